// georient: transforming a camera model (camera_model.hpp) — every camera's pose and every tie
// point — with a transform file, as `georient apply TRANSFORM MODEL OUT` does; and a model's
// camera centres as the source points of `georient solve`.
//
// A similarity target = s R source + t in one frame maps a camera (R_wc, C) and a point X to
//     C' = s R C + t,   R_wc' = R R_wc  (R_cw' = R_cw R^T),   X' = s R X + t;
// COLMAP's tvec' = -R_cw' C' follows. Intrinsics, keypoints, tracks, colours and names are
// unchanged: every camera's image of every point is the same (X'_cam = s X_cam; the projection
// ignores the scale).
//
// When the output frame differs from the transform's fit frame (an ENU or ECEF fit written to a
// UTM grid, say), centres and points go through the whole chain of apply_transform()
// (workflow.hpp), and each camera is turned by the rotation of the chain at its centre: the
// orthogonal (polar) factor Q of J = J_out(C')^-1 J_fit(y) s R, with J_fit, J_out the Jacobians
// d ecef / d coordinates of geodesy.hpp's ecef_jacobian() (y the fitted centre): R_wc' = Q R_wc.
// For a UTM/UPS output frame Q is (on the ellipsoid exactly, above it to ~1e-8 rad) the
// rotation about the vertical by the meridian convergence gamma at the camera: GeographicLib's
// gamma is the bearing of grid north clockwise from true north, so a camera looking to true
// north looks to grid bearing -gamma (camera_model_test checks both against GeographicLib and a
// finite difference). Orientations (and OPK angles) are then relative to GRID north; the
// written text files say so in their header comment.
//
// Refused (RequestError, the request does not fit): an affine transform (it does not map
// rotations to rotations), a reflection (det R = -1 turns a camera frame left-handed), a geodetic
// source or output frame (a camera orientation in degrees of latitude and longitude has no
// axes). Errors naming the image: a camera centre that cannot be converted (outside the zone).
// Layer: workflow (target georient_workflow, sources in lib/src/workflow/; docs/ARCHITECTURE.md).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "georient/camera_model.hpp"
#include "georient/coordinate_file.hpp"
#include "georient/geodesy.hpp"
#include "georient/transform.hpp"
#include "georient/transform_file.hpp"

namespace georient {

/// What transform_camera_model() did.
struct CameraModelMapSummary {
  std::size_t images = 0;   ///< posed images transformed
  std::size_t unposed = 0;  ///< Bundler cameras without a pose, copied
  std::size_t points = 0;   ///< 3-D points transformed
  bool grid = false;        ///< output frame is UTM/UPS: orientations relative to grid north
  /// The least and largest rotation (degrees) of the frame chain beyond R, over the cameras: for
  /// a grid the meridian convergence; 0 when the fit frame is the output frame.
  double min_frame_rotation_deg = 0.0, max_frame_rotation_deg = 0.0;
};

/// Transforms `model` in place with a similarity in one frame (see the file comment). Throws
/// georient::Error for a scale that is not positive or a rotation that is not proper.
void transform_camera_model(CameraModel& model, const SimilarityTransform& target_from_source);

/// Transforms `model` (in transform.source_frame) into `output_frame` (see the file comment).
CameraModelMapSummary transform_camera_model(CameraModel& model, const TransformFile& transform,
                                             const Frame& output_frame);

/// The camera centres of the posed images as a coordinate file in `frame`: id = image name,
/// line = the image's line (or binary record). For `solve` with a model as the source.
CoordinateFile camera_centres(const CameraModel& model, const Frame& frame);

/// The output format `apply` writes for a model read as `input` to the path `output`:
/// `requested` when given; else a folder (an existing directory, a name ending in '/', or no
/// extension for a COLMAP input) is COLMAP in the input's encoding; ".out" Bundler; ".txt" the
/// input's EO flavour (Pix4D for other inputs); ".csv" eo-csv (Metashape/Pix4D inputs keep
/// theirs). Throws RequestError when the format cannot hold the model
/// (camera_model_conversion_refused) or cannot be told.
CameraModelFormat camera_model_output_format(CameraModelFormat input, const std::string& output,
                                             std::optional<CameraModelFormat> requested);

/// `georient apply TRANSFORM MODEL OUT` for a camera model: reads `input` (format detected when
/// std::nullopt), transforms it into `output_frame`, writes every output file in one
/// all-or-none step with a header comment stating the transform and, for a grid, that the
/// orientations are relative to grid north. Returns what was done.
struct CameraModelApplyResult {
  CameraModelFormat input_format = CameraModelFormat::kColmapText;
  CameraModelFormat output_format = CameraModelFormat::kColmapText;
  CameraModelMapSummary summary;
  std::vector<std::string> files;  ///< the paths written
};
CameraModelApplyResult apply_to_camera_model(const TransformFile& transform,
                                             const std::string& transform_name,
                                             const Frame& output_frame, const std::string& input,
                                             const std::string& output,
                                             std::optional<CameraModelFormat> input_format,
                                             std::optional<CameraModelFormat> output_format);

}  // namespace georient
