#include "georient/helmert.hpp"

#include <cmath>

#include "georient/error.hpp"
#include "text/text.hpp"

namespace georient {
namespace {

using text::shortest;  // the decimal that parses back to the same double

Eigen::Matrix3d cross_matrix(const Eigen::Vector3d& r) {
  Eigen::Matrix3d k;
  k << 0.0, -r.z(), r.y(), r.z(), 0.0, -r.x(), -r.y(), r.x(), 0.0;
  return k;
}

}  // namespace

namespace {

constexpr NameEntry<HelmertConvention> kHelmertConventionNames[] = {
    {HelmertConvention::kPositionVector, "position_vector"},
    {HelmertConvention::kCoordinateFrame, "coordinate_frame"},
};

}  // namespace

EnumNames<HelmertConvention> helmert_convention_names() { return names(kHelmertConventionNames); }
const char* helmert_convention_name(HelmertConvention convention) {
  return helmert_convention_names().name(convention);
}
std::optional<HelmertConvention> helmert_convention_from_name(std::string_view name) {
  return helmert_convention_names().from_name(name);
}

Eigen::Matrix3d helmert_rotation_exact(double rx, double ry, double rz,
                                       HelmertConvention convention) {
  const Eigen::Matrix3d pv = rotation_from_omega_phi_kappa(
      {rx / kArcsecondsPerRadian, ry / kArcsecondsPerRadian, rz / kArcsecondsPerRadian});
  return convention == HelmertConvention::kPositionVector ? pv : Eigen::Matrix3d(pv.transpose());
}

HelmertParameters helmert_from_transform(const SimilarityTransform& transform,
                                         HelmertConvention convention) {
  if (!std::isfinite(transform.scale) || !transform.rotation.allFinite() ||
      !transform.translation.allFinite()) {
    throw Error("helmert_from_transform: transform has a non-finite value");
  }
  if (!(transform.scale > 0.0)) {
    throw Error("helmert_from_transform: scale must be > 0, got " + shortest(transform.scale));
  }
  if (!is_rotation(transform.rotation, 1e-9)) {
    throw Error(
        "helmert_from_transform: rotation is not a proper rotation (orthogonal with det +1); a "
        "Helmert transformation cannot represent a reflection");
  }
  // position_vector: R = Rx Ry Rz is the omega-phi-kappa matrix; coordinate_frame: R^T is.
  const Eigen::Matrix3d pv = convention == HelmertConvention::kPositionVector
                                 ? transform.rotation
                                 : Eigen::Matrix3d(transform.rotation.transpose());
  const OmegaPhiKappa opk = omega_phi_kappa_from_rotation(pv);
  HelmertParameters p;
  p.convention = convention;
  p.tx = transform.translation.x();
  p.ty = transform.translation.y();
  p.tz = transform.translation.z();
  p.rx = opk.omega * kArcsecondsPerRadian;
  p.ry = opk.phi * kArcsecondsPerRadian;
  p.rz = opk.kappa * kArcsecondsPerRadian;
  p.s = (transform.scale - 1.0) * 1e6;
  return p;
}

SimilarityTransform transform_from_helmert(const HelmertParameters& p) {
  return SimilarityTransform(1.0 + p.s * 1e-6,
                             helmert_rotation_exact(p.rx, p.ry, p.rz, p.convention),
                             Eigen::Vector3d(p.tx, p.ty, p.tz));
}

AffineTransform transform_from_helmert_small_angle(const HelmertParameters& p) {
  const Eigen::Vector3d r = Eigen::Vector3d(p.rx, p.ry, p.rz) / kArcsecondsPerRadian;
  const Eigen::Matrix3d k = cross_matrix(r);
  const Eigen::Matrix3d rot = p.convention == HelmertConvention::kPositionVector
                                  ? Eigen::Matrix3d(Eigen::Matrix3d::Identity() + k)
                                  : Eigen::Matrix3d(Eigen::Matrix3d::Identity() - k);
  return AffineTransform((1.0 + p.s * 1e-6) * rot, Eigen::Vector3d(p.tx, p.ty, p.tz));
}

std::string proj_helmert_string(const HelmertParameters& p) {
  return "+proj=helmert +x=" + shortest(p.tx) + " +y=" + shortest(p.ty) + " +z=" + shortest(p.tz) +
         " +rx=" + shortest(p.rx) + " +ry=" + shortest(p.ry) + " +rz=" + shortest(p.rz) +
         " +s=" + shortest(p.s) + " +convention=" + helmert_convention_name(p.convention) +
         " +exact";
}

}  // namespace georient
