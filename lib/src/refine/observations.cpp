// georient: corresponding points with their a-priori precision; see observations.hpp.
#include "georient/observations.hpp"

#include <Eigen/Cholesky>

#include <cmath>
#include <string>

#include "georient/error.hpp"

namespace georient {

void Observations::validate() const {
  const Eigen::Index n = source.cols();
  if (target.cols() != n) {
    throw Error("Observations: " + std::to_string(n) + " source points but " +
                std::to_string(target.cols()) + " target points");
  }
  if (weights.size() != 0 && weights.size() != n) {
    throw Error("Observations: " + std::to_string(weights.size()) + " weights for " +
                std::to_string(n) + " points");
  }
  for (Eigen::Index i = 0; i < weights.size(); ++i) {
    if (!(weights[i] >= 0.0) || !std::isfinite(weights[i])) {
      throw Error("Observations: weight " + std::to_string(i) + " is negative or not finite");
    }
  }
  auto check = [n](const std::vector<Eigen::Matrix3d>& covs, const char* what) {
    if (!covs.empty() && static_cast<Eigen::Index>(covs.size()) != n) {
      throw Error(std::string("Observations: ") + std::to_string(covs.size()) + " " + what +
                  " covariances for " + std::to_string(n) + " points");
    }
    for (std::size_t i = 0; i < covs.size(); ++i) {
      const double size = covs[i].cwiseAbs().maxCoeff();
      if (!covs[i].allFinite() ||
          (covs[i] - covs[i].transpose()).cwiseAbs().maxCoeff() > 1e-12 * size) {
        throw Error(std::string("Observations: ") + what + " covariance " + std::to_string(i) +
                    " is not finite and symmetric");
      }
    }
  };
  check(target_covariances, "target");
  check(source_covariances, "source");
  if (!observed.empty()) {
    if (static_cast<Eigen::Index>(observed.size()) != n ||
        (!observed_axes.empty() && static_cast<Eigen::Index>(observed_axes.size()) != n)) {
      throw Error("Observations: " + std::to_string(observed.size()) + " observed masks and " +
                  std::to_string(observed_axes.size()) + " axes for " + std::to_string(n) +
                  " points");
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      if (observed[i] == 0 || observed[i] > 7) {
        throw Error("Observations: point " + std::to_string(i) + " observes no component");
      }
      if (!observed_axes.empty() &&
          !((observed_axes[i] * observed_axes[i].transpose() - Eigen::Matrix3d::Identity())
                .cwiseAbs()
                .maxCoeff() < 1e-9)) {
        throw Error("Observations: the observed axes of point " + std::to_string(i) +
                    " are not orthonormal");
      }
    }
  }
}

int Observations::observed_count(Eigen::Index i) const {
  if (observed.empty()) return 3;
  const unsigned m = observed[i];
  return static_cast<int>((m & 1u) + ((m >> 1) & 1u) + ((m >> 2) & 1u));
}

Eigen::Matrix3d Observations::sqrt_weight(Eigen::Index i, const Eigen::Matrix3d& linear) const {
  const Eigen::Matrix3d c = residual_covariance(i, linear);
  if (!partial(i)) {
    const Eigen::LLT<Eigen::Matrix3d> llt(c);
    if (llt.info() != Eigen::Success) {
      throw Error("Observations: covariance of point " + std::to_string(i) +
                  " is not positive definite");
    }
    return llt.matrixL().solve(Eigen::Matrix3d::Identity());
  }
  // The marginal of the observed components along the axes: W = L_oo^-1 S H.
  const Eigen::Matrix3d h = observed_axes.empty() ? Eigen::Matrix3d::Identity() : observed_axes[i];
  const Eigen::Matrix3d ch = h * c * h.transpose();
  int rows[3], k = 0;
  for (int j = 0; j < 3; ++j) {
    if ((observed[i] >> j) & 1u) rows[k++] = j;
  }
  Eigen::MatrixXd coo(k, k), sh(k, 3);
  for (int a = 0; a < k; ++a) {
    sh.row(a) = h.row(rows[a]);
    for (int b = 0; b < k; ++b) coo(a, b) = ch(rows[a], rows[b]);
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (coo + coo.transpose()));
  if (llt.info() != Eigen::Success) {
    throw Error("Observations: covariance of the observed components of point " +
                std::to_string(i) + " is not positive definite");
  }
  const Eigen::MatrixXd w = llt.matrixL().solve(sh);
  Eigen::Matrix3d out = Eigen::Matrix3d::Zero();
  for (int a = 0; a < k; ++a) out.row(rows[a]) = w.row(a);
  return out;
}

bool Observations::used(Eigen::Index i) const { return weights.size() == 0 || weights[i] > 0.0; }

Eigen::Matrix3d Observations::residual_covariance(Eigen::Index i,
                                                  const Eigen::Matrix3d& linear) const {
  const double w = weights.size() == 0 ? 1.0 : weights[i];
  Eigen::Matrix3d c = target_covariances.empty() ? Eigen::Matrix3d::Identity() / w
                                                 : Eigen::Matrix3d(target_covariances[i] / w);
  if (!source_covariances.empty()) c += linear * source_covariances[i] * linear.transpose();
  return c;
}

Eigen::VectorXd Observations::reference_weights() const {
  Eigen::VectorXd w = Eigen::VectorXd::Zero(size());
  for (Eigen::Index i = 0; i < size(); ++i) {
    if (!used(i)) continue;
    w[i] = weights.size() == 0 ? 1.0 : weights[i];
    if (!target_covariances.empty()) w[i] *= 3.0 / target_covariances[i].trace();
  }
  return w;
}

Eigen::Vector3d weighted_centroid(const Eigen::Matrix3Xd& points, const Eigen::VectorXd& w) {
  // Sum offsets from the first used point, not the coordinates: no loss for UTM/ECEF magnitudes.
  Eigen::Index first = -1;
  for (Eigen::Index i = 0; i < w.size(); ++i) {
    if (w[i] > 0.0) {
      first = i;
      break;
    }
  }
  if (first < 0) return Eigen::Vector3d::Zero();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double weight_sum = 0.0;
  for (Eigen::Index i = 0; i < w.size(); ++i) {
    if (w[i] <= 0.0) continue;
    sum += w[i] * (points.col(i) - points.col(first));
    weight_sum += w[i];
  }
  return points.col(first) + sum / weight_sum;
}

}  // namespace georient
