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

  Eigen::Index size() const { return source.cols(); }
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
