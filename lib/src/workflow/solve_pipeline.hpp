// georient: the stages of run_solve (workflow.hpp), private to georient_workflow. Each stage is a
// function of value types; no stage converts back to an earlier frame:
//
//   validate_request(request)                    every caller error, before any file is opened
//   read_and_match(request) -> PairedPoints      both files streamed into columns, paired by id
//   make_fit_problem(request, paired) -> FitProblem   points, weights, covariances and each
//                                                point's horizon in the fit frame, computed once
//   closed_form(request, problem, report)        the estimate and its optimality certificate
//   adjust(request, problem, report)             RANSAC / snooping / refinement, leave-one-out
//   residuals(request, problem, report)          one PointResidual per point, the summaries
//
// Memory (issue 13 item 7): a point is held once, in columns: its id in an IdList, coordinates in
// 3xN matrices, covariances only when the file has sigmas and an adjustment will use them.
// Layer: workflow (target georient_workflow, sources in lib/src/workflow/; docs/ARCHITECTURE.md).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "georient/workflow.hpp"

namespace georient::solve_stages {

/// Point ids in one buffer: about (length + 8) bytes per id instead of a std::string's 32 + heap.
class IdList {
 public:
  void push_back(std::string_view id);
  std::string_view operator[](std::size_t i) const {
    const std::size_t begin = i == 0 ? 0 : end_[i - 1];
    return std::string_view(chars_).substr(begin, end_[i] - begin);
  }
  std::size_t size() const { return end_.size(); }
  bool empty() const { return end_.empty(); }
  /// Keeps the ids whose mask entry is true, in order (in place).
  void keep(const std::vector<bool>& mask);
  /// Bytes held (capacity), for the memory bookkeeping test.
  std::size_t capacity_bytes() const {
    return chars_.capacity() + end_.capacity() * sizeof(std::uint64_t);
  }

 private:
  std::string chars_;
  std::vector<std::uint64_t> end_;  ///< end offset of id i in chars_
};

/// Stage 1: every error of the request alone (option combinations, column specs), before any
/// file is opened. Throws georient::Error.
void validate_request(const SolveRequest& request);

/// Stage 2: the points of both files that share an id, in model-file order, as read.
struct PairedPoints {
  IdList ids;
  Eigen::Matrix3Xd model;    ///< model frame, as read
  Eigen::Matrix3Xd control;  ///< control frame, as read
  std::vector<int> model_line, control_line;
  /// As read (file units and axes). Kept only when an adjustment was asked for and the file
  /// has sigma columns; else empty.
  std::vector<Eigen::Matrix3d> model_covariance, control_covariance;
  /// trace(control covariance), per point: kept for --weights sigma when the file has sigmas.
  std::vector<double> control_trace;
  /// The smallest control sigma sqrt(trace / 3) of any record read (file units), when the
  /// control file has sigmas: for the warning about a datum change coarser than the survey.
  std::optional<double> control_smallest_sigma;
  std::vector<bool> check;  ///< a check point (SolveRequest::check_ids or the type column)
  /// Partial control points (type horizontal / height): per point the known_mask of its control
  /// coordinates (7: 3-D); empty when every point is 3-D. Unknown coordinates are NaN.
  std::vector<unsigned char> known;
  /// Common ids that the control file's type column marks `ignore`: listed, not used.
  std::vector<std::string> ignored;
  bool model_sigmas = false;  ///< the file has sigma columns and a common point
  bool control_sigmas = false;
  std::vector<std::string> only_in_model, only_in_control;  ///< ids without a partner
  Eigen::Index size() const { return static_cast<Eigen::Index>(ids.size()); }
};

/// Reads the model then the control file record by record (CoordinateReader) and pairs them by
/// id. Throws georient::Error for unreadable files, RequestError for a check id that is not a
/// common id.
PairedPoints read_and_match(const SolveRequest& request);

/// Stage 3: the least-squares problem in the fit frame.
struct FitProblem {
  Frame fit;                             ///< the Cartesian frame of the fit
  LengthUnit unit = LengthUnit::kMetre;  ///< of the fit frame
  IdList ids;
  std::vector<int> model_line, control_line;
  std::vector<bool> check;
  bool model_sigmas = false, control_sigmas = false;
  Eigen::Matrix3Xd source;  ///< model points, Cartesian (geodetic model coordinates: ECEF)
  /// The model as read when it differs from source (a geodetic model); else empty.
  Eigen::Matrix3Xd model_as_read;
  Eigen::Matrix3Xd target;  ///< control points in the fit frame
  Eigen::VectorXd weights;  ///< closed-form weights, 0 for check points
  /// Control covariances in the fit frame (symmetrised), when the adjustment has a-priori sigmas
  /// (file sigmas or --sigma); model covariances in Cartesian model units (errors in both sets).
  std::vector<Eigen::Matrix3d> target_covariances, source_covariances;
  /// The fit -> ECEF rotation: transposed ENU rotation for an ENU fit, identity for ECEF; unused
  /// when `horizon` is empty.
  Eigen::Matrix3d ecef_from_fit = Eigen::Matrix3d::Identity();
  /// Each control point's horizon, (latitude, longitude) in degrees: its ENU rotation is
  /// enu_from_ecef_rotation(lat, lon) (16 bytes a point instead of the 72 of the matrix). Empty
  /// when the fit frame's own axes are the horizon (local, grid: x, y horizontal).
  Eigen::Matrix2Xd horizon;
  /// Partial control points: per point the mask of its known components along its (e, n, u)
  /// (7: 3-D), empty when every point is 3-D; and the control coordinates and covariances as
  /// read (NaN where unknown), from which place_partial_points rebuilds them.
  std::vector<unsigned char> known;
  Eigen::Matrix3Xd control_as_read;
  std::vector<Eigen::Matrix3d> control_covariance_as_read;

