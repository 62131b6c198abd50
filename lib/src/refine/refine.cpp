// georient: Ceres refinement of an absolute orientation; see refine.hpp for the model.
#include "georient/refine.hpp"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "georient/error.hpp"

namespace georient {
namespace {

constexpr NameEntry<LossType> kLossTypeNames[] = {
    {LossType::kSquared, "squared"},
    {LossType::kHuber, "huber"},
    {LossType::kCauchy, "cauchy"},
};

// Whitens e by the Cholesky factor of the 3x3 covariance c (c = L L^T): returns L^-1 e, so that
// |L^-1 e|^2 = e^T c^-1 e. Written out for a templated scalar so that automatic differentiation
// carries the derivative of c (which depends on s and R in the errors-in-variables cost).
template <typename T>
void whiten_by_cholesky(const Eigen::Matrix<T, 3, 3>& c, const Eigen::Matrix<T, 3, 1>& e, T* out) {
  using std::sqrt;
  const T l00 = sqrt(c(0, 0));
  const T l10 = c(1, 0) / l00;
  const T l20 = c(2, 0) / l00;
  const T l11 = sqrt(c(1, 1) - l10 * l10);
  const T l21 = (c(2, 1) - l20 * l10) / l11;
  const T l22 = sqrt(c(2, 2) - l20 * l20 - l21 * l21);
  out[0] = e(0) / l00;  // forward substitution L y = e
  out[1] = (e(1) - l10 * out[0]) / l11;
  out[2] = (e(2) - l20 * out[0] - l21 * out[1]) / l22;
}

// What the two residuals below share: one shifted point pair and the whitening of its error e.
// Ceres minimises 1/2 |r|^2, so r must be whitened: with the a-priori covariance C = L L^T of e
// (Cholesky), r = L^-1 e gives |r|^2 = e^T C^-1 e, the Mahalanobis norm of the error, i.e. r is
// the error scaled by the square root of the information matrix C^-1 = L^-T L^-1 (the same
// weighting as the pose_graph_3d example's sqrt_information).
//
// Plain weighting: C = Sigma_target (or I / w) is fixed and L^-1 is precomputed.
// Errors in variables: C = Sigma_target + F Sigma_source F^T for the current linear part F of the
// transform (s Q for a similarity, A for an affine map), the covariance of e when the source point
// is also observed with error (first order, exact because the observation equation is linear in
// the true source point); L is formed from the parameters on every evaluation.
class WeightedPair {
 public:
  WeightedPair(const Eigen::Vector3d& source_shifted, const Eigen::Vector3d& target_shifted,
               const Eigen::Matrix3d& sqrt_information)
      : p_(source_shifted), q_(target_shifted), a_(sqrt_information) {}
  WeightedPair(const Eigen::Vector3d& source_shifted, const Eigen::Vector3d& target_shifted,
               const Eigen::Matrix3d& target_covariance, const Eigen::Matrix3d& source_covariance)
      : p_(source_shifted),
        q_(target_shifted),
        errors_in_variables_(true),
        a_(target_covariance),
        b_(source_covariance) {}

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW

 protected:
  // r = L^-1 e; `linear` (F) is used only with errors in variables.
  template <typename T>
  void whiten(const Eigen::Matrix<T, 3, 3>& linear, const Eigen::Matrix<T, 3, 1>& e,
              T* residual) const {
    if (!errors_in_variables_) {
      Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residual);
      r = a_.cast<T>() * e;
      return;
    }
    const Eigen::Matrix<T, 3, 3> c = a_.cast<T>() + linear * b_.cast<T>() * linear.transpose();
    whiten_by_cholesky(c, e, residual);
  }

