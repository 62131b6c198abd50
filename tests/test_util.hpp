// Shared helpers for georient tests: seeded random data and matchers that fail on NaN.
#pragma once

#include <gmock/gmock.h>

#include <stdlib.h>  // NOLINT(modernize-deprecated-headers): POSIX mkdtemp is declared here
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "georient/error.hpp"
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

/// One line per transform for failure messages: s, R row by row, t (17 digits).
inline std::string describe(const SimilarityTransform& t) {
  std::ostringstream s;
  s.precision(17);
  const Eigen::IOFormat rows(Eigen::FullPrecision, Eigen::DontAlignCols, ", ", "; ", "", "", "[",
                             "]");
  s << "s = " << t.scale << ", R = " << t.rotation.format(rows)
    << ", t = " << t.translation.transpose().format(rows);
  return s.str();
}
inline std::string describe(const AffineTransform& t) {
  std::ostringstream s;
  s.precision(17);
  const Eigen::IOFormat rows(Eigen::FullPrecision, Eigen::DontAlignCols, ", ", "; ", "", "", "[",
                             "]");
  s << "A = " << t.linear.format(rows) << ", t = " << t.translation.transpose().format(rows);
  return s.str();
}

/// A similarity within tolerances of the expected one (after COLMAP's Sim3dNear, our own code):
/// |s - s_expected| <= scale_tol, the angle of R_expected^T R <= rot_tol_rad (for two O(3)
/// reflections that of their relative rotation), |t - t_expected| <= t_tol (Euclidean). Any NaN
/// fails. On a mismatch it prints both transforms and the three errors.
MATCHER_P4(SimilarityNear, expected, scale_tol, rot_tol_rad, t_tol,
           "is a similarity within scale " + ::testing::PrintToString(scale_tol) + ", rotation " +
               ::testing::PrintToString(rot_tol_rad) + " rad and translation " +
               ::testing::PrintToString(t_tol) + " of " + describe(expected)) {
  const SimilarityTransform& a = arg;
  const SimilarityTransform& e = expected;
  const double ds = std::abs(a.scale - e.scale);
  const bool same_handedness = (a.rotation.determinant() > 0.0) == (e.rotation.determinant() > 0.0);
  const double dr = same_handedness ? rotation_angle_between(a.rotation, e.rotation) : HUGE_VAL;
  const double dt = (a.translation - e.translation).norm();
  *result_listener << "\n    actual:   " << describe(a) << "\n    expected: " << describe(e)
                   << "\n    errors: scale " << ds << ", rotation " << dr << " rad"
                   << (same_handedness ? "" : " (one is a reflection)") << ", translation " << dt;
  return ds <= scale_tol && dr <= rot_tol_rad && dt <= t_tol;  // false for NaN
}

/// An affine map within tolerances of the expected one: the linear parts within linear_tol
/// (max-abs over the nine entries), the translations within t_tol (Euclidean). Any NaN fails;
/// on a mismatch it prints both maps and the errors.
MATCHER_P3(AffineNear, expected, linear_tol, t_tol,
           "is an affine map within " + ::testing::PrintToString(linear_tol) +
               " (linear part, max-abs) and " + ::testing::PrintToString(t_tol) +
               " (translation) of " + describe(expected)) {
  const AffineTransform& a = arg;
  const AffineTransform& e = expected;
  const double dl = max_abs_diff(a.linear, e.linear);
  const double dt = (a.translation - e.translation).norm();
  *result_listener << "\n    actual:   " << describe(a) << "\n    expected: " << describe(e)
                   << "\n    errors: linear part " << dl << ", translation " << dt;
  return dl <= linear_tol && dt <= t_tol;  // false for NaN
}

/// A survey-like scene: n model points around (1000, 2000, 100) in a 300 x 300 x 60 m block
/// (relief +-30 m), and their images under a random similarity (optionally with a reflection
/// `flip`: target = s R D p + t) into UTM-sized control coordinates (east 5e5, north 5.5e6).
struct SurveyScene {
  SimilarityTransform truth;  ///< s, R, t (R without the flip)
  Eigen::Matrix3Xd source;
  Eigen::Matrix3Xd clean_target;
};
inline SurveyScene make_survey_scene(std::mt19937_64& rng, Eigen::Index n, double scale,
                                     const Eigen::Matrix3d& flip = Eigen::Matrix3d::Identity()) {
  SurveyScene sc;
  sc.source = random_points(rng, n, 150.0, Eigen::Vector3d(1000, 2000, 100));
  sc.source.row(2) = (sc.source.row(2).array() - 100.0) * 0.2 + 100.0;
  sc.truth.scale = scale;
  sc.truth.rotation = random_rotation(rng);
  sc.truth.translation = Eigen::Vector3d(500000.0, 5500000.0, 300.0) -
                         scale * sc.truth.rotation * flip * Eigen::Vector3d(1000, 2000, 100);
  sc.clean_target =
      ((scale * sc.truth.rotation * flip) * sc.source).colwise() + sc.truth.translation;
  return sc;
}

/// A fixture with a fresh temporary directory for every test, removed afterwards, and small
/// file helpers.
class TempDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string templ = (std::filesystem::temp_directory_path() / "georient_test_XXXXXX").string();
    ASSERT_NE(mkdtemp(templ.data()), nullptr);
    dir_ = templ;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  /// `name` inside the test's directory.
  std::string path(const std::string& name) const {
    return (std::filesystem::path(dir_) / name).string();
  }
  /// The whole file, bytes as they are.
  static std::string slurp(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  /// Writes `contents` to `p`, bytes as they are.
  static void put(const std::string& p, const std::string& contents) {
    std::ofstream(p, std::ios::binary) << contents;
  }
  std::string dir_;
};

}  // namespace georient::testing

// Expects `statement` to throw georient::Error whose message contains `text`.
#define EXPECT_ERROR_WITH(statement, text)                            \
  do {                                                                \
    try {                                                             \
      statement;                                                      \
      ADD_FAILURE() << "no georient::Error thrown";                   \
    } catch (const ::georient::Error& e) {                            \
      EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr(text)); \
    }                                                                 \
  } while (0)
