// georient: the jobs behind the command line — solve (georeference a model on surveyed control)
// and apply (map other files with the result). The apps are thin wrappers around these.
//
// Solve, step by step:
//   1. read the model (source) and control (target) coordinate files in their frames and pair
//      the points by id; ids found in one file only are listed in the report, never dropped
//      silently;
//   2. choose the fit frame, a Cartesian frame for the control: by default a local east-north-up
//      tangent frame at the control centroid for Earth-tied control (geodetic, UTM/UPS, ECEF), the
//      control's own frame for local and ENU control; on request ECEF, or the UTM grid itself;
//   3. model coordinates are used as read (geodetic model coordinates are first turned into ECEF);
//   4. fit `fit = s * R * model + t` (or `A * model + t`) with a closed form, control points only:
//      check points are left out and reported separately, as photogrammetric QA does;
//   5. optionally (AdjustmentRequest) go beyond the closed form: a Ceres refinement that certifies
//      the closed form and adds precision and blunder tests, using the files' sigmas as full
//      covariances in the fit frame (errors in both sets when the model has sigmas too); data
//      snooping or RANSAC, which reject points; leave-one-out residuals. The final transform is
//      the refined one when a refinement ran;
//   6. residuals v = control - fitted model, per point, in the fit frame and as (dE, dN, dU) in
//      the local horizon of each point (for local control frames: x, y horizontal, z vertical;
//      for a grid fit: grid easting, northing and height differences).
//
// Errors: unreadable or inconsistent input throws georient::Error (file, line, cause); data that
// cannot determine the transform returns a report whose estimate is not usable (status, reason).
// Layer: workflow (target georient_workflow, sources in lib/src/workflow/; docs/ARCHITECTURE.md).
#pragma once

#include <cmath>
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "georient/closed_form.hpp"
#include "georient/coordinate_file.hpp"
#include "georient/geodesy.hpp"
#include "georient/refine.hpp"
#include "georient/robust.hpp"
#include "georient/transform_file.hpp"

