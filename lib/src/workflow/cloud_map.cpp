#include "georient/cloud_map.hpp"

#include <string>

#include <Eigen/LU>

#include "georient/error.hpp"

namespace georient {
namespace {

// J^-T n, scaled back to the length of n (unit normals stay unit, zero stays zero; for a
// similarity this is R n).
Eigen::Vector3d map_normal(const Eigen::Matrix3d& normal_map, const Eigen::Vector3d& n) {
  const Eigen::Vector3d v = normal_map * n;
  const double norm = v.norm();
  return norm > 0.0 ? Eigen::Vector3d(v * (n.norm() / norm)) : v;
}

}  // namespace

CloudMap::CloudMap(const TransformFile& transform, const Frame& output_frame)
    : source_(parse_frame(transform.source_frame)),
      fit_(parse_frame(transform.effective_fit_frame())),
      output_(output_frame),
      fit_from_source_(transform.fit_from_source()),
      normal_map_(fit_from_source_.linear.inverse().transpose()),
      same_frame_(fit_ == output_frame) {
  if (transform.type != TransformType::kAffine) rotation_ = transform.similarity.rotation;
  if (!same_frame_ && (fit_.kind == FrameKind::kEnu || fit_.kind == FrameKind::kEcef)) {
    // Their Jacobian is the same at every point (a rotation): J_fit^-T A^-T once.
    fit_normal_ = ecef_jacobian(fit_, Eigen::Vector3d::Zero()).inverse().transpose() * normal_map_;
  }
  if (!same_frame_ && (fit_.kind == FrameKind::kLocal || output_.kind == FrameKind::kLocal)) {
    throw Error("cannot convert from the fit frame '" + to_string(fit_) + "' to '" +
                to_string(output_) + "': a local frame has no geodetic meaning");
  }
}

void CloudMap::operator()(PointCloudChunk& c) const {
  const Eigen::Index n = c.xyz.cols();
  const bool normals = c.normals.cols() > 0;
  if (normals && (source_.kind == FrameKind::kCrs || output_.kind == FrameKind::kCrs)) {
    throw Error(
        "the cloud has normals, which georient does not map into or out of a CRS frame "
        "(its axes may be angles, feet or a projection's grid): use a Cartesian frame "
        "(ecef, enu:...)");
  }
  if (normals && (source_.kind == FrameKind::kGeodetic || output_.kind == FrameKind::kGeodetic)) {
    throw Error(std::string("the cloud has normals, which cannot be expressed in geodetic "
                            "coordinates (degrees): use a Cartesian ") +
                (source_.kind == FrameKind::kGeodetic ? "source" : "output") +
                " frame (ecef, enu:..., utm:...)");
  }
  const bool angular_source =
      source_.kind == FrameKind::kGeodetic || source_.kind == FrameKind::kCrs;
  if (same_frame_ && !angular_source) {  // one affine map for all points
    c.xyz = (fit_from_source_.linear * c.xyz).colwise() + fit_from_source_.translation;
    if (!normals) return;
    if (rotation_) {  // A = s R: A^-T n rescaled to |n| is R n
      c.normals = *rotation_ * c.normals;
      return;
    }
    for (Eigen::Index j = 0; j < n; ++j) {
      c.normals.col(j) = map_normal(normal_map_, c.normals.col(j));
    }
    return;
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    try {
      Eigen::Vector3d x = c.xyz.col(j);
      if (angular_source) x = to_ecef(source_, x);  // as the solve's model_cartesian
      const Eigen::Vector3d y = fit_from_source_ * x;
      if (!y.allFinite()) {  // reported by the streamer, with the record
        c.xyz.col(j) = y;
        continue;
      }
      Eigen::Vector3d z = y;
      Eigen::Matrix3d normal_map = normal_map_;
      if (!same_frame_) {
        z = convert(fit_, output_, y);  // with a CRS datum change through PROJ, if any
        if (normals) {
          // J^-T = J_out^T * J_fit^-T * A^-T (see the file comment of cloud_map.hpp).
          const Eigen::Matrix3d j_out = ecef_jacobian(output_, z);
          normal_map =
              j_out.transpose() *
              (fit_normal_
                   ? *fit_normal_
                   : Eigen::Matrix3d(ecef_jacobian(fit_, y).inverse().transpose() * normal_map_));
        }
      }
      c.xyz.col(j) = z;
      if (normals) c.normals.col(j) = map_normal(normal_map, c.normals.col(j));
    } catch (const PointMapError&) {
      throw;
    } catch (const Error& e) {
      throw PointMapError(j, e.what());
    }
  }
}

}  // namespace georient
