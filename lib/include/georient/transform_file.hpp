// georient: the transform file written by `georient solve --transform-out` and read by
// `georient apply`.
//
// Schema, version 1 (JSON, UTF-8; keys in any order; unknown keys are ignored):
//
//   {
//     "georient_transform": 1,                    required; the schema version, an integer
//     "kind": "similarity" | "rigid" | "affine",  required
//     "convention": "fit = s*R*source + t",       required; for affine "fit = A*source + t"
//     "scale": s,                                 similarity: required, > 0; rigid: optional, == 1
//     "rotation": [[r00,r01,r02],[r10,..],[..]],  similarity/rigid: required, row-major,
//                                                 orthonormal to 1e-9, det +1 unless "reflection"
//     "reflection": false,                        optional; true allows det R = -1
//     "linear": [[a00,a01,a02],[..],[..]],        affine: required, row-major, finite
//     "translation": [tx, ty, tz],                required
//     "source_frame": "local",                    required; frame of the points `apply` reads
//     "target_frame": "utm:32N",                  required; frame of the points `apply` writes
//     "fit_frame": "enu:47,8,400",                optional; default: target_frame
//   Frames are parse_frame strings (geodesy.hpp); `solve` writes every CRS as one-line PROJJSON
//   (to_self_contained_string: "{\"type\":\"ProjectedCRS\",...}", "enu:LAT,LON,H@{...}"), so
//   the file needs no database to be read back.
//     "fit_origin": [x0, y0, z0],                 optional; default: none (zero)
//     "method": "horn_quaternion",                optional; the solver that produced it
//     "created_by": "georient 0.1.0",             optional
//     "covariance": { ... }                       optional; see "Covariance" below
//   }
//
// Meaning. Frames are opaque strings here ("local", "ecef", "utm:32N", "enu:47,8,400", ...; the
// geodesy module parses them). The transform was estimated between the source points and the
// control points expressed in the *fit frame*, which need not be the target frame: survey control
// in UTM or ECEF is usually converted to a local ENU frame at the control centroid before the fit,
// so that the solver works on small, centred, isotropic coordinates. `apply` therefore maps a
// source point p in three steps:
//
//     f = s * R * p + t                 (affine: f = A * p + t)       the fitted map
//     x_fit = f + fit_origin            (when fit_origin is given)    coordinates in fit_frame
//     x_target = convert(fit_frame -> target_frame)(x_fit)            geodesy module; identity when
//                                                                     fit_frame == target_frame
//
// fit_origin lets a fit made on coordinates centred at a large offset (e.g. the control centroid
// in UTM, ~1e6 m) keep t small and exact; when the fit frame is "enu:lat,lon,h" the origin is
// already in the frame string and fit_origin is normally absent. With fit_frame == target_frame
// and no fit_origin, the file is simply target = s * R * source + t.
//
// Covariance. `solve --refine` (any adjustment) writes the a-posteriori covariance of the
// adjustment's parameters (adjustment_statistics.hpp), so that `apply --sigma` can propagate it to
// every mapped point:
//
//     "covariance": {
//       "parameterization": "fit = exp([omega]x) * s*exp(log_scale) * R * (source - p0) + T0",
//       "parameters": ["omega_x", "omega_y", "omega_z", "T0_x", "T0_y", "T0_z", "log_scale"],
//       "source_reference": [p0x, p0y, p0z],      p0, source (Cartesian) coordinates
//       "reference_image": [T0x, T0y, T0z],       T0 = fitted map of p0 (without fit_origin)
//       "matrix": [[...], ...],                   u x u, a posteriori, fit-frame units
//       "variance_factor": 1.07                   sigma0^2 of the adjustment (matrix / it =
//     }                                           the a-priori covariance)
//
// A solve with held parameters (--kind site4|site5|translation, --fix) writes the same seven (six
// for rigid) parameters, mapped from its own (AdjustmentStatistics::full_covariance): what the
// held ones fix has zero rows and columns, exactly (log_scale with the scale held; omega_x and
// omega_y for site4/site5; all of omega for translation only).
//
// The parameters are increments at the estimate: omega a small rotation (radians) about the fit
// frame's x, y, z axes applied after R, T0 the image of p0 (fit units), log_scale the natural log
// of the scale factor; an affine map has a11 ... a33 (row-major increments of A) instead of omega
// and log_scale ("fit = (A + dA) * (source - p0) + T0"). Any subset in any order is read; each
// name at most once. The covariance of the fitted image of a source point p is J C J^T with
// J = [ -[sR (p - p0)]x  I  sR (p - p0) ] (columns in the order of "parameters"). Checks on
// reading: names known and unique, matrix u x u, finite, symmetric to 1e-9 relative, diagonal >= 0
// and positive semi-definite (smallest eigenvalue >= -1e-9 of the largest), variance_factor > 0,
// and the map of source_reference equal to reference_image within 1e-6 (1 + |T0|): a covariance
// kept with a map it does not belong to (an inverted or composed transform) is refused.
//
// Numbers are written in the shortest decimal form that parses back to the same double (at most
// 17 significant digits), so write then read reproduces every value bit for bit.
//
// Validation on reading (each throws georient::Error naming the file and the key, e.g.
// `t.json: key "rotation"[1][2]: expected a number, got string`; JSON syntax errors give
// `t.json:3:17: JSON syntax error: ...`, the position where the parser stopped): missing key, wrong
// type, non-finite number (JSON has no NaN; overflowing literals such as 1e999 are caught),
// unsupported version, unknown kind or convention, scale <= 0, rotation not orthonormal (max |R^T R
// - I| > 1e-9, the amount is reported), det R = -1 without "reflection": true, a key that
// appears twice in one object (`t.json:7:3: duplicate key "scale" (first on line 4)`; JSON
// parsers disagree on which value wins, so neither is taken). read_transform_file() reads at
// most kMaxTransformFileBytes (1 MiB; a real file is under 1 KiB): a larger file, or a device or
// FIFO that delivers more (/dev/zero), is refused with `t.json: larger than 1048576 bytes (1 MiB),
// the limit for a transform file` after reading at most that much.
// Layer: io (target georient_io, sources in lib/src/io/; docs/ARCHITECTURE.md).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "georient/transform.hpp"

