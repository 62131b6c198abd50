// georient: constrained models and their closed forms; see parameter_constraints.hpp.
#include "georient/parameter_constraints.hpp"

#include <Eigen/SVD>
#include <cmath>

#include "georient/error.hpp"
#include "text/text.hpp"

namespace georient {
namespace {

constexpr NameEntry<HelmertParameter> kHelmertParameterNames[] = {
    {HelmertParameter::kRx, "rx"},       {HelmertParameter::kRy, "ry"},
    {HelmertParameter::kRz, "rz"},       {HelmertParameter::kTx, "tx"},
    {HelmertParameter::kTy, "ty"},       {HelmertParameter::kTz, "tz"},
    {HelmertParameter::kScale, "scale"}, {HelmertParameter::kRx, "omega"},
    {HelmertParameter::kRy, "phi"},      {HelmertParameter::kRz, "kappa"},
    {HelmertParameter::kScale, "s"},
};

constexpr NameEntry<ConstrainedModel> kConstrainedModelNames[] = {
    {ConstrainedModel::kNone, "none"},
    {ConstrainedModel::kSite4, "site4"},
    {ConstrainedModel::kSite5, "site5"},
    {ConstrainedModel::kTranslation, "translation"},
};

// Weighted centroid of the columns (weights > 0 only); the caller checks the weight sum.
Eigen::Vector3d centroid(const Eigen::Matrix3Xd& x, const Eigen::VectorXd& w) {
  Eigen::Index first = 0;
  while (first < w.size() && !(w[first] > 0.0)) ++first;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double ws = 0.0;
  for (Eigen::Index i = 0; i < w.size(); ++i) {
    if (!(w[i] > 0.0)) continue;
    sum += w[i] * (x.col(i) - x.col(first));  // offsets: no loss at UTM/ECEF magnitudes
    ws += w[i];
  }
  return x.col(first) + sum / ws;
}

Eigen::Matrix3d rot_z(double k) {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  r(0, 0) = r(1, 1) = std::cos(k);
  r(1, 0) = std::sin(k);
  r(0, 1) = -r(1, 0);
  return r;
}

}  // namespace

EnumNames<HelmertParameter> helmert_parameter_names() { return names(kHelmertParameterNames); }
const char* helmert_parameter_name(HelmertParameter p) { return helmert_parameter_names().name(p); }
std::optional<HelmertParameter> helmert_parameter_from_name(std::string_view name) {
  return helmert_parameter_names().from_name(name);
}

EnumNames<ConstrainedModel> constrained_model_names() { return names(kConstrainedModelNames); }
const char* constrained_model_name(ConstrainedModel m) { return constrained_model_names().name(m); }
std::optional<ConstrainedModel> constrained_model_from_name(std::string_view name) {
  return constrained_model_names().from_name(name);
}

bool ParameterConstraints::any() const {
  for (bool f : fixed) {
    if (f) return true;
  }
  return false;
}

int ParameterConstraints::fixed_rotations() const { return fixed[0] + fixed[1] + fixed[2]; }

int ParameterConstraints::free_count(TransformType type) const {
  int u = 0;
  for (int k = 0; k < 6; ++k) u += !fixed[k];
  return u + (type == TransformType::kSimilarity && !fixed[6]);
}

std::string ParameterConstraints::to_text() const {
  std::string out;
  for (int k = 0; k < 7; ++k) {
    if (!fixed[k]) continue;
    out += (out.empty() ? "" : ",") + std::string(helmert_parameter_name(HelmertParameter(k))) +
           "=" + text::shortest(value[k]);
  }
  return out;
}

ParameterConstraints parse_parameter_constraints(const std::string& text) {
  ParameterConstraints c;
  std::size_t start = 0;
  int item = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    const std::string part = text.substr(start, comma == std::string::npos ? comma : comma - start);
    ++item;
    const std::string where = "--fix item " + std::to_string(item) + " (\"" + part + "\"): ";
    const std::size_t eq = part.find('=');
    const std::string name = part.substr(0, eq);
    const auto p = helmert_parameter_from_name(name);
    if (!p) {
      throw Error(where + "unknown parameter (" + helmert_parameter_names().list() + ")");
    }
    if (c.is_fixed(*p)) throw Error(where + "given twice");
    double v = *p == HelmertParameter::kScale ? 1.0 : 0.0;
    if (eq != std::string::npos) {
      const text::NumberError e = text::parse_finite(part.substr(eq + 1), v);
      if (e != text::NumberError::kNone) {
        throw Error(where + "the value: " + text::number_error_name(e));
      }
    }
    const int k = static_cast<int>(*p);
    if (k < 3 && v != 0.0) {
      throw Error(where + "a rotation can only be held at 0 (its axis is then not used)");
    }
    if (*p == HelmertParameter::kScale && !(v > 0.0)) {
      throw Error(where + "the scale must be positive");
    }
    c.fix(*p, v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return c;
}

TransformType constrained_model_type(ConstrainedModel m) {
  return m == ConstrainedModel::kSite5 || m == ConstrainedModel::kNone ? TransformType::kSimilarity
                                                                       : TransformType::kRigid;
}

ParameterConstraints constrained_model_constraints(ConstrainedModel m) {
  ParameterConstraints c;
  if (m == ConstrainedModel::kNone) return c;
  c.fix(HelmertParameter::kRx, 0.0);
  c.fix(HelmertParameter::kRy, 0.0);
  if (m == ConstrainedModel::kTranslation) c.fix(HelmertParameter::kRz, 0.0);
  return c;
}

ConstrainedModel constrained_model_of(TransformType type, const ParameterConstraints& c) {
  for (ConstrainedModel m :
       {ConstrainedModel::kSite4, ConstrainedModel::kSite5, ConstrainedModel::kTranslation}) {
    const ParameterConstraints mc = constrained_model_constraints(m);
    if (constrained_model_type(m) == type && mc.fixed == c.fixed && mc.value == c.value) return m;
  }
  return ConstrainedModel::kNone;
}

ConstrainedStart constrained_closed_form(const Eigen::Matrix3Xd& source,
                                         const Eigen::Matrix3Xd& target,
                                         const Eigen::VectorXd& weights, TransformType type,
                                         const ParameterConstraints& c) {
  ConstrainedStart out;
  if (type == TransformType::kAffine) {
    out.reason = "an affine transform has no parameters to hold (rx ... scale are a similarity's)";
    return out;
  }
  const bool scale_free =
      type == TransformType::kSimilarity && !c.is_fixed(HelmertParameter::kScale);
  const double held_scale =
      type == TransformType::kRigid ? 1.0 : c.value_of(HelmertParameter::kScale);
  Eigen::Index used = 0;
  for (Eigen::Index i = 0; i < weights.size(); ++i) used += weights[i] > 0.0;
  if (used == 0) {
    out.reason = "no control point in the fit";
    return out;
  }
  const Eigen::Vector3d pc = centroid(source, weights), qc = centroid(target, weights);
  // Centred second moments: horizontal dot and cross sums, spreads.
  double dot = 0.0, cross = 0.0, pp_h = 0.0, qq_h = 0.0, pz_qz = 0.0, pp_z = 0.0;
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  double pp = 0.0, qq = 0.0;
  for (Eigen::Index i = 0; i < weights.size(); ++i) {
    const double w = weights[i];
    if (!(w > 0.0)) continue;
    const Eigen::Vector3d p = source.col(i) - pc, q = target.col(i) - qc;
    dot += w * (p.x() * q.x() + p.y() * q.y());
    cross += w * (p.x() * q.y() - p.y() * q.x());
    pp_h += w * p.head<2>().squaredNorm();
    qq_h += w * q.head<2>().squaredNorm();
    pz_qz += w * p.z() * q.z();
    pp_z += w * p.z() * p.z();
    m += w * q * p.transpose();
    pp += w * p.squaredNorm();
    qq += w * q.squaredNorm();
  }
  const int rotations = c.fixed_rotations();
  const bool vertical_only =
      rotations == 2 && c.is_fixed(HelmertParameter::kRx) && c.is_fixed(HelmertParameter::kRy);
  const bool translations_held = c.is_fixed(HelmertParameter::kTx) ||
                                 c.is_fixed(HelmertParameter::kTy) ||
                                 c.is_fixed(HelmertParameter::kTz);
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  double s = held_scale;
  // Relative thresholds: a spread or a cross sum at rounding level of the coordinates is none.
  const double tiny = 1e-20;
  if (rotations == 3) {
    if (scale_free) {  // s = sum w p.q / sum w |p|^2 with R = I
      if (!(pp > tiny * (pp + qq)) || used < 2) {
        out.reason = "a scale needs 2 control points at distinct positions";
        return out;
      }
      s = (m.trace()) / pp;
    }
    out.exact = !translations_held;
    out.description = scale_free ? "translation only (R = I), the scale from the centred moments"
                                 : "translation only (R = I)";
  } else if (vertical_only) {
    if (used < 2 || !(pp_h > tiny * (pp_h + qq_h + pp + qq)) ||
        !(std::hypot(dot, cross) > 1e-12 * std::sqrt(pp_h * qq_h))) {
      out.reason =
          "a rotation about the vertical needs 2 control points at distinct horizontal "
          "positions (in both sets)";
      return out;
    }
    r = rot_z(std::atan2(cross, dot));
    // With the rotation fixed the least-squares scale is linear: sum of q.(R p) over sum |p|^2.
    if (scale_free) s = (std::hypot(dot, cross) + pz_qz) / (pp_h + pp_z);
    out.exact = !translations_held;
    out.description = scale_free ? "rotation about the vertical by a 2-D Procrustes in the "
                                   "horizontal plane, the scale from all three axes at it"
                                 : "rotation about the vertical by a 2-D Procrustes in the "
                                   "horizontal plane";
  } else {
    if (used < 3) {
      out.reason = "rotations about more than the vertical need 3 non-collinear control points";
      return out;
    }
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
    d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
    r = svd.matrixU() * d * svd.matrixV().transpose();
    if (rotations > 0) {  // the full rotation with the held angles set to 0: a start only
      OmegaPhiKappa opk = omega_phi_kappa_from_rotation(r);
      if (c.is_fixed(HelmertParameter::kRx)) opk.omega = 0.0;
      if (c.is_fixed(HelmertParameter::kRy)) opk.phi = 0.0;
      if (c.is_fixed(HelmertParameter::kRz)) opk.kappa = 0.0;
      r = rotation_from_omega_phi_kappa(opk);
    }
    if (scale_free) s = (m.cwiseProduct(r).sum()) / pp;  // sum w q.(R p) / sum w |p|^2
    out.exact = rotations == 0 && !translations_held && !scale_free;
    out.description = std::string("the SVD (Kabsch) rotation of the centred moments") +
                      (rotations > 0 ? " with the held angles set to 0" : "") +
                      (scale_free ? ", the scale at that rotation" : "");
  }
  if (!(s > 0.0) || !std::isfinite(s)) {
    out.reason = "the scale is not positive: the model points do not match the control";
    return out;
  }
  Eigen::Vector3d t = qc - s * (r * pc);
  for (int k = 0; k < 3; ++k) {
    if (c.fixed[3 + k]) t[k] = c.value[3 + k];
  }
  out.description += translations_held ? ", the free shifts from the weighted centroids"
                                       : ", the shifts from the weighted centroids";
  out.similarity = SimilarityTransform(s, r, t);
  return out;
}

}  // namespace georient
