// Shared helpers for georient tests: seeded random data and matchers that fail on NaN.
#pragma once

#include <gmock/gmock.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "georient/transform.hpp"

namespace georient::testing {

/// Uniformly distributed rotation (uniform unit quaternion, Shoemake's method).
inline Eigen::Matrix3d random_rotation(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double u1 = u(rng), u2 = 2.0 * M_PI * u(rng), u3 = 2.0 * M_PI * u(rng);
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  return Eigen::Quaterniond(b * std::cos(u3), a * std::sin(u2), a * std::cos(u2), b * std::sin(u3))
      .toRotationMatrix();
}

/// n points uniform in the cube [-half, half]^3 around `centre`.
inline Eigen::Matrix3Xd random_points(std::mt19937_64& rng, Eigen::Index n, double half,
                                      const Eigen::Vector3d& centre = Eigen::Vector3d::Zero()) {
  std::uniform_real_distribution<double> u(-half, half);
  Eigen::Matrix3Xd p(3, n);
  for (Eigen::Index i = 0; i < n; ++i) p.col(i) = centre + Eigen::Vector3d(u(rng), u(rng), u(rng));
  return p;
}

/// Adds isotropic Gaussian noise of standard deviation sigma to every coordinate.
inline Eigen::Matrix3Xd add_noise(std::mt19937_64& rng, Eigen::Matrix3Xd p, double sigma) {
  std::normal_distribution<double> g(0.0, sigma);
  for (Eigen::Index i = 0; i < p.size(); ++i) p.data()[i] += g(rng);
  return p;
}

/// Max-abs difference of two matrices, NaN-safe: any NaN gives +inf.
template <typename A, typename B>
double max_abs_diff(const A& a, const B& b) {
  const double d = (a - b).cwiseAbs().maxCoeff();
  return std::isnan(d) ? HUGE_VAL : d;
}

MATCHER_P2(MatrixNear, expected, tolerance,
           "is within " + ::testing::PrintToString(tolerance) +
               " (max-abs) of the expected matrix") {
  if (arg.rows() != expected.rows() || arg.cols() != expected.cols()) return false;
  const double d = max_abs_diff(arg, expected);
  *result_listener << "max-abs difference " << d;
  return d <= tolerance;
}

}  // namespace georient::testing
