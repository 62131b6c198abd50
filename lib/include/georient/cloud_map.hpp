// georient: the map `georient apply` hands to transform_point_cloud() (point_cloud.hpp).
//
// A point p of the cloud, in the transform file's source frame, goes
//     p --(geodetic source: to ECEF)--> x --(fit: A x + t)--> y --(fit frame -> output frame,
//     through ECEF, when they differ)--> z,
// the same chain as apply_transform() (workflow.hpp). A normal n is a covector of the surface:
// it is mapped by the inverse transpose of the Jacobian of that whole chain at the point,
//     n' = |n| J^-T n / |J^-T n|,   J = J_out(z)^-1 * J_fit(y) * A,
// with J_fit = d ecef / d fit-coordinates and J_out = d ecef / d output-coordinates from
// ecef_jacobian() (geodesy.hpp; closed forms: constant rotations for ENU, and for UTM/UPS the
// grid convergence, the point scale and the height terms). So a normal is rotated by R for a
// similarity in one frame, by A^-T (rescaled to the normal's length) for an affine map, and
// turned by the grid convergence (and the tiny anisotropy of the height terms) into a UTM grid.
// A normal keeps its length (unit stays unit, zero stays zero). Normals in geodetic coordinates
// (lat, lon in degrees) have no metric meaning: a cloud with normals and a geodetic source or
// output frame is refused.
// Layer: workflow (target georient_workflow, sources in lib/src/workflow/; docs/ARCHITECTURE.md).
#pragma once

#include <Eigen/Core>

#include <optional>

#include "georient/geodesy.hpp"
#include "georient/point_cloud.hpp"
#include "georient/transform_file.hpp"

namespace georient {

/// transform_point_cloud()'s map for a transform file and an output frame.
class CloudMap {
 public:
  /// Throws georient::Error for a bad frame in the file or a conversion that cannot be made
  /// (a local fit frame to a geographic output frame and back).
  CloudMap(const TransformFile& transform, const Frame& output_frame);

  /// Maps the chunk in place. Throws PointMapError naming the column of a point that cannot be
  /// converted (e.g. outside a UTM zone's range), Error for normals with a geodetic frame.
  /// A point the fit maps outside the range of a double is left non-finite (the streamer
  /// reports it with its record).
  void operator()(PointCloudChunk& chunk) const;

 private:
  Frame source_, fit_, output_;
  AffineTransform fit_from_source_;
  Eigen::Matrix3d normal_map_;                 // A^-T
  std::optional<Eigen::Matrix3d> rotation_;    // R of a similarity or rigid transform
  std::optional<Eigen::Matrix3d> fit_normal_;  // J_fit^-T A^-T when J_fit is constant
  bool same_frame_ = true;                     // fit frame == output frame
};

}  // namespace georient