  Eigen::Index size() const { return source.cols(); }
  bool any_partial() const { return !known.empty(); }
  bool partial(Eigen::Index i) const {
    return !known.empty() && known[static_cast<std::size_t>(i)] != 7;
  }
  /// Point i's (e, n, u) axes as rows in fit coordinates (identity when `horizon` is empty).
  Eigen::Matrix3d point_axes(Eigen::Index i) const;
  const Eigen::Matrix3Xd& model() const { return model_as_read.cols() ? model_as_read : source; }
  /// A fit-frame vector (a residual) as (dE, dN, dU) in point i's own horizon.
  Eigen::Vector3d to_point_enu(Eigen::Index i, const Eigen::Vector3d& v) const;
};

/// The control frame -> ECEF conversion, the one place where control points leave their frame
/// (a new kind of control frame hooks in here): the ECEF positions of the control points as
/// read, and the Jacobian d(ecef)/d(control coordinates) of point i, which carries its covariance
/// to ECEF (J C J^T). Throw georient::Error naming the control file, line and point.
Eigen::Matrix3Xd control_to_ecef(const SolveRequest& request, const PairedPoints& paired);
Eigen::Matrix3d control_ecef_jacobian(const SolveRequest& request, const PairedPoints& paired,
                                      Eigen::Index i);

/// Builds the fit problem; consumes `paired`. Throws georient::Error naming file, line and point
/// for a coordinate that cannot be converted, or a missing sigma that --weights sigma needs.
FitProblem make_fit_problem(const SolveRequest& request, PairedPoints&& paired);

/// Partial control points: fills each one's unknown coordinates with those of its model point
/// under `fit_from_source` (a provisional position, in the control frame) and rebuilds its
/// target, horizon and covariance in the fit frame. Returns the largest move of a target
/// (fit units). The solution does not depend on the provisional values (the unknown components
/// have no weight); only the linearisation point of a height point's horizon does, hence the
/// iteration in run_solve. Throws georient::Error naming file, line and point.
double place_partial_points(const SolveRequest& request, FitProblem& problem,
                            const AffineTransform& fit_from_source);

/// Stage 4: the closed form (report.estimate) and, when asked, its certificate.
void closed_form(const SolveRequest& request, const FitProblem& problem, SolveReport& report);

/// Stage 5 (request.adjustment.any()): fills report.refinement & co; marks in `rejected` the
/// control points that RANSAC or snooping removed. Consumes problem's covariances.
void adjust(const SolveRequest& request, FitProblem& problem, SolveReport& report,
            std::vector<bool>& rejected);

/// Stage 6: report.points (control points first, then check points, file order), the summaries,
/// the final diagnostics and the sigma0 warning.
void residuals(const SolveRequest& request, const FitProblem& problem,
               const std::vector<bool>& rejected, SolveReport& report);

}  // namespace georient::solve_stages