namespace georient {

/// Where the fit happens; see the file comment.
enum class FitFrameChoice {
  kAuto,     ///< ENU at the control centroid for Earth-tied control, else the control frame
  kEnu,      ///< ENU at the control centroid (Earth-tied control only)
  kEcef,     ///< ECEF (Earth-tied control only); the report adds the PROJ Helmert step
  kControl,  ///< the control frame's own coordinates (UTM: the grid, distortions and all)
};

/// The name table (names.hpp): "auto", "enu", "ecef", "control" (`--fit-frame`, the manifest).
EnumNames<FitFrameChoice> fit_frame_choice_names();
const char* fit_frame_choice_name(FitFrameChoice choice);
std::optional<FitFrameChoice> fit_frame_choice_from_name(std::string_view name);

// Length units (LengthUnit, length_unit_name, length_unit_from_name) are coordinate_file.hpp's.

/// How control points are weighted in the closed form.
enum class Weighting {
  kUnit,   ///< every control point weight 1
  kSigma,  ///< w = 1 / mean variance, mean variance = trace(covariance) / 3 of the control
           ///< point's sigmas (metres); a control point without sigmas is an Error
};

/// The name table (names.hpp): "unit", "sigma" (`--weights`, the manifest). What weighted a
/// finished fit, which may be "covariance", is weighting_name(const SolveReport&) below.
EnumNames<Weighting> weighting_names();
const char* weighting_name(Weighting weighting);
std::optional<Weighting> weighting_from_name(std::string_view name);

/// What to do beyond the closed form (all off by default). Precision and blunder tests need
/// a-priori sigmas: from the control file's sigma columns, or `apriori_sigma_m`.
struct AdjustmentRequest {
  bool refine = false;  ///< Ceres refinement, certificate, precision, w-tests
  bool snoop = false;   ///< data snooping: drop the worst point, refit, while the w-test rejects
  bool leave_one_out = false;  ///< each control point's residual when left out of the fit
  /// RANSAC inlier threshold in metres (the minimal closed form on random samples), then a
  /// refinement on the inliers. Not together with `snoop`.
  std::optional<double> ransac_threshold_m;
  std::uint64_t ransac_seed = 42;
  RobustLoss loss;               ///< robust loss of the refinement (Huber, Cauchy; scale in metres)
  double blunder_alpha = 0.001;  ///< significance of each w-test (Baarda: 0.001, |w| > 3.29)
  /// Power of the w-test at the minimal detectable bias (`--power`), in (0, 1).
  double power = 0.80;
  /// Isotropic a-priori sigma (metres) of every control point whose file has no sigma columns.
  std::optional<double> apriori_sigma_m;
  bool any() const { return refine || snoop || leave_one_out || ransac_threshold_m.has_value(); }
};

/// The check survey's own accuracy (`solve --check-survey-rmse H,V`), metres: RMSE_H2 and
/// RMSE_V2 of ASPRS Edition 2, folded into the check points' figures (accuracy.hpp).
struct CheckSurveyRmse {
  double horizontal_m = 0.0;  ///< RMSE_H2 = sqrt(RMSE_x^2 + RMSE_y^2) of the check survey
  double vertical_m = 0.0;    ///< RMSE_V2
};

/// Parses "H,V" (metres; finite, >= 0). Throws georient::Error naming what is wrong.
CheckSurveyRmse parse_check_survey_rmse(const std::string& text);

/// Everything `georient solve` needs.
struct SolveRequest {
  std::string model_path;
  /// The model's points when already read (a camera model's centres, pose_map.hpp's
  /// camera_centres()): then model_path only names them and model_read is unused.
  std::optional<CoordinateFile> model_points;
  std::string control_path;
  Frame model_frame = Frame::local();
  Frame control_frame = Frame::local();
  /// How to read each file (column mapping, decimal comma, sigma unit; coordinate_file.hpp).
  ReadOptions model_read;
  ReadOptions control_read;
  FitFrameChoice fit_frame = FitFrameChoice::kAuto;
  TransformType transform_type = TransformType::kSimilarity;  ///< `--kind`
  /// Parameters held fixed (`--fix`, `--kind site4|site5|translation`; parameter_constraints.hpp),
  /// rigid/similarity only. Rotations are about the fit frame's axes: in an ECEF fit frame,
  /// holding one or two of them is refused (no vertical axis there). A subset without an exact
  /// closed form (held translations, a single held angle, or rotations about more than the
  /// vertical with a free scale held elsewhere) always runs the adjustment. Not with --snoop,
  /// --robust or --loo (their refits use the unconstrained closed form).
  ParameterConstraints fixed;
  /// The closed form; std::nullopt picks arun_svd for rigid/similarity and affine for affine.
  std::optional<Method> method;
  /// Scale estimator for a similarity (ignored otherwise).
  ScaleMode scale_mode = ScaleMode::kUmeyama;
  Weighting weighting = Weighting::kUnit;
  /// Ids left out of the fit and reported as check points; each must be in both files (else
  /// RequestError).
  std::vector<std::string> check_ids;
  SolveOptions solve_options;
  AdjustmentRequest adjustment;
  /// Certify the closed form: refine it with Ceres on the same (scalar-weighted) problem and
  /// report cost and gradient before and after (OptimalityCertificate).
  bool certify = true;
  /// ... but only up to this many points in the fit: the Ceres problem needs about 1 kB per
  /// point, the rest of a solve a few hundred bytes. Above it the report says why it has none.
  Eigen::Index certify_max_points = 200000;
  /// The unit of a local control frame (`--units`); kUnknown says nothing. Earth-tied control is
  /// in metres: anything but kUnknown or kMetre with it is an Error.
  LengthUnit local_unit = LengthUnit::kUnknown;
  /// The check survey's own accuracy (`--check-survey-rmse`), for the ASPRS 2023 statement of
  /// the check points (accuracy.hpp); std::nullopt: not known, not folded in.
  std::optional<CheckSurveyRmse> check_survey_rmse;
  /// The command line that asked for the job, arguments already shell-quoted, for the HTML
  /// report's header; empty when the job did not come from a command line.
  std::string command_line;
};

/// One point's residual.
struct PointResidual {
  std::string id;
  bool check = false;           ///< a check point (not in the fit)
  double weight = 0.0;          ///< its weight in the fit (0 for check points and rejected points)
  bool rejected = false;        ///< a control point removed by data snooping or RANSAC
  std::optional<double> w_max;  ///< largest |w| of Baarda's test (refinement only)
  /// The final adjustment's w-test rejects it (it still takes part in that fit: only --snoop
  /// removes points).
  bool w_rejected = false;
  std::optional<double> redundancy;  ///< redundancy number r_i in [0, 3] (refinement only)
  std::optional<Eigen::Vector3d> loo_residual_enu;  ///< leave-one-out residual (dE, dN, dU)
  /// 1, 2, ...: when data snooping removed it (0: not removed); its estimated gross error is
  /// that of SolveReport::snooping->removals[removal_order - 1], along (E, N, U) as below.
  int removal_order = 0;
  double removal_statistic = 0.0;  ///< its test statistic at removal, and the critical value
  double removal_critical = 0.0;
  /// Its column in the final adjustment's statistics (SolveReport::refinement->statistics->
  /// points), -1 without one; point_statistics() below resolves it.
  Eigen::Index statistics_index = -1;
  int model_line = 0;  ///< line numbers in the two files
  int control_line = 0;
  Eigen::Vector3d model = Eigen::Vector3d::Zero();         ///< as read
  Eigen::Vector3d control = Eigen::Vector3d::Zero();       ///< in the fit frame
  Eigen::Vector3d fitted = Eigen::Vector3d::Zero();        ///< transformed model, fit frame
  Eigen::Vector3d residual_fit = Eigen::Vector3d::Zero();  ///< control - fitted, fit frame
  /// (dE, dN, dU), see file comment; NaN for a component a partial point does not know.
  Eigen::Vector3d residual_enu = Eigen::Vector3d::Zero();
  /// A partial control point (type horizontal / height): its unknown components of
  /// `residual_enu` and `control` are NaN ("not observed" in the reports).
  KnownComponents known = KnownComponents::kAll;
  double horizontal() const { return residual_enu.head<2>().norm(); }  ///< NaN: height point
  double norm() const { return residual_enu.norm(); }                  ///< NaN: partial point
  /// |v| over the observed components (= norm() for a 3-D point).
  double observed_norm() const {
    double sum = 0.0;
    for (int k = 0; k < 3; ++k) {
      if (!std::isnan(residual_enu(k))) sum += residual_enu(k) * residual_enu(k);
    }
    return std::sqrt(sum);
  }
};

/// RMS statistics of a group of residuals (unweighted, as surveyors quote them); points rejected
/// by snooping or RANSAC are not counted.
struct ResidualSummary {
  int count = 0;
  Eigen::Vector3d rms_enu = Eigen::Vector3d::Zero();  ///< per axis dE, dN, dU
  double rms_horizontal = 0.0;                        ///< sqrt(mean(dE^2 + dN^2))
  double rms_vertical = 0.0;                          ///< = rms_enu(2)
  double rms_3d = 0.0;                                ///< sqrt(mean(|v|^2))
  std::string largest_id;                             ///< point with the largest |v|
  double largest = 0.0;                               ///< its |v|
};
ResidualSummary summarize(const std::vector<PointResidual>& residuals, bool check_points);

/// The result of a solve job.
///
/// The FINAL transform (fit_from_source(), final_similarity()) is the one every residual, RMS,
/// map and the transform file use: the adjustment's when one ran, else the closed form. With an
/// adjustment the closed form `estimate` is only its initial estimate, computed on all control
/// points (the ones RANSAC or snooping rejected later included).
struct SolveReport {
  SolveRequest request;
  Method method = Method::kArunSvd;
  Frame fit_frame;  ///< the Cartesian frame of the fit
  /// The unit of the fit frame (residuals, RMS, translation): metres for an Earth-tied fit, the
  /// request's local_unit for a local one.
  LengthUnit unit = LengthUnit::kMetre;
  /// When the job ran, UTC, ISO 8601 to the second ("2026-12-15T10:12:00Z"); shown by the HTML
  /// report only, so that the text and JSON reports of a job are reproducible.
  std::string created_utc;
  /// Closed form (the initial estimate of an adjustment): status, reason. With held parameters
  /// it is the constrained closed form or start of parameter_constraints.hpp, not `method`'s,
  /// and its summary says which ("constrained closed form (held rx=0,ry=0): rotation about the
  /// vertical by a 2-D Procrustes ..."); initial_estimate_name() below names it.
  Estimate estimate;
  /// Geometry of the points of the final fit, when it is not the closed form's point set (points
  /// were rejected): the closed form's Diagnostics computed on the kept points.
  std::optional<Diagnostics> final_diagnostics;
  /// What the control and model files carried: sigma columns on every point.
  bool control_sigmas = false;
  bool model_sigmas = false;
  /// Warnings about the result that the user must see (each also printed on stderr by the
  /// CLI), e.g. a sigma0 far from 1 that suggests sigmas in the wrong unit.
  std::vector<std::string> warnings;
  /// The PROJ operations that took the CRS frames (model, then control) to ECEF, for the
  /// report: name, pipeline, stated accuracy (empty when no frame is a CRS).
  std::vector<CoordinateOperation> operations;
  /// A complete PROJ pipeline from the model (as read) to the control CRS: the final similarity
  /// as a Helmert step into the ECEF of the control's datum, then PROJ's steps to the CRS
  /// (inverse cart, projection, geoid grid); `cct` reproduces `apply`. Empty unless the control
  /// frame is a CRS, the model frame is Cartesian as read (not geodetic, not a CRS) and the
  /// final transform is a proper similarity or rigid motion.
  std::string proj_pipeline;
  /// The refinement that gives the final transform (of snooping or RANSAC when they ran).
  std::optional<RefineResult> refinement;
  std::optional<SnoopResult> snooping;
  std::optional<RansacResult> ransac;
  std::vector<LeaveOneOutPoint> leave_one_out;  ///< one per matched point, when asked
  /// Ceres started from the closed form on the closed form's own problem: is it the optimum?
  std::optional<OptimalityCertificate> certificate;
  /// Why there is no certificate although one was asked for (empty otherwise): more than
  /// request.certify_max_points points in the fit.
  std::string certificate_skipped;
  /// True when the adjustment had a-priori sigmas (file sigma columns or --sigma): only then do
  /// the chi-square and w-tests mean anything.
  bool apriori_sigmas = false;
  std::vector<PointResidual> points;  ///< control points first, then check points, file order
  ResidualSummary control_summary;
  ResidualSummary check_summary;
  std::vector<std::string> only_in_model;  ///< ids without a partner (listed, not used)
  std::vector<std::string> only_in_control;
  /// Common ids the control file's type column marks `ignore` (listed, not used), model order.
  std::vector<std::string> ignored;
  /// The final map source (the model) -> fit frame: the refined transform when a refinement ran,
  /// else the closed form (affine for an affine fit; else the similarity). The same map as the
  /// transform file's TransformFile::fit_from_source().
  AffineTransform fit_from_source() const {
    return refinement ? refinement->transform.affine : estimate.affine;
  }
  /// The final similarity (rigid/similarity types).
  SimilarityTransform final_similarity() const {
    return refinement ? refinement->transform.similarity : estimate.similarity;
  }
  /// The diagnostics of the final point set (see final_diagnostics).
  const Diagnostics& diagnostics() const {
    return final_diagnostics ? *final_diagnostics : estimate.diagnostics;
  }
  /// Control points in the final fit (not check, not rejected), and those rejected.
  int fitted_count() const;
  std::vector<std::string> rejected_ids() const;
  /// Partial control points (horizontal / height): the adjustment uses them, the closed form not.
  int partial_control_count() const;
  /// A usable closed form, and a usable adjustment when one was asked for.
  bool ok() const { return estimate.ok() && reason.empty(); }
  /// Why the job is not ok; empty when it is: "<status>: <reason>" of the closed form, or with
  /// a usable closed form why the requested adjustment failed ("refinement: ...", "RANSAC: ...",
  /// "data snooping: ...": the JSON report's `adjustment_error`).
  std::string reason;
  /// The adjustment's part of `reason` (empty when the closed form failed or all is ok).
  std::string adjustment_error() const { return estimate.ok() ? reason : std::string(); }
};

/// The final adjustment's figures of point `p` (reliability, MDB, precision, 95 % ellipse;
/// adjustment_statistics.hpp), per component along (E, N, U) of its horizon (x, y, z in a local
/// or grid frame); nullptr without a usable adjustment or for a point not in it.
const PointStatistics* point_statistics(const SolveReport& report, const PointResidual& p);

/// Runs the solve job. Throws georient::Error for unreadable or inconsistent input; errors of
/// the request alone (option combinations, column specs) before any file is opened. Memory:
/// about 360-380 bytes per point (280 of them the report's PointResidual), plus about 700 per
/// point in the fit while Ceres runs (docs/PERFORMANCE.md).
SolveReport run_solve(const SolveRequest& request);

/// The transform file `apply` reads: model frame -> fit frame (-> control frame).
TransformFile make_transform_file(const SolveReport& report);

/// What the initial estimate of an adjustment was, for the reports: "closed form arun_svd", or
/// with held parameters the constrained start's summary (SolveReport::estimate).
std::string initial_estimate_name(const SolveReport& report);

/// The held parameters in words for the reports ("site5: rotation about the vertical, 3 shifts
/// and the scale; held rx=0, ry=0 (z is the vertical of the fit frame)"); "" when none is held.
std::string constraints_description(const SolveRequest& request);

/// "m", "ft", "usft" or "units": the unit name the reports print for lengths in the fit frame.
inline const char* unit_name(const SolveReport& report) { return length_unit_name(report.unit); }

/// What weighted the final fit, in words ("unit", "a-priori covariances from the control file's
/// sigmas", ...), and the JSON `weighting` value ("unit", "sigma", "covariance").
std::string weights_description(const SolveReport& report);
const char* weighting_name(const SolveReport& report);

/// Maps `file`'s points (in transform.source_frame) into `output_frame`: the fitted map, then the
/// fit frame -> output frame conversion through ECEF. Throws georient::Error when a frame
/// conversion is impossible (a local fit frame to a geodetic output frame).
Eigen::Matrix3Xd apply_transform(const TransformFile& transform, const Frame& output_frame,
                                 const Eigen::Matrix3Xd& source_points);

/// The covariance of each point apply_transform maps, propagated from the transform file's
/// parameter covariance (transform_file.hpp: J C J^T in the fit frame), then carried into
/// `output_frame` through ECEF with geodesy.hpp's ecef_jacobian: in the output frame's own axes
/// and units (fit-frame units when the output is the fit frame; grid units for UTM/UPS; metres
/// along north, east, up for geodetic and metres along each axis for a CRS, the convention of the
/// coordinate reader's sigmas). `output_points` are apply_transform's results for
/// `source_points`. Throws georient::Error when the file has no covariance.
std::vector<Eigen::Matrix3d> apply_covariance(const TransformFile& transform,
                                              const Frame& output_frame,
                                              const Eigen::Matrix3Xd& source_points,
                                              const Eigen::Matrix3Xd& output_points);

}  // namespace georient
