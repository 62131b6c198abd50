// georient: 7-parameter Helmert (Bursa-Wolf) parameters and the PROJ `helmert` step.
//
// This header is the project's single statement of the Helmert conventions.
//
// Model (ECEF to ECEF, metres):   target = (1 + s * 1e-6) * R * source + t
//
// with t = (tx, ty, tz) in metres, s in parts per million (ppm) and R built from three rotation
// angles rx, ry, rz given in arc-seconds (1" = pi / 648000 rad). Two sign conventions exist; PROJ
// (`+proj=helmert +convention=...`, PROJ 6 and later, checked against PROJ 9.1) defines both:
//
//   position_vector (EPSG method 1033/9606, "Bursa-Wolf" as published in Europe; also +towgs84):
//     exact (`+exact`):  R_pv = Rx(rx) * Ry(ry) * Rz(rz)
//     small angle:       R_pv ~ [  1  -rz   ry ]
//                               [  rz   1  -rx ]
//                               [ -ry   rx   1 ]       (= I + [r]x, r = (rx, ry, rz) in radians)
//   coordinate_frame (EPSG method 1032/9607, as published in the US and Australia):
//     exact:             R_cf = R_pv(rx, ry, rz)^T = Rz(-rz) * Ry(-ry) * Rx(-rx)
//     small angle:       R_cf ~ (I + [r]x)^T = I - [r]x
//
// Rx, Ry, Rz are the active counter-clockwise elementary rotations of transform.hpp, so R_pv is
// exactly georient's omega-phi-kappa matrix with (omega, phi, kappa) = (rx, ry, rz). PROJ builds
// the coordinate-frame matrix and transposes it for position_vector (src/transformations/
// helmert.cpp, build_rot_matrix). Hence switching convention negates the angles *only to first
// order*: for the exact matrix, the coordinate-frame angles of a rotation R are the
// position-vector angles of R^T, which differ from the negated angles by products of two angles:
// about 1e-4 arc-seconds for 5" rotations (3 mm at the Earth's radius) and about 190
// arc-seconds for 2-degree rotations (measured in helmert_test). So always convert a
// SimilarityTransform with the convention wanted instead of flipping signs.
//
// PROJ's default (no `+exact`) is the small-angle matrix, which most published datum parameters
// were fitted with; a transform estimated by georient is an exact rotation, so
// proj_helmert_string() always writes `+exact`.
//
// Accuracy: helmert_from_transform() followed by transform_from_helmert() reproduces the rotation
// to a few ulp (angles via atan2, no asin near gimbal lock); proj_helmert_string() prints every
// parameter in the shortest form that round-trips, so PROJ sees exactly our doubles. The test
// compares PROJ's `cct` output with SimilarityTransform at ECEF points to 1e-6 m.
// Valid range: any proper rotation (|ry| < 90 degrees for a unique decomposition), scale > 0.
// Layer: io (target georient_io, sources in lib/src/io/; docs/ARCHITECTURE.md).
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "georient/names.hpp"
#include "georient/transform.hpp"

namespace georient {

/// Rotation sign convention of Helmert parameters, named as PROJ names them.
enum class HelmertConvention {
  kPositionVector,   ///< `position_vector`, EPSG 9606: R = Rx(rx) Ry(ry) Rz(rz)
  kCoordinateFrame,  ///< `coordinate_frame`, EPSG 9607: R = (Rx(rx) Ry(ry) Rz(rz))^T
};

/// The name table (names.hpp): "position_vector", "coordinate_frame".
EnumNames<HelmertConvention> helmert_convention_names();
const char* helmert_convention_name(HelmertConvention convention);
std::optional<HelmertConvention> helmert_convention_from_name(std::string_view name);

/// Seven Helmert parameters in the published units.
struct HelmertParameters {
  double tx = 0.0;  ///< translation x, metres
  double ty = 0.0;  ///< translation y, metres
  double tz = 0.0;  ///< translation z, metres
  double rx = 0.0;  ///< rotation about x, arc-seconds (sign per `convention`)
  double ry = 0.0;  ///< rotation about y, arc-seconds
  double rz = 0.0;  ///< rotation about z, arc-seconds
  double s = 0.0;   ///< scale difference, ppm: scale = 1 + s * 1e-6
  HelmertConvention convention = HelmertConvention::kPositionVector;
};

/// Arc-seconds per radian as PROJ uses it (its ARCSEC_TO_RAD is DEG_TO_RAD / 3600).
constexpr double kArcsecondsPerRadian = 648000.0 / 3.14159265358979323846;

/// The exact rotation matrix of angles (rx, ry, rz) in arc-seconds, in `convention`.
Eigen::Matrix3d helmert_rotation_exact(double rx, double ry, double rz,
                                       HelmertConvention convention);

/// Helmert parameters whose exact (`+exact`) matrix reproduces `transform` (ECEF to ECEF).
/// Throws georient::Error when the rotation is not a proper rotation (det -1 or not orthogonal
/// within 1e-9) or scale <= 0 or a value is not finite.
HelmertParameters helmert_from_transform(const SimilarityTransform& transform,
                                         HelmertConvention convention);

/// The exact transform of PROJ's `+exact` helmert step.
SimilarityTransform transform_from_helmert(const HelmertParameters& parameters);

/// PROJ's default small-angle helmert step: target = (1 + s 1e-6) (I ± [r]x) source + t. Its
/// linear part is not orthogonal (error of order angle^2), hence an AffineTransform.
AffineTransform transform_from_helmert_small_angle(const HelmertParameters& parameters);

/// `+proj=helmert +x=.. +y=.. +z=.. +rx=.. +ry=.. +rz=.. +s=.. +convention=<c> +exact`, every value
/// in the shortest decimal form that round-trips to the same double.
std::string proj_helmert_string(const HelmertParameters& parameters);

}  // namespace georient
