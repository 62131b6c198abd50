// georient: corresponding points with their a-priori precision, the input of the adjustment
// (refine.hpp), its statistics (adjustment_statistics.hpp) and the robust estimators (robust.hpp).
//
// Model (the convention of transform.hpp): target_i = s R source_i + t + e_i, e_i ~ N(0, C_i),
// C_i = Sigma_target_i / w_i + (sR) Sigma_source_i (sR)^T. Points are columns (source and target
// the same size); weights and covariances are either empty or hold one entry per point. In the
// solve workflow the source points are the model and the target points the control, in the fit
// frame (workflow.hpp); the library itself only speaks of source and target.
//
// Errors: validate() throws georient::Error for mismatched sizes, negative or non-finite weights
// and non-symmetric or non-finite covariances; the other members assume a validated object.
// Layer: refine (target georient_refine, sources in lib/src/refine/; docs/ARCHITECTURE.md).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace georient {

/// Corresponding points with their a-priori precision. Points are columns; the vectors of
/// covariances are either empty or hold one matrix per point.
struct Observations {
  Eigen::Matrix3Xd source;  ///< source points p_i (any frame, any magnitude)
  Eigen::Matrix3Xd target;  ///< target points q_i (metres)
  /// Scalar weights w_i in 1/m^2; empty means 1 for every point. Without target covariances
  /// w_i = 1 / sigma_i^2 (isotropic). With them, C_i = Sigma_target_i / w_i (so 1 keeps the
  /// covariance). A zero weight excludes the point (its residual is still reported).
  Eigen::VectorXd weights;
  /// Full 3x3 a-priori covariance of each target point in m^2 (symmetric positive definite).
  std::vector<Eigen::Matrix3d> target_covariances;
  /// Optional 3x3 covariance of each source point, in source units^2 (positive semi-definite; zero
  /// means an error-free source point). Makes the adjustment errors-in-variables.
  std::vector<Eigen::Matrix3d> source_covariances;
  /// Partial target points (a control point known only horizontally or only in height): per
  /// point a mask of the observed components (bit k: along row k of observed_axes[i]; 7 = all
  /// three), empty when every point is 3-D. A partial point's observation is the marginal
  /// (observed_axes * residual)_observed with the marginal block of its covariance (its target
  /// covariance must be positive definite; the unobserved target coordinate is a placeholder
  /// with no effect). With source covariances, refine() weights a partial point by its marginal
  /// at the START transform's linear part (fixed, not re-formed per iteration as for 3-D points;
  /// the statistics use the final one: a difference of second order in the change of sR).
  std::vector<unsigned char> observed;
  /// Rows: orthonormal component axes in target coordinates (a point's east, north, up), one
  /// matrix per point; empty: the target axes. Used only with `observed`.
  std::vector<Eigen::Matrix3d> observed_axes;

  Eigen::Index size() const { return source.cols(); }
  /// Components observed for point i (3 unless partial).
  int observed_count(Eigen::Index i) const;
  /// True when point i is partial (some component not observed).
  bool partial(Eigen::Index i) const { return !observed.empty() && observed[i] != 7; }
  /// The square-root weight W_i (3x3) of point i's residual for the linear part `linear`:
  /// W^T W = P_i, the (rank-deficient, for a partial point) weight matrix; rows of unobserved
  /// components are zero. For a 3-D point W = L^-1 with C = L L^T (residual_covariance).
  /// Throws Error when the (marginal) covariance is not positive definite.
  Eigen::Matrix3d sqrt_weight(Eigen::Index i, const Eigen::Matrix3d& linear) const;
  /// Throws Error on mismatched sizes, negative weights or non-symmetric covariances.
  void validate() const;
  /// True when point i takes part (no weights given, or w_i > 0).
  bool used(Eigen::Index i) const;
  /// The a-priori covariance of target_i - s R source_i - t for the linear part `linear` (sR or A):
  /// Sigma_target_i + linear Sigma_source_i linear^T.
  Eigen::Matrix3d residual_covariance(Eigen::Index i, const Eigen::Matrix3d& linear) const;
  /// Weights of the reference points p0, q0: 3 w_i / tr(Sigma_target_i) (= w_i without
  /// covariances), 0 for an unused point.
  Eigen::VectorXd reference_weights() const;
};

/// Weighted centroid sum w_i x_i / sum w_i, summed as offsets from the first point with w_i > 0
/// (no loss for coordinates of any magnitude). Zero when no weight is positive.
Eigen::Vector3d weighted_centroid(const Eigen::Matrix3Xd& points, const Eigen::VectorXd& weights);

}  // namespace georient