  Eigen::Vector3d p_;
  Eigen::Vector3d q_;
  bool errors_in_variables_ = false;
  // Plain: the sqrt information L^-1; errors in variables: Sigma_target, and b_ = Sigma_source
  // (two matrices, not three: a block per point, so 72 bytes a point).
  Eigen::Matrix3d a_;
  Eigen::Matrix3d b_ = Eigen::Matrix3d::Zero();
};

// Residual of one correspondence for the rigid and similarity types.
//
// With the shifted coordinates p' = D (source - p0) and q' = target - q0 (refine.hpp), where
// D = I for a proper start and D = diag(1, 1, -1) inside a reflection, the model is
//
//     q' = s Q p' + d,     s = exp(log_s),  Q the unit quaternion's rotation,  R = Q D,
//
// and the error e = q' - s Q p' - d is whitened by WeightedPair, with F = s Q and the model
// covariance Sigma' = D Sigma_source D (the caller applies D).
class SimilarityResidual : public WeightedPair {
 public:
  using WeightedPair::WeightedPair;

  template <typename T>
  bool operator()(const T* quaternion, const T* shift, const T* log_scale, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(quaternion);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> d(shift);
    const T s = exp(log_scale[0]);
    const Eigen::Matrix<T, 3, 1> e = q_.cast<T>() - s * (q * p_.cast<T>()) - d;
    // The rotation matrix is needed only for the errors-in-variables covariance.
    const Eigen::Matrix<T, 3, 3> linear = errors_in_variables_
                                              ? Eigen::Matrix<T, 3, 3>(s * q.toRotationMatrix())
                                              : Eigen::Matrix<T, 3, 3>::Zero();
    whiten(linear, e, residual);
    return true;
  }
};

// Residual of one correspondence for the affine type: with p' = source - p0, q' = target - q0,
//
//     e = q' - A p' - d,     A row-major in a[9],
//
// whitened by WeightedPair with F = A.
class AffineResidual : public WeightedPair {
 public:
  using WeightedPair::WeightedPair;

  template <typename T>
  bool operator()(const T* linear, const T* shift, T* residual) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 3, Eigen::RowMajor>> a(linear);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> d(shift);
    const Eigen::Matrix<T, 3, 1> e = q_.cast<T>() - a * p_.cast<T>() - d;
    whiten(Eigen::Matrix<T, 3, 3>(a), e, residual);
    return true;
  }
};

// R = Rx(a) Ry(b) Rz(c) (omega-phi-kappa, transform.hpp) for a templated scalar.
template <typename T>
Eigen::Matrix<T, 3, 3> rotation_xyz(const T* angles) {
  using std::cos;
  using std::sin;
  Eigen::Matrix<T, 3, 3> x = Eigen::Matrix<T, 3, 3>::Identity(), y = x, z = x;
  x(1, 1) = x(2, 2) = cos(angles[0]);
  x(2, 1) = sin(angles[0]);
  x(1, 2) = -x(2, 1);
  y(0, 0) = y(2, 2) = cos(angles[1]);
  y(0, 2) = sin(angles[1]);
  y(2, 0) = -y(0, 2);
  z(0, 0) = z(1, 1) = cos(angles[2]);
  z(1, 0) = sin(angles[2]);
  z(0, 1) = -z(1, 0);
  return x * y * z;
}

// Residual of one correspondence for a constrained rigid/similarity model
// (parameter_constraints.hpp): angles (rx, ry, rz) of R = Rx Ry Rz, so that a held angle is
// exactly one constant parameter; e = q' - s R p' - d, where a held translation t_k replaces the
// shift component by d_k = t_k - q0_k + (s R p0)_k (then e_k = q_k - (s R p)_k - t_k).
class ConstrainedResidual : public WeightedPair {
 public:
  template <typename... Args>
  ConstrainedResidual(const Eigen::Vector3d& p0, const Eigen::Vector3d& held_t_minus_q0,
                      const std::array<bool, 3>& held, const Args&... pair)
      : WeightedPair(pair...), p0_(p0), tq_(held_t_minus_q0), held_(held) {}

