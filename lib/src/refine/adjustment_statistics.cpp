// georient: precision and blunder statistics; see adjustment_statistics.hpp for the equations.
#include "georient/adjustment_statistics.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "georient/error.hpp"

namespace georient {
namespace {

std::string format_fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string format_percent(double fraction) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g %%", 100.0 * fraction);
  return buf;
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kArcsecPerRadian = 180.0 / M_PI * 3600.0;

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

// Log of the upper incomplete gamma Q(a, x) = 1 - P(a, x) by the modified Lentz continued
// fraction (Numerical Recipes §6.2, eq. 6.2.7); converges fast for x > a + 1. In logs, so that
// the tail of a huge test statistic (a gross blunder) still ranks instead of underflowing to 0.
double log_gamma_q_continued_fraction(double a, double x) {
  constexpr double kTiny = 1e-300;
  double b = x + 1.0 - a;
  double c = 1.0 / kTiny;
  double d = 1.0 / b;
  double h = d;
  for (int i = 1; i < 10000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::fabs(delta - 1.0) < 1e-16) break;
  }
  // exp(-x + a log x - lgamma(a)) formed in logs: no overflow for large a or x.
  return -x + a * std::log(x) - std::lgamma(a) + std::log(h);
}

double gamma_q_continued_fraction(double a, double x) {
  return std::exp(log_gamma_q_continued_fraction(a, x));
}

// Lower P(a, x) by its series sum x^n / (a (a+1) ... (a+n)) (NR eq. 6.2.5); for x < a + 1.
double gamma_p_series(double a, double x) {
  double ap = a;
  double sum = 1.0 / a;
  double term = sum;
  for (int n = 1; n < 100000; ++n) {
    ap += 1.0;
    term *= x / ap;
    sum += term;
    if (std::fabs(term) < std::fabs(sum) * 1e-17) break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

double regularized_gamma_q(double a, double x) {
  if (x <= 0.0) return 1.0;
  if (x < a + 1.0) return 1.0 - gamma_p_series(a, x);
  return gamma_q_continued_fraction(a, x);
}

// Finds x in [lo, hi] with f(x) = target for an increasing f by bisection to the last bit.
template <typename F>
double bisect_increasing(F f, double target, double lo, double hi) {
  for (int i = 0; i < 2000; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;  // adjacent doubles: done
    if (f(mid) < target) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

// Moore-Penrose inverse of a symmetric positive semi-definite 3x3 matrix and its rank:
// eigenvalues below 1e-10 of the largest (or of `scale`, when larger) count as zero.
Eigen::Matrix3d pseudo_inverse(const Eigen::Matrix3d& m, double scale, int* rank) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m);
  const double tol = 1e-10 * std::max(scale, eig.eigenvalues().cwiseAbs().maxCoeff());
  Eigen::Vector3d inv = Eigen::Vector3d::Zero();
  int k = 0;
  for (int j = 0; j < 3; ++j) {
    if (eig.eigenvalues()[j] > tol) {
      inv[j] = 1.0 / eig.eigenvalues()[j];
      ++k;
    }
  }
  if (rank) *rank = k;
  return eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
}

// What point_reliability needs besides the point's own blocks.
struct ReliabilityContext {
  const Eigen::MatrixXd* cofactor = nullptr;  // Q_xx
  double variance_factor = 0.0;               // sigma0^2
  double delta0 = 0.0;
  double ellipse_factor = 0.0;
  double vertical_factor = 0.0;
  BlunderTest test = BlunderTest::kPerComponent;
  double alpha = 0.001;
  double critical = 0.0;
  // Indices of omega_x..z, T0_x..z, log_scale among the parameters, -1 when not a parameter.
  int rotation[3] = {-1, -1, -1};
  int translation[3] = {-1, -1, -1};
  int scale = -1;
};

// Norm of the selected entries of dx (scaled), NaN when none of them is a parameter.
double selected_norm(const Eigen::VectorXd& dx, const int (&idx)[3], double unit) {
  double sum = 0.0;
  bool any = false;
  for (int k : idx) {
    if (k < 0) continue;
    any = true;
    sum += dx[k] * dx[k];
  }
  return any ? unit * std::sqrt(sum) : kNaN;
}

// The tests, reliability and precision of one point from the blocks of P and Q_vv (see the file
// comment of adjustment_statistics.hpp): P_i = `weight` (positive semi-definite), A_i = `design`,
// v_i = `residual`, all already along the component axes. Fills the fields of `ps` from
// redundancy_components on.
void point_reliability(const Eigen::Matrix3d& weight, const Eigen::MatrixXd& design,
                       const Eigen::Vector3d& residual, const ReliabilityContext& ctx,
                       PointStatistics& ps) {
  const Eigen::MatrixXd& q = *ctx.cofactor;
  const Eigen::Matrix3d aqa = design * q * design.transpose();  // A_i Q_xx A_i^T
  const Eigen::Matrix3d m = weight - weight * aqa * weight;     // (P Q_vv P)_ii
  const Eigen::Vector3d g = weight * residual;                  // (P v)_i
  int weight_rank = 0;
  const Eigen::Matrix3d weight_pinv = pseudo_inverse(weight, 0.0, &weight_rank);
  const Eigen::Matrix3d projector =
      weight_rank == 3 ? Eigen::Matrix3d::Identity() : Eigen::Matrix3d(weight_pinv * weight);
  const Eigen::Matrix3d redundancy = projector - aqa * weight;  // (Q_vv P)_ii
  ps.redundancy_number = redundancy.trace();
  const double weight_scale = weight.trace();
  for (int j = 0; j < 3; ++j) {
    const bool observed = weight(j, j) > 1e-12 * weight_scale;
    // No weight, or (almost) no redundancy: the component is not controlled, no test.
    const bool tested = observed && m(j, j) > 1e-10 * weight(j, j);
    ps.redundancy_components[j] = observed ? redundancy(j, j) : kNaN;
    if (!tested) {
      ps.w[j] = ps.mdb[j] = ps.delta_bar[j] = kNaN;
      ps.mdb_translation_m[j] = ps.mdb_rotation_arcsec[j] = ps.mdb_scale_ppm[j] = kNaN;
      continue;
    }
    ps.w[j] = g[j] / std::sqrt(m(j, j));
    ps.mdb[j] = ctx.delta0 / std::sqrt(m(j, j));
    ps.delta_bar[j] = ps.mdb[j] * std::sqrt(std::max(0.0, weight(j, j) - m(j, j)));
    // External reliability: the parameter shift Q_xx A^T P c nabla0 of an undetected blunder.
    const Eigen::VectorXd dx = q * (design.transpose() * weight.col(j)) * ps.mdb[j];
    ps.mdb_translation_m[j] = selected_norm(dx, ctx.translation, 1.0);
    ps.mdb_rotation_arcsec[j] = selected_norm(dx, ctx.rotation, kArcsecPerRadian);
    ps.mdb_scale_ppm[j] = ctx.scale >= 0 ? std::fabs(dx[ctx.scale]) * 1e6 : kNaN;
  }
  ps.w_max = 0.0;
  for (int j = 0; j < 3; ++j) {
    if (!std::isnan(ps.w[j])) ps.w_max = std::max(ps.w_max, std::fabs(ps.w[j]));
  }
  ps.studentized = ctx.variance_factor > 0.0
                       ? Eigen::Vector3d(ps.w / std::sqrt(ctx.variance_factor))
                       : Eigen::Vector3d::Zero();
  // The 3-D test and the 3-D gross error on the testable subspace of the point.
  int dof = 0;
  const Eigen::Matrix3d m_pinv = pseudo_inverse(m, 1e-10 * weight_scale, &dof);
  ps.point_test_dof = dof;
  ps.point_test = dof > 0 ? g.dot(m_pinv * g) : 0.0;
  const double point_log_p = chi_square_log_upper_tail(ps.point_test, dof > 0 ? dof : 1);
  ps.point_test_p = dof > 0 ? std::exp(point_log_p) : 1.0;
  ps.gross_error = m_pinv * g;
  ps.gross_error_sd = m_pinv.diagonal().cwiseMax(0.0).cwiseSqrt();
  for (int j = 0; j < 3; ++j) {
    if (std::isnan(ps.w[j])) ps.gross_error[j] = ps.gross_error_sd[j] = kNaN;
  }
  if (ctx.test == BlunderTest::kPerComponent) {
    ps.log_p = ps.w_max > 0.0 ? chi_square_log_upper_tail(ps.w_max * ps.w_max, 1.0) : 0.0;
    ps.rejected = ps.w_max > ctx.critical;
  } else {
    ps.log_p = dof > 0 ? point_log_p : 0.0;
    const double critical =
        dof == 3 ? ctx.critical : (dof > 0 ? chi_square_quantile(1.0 - ctx.alpha, dof) : kNaN);
    ps.rejected = dof > 0 && ps.point_test > critical;
  }
  // Precision of the adjusted point and its 95 % figures.
  const Eigen::Matrix3d adjusted_covariance = ctx.variance_factor * aqa;
  ps.adjusted_sd = adjusted_covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  const double h11 = adjusted_covariance(0, 0);
  const double h22 = adjusted_covariance(1, 1);
  const double h12 = adjusted_covariance(0, 1);
  const double mean = 0.5 * (h11 + h22);
  const double radius = std::hypot(0.5 * (h11 - h22), h12);
  ps.ellipse_a = ctx.ellipse_factor * std::sqrt(std::max(0.0, mean + radius));
  ps.ellipse_b = ctx.ellipse_factor * std::sqrt(std::max(0.0, mean - radius));
  // Major axis at theta counter-clockwise from axis 1; azimuth = 90 deg - theta, in [0, 180).
  const double theta_deg = 0.5 * std::atan2(2.0 * h12, h11 - h22) * 180.0 / M_PI;
  double azimuth = std::fmod(90.0 - theta_deg, 180.0);
  if (azimuth < 0.0) azimuth += 180.0;
  ps.ellipse_azimuth_deg = azimuth >= 180.0 ? 0.0 : azimuth;
  ps.vertical_95 = ctx.vertical_factor * ps.adjusted_sd[2];
}

// The covariance of a constrained adjustment in the full model's parameters (omega, T0, log s;
// AdjustmentStatistics::full_covariance): J C J^T with J's column j the derivative of the full
// parameters by free parameter free_columns[j] (rx ry rz, T0_x T0_y T0_z, log s).
void full_model_covariance(AdjustmentStatistics& st, const std::vector<int>& free_columns,
                           const Eigen::Matrix3d& euler,
                           const Eigen::Matrix<double, 3, 7>& held_rows) {
  const bool similarity = st.type == TransformType::kSimilarity;
  const Eigen::Index full = similarity ? 7 : 6;
  st.full_parameter_names = {"omega_x", "omega_y", "omega_z", "T0_x", "T0_y", "T0_z"};
  if (similarity) st.full_parameter_names.emplace_back("log_scale");
  const Eigen::Index u = static_cast<Eigen::Index>(free_columns.size());
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(full, u);
  for (Eigen::Index col = 0; col < u; ++col) {
    const int k = free_columns[static_cast<std::size_t>(col)];
    j.block<3, 1>(3, col) = held_rows.col(k);  // T0_k of a held t_k: d(s R p0)_k
    if (k < 3) j.block<3, 1>(0, col) = euler.col(k);
    if (k >= 3) j(k, col) = 1.0;  // a free T0_k, or log s
  }
  Eigen::MatrixXd c = j * st.covariance * j.transpose();
  c = 0.5 * (c + c.transpose()).eval();
  // A full parameter no free one moves: exactly zero (not a -0 or a rounding residue).
  for (Eigen::Index r = 0; r < full; ++r) {
    if (j.row(r).cwiseAbs().maxCoeff() == 0.0) {
      c.row(r).setZero();
      c.col(r).setZero();
    }
  }
  st.full_covariance = std::move(c);
}

}  // namespace

AdjustmentStatistics compute_adjustment_statistics(const Observations& obs,
                                                   const AdjustedTransform& transform,
                                                   const StatisticsOptions& options) {
  obs.validate();
  if (!(options.global_alpha > 0.0 && options.global_alpha < 1.0) ||
      !(options.blunder_alpha > 0.0 && options.blunder_alpha < 1.0)) {
    throw Error("StatisticsOptions: significance levels must be in (0, 1)");
  }
  if (!(options.power > 0.0 && options.power < 1.0)) {
    throw Error("StatisticsOptions: the power of the test must be in (0, 1)");
  }
  AdjustmentStatistics st;
  st.type = transform.type;
  const ParameterConstraints& fixed = options.fixed;
  const bool constrained = transform.type != TransformType::kAffine && fixed.any();
  if (transform.type == TransformType::kAffine && fixed.any()) {
    throw Error("StatisticsOptions: an affine type has no parameters to hold");
  }
  st.num_parameters =
      constrained ? fixed.free_count(transform.type) : parameter_count(transform.type);
  st.global_alpha = options.global_alpha;
  st.blunder_test = options.blunder_test;
  st.blunder_alpha = options.blunder_alpha;
  const int u = st.num_parameters;
  const bool affine = transform.type == TransformType::kAffine;
  const Eigen::Matrix3d linear = affine ? transform.affine.linear : transform.similarity.linear();
  const Eigen::Vector3d t =
      affine ? transform.affine.translation : transform.similarity.translation;

  const Eigen::VectorXd ref_w = obs.reference_weights();
  const Eigen::Vector3d p0 = weighted_centroid(obs.source, ref_w);
  const Eigen::Vector3d q0 = weighted_centroid(obs.target, ref_w);
  st.source_reference = p0;
  // T0 - q0 = A p0 + t - q0: the only place the large coordinates meet; ~1e-16 of |t|.
  const Eigen::Vector3d d = (linear * p0 + t) - q0;

  // A constrained model: the 7 columns (rx ry rz, T0, log s) of which the free ones are the
  // parameters; `euler` maps the angle increments to omega (R = Rx Ry Rz: omega = E dangles).
  std::vector<int> free_columns;
  Eigen::Matrix3d euler = Eigen::Matrix3d::Identity();
  if (constrained) {
    const char* const all[7] = {"rx", "ry", "rz", "T0_x", "T0_y", "T0_z", "log_scale"};
    for (int k = 0; k < 7; ++k) {
      const bool is_free =
          k < 6 ? !fixed.fixed[k] : transform.type == TransformType::kSimilarity && !fixed.fixed[6];
      if (!is_free) continue;
      free_columns.push_back(k);
      st.parameter_names.emplace_back(all[k]);
    }
    OmegaPhiKappa opk = omega_phi_kappa_from_rotation(transform.similarity.rotation);
    if (fixed.is_fixed(HelmertParameter::kRx)) opk.omega = fixed.value_of(HelmertParameter::kRx);
    if (fixed.is_fixed(HelmertParameter::kRy)) opk.phi = fixed.value_of(HelmertParameter::kRy);
    const Eigen::Matrix3d rx = Eigen::AngleAxisd(opk.omega, Eigen::Vector3d::UnitX()).matrix();
    const Eigen::Matrix3d ry = Eigen::AngleAxisd(opk.phi, Eigen::Vector3d::UnitY()).matrix();
    euler.col(1) = rx * Eigen::Vector3d::UnitY();
    euler.col(2) = rx * ry * Eigen::Vector3d::UnitZ();
  } else if (affine) {
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        st.parameter_names.push_back("a" + std::to_string(j + 1) + std::to_string(k + 1));
  } else {
    st.parameter_names = {"omega_x", "omega_y", "omega_z"};
  }
  if (!constrained) {
    st.parameter_names.insert(st.parameter_names.end(), {"T0_x", "T0_y", "T0_z"});
    if (transform.type == TransformType::kSimilarity) st.parameter_names.emplace_back("log_scale");
  }
  // d(s R p0)/d(rx ry rz, log s): the rows of a held t_k (T0_k = (s R p0)_k + t_k moves with them).
  const Eigen::Vector3d image0 = linear * p0;
  Eigen::Matrix<double, 3, 7> held_rows = Eigen::Matrix<double, 3, 7>::Zero();
  if (constrained) {
    held_rows.block<3, 3>(0, 0) = -skew(image0) * euler;
    held_rows.col(6) = image0;
    for (int k = 0; k < 3; ++k) {
      if (!fixed.fixed[3 + k]) held_rows.row(k).setZero();
    }
  }

  const Eigen::Index n_all = obs.size();
  st.points.resize(n_all);
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> whitened_design(n_all);
  std::vector<Eigen::Vector3d> whitened_residual(n_all);
  // A partial point's design as it is (its square-root weight has no inverse to recover it).
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> partial_design(
      obs.observed.empty() ? 0 : n_all);
  Eigen::Index observed_components = 0;
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(u, u);
  double square_sum = 0.0;
  double plain_square_sum = 0.0;
  for (Eigen::Index i = 0; i < n_all; ++i) {
    PointStatistics& ps = st.points[i];
    ps.index = i;
    ps.used = obs.used(i);
    const Eigen::Vector3d pc = obs.source.col(i) - p0;
    // v = (q - q0) - A (p - p0) - (T0 - q0): residual formed from block-sized numbers.
    ps.residual = (obs.target.col(i) - q0) - linear * pc - d;
    ps.residual_norm = ps.residual.norm();
    if (!ps.used) continue;
    ++st.num_points;
    observed_components += obs.observed_count(i);
    const bool partial = obs.partial(i);
    if (partial) {  // the observed components of the residual only
      const Eigen::Matrix3d h =
          obs.observed_axes.empty() ? Eigen::Matrix3d::Identity() : obs.observed_axes[i];
      const Eigen::Vector3d along = h * ps.residual;
      for (int j = 0; j < 3; ++j) {
        if ((obs.observed[i] >> j) & 1u) plain_square_sum += along[j] * along[j];
      }
    } else {
      plain_square_sum += ps.residual.squaredNorm();
    }
    const Eigen::Matrix3d c = obs.residual_covariance(i, linear);
    const Eigen::LLT<Eigen::Matrix3d> llt(c);
    if (llt.info() != Eigen::Success && !partial) {
      throw Error("compute_adjustment_statistics: covariance of point " + std::to_string(i) +
                  " is not positive definite");
    }
    Eigen::Matrix<double, 3, Eigen::Dynamic> a(3, u);
    const Eigen::Vector3d image = linear * pc;
    if (affine) {
      a.setZero();
      for (Eigen::Index j = 0; j < 3; ++j) a.block<1, 3>(j, 3 * j) = pc.transpose();
      a.block<3, 3>(0, 9).setIdentity();
    } else if (constrained) {
      Eigen::Matrix<double, 3, 7> all;
      all.block<3, 3>(0, 0) = -skew(image) * euler;  // d(model)/d(rx ry rz)
      all.block<3, 3>(0, 3).setIdentity();
      all.col(6) = image;
      all += held_rows;
      for (int j = 0; j < u; ++j) a.col(j) = all.col(free_columns[static_cast<std::size_t>(j)]);
    } else {
      a.block<3, 3>(0, 0) = -skew(image);  // d(model)/d(omega): omega x (sR p')
      a.block<3, 3>(0, 3).setIdentity();
      if (u == 7) a.col(6) = image;  // d(model)/d(log s)
    }
    if (partial) {
      const Eigen::Matrix3d w = obs.sqrt_weight(i, linear);
      whitened_design[i] = w * a;
      whitened_residual[i] = w * ps.residual;
      partial_design[i] = a;
    } else {
      whitened_design[i] = llt.matrixL().solve(a);
      whitened_residual[i] = llt.matrixL().solve(ps.residual);
    }
    normal += whitened_design[i].transpose() * whitened_design[i];
    square_sum += whitened_residual[i].squaredNorm();
  }
  st.num_observations = observed_components;  // 3n when every point is 3-D
  st.redundancy = st.num_observations - u;
  st.weighted_square_sum = square_sum;
  // Per point (3 components): sqrt(sum |v_i|^2 / n) when all are 3-D.
  st.rms_residual =
      st.num_observations > 0
          ? std::sqrt(3.0 * plain_square_sum / static_cast<double>(st.num_observations))
          : 0.0;
  if (st.redundancy <= 0) {
    st.reason = "no redundancy: " + std::to_string(st.num_points) + " points (" +
                std::to_string(st.num_observations) + " observed components) for " +
                std::to_string(u) + " parameters";
    return st;
  }
  // Jacobi scaling before the inversion: the columns mix radians, metres and log scale.
  const Eigen::VectorXd diag = normal.diagonal();
  if (!(diag.minCoeff() > 0.0)) {
    st.reason = "normal matrix is singular (a parameter is not determined)";
    return st;
  }
  const Eigen::VectorXd scaling = diag.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd scaled = scaling.asDiagonal() * normal * scaling.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled);
  const double condition = eig.eigenvalues().maxCoeff() / eig.eigenvalues().minCoeff();
  if (!(eig.eigenvalues().minCoeff() > 0.0) || !(condition < 1e14)) {
    st.reason = "normal matrix is singular or ill-conditioned (condition " +
                std::to_string(condition) + "): collinear or coincident control";
    return st;
  }
  st.cofactor = scaling.asDiagonal() *
                (eig.eigenvectors() * eig.eigenvalues().cwiseInverse().asDiagonal() *
                 eig.eigenvectors().transpose()) *
                scaling.asDiagonal();
  st.cofactor = 0.5 * (st.cofactor + st.cofactor.transpose()).eval();
  st.variance_factor = square_sum / static_cast<double>(st.redundancy);
  st.sigma0 = std::sqrt(st.variance_factor);
  st.covariance = st.variance_factor * st.cofactor;
  st.parameter_sd = st.covariance.diagonal().cwiseSqrt();
  st.parameter_sd_a_priori = st.cofactor.diagonal().cwiseSqrt();
  const Eigen::VectorXd inv_sd = st.parameter_sd_a_priori.cwiseInverse();
  st.correlation = inv_sd.asDiagonal() * st.cofactor * inv_sd.asDiagonal();
  if (constrained) {
    full_model_covariance(st, free_columns, euler, held_rows);
  } else {
    st.full_parameter_names = st.parameter_names;
    st.full_covariance = st.covariance;
  }

  const auto r = static_cast<double>(st.redundancy);
  st.chi2_lower = chi_square_quantile(0.5 * options.global_alpha, r);
  st.chi2_upper = chi_square_quantile(1.0 - 0.5 * options.global_alpha, r);
  st.global_test_passed = st.chi2_lower <= square_sum && square_sum <= st.chi2_upper;

  // Survey-unit standard deviations and the covariance of the origin translation t = T0 - A p0.
  Eigen::MatrixXd jt = Eigen::MatrixXd::Zero(3, u);
  if (affine) {
    for (Eigen::Index j = 0; j < 3; ++j) jt.block<1, 3>(j, 3 * j) = -p0.transpose();
    jt.block<3, 3>(0, 9).setIdentity();
    st.rotation_sd_arcsec.setConstant(kNaN);
    st.scale_sd_ppm = kNaN;
    st.translation_sd_m = st.parameter_sd.segment<3>(9);
  } else if (constrained) {
    // The 7 columns, then the free ones: t = T0 - s R p0 for a free t_k; a held t_k has no SD.
    Eigen::Matrix<double, 3, 7> jt_all = Eigen::Matrix<double, 3, 7>::Zero(), jt0_all = jt_all;
    jt_all.block<3, 3>(0, 0) = skew(image0) * euler;
    jt_all.block<3, 3>(0, 3).setIdentity();
    jt_all.col(6) = -image0;
    jt0_all.block<3, 3>(0, 3).setIdentity();
    jt0_all += held_rows;  // T0_k of a held t_k: (s R p0)_k + t_k
    Eigen::MatrixXd jt0(3, u);
    for (int k = 0; k < 3; ++k) {
      if (fixed.fixed[3 + k]) jt_all.row(k).setZero();
    }
    for (int j = 0; j < u; ++j) {
      jt.col(j) = jt_all.col(free_columns[static_cast<std::size_t>(j)]);
      jt0.col(j) = jt0_all.col(free_columns[static_cast<std::size_t>(j)]);
    }
    st.translation_sd_m = (jt0 * st.covariance * jt0.transpose()).diagonal().cwiseSqrt();
    st.rotation_sd_arcsec.setConstant(kNaN);
    st.scale_sd_ppm = kNaN;
    for (int j = 0; j < u; ++j) {
      const int k = free_columns[static_cast<std::size_t>(j)];
      if (k < 3) st.rotation_sd_arcsec[k] = st.parameter_sd[j] * kArcsecPerRadian;
      if (k == 6) st.scale_sd_ppm = st.parameter_sd[j] * 1e6;
    }
  } else {
    jt.block<3, 3>(0, 0) = skew(image0);  // -d(sR p0)/d(omega)
    jt.block<3, 3>(0, 3).setIdentity();
    if (u == 7) jt.col(6) = -image0;
    st.rotation_sd_arcsec = st.parameter_sd.head<3>() * kArcsecPerRadian;
    st.translation_sd_m = st.parameter_sd.segment<3>(3);
    st.scale_sd_ppm = u == 7 ? st.parameter_sd[6] * 1e6 : kNaN;
  }
  st.origin_translation_sd_m = (jt * st.covariance * jt.transpose()).diagonal().cwiseSqrt();

  // Blunder tests and reliability on the blocks of P and Q_vv, along the component axes.
  st.blunder_critical = options.blunder_test == BlunderTest::kPerComponent
                            ? normal_quantile(1.0 - 0.5 * options.blunder_alpha)
                            : chi_square_quantile(1.0 - options.blunder_alpha, 3.0);
  st.power = options.power;
  st.delta0 = normal_quantile(1.0 - 0.5 * options.blunder_alpha) + normal_quantile(options.power);
  st.ellipse_factor = std::sqrt(chi_square_quantile(0.95, 2.0));
  st.vertical_factor = normal_quantile(0.975);
  ReliabilityContext ctx;
  ctx.cofactor = &st.cofactor;
  ctx.variance_factor = st.variance_factor;
  ctx.delta0 = st.delta0;
  ctx.ellipse_factor = st.ellipse_factor;
  ctx.vertical_factor = st.vertical_factor;
  ctx.test = options.blunder_test;
  ctx.alpha = options.blunder_alpha;
  ctx.critical = st.blunder_critical;
  const auto parameter_index = [&st](const char* name) {
    const auto it = std::find(st.parameter_names.begin(), st.parameter_names.end(), name);
    return it == st.parameter_names.end() ? -1 : static_cast<int>(it - st.parameter_names.begin());
  };
  const char* rotation_names[3] = {"omega_x", "omega_y", "omega_z"};
  const char* translation_names[3] = {"T0_x", "T0_y", "T0_z"};
  for (int k = 0; k < 3; ++k) {
    ctx.rotation[k] = parameter_index(rotation_names[k]);
    ctx.translation[k] = parameter_index(translation_names[k]);
  }
  ctx.scale = parameter_index("log_scale");
  double worst = 1.0;  // the smallest log p-value so far (log p <= 0)
  for (Eigen::Index i = 0; i < n_all; ++i) {
    PointStatistics& ps = st.points[i];
    if (!ps.used) continue;
    const Eigen::Matrix3d axes =
        options.component_axes ? options.component_axes(i) : Eigen::Matrix3d::Identity();
    if (!((axes * axes.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-9)) {
      throw Error("StatisticsOptions: the component axes of point " + std::to_string(i) +
                  " are not orthonormal");
    }
    // P_i = C_i^-1 and A_i = L_i A~_i (recomputed: no second copy per point), v_i, rotated
    // onto the component axes.
    Eigen::Matrix3d weight;
    Eigen::MatrixXd design;
    if (obs.partial(i)) {  // P_i = W^T W, rank 1 or 2
      const Eigen::Matrix3d w = obs.sqrt_weight(i, linear);
      weight = axes * (w.transpose() * w) * axes.transpose();
      design = axes * partial_design[i];
    } else {
      const Eigen::LLT<Eigen::Matrix3d> llt(obs.residual_covariance(i, linear));
      weight = axes * llt.solve(Eigen::Matrix3d::Identity()) * axes.transpose();
      design = axes * (llt.matrixL() * whitened_design[i]);
    }
    point_reliability(0.5 * (weight + weight.transpose()), design, axes * ps.residual, ctx, ps);
    if (ps.log_p < worst) {
      worst = ps.log_p;
      st.worst_point = i;
    }
    st.any_rejected = st.any_rejected || ps.rejected;
  }
  st.reason.clear();
  return st;
}

double regularized_gamma_p(double a, double x) {
  if (!(a > 0.0) || !(x >= 0.0)) throw Error("regularized_gamma_p: needs a > 0 and x >= 0");
  if (x == 0.0) return 0.0;
  if (std::isinf(x)) return 1.0;
  if (x < a + 1.0) return gamma_p_series(a, x);
  return 1.0 - gamma_q_continued_fraction(a, x);
}

double chi_square_cdf(double x, double k) {
  if (!(k > 0.0)) throw Error("chi_square_cdf: degrees of freedom must be positive");
  if (x <= 0.0) return 0.0;
  return regularized_gamma_p(0.5 * k, 0.5 * x);
}

double chi_square_quantile(double p, double k) {
  if (!(p > 0.0 && p < 1.0) || !(k > 0.0)) {
    throw Error("chi_square_quantile: needs p in (0, 1) and k > 0");
  }
  double hi = std::max(1.0, k);
  while (chi_square_cdf(hi, k) < p) hi *= 2.0;
  if (p <= 0.5)
    return bisect_increasing([k](double x) { return chi_square_cdf(x, k); }, p, 0.0, hi);
  // Upper half: bisect on -Q = P - 1, computed directly, so 1 - p keeps its relative accuracy.
  return bisect_increasing([k](double x) { return -regularized_gamma_q(0.5 * k, 0.5 * x); },
                           -(1.0 - p), 0.0, hi);
}

double chi_square_log_upper_tail(double x, double k) {
  if (!(k > 0.0)) throw Error("chi_square_log_upper_tail: degrees of freedom must be positive");
  if (!(x > 0.0)) return 0.0;
  if (std::isinf(x)) return -std::numeric_limits<double>::infinity();
  const double a = 0.5 * k;
  const double y = 0.5 * x;
  if (y < a + 1.0) return std::log1p(-gamma_p_series(a, y));  // Q is not small here
  return log_gamma_q_continued_fraction(a, y);
}

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

double normal_quantile(double p) {
  if (!(p > 0.0 && p < 1.0)) throw Error("normal_quantile: needs p in (0, 1)");
  if (p > 0.5) return -normal_quantile(1.0 - p);  // symmetry; the lower tail is accurate in erfc
  double z = bisect_increasing(normal_cdf, p, -40.0, 0.0);
  // One Newton step on the bisection result removes the last bits of the bracket error.
  const double density = std::exp(-0.5 * z * z) / std::sqrt(2.0 * M_PI);
  if (density > 0.0) z -= (normal_cdf(z) - p) / density;
  return z;
}

std::string global_test_advice(const AdjustmentStatistics& st) {
  if (!st.ok() || st.global_test_passed) return {};
  const std::string chance = "A correct model with correct sigmas also fails this test in " +
                             format_percent(st.global_alpha) + " of surveys (its alpha).";
  if (st.weighted_square_sum > st.chi2_upper) {
    return "The residuals are larger than the a-priori sigmas predict (sigma0 " +
           format_fixed(st.sigma0, 2) +
           " > 1). Check, in this order: a blunder the w-test did not single out (largest |w|, "
           "leave-one-out residuals); the sigmas (too optimistic, or in the wrong unit); the "
           "height system (orthometric heights read as ellipsoidal) and the datum of the "
           "control; the transform kind. Scaling the precision by sigma0 is right only once "
           "these are ruled out. " +
           chance;
  }
  return "The residuals are smaller than the a-priori sigmas predict (sigma0 " +
         format_fixed(st.sigma0, 2) +
         " < 1): the sigmas are probably too pessimistic (or in the wrong unit), or the "
         "points are not independent (coordinates from one adjustment); the reported precision "
         "is then too pessimistic. " +
         chance;
}

}  // namespace georient
