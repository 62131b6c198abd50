// Helpers shared by the experiment programs in bench/ (not part of the library).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "georient/closed_form.hpp"
#include "georient/transform.hpp"

namespace georient::bench {

/// "--key value" and "--flag" arguments; unknown keys are an error.
class Args {
 public:
  Args(int argc, char** argv, const std::map<std::string, std::string>& defaults,
       const std::string& usage)
      : values_(defaults) {
    for (int i = 1; i < argc; ++i) {
      std::string key = argv[i];
      if (key == "--help" || key == "-h") {
        std::cout << usage;
        std::exit(0);
      }
      if (key.rfind("--", 0) != 0 || values_.count(key.substr(2)) == 0) {
        std::cerr << "unknown argument: " << key << "\n" << usage;
        std::exit(2);
      }
      key = key.substr(2);
      if (i + 1 >= argc) {
        std::cerr << "missing value for --" << key << "\n";
        std::exit(2);
      }
      values_[key] = argv[++i];
    }
  }
  std::string str(const std::string& key) const { return values_.at(key); }
  double num(const std::string& key) const { return std::stod(values_.at(key)); }
  long integer(const std::string& key) const { return std::stol(values_.at(key)); }
  /// Comma-separated list of numbers.
  std::vector<double> list(const std::string& key) const {
    std::vector<double> out;
    std::stringstream in(values_.at(key));
    std::string item;
    while (std::getline(in, item, ',')) out.push_back(std::stod(item));
    return out;
  }

 private:
  std::map<std::string, std::string> values_;
};

/// `n` points uniform in the 2x2x2 cube centred at the origin, scaled per axis by `scale`.
inline Eigen::Matrix3Xd cube_points(Eigen::Index n, const Eigen::Vector3d& scale,
                                    std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix3Xd p(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) p(k, i) = scale(k) * u(rng);
  }
  return p;
}

/// Uniformly random unit quaternion (Shoemake 1992, "Uniform random rotations"): uniform on S^3,
/// hence a uniform rotation.
inline Eigen::Quaterniond random_quaternion(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double u1 = u(rng), u2 = u(rng), u3 = u(rng);
  const double two_pi = 6.283185307179586;
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  return Eigen::Quaterniond(b * std::cos(two_pi * u3), a * std::sin(two_pi * u2),
                            a * std::cos(two_pi * u2), b * std::sin(two_pi * u3));
}

/// Uniformly random unit vector (normalised isotropic Gaussian).
inline Eigen::Vector3d random_axis(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Vector3d v;
  do {
    v << g(rng), g(rng), g(rng);
  } while (v.norm() < 1e-12);
  return v.normalized();
}

/// Adds Gaussian noise with per-axis standard deviations `sigma`.
inline void add_noise(Eigen::Matrix3Xd& p, const Eigen::Vector3d& sigma, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    for (int k = 0; k < 3; ++k) p(k, i) += sigma(k) * g(rng);
  }
}

/// ||q_hat - q|| with the sign of q_hat chosen nearest to q (q and -q are the same rotation).
inline double quaternion_error(const Eigen::Quaterniond& q_hat, const Eigen::Quaterniond& q) {
  const Eigen::Vector4d a = q_hat.coeffs(), b = q.coeffs();
  return std::min((a - b).norm(), (a + b).norm());
}

/// The methods with an orthogonal linear part (every Method except the plain affine one).
inline std::vector<Method> orthogonal_methods() {
  std::vector<Method> out;
  for (Method m : all_methods()) {
    if (method_group(m) != Group::kGL3) out.push_back(m);
  }
  return out;
}

}  // namespace georient::bench