  template <typename T>
  bool operator()(const T* angles, const T* shift, const T* log_scale, T* residual) const {
    const Eigen::Matrix<T, 3, 3> linear = exp(log_scale[0]) * rotation_xyz(angles);
    Eigen::Matrix<T, 3, 1> d(shift[0], shift[1], shift[2]);
    if (held_[0] || held_[1] || held_[2]) {
      const Eigen::Matrix<T, 3, 1> image0 = linear * p0_.cast<T>();
      for (int k = 0; k < 3; ++k) {
        if (held_[k]) d[k] = T(tq_[k]) + image0[k];
      }
    }
    const Eigen::Matrix<T, 3, 1> e = q_.cast<T>() - linear * p_.cast<T>() - d;
    whiten(linear, e, residual);
    return true;
  }

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW

 private:
  Eigen::Vector3d p0_, tq_;
  std::array<bool, 3> held_;
};

// The residual blocks of one problem, functors and cost functions each in one array: no heap
// allocation per block beyond Ceres' own residual block (and the cost function's 3 block sizes).
template <typename Functor, int... Sizes>
class ResidualBlocks {
 public:
  using Cost = ceres::AutoDiffCostFunction<Functor, 3, Sizes...>;
  explicit ResidualBlocks(std::size_t n) {
    functors_.reserve(n);  // never reallocated: the Problem keeps pointers into both arrays
    costs_.reserve(n);
  }
  template <typename... Args>
  ceres::CostFunction* add(const Args&... args) {
    functors_.emplace_back(args...);
    costs_.emplace_back(&functors_.back(), ceres::DO_NOT_TAKE_OWNERSHIP);
    return &costs_.back();
  }

 private:
  std::vector<Functor> functors_;
  std::vector<Cost> costs_;
};

// Cost, gradient max-norm and the scale-free relative gradient at the current parameter values.
struct Evaluation {
  double cost = 0.0;
  double gradient_max_norm = 0.0;
  double relative_gradient = 0.0;
};

// The squared column norms of the Jacobian (tangent space), summed block by block: the whole
// sparse Jacobian of Problem::Evaluate would cost ~500 bytes a point. Rows in block order and
// columns in the order the parameter blocks were first used, as in that Jacobian (same sums, same
// order); a constant block (the scale of the rigid model) has zero columns.
std::vector<double> jacobian_column_squares(ceres::Problem& problem) {
  std::vector<ceres::ResidualBlockId> blocks;
  problem.GetResidualBlocks(&blocks);
  std::vector<double*> parameters;  // in the order of first use
  std::vector<int> offset{0};
  std::vector<double*> block_parameters;
  for (const ceres::ResidualBlockId block : blocks) {
    problem.GetParameterBlocksForResidualBlock(block, &block_parameters);
    for (double* x : block_parameters) {
      if (std::find(parameters.begin(), parameters.end(), x) != parameters.end()) continue;
      parameters.push_back(x);
      offset.push_back(offset.back() + problem.ParameterBlockTangentSize(x));
    }
  }
  std::vector<double> column_sq(static_cast<std::size_t>(offset.back()), 0.0);
  std::vector<std::vector<double>> jacobian_storage;
  std::vector<double*> jacobians;
  std::vector<int> column;  // first column of each of the block's parameter blocks
  double block_residuals[3];
  for (const ceres::ResidualBlockId block : blocks) {
    problem.GetParameterBlocksForResidualBlock(block, &block_parameters);
    const std::size_t m = block_parameters.size();
    jacobian_storage.resize(m);
    jacobians.assign(m, nullptr);
    column.assign(m, 0);
    for (std::size_t k = 0; k < m; ++k) {
      const auto at = std::find(parameters.begin(), parameters.end(), block_parameters[k]);
      const std::size_t index = static_cast<std::size_t>(at - parameters.begin());
      column[k] = offset[index];
      if (problem.IsParameterBlockConstant(block_parameters[k])) continue;
      jacobian_storage[k].resize(static_cast<std::size_t>(3 * (offset[index + 1] - offset[index])));
      jacobians[k] = jacobian_storage[k].data();
    }
    double cost = 0.0;
    if (!problem.EvaluateResidualBlock(block, true, &cost, block_residuals, jacobians.data())) {
      throw Error("refine: Ceres could not evaluate a residual block's Jacobian");
    }
    for (int r = 0; r < 3; ++r) {
      for (std::size_t k = 0; k < m; ++k) {
        if (jacobians[k] == nullptr) continue;
        const int width = static_cast<int>(jacobian_storage[k].size() / 3);
        for (int c = 0; c < width; ++c) {
          const double v = jacobians[k][r * width + c];
          column_sq[static_cast<std::size_t>(column[k] + c)] += v * v;
        }
      }
    }
  }
  return column_sq;
}

