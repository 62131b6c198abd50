// georient: corresponding points with their a-priori precision; see observations.hpp.
#include "georient/observations.hpp"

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
