// georient: point-to-point ICP with any closed-form solver as its inner step.
//
// Model (the convention of transform.hpp): find T with
//
//     target_{c(i)} ≈ T(source_i),    T(x) = A x + t,
//
// where c(i) is the index of the target point nearest to T(source_i) (Besl & McKay 1992). Each
// iteration k
//   1. matches: c_k(i) = argmin_j || T_k(source_i) - target_j ||, with a k-d tree (nanoflann) over
//      the target cloud built once; pairs farther than `max_correspondence_distance` are dropped;
//   2. solves: T_{k+1} = solve(method, source, target_{c_k}) — the closed form of closed_form.hpp
//      from the *original* source points, so the affine methods ([M] §6.1) and scale modes work
//      unchanged and no rounding accumulates through composed increments;
//   3. stops when the increment or the relative change of the RMS is below its tolerance.
// With an SO(3) method this is Makovetskii et al.'s PtP_es (kExactSO3, [M] §6.6) or PtP_pr
// (kAffineProjectedSO3, [M] §6.7); see docs/EXPERIMENTS.md for their convergence comparison.
//
// Units: distances and RMS in target units. Like every ICP, the result is a local optimum: it is
// the true motion only when the initial transform lies in its basin of attraction (for the
// Stanford models scaled into a unit sphere, rotations up to ~30-60 degrees, see EXPERIMENTS.md).
//
// Failure modes (a status, never an exception, for data): non-finite coordinates, an empty target,
// too few correspondences within the distance limit, or an inner solve that reports degenerate
// data (e.g. a collinear source: Status::kCollinear) — the result then keeps the last good
// transform and says why it stopped. Caller bugs (max_iterations < 1, negative tolerances or
// distance, a scale mode with an affine method) throw georient::Error.
//
// Accuracy: on exactly overlapping clouds inside the basin of attraction the iteration reaches
// the closed form's own accuracy (~1e-12 relative) once every point has found its true partner.
// Cost per iteration: N k-d tree queries (O(N log M)) and one closed-form solve (O(N)).
// Layer: icp (target georient_icp, sources in lib/src/icp/; docs/ARCHITECTURE.md).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>

#include "georient/closed_form.hpp"
#include "georient/names.hpp"
#include "georient/transform.hpp"

namespace georient {

/// Options of icp(). Fields carry their meaning and default.
struct IcpOptions {
  /// The closed-form inner step; any Method works, including the affine ones.
  Method method = Method::kExactSO3;
  /// Passed to every inner solve (scale mode, degeneracy tolerance).
  SolveOptions solve;
  /// Maximum number of inner solves (>= 1).
  int max_iterations = 50;
  /// Stop when |rms_k - rms_{k+1}| <= relative_rms_tolerance * rms_k (or rms_{k+1} == 0).
  double relative_rms_tolerance = 1e-10;
  /// Stop when || A_{k+1} - A_k ||_F <= linear_tolerance (dimensionless; for a rotation this is
  /// about sqrt(2) times the angle of the increment, in radians) ...
  double linear_tolerance = 1e-12;
  /// ... and the source centroid moved by at most translation_tolerance (target units).
  double translation_tolerance = 1e-12;
  /// Pairs farther apart than this (target units) are dropped; unset means every pair is kept.
  std::optional<double> max_correspondence_distance;
  /// Start transform T_0; unset means identity.
  std::optional<AffineTransform> initial_transform;
};

/// Why icp() stopped.
enum class IcpStatus {
  kConverged,              ///< an increment or RMS criterion was met
  kMaxIterations,          ///< max_iterations solves without meeting a criterion (not ok)
  kSolveFailed,            ///< the inner closed form refused the pairs; see solve_status
  kTooFewCorrespondences,  ///< fewer pairs within max_correspondence_distance than the method needs
  kEmptyTarget,            ///< the target cloud has no points
  kNonFiniteInput,         ///< a source or target coordinate (or the initial transform) is NaN/inf
};

/// The name table (names.hpp): stable lower-case names, e.g. "max_iterations".
EnumNames<IcpStatus> icp_status_names();
const char* icp_status_name(IcpStatus status);
std::optional<IcpStatus> icp_status_from_name(std::string_view name);

/// Which convergence test fired (kNone unless status == kConverged).
enum class IcpStopCriterion { kNone, kIncrement, kRmsChange };

/// The result of icp().
struct IcpResult {
  IcpStatus status = IcpStatus::kNonFiniteInput;
  std::string reason;   ///< why the iteration did not converge (empty when ok())
  std::string summary;  ///< when ok(): iterations, criterion, RMS
  /// target_from_source after the last successful solve (the initial transform if none was;
  /// with kMaxIterations the last iterate, which the caller may still want to look at).
  AffineTransform transform;
  /// The same transform as a similarity, when the inner method is orthogonal (SO(3)/O(3)) and at
  /// least one solve succeeded; unset for the affine methods.
  std::optional<SimilarityTransform> similarity;
  int iterations = 0;  ///< successful inner solves
  /// RMS distance of the pairs (within the distance limit) under `transform`, recomputed after the
  /// last solve with fresh nearest neighbours. Target units.
  double rms = 0.0;
  double initial_rms = 0.0;              ///< the same under the initial transform
  Eigen::Index num_correspondences = 0;  ///< pairs used for `rms`
  IcpStopCriterion criterion = IcpStopCriterion::kNone;
  /// Status of the last inner solve (kOk etc.; the refusal when status == kSolveFailed).
  Status solve_status = Status::kOk;

  /// The registration converged (status kConverged). kMaxIterations is not ok, but its
  /// `transform` is the result of solves (iterations > 0), unlike the other statuses.
  bool ok() const { return status == IcpStatus::kConverged; }
  /// What a report prints after the status name: the summary when ok(), else the reason.
  const std::string& message() const { return ok() ? summary : reason; }
};

/// A target cloud with its k-d tree, built once, for many icp runs against it.
class IcpTarget {
 public:
  /// Copies the target (one point per column) and builds the k-d tree. O(M log M).
  explicit IcpTarget(const Eigen::Ref<const Eigen::Matrix3Xd>& target);
  ~IcpTarget();
  IcpTarget(IcpTarget&&) noexcept;
  IcpTarget& operator=(IcpTarget&&) noexcept;
  IcpTarget(const IcpTarget&) = delete;
  IcpTarget& operator=(const IcpTarget&) = delete;

  Eigen::Index size() const;
  /// Registers `source` onto this target. Throws georient::Error for invalid options.
  IcpResult align(const Eigen::Ref<const Eigen::Matrix3Xd>& source,
                  const IcpOptions& options = {}) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One call: builds the k-d tree over `target` and registers `source` onto it.
IcpResult icp(const Eigen::Ref<const Eigen::Matrix3Xd>& source,
              const Eigen::Ref<const Eigen::Matrix3Xd>& target, const IcpOptions& options = {});

}  // namespace georient