Evaluation evaluate(ceres::Problem& problem) {
  Evaluation ev;
  std::vector<double> residuals;
  std::vector<double> gradient;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), &ev.cost, &residuals, &gradient, nullptr);
  const std::vector<double> column_sq = jacobian_column_squares(problem);
  double residual_sq = 0.0;
  for (double r : residuals) residual_sq += r * r;
  const double residual_norm = std::sqrt(residual_sq);
  for (std::size_t j = 0; j < gradient.size(); ++j) {
    ev.gradient_max_norm = std::max(ev.gradient_max_norm, std::fabs(gradient[j]));
    const double scale = std::sqrt(column_sq[j]) * residual_norm;
    // A zero column is a constant parameter (the scale of the rigid type): nothing to certify.
    if (scale > 0.0) {
      ev.relative_gradient = std::max(ev.relative_gradient, std::fabs(gradient[j]) / scale);
    }
  }
  return ev;
}

ceres::LossFunction* make_loss(const RobustLoss& loss, double point_sigma) {
  // The loss acts on the whitened residual (units of the point's sigma): convert the metre scale.
  const double a = loss.scale_m / point_sigma;
  switch (loss.type) {
    case LossType::kSquared:
      return nullptr;
    case LossType::kHuber:
      return new ceres::HuberLoss(a);
    case LossType::kCauchy:
      return new ceres::CauchyLoss(a);
  }
  return nullptr;
}