namespace georient {

/// The largest transform file read_transform_file() accepts, in bytes (1 MiB).
constexpr std::size_t kMaxTransformFileBytes = std::size_t{1} << 20;

/// The version this library writes and the only one it reads.
constexpr int kTransformFileVersion = 1;

/// The parameter covariance of the adjustment that produced a transform (the "covariance" key;
/// see the file comment).
struct TransformCovariance {
  /// Names in the order of the matrix rows: omega_x omega_y omega_z T0_x T0_y T0_z log_scale, or
  /// a11 ... a33 for an affine map; any subset.
  std::vector<std::string> parameters;
  Eigen::Vector3d source_reference = Eigen::Vector3d::Zero();  ///< p0, source coordinates
  Eigen::Vector3d reference_image = Eigen::Vector3d::Zero();   ///< T0, fit frame
  Eigen::MatrixXd matrix;        ///< a-posteriori covariance, fit-frame units, radians, log scale
  double variance_factor = 1.0;  ///< sigma0^2 of the adjustment
};

/// Contents of a transform file; see the file comment for the meaning of every field.
struct TransformFile {
  /// The "kind" key: which member holds the map (transform_type_name() names it).
  TransformType type = TransformType::kSimilarity;
  /// The map for kSimilarity and kRigid (scale == 1 for kRigid): fit = s R source + t.
  SimilarityTransform similarity;
  /// The map for kAffine: fit = A source + t.
  AffineTransform affine;
  /// True allows det R = -1 (an O(3) solver's reflection); similarity/rigid only.
  bool reflection = false;
  std::string source_frame = "local";
  std::string target_frame = "local";
  /// Frame the fit was made in; empty means "same as target_frame".
  std::string fit_frame;
  /// Offset added after the fitted map, in fit-frame coordinates (see the file comment).
  std::optional<Eigen::Vector3d> fit_origin;
  std::string method;
  /// The "fixed" key: the parameters a constrained solve held, "rx=0,ry=0,scale=1.0000123"
  /// (parameter_constraints.hpp to_text()); empty (no key) when none was held. Informative only.
  std::string fixed_parameters;
  std::string created_by;
  /// The adjustment's parameter covariance; std::nullopt when the transform had no adjustment.
  std::optional<TransformCovariance> covariance;

  /// fit_frame, or target_frame when fit_frame is empty.
  const std::string& effective_fit_frame() const {
    return fit_frame.empty() ? target_frame : fit_frame;
  }
  /// The affine map source -> fit frame including fit_origin (the first two steps of `apply`).
  AffineTransform fit_from_source() const;
};

/// The 3x3 covariance, in the fit frame (fit units squared), of the fitted image of the source
/// point `source` (Cartesian source coordinates, as the fit used them): J C J^T (file comment).
/// Throws georient::Error when `file` has no covariance.
Eigen::Matrix3d fit_covariance_at(const TransformFile& file, const Eigen::Vector3d& source);

/// Serialises to JSON text (schema version 1). Validates first: throws georient::Error for a
/// TransformFile that read_transform_file() would reject.
std::string transform_file_to_json(const TransformFile& file);

/// Parses and validates JSON text; `name` (usually the path) prefixes every error message.
TransformFile parse_transform_file(std::string_view json_text, const std::string& name);

/// Writes `file` atomically (AtomicOutputFile). Throws georient::Error.
void write_transform_file(const std::string& path, const TransformFile& file);

/// The bytes of a transform file, at most kMaxTransformFileBytes (the reading part of
/// read_transform_file, for a reader of other transform formats). Throws georient::Error.
std::string read_transform_file_text(const std::string& path);

/// Reads and validates a transform file. Throws georient::Error (file, key or line:column, cause).
TransformFile read_transform_file(const std::string& path);

}  // namespace georient
