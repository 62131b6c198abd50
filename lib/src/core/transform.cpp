#include "georient/transform.hpp"

#include <algorithm>
#include <cmath>

#include "georient/error.hpp"

namespace georient {

namespace {

constexpr NameEntry<TransformType> kTransformTypeNames[] = {
    {TransformType::kRigid, "rigid"},
    {TransformType::kSimilarity, "similarity"},
    {TransformType::kAffine, "affine"},
};

}  // namespace

EnumNames<TransformType> transform_type_names() { return names(kTransformTypeNames); }
const char* transform_type_name(TransformType type) { return transform_type_names().name(type); }
std::optional<TransformType> transform_type_from_name(std::string_view name) {
  return transform_type_names().from_name(name);
}

int parameter_count(TransformType type) {
  switch (type) {
    case TransformType::kRigid:
      return 6;
    case TransformType::kSimilarity:
      return 7;
    case TransformType::kAffine:
      return 12;
  }
  throw Error("unknown georient::TransformType value");
}

RigidTransform RigidTransform::inverse() const {
  RigidTransform inv;
  inv.rotation = rotation.transpose();
  inv.translation = -(inv.rotation * translation);
  return inv;
}

RigidTransform RigidTransform::operator*(const RigidTransform& b) const {
  RigidTransform c;
  c.rotation = rotation * b.rotation;
  c.translation = rotation * b.translation + translation;
  return c;
}

Eigen::Matrix4d RigidTransform::matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = rotation;
  m.topRightCorner<3, 1>() = translation;
  return m;
}

Eigen::Matrix3Xd SimilarityTransform::apply(const Eigen::Matrix3Xd& source) const {
  return ((scale * rotation) * source).colwise() + translation;
}

SimilarityTransform SimilarityTransform::inverse() const {
  if (!(scale != 0.0) || !std::isfinite(scale)) {
    throw Error("SimilarityTransform::inverse: scale must be finite and non-zero");
  }
  // R is orthogonal, so R^{-1} = R^T for either determinant.
  const Eigen::Matrix3d rt = rotation.transpose();
  return {1.0 / scale, rt, -(rt * translation) / scale};
}

SimilarityTransform SimilarityTransform::operator*(const SimilarityTransform& b) const {
  return {scale * b.scale, rotation * b.rotation, scale * (rotation * b.translation) + translation};
}

Eigen::Matrix4d SimilarityTransform::matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = scale * rotation;
  m.topRightCorner<3, 1>() = translation;
  return m;
}

Eigen::Matrix3Xd AffineTransform::apply(const Eigen::Matrix3Xd& source) const {
  return (linear * source).colwise() + translation;
}

AffineTransform AffineTransform::inverse() const {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(linear);
  // A copy on purpose (24 bytes): read through a reference, the singular values make g++ 12 -O3
  // report -Wmaybe-uninitialized inside JacobiSVD (a false positive: all three are computed).
  // NOLINTNEXTLINE(performance-unnecessary-copy-initialization)
  const Eigen::Vector3d sv = svd.singularValues();
  if (!(sv(2) > 1e-300) || sv(0) / sv(2) > 1e15) {
    throw Error("AffineTransform::inverse: the linear part is singular (condition number " +
                std::to_string(sv(0) / sv(2)) + ")");
  }
  const Eigen::Matrix3d inv = linear.inverse();
  return {inv, -(inv * translation)};
}

AffineTransform AffineTransform::operator*(const AffineTransform& b) const {
  return {linear * b.linear, linear * b.translation + translation};
}

Eigen::Matrix4d AffineTransform::matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = linear;
  m.topRightCorner<3, 1>() = translation;
  return m;
}

Eigen::Matrix3d rotation_from_omega_phi_kappa(const OmegaPhiKappa& opk) {
  return (Eigen::AngleAxisd(opk.omega, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(opk.phi, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(opk.kappa, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

OmegaPhiKappa omega_phi_kappa_from_rotation(const Eigen::Matrix3d& r) {
  // With R = Rx(w) Ry(p) Rz(k):  R02 = sin p,  R12 = -sin w cos p,  R22 = cos w cos p,
  //                              R01 = -cos p sin k,  R00 = cos p cos k.
  OmegaPhiKappa opk;
  const double cos_phi = std::hypot(r(0, 0), r(0, 1));
  opk.phi = std::atan2(r(0, 2), cos_phi);  // atan2, not asin: full precision near ±90°
  if (cos_phi > 1e-12) {
    opk.omega = std::atan2(-r(1, 2), r(2, 2));
    opk.kappa = std::atan2(-r(0, 1), r(0, 0));
  } else {
    // Gimbal lock: only omega ± kappa is defined; put it all in omega (kappa = 0). Then
    // R = Rx(w) Ry(±pi/2), whose entries R21 = sin w and R11 = cos w give omega.
    opk.omega = std::atan2(r(2, 1), r(1, 1));
    opk.kappa = 0.0;
  }
  return opk;
}

Eigen::Quaterniond quaternion_from_rotation(const Eigen::Matrix3d& rotation) {
  Eigen::Quaterniond q(rotation);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // canonical sign: q and -q are the same rotation
  return q;
}

double rotation_angle_between(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  // Angle of the relative rotation from its quaternion: atan2 of vector part norm and scalar part
  // keeps full precision for tiny angles, where acos((tr - 1) / 2) would lose half the digits.
  const Eigen::Quaterniond q(Eigen::Matrix3d(a.transpose() * b));
  return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
}

bool is_orthogonal(const Eigen::Matrix3d& r, double tolerance) {
  if (!r.allFinite()) return false;
  return ((r.transpose() * r) - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= tolerance;
}

bool is_rotation(const Eigen::Matrix3d& r, double tolerance) {
  return is_orthogonal(r, tolerance) && r.determinant() > 0.0;
}

}  // namespace georient