// The shared body of both refine() overloads. `linear`/`translation` is the start; for kRigid and
// kSimilarity, `linear` = s R with R orthogonal.
RefineResult refine_impl(const Observations& obs, const Eigen::Matrix3d& start_linear,
                         const Eigen::Vector3d& start_translation, const RefineOptions& options) {
  obs.validate();
  if (options.max_iterations < 0) throw Error("RefineOptions: max_iterations must be >= 0");
  if (options.loss.type != LossType::kSquared && !(options.loss.scale_m > 0.0)) {
    throw Error("RefineOptions: the robust loss scale must be positive (metres)");
  }
  RefineResult result;
  result.transform.type = options.type;
  const Eigen::Index n = obs.size();
  result.residuals = Eigen::Matrix3Xd::Zero(3, n);

  const bool affine = options.type == TransformType::kAffine;
  const ParameterConstraints& fixed = options.fixed;
  if (affine && fixed.any()) throw Error("RefineOptions: an affine type has no parameters to hold");
  const bool constrained = fixed.any();
  // What the free parameters need: a shift 1 point, a scale or a rotation about one axis 2.
  const bool scale_free =
      options.type == TransformType::kSimilarity && !fixed.is_fixed(HelmertParameter::kScale);
  const int min_points = affine                         ? 4
                         : !constrained                 ? 3
                         : fixed.fixed_rotations() == 3 ? (scale_free ? 2 : 1)
                         : fixed.fixed_rotations() == 2 ? 2
                                                        : 3;
  Eigen::Index num_used = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!obs.used(i)) continue;
    ++num_used;
    if (!obs.source.col(i).allFinite() || !obs.target.col(i).allFinite()) {
      result.reason = "point " + std::to_string(i) + " has a non-finite coordinate";
      return result;
    }
  }
  if (num_used < min_points) {
    result.reason = "too few points: " + std::to_string(num_used) + " used, " +
                    std::to_string(min_points) + " needed";
    return result;
  }
  if (!start_linear.allFinite() || !start_translation.allFinite()) {
    result.reason = "the start transform is not finite";
    return result;
  }

  // Gauge/shift: solve for q - q0 = s R (p - p0) + d with p0, q0 the weighted centroids.
  const Eigen::VectorXd ref_w = obs.reference_weights();
  const Eigen::Vector3d p0 = weighted_centroid(obs.source, ref_w);
  const Eigen::Vector3d q0 = weighted_centroid(obs.target, ref_w);
  result.source_reference = p0;
  result.target_reference = q0;

  // Parameter blocks (the Problem keeps pointers to them).
  double quaternion[4] = {0.0, 0.0, 0.0, 1.0};  // Eigen order x, y, z, w
  double angles[3] = {0.0, 0.0, 0.0};           // constrained: rx ry rz of R = Rx Ry Rz
  double log_scale = 0.0;
  double linear[9];
  double shift[3] = {};
  Eigen::Matrix3d flip = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d d0 = (start_linear * p0 + start_translation) - q0;
  Eigen::Map<Eigen::Vector3d>{shift} = d0;
  double start_scale = 1.0;
  if (affine) {
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>{linear} = start_linear;
  } else {
    // start_linear = s R with R orthogonal: s = |det|^(1/3); project R onto O(3) by SVD to remove
    // the rounding of the start (the quaternion needs an exact rotation).
    start_scale = std::cbrt(std::fabs(start_linear.determinant()));
    if (!(start_scale > 0.0) || !std::isfinite(start_scale)) {
      result.reason = "the start has a singular linear part";
      return result;
    }
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(start_linear,
                                                Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d r = svd.matrixU() * svd.matrixV().transpose();
    if (r.determinant() < 0.0) {
      // A reflection (O(3) start): refine R = Q D within det = -1, D = diag(1, 1, -1).
      result.reflection = true;
      flip(2, 2) = -1.0;
      r = r * flip;  // Q = R D
    }
    const Eigen::Quaterniond quat(r);
    Eigen::Map<Eigen::Vector4d>{quaternion} = quat.normalized().coeffs();
    log_scale = std::log(start_scale);
    if (constrained) {
      if (result.reflection) {
        result.reason = "a model with held parameters needs a proper rotation (det R = +1) start";
        return result;
      }
      const OmegaPhiKappa opk = omega_phi_kappa_from_rotation(r);
      angles[0] = opk.omega;
      angles[1] = opk.phi;
      angles[2] = opk.kappa;
      for (int k = 0; k < 3; ++k) {
        if (fixed.fixed[k]) angles[k] = fixed.value[k];
      }
      if (options.type == TransformType::kSimilarity && !scale_free) {
        log_scale = std::log(fixed.value_of(HelmertParameter::kScale));
      }
    }
  }

  // The blocks and losses outlive the Problem, which does not own them (no ownership map either).
  ResidualBlocks<SimilarityResidual, 4, 3, 1> similarity_blocks(
      affine || constrained ? 0 : static_cast<std::size_t>(num_used));
  ResidualBlocks<ConstrainedResidual, 3, 3, 1> constrained_blocks(
      constrained ? static_cast<std::size_t>(num_used) : 0);
  const std::array<bool, 3> held_t = {fixed.fixed[3], fixed.fixed[4], fixed.fixed[5]};
  const Eigen::Vector3d held_tq =
      Eigen::Vector3d(fixed.value[3], fixed.value[4], fixed.value[5]) - q0;
  ResidualBlocks<AffineResidual, 9, 3> affine_blocks(affine ? static_cast<std::size_t>(num_used)
                                                            : 0);
  std::vector<std::unique_ptr<ceres::LossFunction>> losses;
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  const bool eiv = !obs.source_covariances.empty();
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!obs.used(i)) continue;
    const Eigen::Vector3d p = flip * (obs.source.col(i) - p0);
    const Eigen::Vector3d q = obs.target.col(i) - q0;
    const Eigen::Matrix3d target_cov = obs.residual_covariance(i, Eigen::Matrix3d::Zero());
    const Eigen::LLT<Eigen::Matrix3d> llt(target_cov);
    if (llt.info() != Eigen::Success && !eiv && !obs.partial(i)) {
      throw Error("refine: covariance of point " + std::to_string(i) + " is not positive definite");
    }
    const double point_sigma = std::sqrt(obs.residual_covariance(i, start_linear).trace() / 3.0);
    ceres::CostFunction* cost = nullptr;
    if (obs.partial(i)) {
      // A partial point: its marginal weight, with a source covariance at the start's sR.
      const Eigen::Matrix3d sqrt_information =
          obs.sqrt_weight(i, eiv ? start_linear : Eigen::Matrix3d::Zero());
      cost = affine        ? affine_blocks.add(p, q, sqrt_information)
             : constrained ? constrained_blocks.add(p0, held_tq, held_t, p, q, sqrt_information)
                           : similarity_blocks.add(p, q, sqrt_information);
    } else if (eiv) {
      const Eigen::Matrix3d source_cov = flip * obs.source_covariances[i] * flip;
      cost = affine ? affine_blocks.add(p, q, target_cov, source_cov)
             : constrained
                 ? constrained_blocks.add(p0, held_tq, held_t, p, q, target_cov, source_cov)
                 : similarity_blocks.add(p, q, target_cov, source_cov);
    } else {
      // sqrt information L^-1 (lower triangular): |L^-1 e|^2 = e^T C^-1 e; a partial point's
      // has zero rows for its unobserved components (Observations::sqrt_weight).
      const Eigen::Matrix3d sqrt_information = llt.matrixL().solve(Eigen::Matrix3d::Identity());
      cost = affine        ? affine_blocks.add(p, q, sqrt_information)
             : constrained ? constrained_blocks.add(p0, held_tq, held_t, p, q, sqrt_information)
                           : similarity_blocks.add(p, q, sqrt_information);
    }
    ceres::LossFunction* loss = make_loss(options.loss, point_sigma);
    if (loss != nullptr) losses.emplace_back(loss);
    if (affine) {
      problem.AddResidualBlock(cost, loss, linear, shift);
    } else if (constrained) {
      problem.AddResidualBlock(cost, loss, angles, shift, &log_scale);
    } else {
      problem.AddResidualBlock(cost, loss, quaternion, shift, &log_scale);
    }
  }
  // Held angles and translations: constant components of their blocks.
  const auto hold = [&problem](double* block, const std::vector<int>& held) {
    if (held.size() == 3) {
      problem.SetParameterBlockConstant(block);
    } else if (!held.empty()) {
      problem.SetManifold(block, new ceres::SubsetManifold(3, held));
    }
  };
  if (constrained) {
    std::vector<int> held_angles, held_shift;
    for (int k = 0; k < 3; ++k) {
      if (fixed.fixed[k]) held_angles.push_back(k);
      if (fixed.fixed[3 + k]) held_shift.push_back(k);
    }
    hold(angles, held_angles);
    hold(shift, held_shift);
    if (!scale_free) problem.SetParameterBlockConstant(&log_scale);
  } else if (!affine) {
    problem.SetManifold(quaternion, new ceres::EigenQuaternionManifold);
    // The rigid type holds the scale at the start's value (1 for every kFixed closed form).
    if (options.type == TransformType::kRigid) problem.SetParameterBlockConstant(&log_scale);
  }

  const Evaluation initial = evaluate(problem);

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.parameter_tolerance = options.parameter_tolerance;
  solver_options.gradient_tolerance = options.gradient_tolerance;
  solver_options.num_threads = 1;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);

  const Evaluation final_eval = evaluate(problem);
  OptimalityCertificate& cert = result.certificate;
  cert.initial_cost = initial.cost;
  cert.final_cost = final_eval.cost;
  cert.relative_cost_decrease =
      initial.cost > 0.0 ? (initial.cost - final_eval.cost) / initial.cost : 0.0;
  cert.initial_gradient_max_norm = initial.gradient_max_norm;
  cert.final_gradient_max_norm = final_eval.gradient_max_norm;
  cert.initial_relative_gradient = initial.relative_gradient;
  cert.final_relative_gradient = final_eval.relative_gradient;
  cert.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  cert.termination = ceres::TerminationTypeToString(summary.termination_type);
  cert.solver_message = summary.message;

  if (!summary.IsSolutionUsable()) {
    result.reason = "Ceres: " + summary.message;
    return result;
  }

  // Map back to target = s R source + t: t = q0 + d - s R p0.
  const Eigen::Vector3d d = Eigen::Map<const Eigen::Vector3d>(shift);
  AdjustedTransform& tr = result.transform;
  if (affine) {
    const Eigen::Matrix3d a =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(linear);
    tr.affine = AffineTransform(a, q0 + d - a * p0);
  } else {
    const Eigen::Matrix3d r =
        constrained
            ? rotation_xyz(angles)
            : Eigen::Matrix3d(
                  Eigen::Map<const Eigen::Quaterniond>(quaternion).normalized().toRotationMatrix() *
                  flip);
    const double s = std::exp(log_scale);
    Eigen::Vector3d t = q0 + d - s * (r * p0);
    for (int k = 0; k < 3; ++k) {
      if (held_t[k]) t[k] = fixed.value[3 + k];  // exactly the held value
    }
    tr.similarity = SimilarityTransform(s, r, t);
    tr.affine = AffineTransform(tr.similarity);
  }
  const Eigen::Matrix3d a = tr.affine.linear;
  Eigen::Vector3d d_final = d;  // a held t_k replaces d_k (ConstrainedResidual)
  for (int k = 0; k < 3; ++k) {
    if (!affine && held_t[k]) d_final[k] = held_tq[k] + (a * p0)[k];
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    // Residual from block-sized numbers: (q - q0) - A (p - p0) - d.
    result.residuals.col(i) = (obs.target.col(i) - q0) - a * (obs.source.col(i) - p0) - d_final;
  }
  result.reason.clear();
  result.summary = std::string("refined (") + transform_type_name(options.type) +
                   (result.reflection ? ", within reflections det R = -1" : "") +
                   (eiv ? ", errors in variables" : "") +
                   (constrained ? ", held " + fixed.to_text() : "") + "): " + cert.termination;
  if (options.compute_statistics) {
    StatisticsOptions so = options.statistics;
    so.fixed = fixed;
    result.statistics = compute_adjustment_statistics(obs, tr, so);
  }
  return result;
}

}  // namespace

EnumNames<LossType> loss_type_names() { return names(kLossTypeNames); }
const char* loss_type_name(LossType type) { return loss_type_names().name(type); }
std::optional<LossType> loss_type_from_name(std::string_view name) {
  return loss_type_names().from_name(name);
}

RefineResult refine(const Observations& observations, const Estimate& start,
                    const RefineOptions& options) {
  if (!start.ok()) {
    throw Error(std::string("refine: the start estimate is not usable (") +
                status_name(start.status) + ": " + start.reason + ")");
  }
  if (options.type == TransformType::kAffine || method_group(start.method) == Group::kGL3) {
    // An affine start for a rigid/similarity type is projected inside refine_impl (SVD,
    // |det|^1/3).
    return refine_impl(observations, start.affine.linear, start.affine.translation, options);
  }
  return refine_impl(observations, start.similarity.linear(), start.similarity.translation,
                     options);
}

RefineResult refine(const Observations& observations, const SimilarityTransform& start,
                    const RefineOptions& options) {
  return refine_impl(observations, start.linear(), start.translation, options);
}

RefineResult refine(const Observations& observations, const AffineTransform& start,
                    const RefineOptions& options) {
  if (options.type != TransformType::kAffine) {
    throw Error("refine: an AffineTransform start needs options.type == kAffine");
  }
  return refine_impl(observations, start.linear, start.translation, options);
}

}  // namespace georient
