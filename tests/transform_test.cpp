// Transform value types and rotation conversions: properties over hand-picked edge cases
// (identity, tiny angles, pi rotations, gimbal lock) and literal known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "georient/error.hpp"
#include "georient/transform.hpp"
#include "test_util.hpp"

namespace georient {
namespace {

using testing::AffineNear;
using testing::max_abs_diff;
using testing::random_rotation;
using testing::SimilarityNear;

constexpr double kDeg = M_PI / 180.0;

TEST(Transform, OmegaPhiKappaElementaryRotationsKnownAnswers) {
  // omega = 90 deg about x maps +y to +z (counter-clockwise seen from +x).
  const Eigen::Matrix3d rx = rotation_from_omega_phi_kappa({90 * kDeg, 0, 0});
  EXPECT_LE(max_abs_diff(rx * Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()), 1e-15);
  // phi = 90 deg about y maps +z to +x.
  const Eigen::Matrix3d ry = rotation_from_omega_phi_kappa({0, 90 * kDeg, 0});
  EXPECT_LE(max_abs_diff(ry * Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX()), 1e-15);
  // kappa = 90 deg about z maps +x to +y.
  const Eigen::Matrix3d rz = rotation_from_omega_phi_kappa({0, 0, 90 * kDeg});
  EXPECT_LE(max_abs_diff(rz * Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()), 1e-15);
  // Order: R = Rx(w) Ry(p) Rz(k), so kappa acts first on the vector.
  const Eigen::Matrix3d r = rotation_from_omega_phi_kappa({90 * kDeg, 0, 90 * kDeg});
  EXPECT_LE(max_abs_diff(r, rx * rz), 1e-15);
  // Literal matrix for (10, 20, 30) degrees, entries from the closed form
  // R02 = sin p, R12 = -sin w cos p, R22 = cos w cos p, R00 = cos p cos k, R01 = -cos p sin k.
  const Eigen::Matrix3d m = rotation_from_omega_phi_kappa({10 * kDeg, 20 * kDeg, 30 * kDeg});
  EXPECT_NEAR(m(0, 2), 0.3420201433256687, 1e-15);
  EXPECT_NEAR(m(1, 2), -0.1631759111665348, 1e-15);
  EXPECT_NEAR(m(2, 2), 0.9254165783983234, 1e-15);
  EXPECT_NEAR(m(0, 0), 0.8137976813493738, 1e-15);
  EXPECT_NEAR(m(0, 1), -0.4698463103929542, 1e-15);
}

TEST(Transform, OmegaPhiKappaRoundTripOverEdgeCases) {
  const double angles[] = {0.0,  1e-12,         -1e-9,       1e-6,        0.3,
                           -1.2, 89.999 * kDeg, M_PI - 1e-9, -M_PI + 1e-9};
  for (double w : angles) {
    for (double p : {0.0, 1e-10, 0.7, -0.7, 89.9 * kDeg, -89.9 * kDeg}) {
      for (double k : angles) {
        const OmegaPhiKappa in{w, p, k};
        const OmegaPhiKappa out = omega_phi_kappa_from_rotation(rotation_from_omega_phi_kappa(in));
        EXPECT_NEAR(out.omega, w, 1e-12) << w << " " << p << " " << k;
        EXPECT_NEAR(out.phi, p, 1e-12);
        EXPECT_NEAR(out.kappa, k, 1e-12);
      }
    }
  }
}

TEST(Transform, OmegaPhiKappaGimbalLockKeepsTheRotation) {
  for (double p : {M_PI / 2, -M_PI / 2}) {
    const Eigen::Matrix3d r = rotation_from_omega_phi_kappa({0.4, p, 0.25});
    const OmegaPhiKappa out = omega_phi_kappa_from_rotation(r);
    EXPECT_EQ(out.kappa, 0.0);
    EXPECT_LE(max_abs_diff(rotation_from_omega_phi_kappa(out), r), 1e-14);
  }
}

TEST(Transform, QuaternionCanonicalSignAndRoundTrip) {
  std::mt19937_64 rng(1);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Matrix3d r = random_rotation(rng);
    const Eigen::Quaterniond q = quaternion_from_rotation(r);
    EXPECT_GE(q.w(), 0.0);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    EXPECT_LE(max_abs_diff(q.toRotationMatrix(), r), 1e-15);
  }
  // A rotation by pi: w = 0, axis recovered up to sign.
  const Eigen::Matrix3d half_turn =
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d(0, 0.6, 0.8)).toRotationMatrix();
  const Eigen::Quaterniond q = quaternion_from_rotation(half_turn);
  EXPECT_NEAR(q.w(), 0.0, 1e-15);
  EXPECT_NEAR(std::abs(q.y()), 0.6, 1e-15);
}

TEST(Transform, RotationAngleTinyAnglesKeepPrecision) {
  const Eigen::Matrix3d a = Eigen::Matrix3d::Identity();
  for (double angle : {1e-14, 1e-10, 1e-5, 0.5, 3.0}) {
    const Eigen::Matrix3d b =
        Eigen::AngleAxisd(angle, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    EXPECT_NEAR(rotation_angle_between(a, b), angle, 1e-15 + 1e-12 * angle) << angle;
  }
}

TEST(Transform, SimilarityInverseAndComposition) {
  std::mt19937_64 rng(2);
  for (int i = 0; i < 50; ++i) {
    const SimilarityTransform a(1.3, random_rotation(rng), Eigen::Vector3d(5, -2, 7));
    const SimilarityTransform b(0.8, random_rotation(rng), Eigen::Vector3d(-1, 3, 0.5));
    const Eigen::Vector3d x(0.3, -4.0, 2.5);
    EXPECT_LE(max_abs_diff((a * b) * x, a * (b * x)), 1e-13);
    EXPECT_LE(max_abs_diff(a.inverse() * (a * x), x), 1e-13);
    EXPECT_LE(max_abs_diff((a * a.inverse()).matrix(), Eigen::Matrix4d::Identity()), 1e-14);
    EXPECT_LE(max_abs_diff(a.matrix() * b.matrix(), (a * b).matrix()), 1e-13);
    Eigen::Matrix3Xd pts = Eigen::Matrix3Xd::Random(3, 4);
    EXPECT_LE(max_abs_diff(a.apply(pts).col(2), a * Eigen::Vector3d(pts.col(2))), 1e-15);
  }
  SimilarityTransform zero;
  zero.scale = 0.0;
  EXPECT_THROW(zero.inverse(), Error);
}

TEST(Transform, RigidInverseCompositionAndConversion) {
  std::mt19937_64 rng(3);
  RigidTransform a{random_rotation(rng), Eigen::Vector3d(1, 2, 3)};
  RigidTransform b{random_rotation(rng), Eigen::Vector3d(-3, 0, 1)};
  const Eigen::Vector3d x(2, 1, -1);
  EXPECT_LE(max_abs_diff((a * b) * x, a * (b * x)), 1e-14);
  EXPECT_LE(max_abs_diff(a.inverse() * (a * x), x), 1e-14);
  const SimilarityTransform s = a;
  EXPECT_EQ(s.scale, 1.0);
  EXPECT_LE(max_abs_diff(s * x, a * x), 0.0);
}

TEST(Transform, AffineInverseAndSingular) {
  Eigen::Matrix3d a;
  a << 2, 0.1, 0, 0, 1.5, 0.2, 0.1, 0, 0.9;
  const AffineTransform t(a, Eigen::Vector3d(1, 1, 1));
  const Eigen::Vector3d x(1, -2, 3);
  EXPECT_LE(max_abs_diff(t.inverse() * (t * x), x), 1e-14);
  EXPECT_LE(max_abs_diff((t * t.inverse()).matrix(), Eigen::Matrix4d::Identity()), 1e-14);
  Eigen::Matrix3d singular = a;
  singular.row(2) = singular.row(0) + singular.row(1);
  EXPECT_THROW(AffineTransform(singular, Eigen::Vector3d::Zero()).inverse(), Error);
}

TEST(Transform, OrthogonalityChecks) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_TRUE(is_rotation(r));
  const Eigen::Matrix3d reflection = r * Eigen::Vector3d(1, 1, -1).asDiagonal();
  EXPECT_TRUE(is_orthogonal(reflection));
  EXPECT_FALSE(is_rotation(reflection));
  EXPECT_FALSE(is_orthogonal(1.001 * r));
  Eigen::Matrix3d nan = r;
  nan(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(is_orthogonal(nan));
}

// The transform matchers of test_util.hpp: each error is caught alone, a NaN anywhere fails, and
// the explanation prints both transforms and the errors.
TEST(Transform, MatchersCatchEachErrorAndNaN) {
  std::mt19937_64 rng(4);
  const SimilarityTransform truth(1.2, random_rotation(rng), Eigen::Vector3d(10, -20, 30));
  const auto near = SimilarityNear(truth, 1e-9, 1e-9, 1e-6);
  EXPECT_TRUE(::testing::Matches(near)(truth));
  SimilarityTransform t = truth;
  t.scale += 2e-9;
  EXPECT_FALSE(::testing::Matches(near)(t));
  t = truth;
  t.rotation =
      truth.rotation * Eigen::AngleAxisd(2e-9, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_FALSE(::testing::Matches(near)(t));
  t.rotation =
      truth.rotation * Eigen::AngleAxisd(5e-10, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_TRUE(::testing::Matches(near)(t));
  t = truth;
  t.rotation = truth.rotation * Eigen::Vector3d(1, 1, -1).asDiagonal();  // a reflection
  EXPECT_FALSE(::testing::Matches(near)(t));
  t = truth;
  t.translation.z() += 2e-6;
  EXPECT_FALSE(::testing::Matches(near)(t));
  for (int k = 0; k < 3; ++k) {
    t = truth;
    if (k == 0) t.scale = std::nan("");
    if (k == 1) t.rotation(1, 2) = std::nan("");
    if (k == 2) t.translation(0) = std::nan("");
    EXPECT_FALSE(::testing::Matches(near)(t)) << k;
  }
  ::testing::StringMatchResultListener listener;
  t = truth;
  t.translation.x() += 1.0;
  EXPECT_FALSE(::testing::ExplainMatchResult(near, t, &listener));
  EXPECT_NE(listener.str().find("actual:"), std::string::npos) << listener.str();
  EXPECT_NE(listener.str().find("expected:"), std::string::npos) << listener.str();
  EXPECT_NE(listener.str().find("translation 1"), std::string::npos) << listener.str();

  const AffineTransform a(truth);
  EXPECT_TRUE(::testing::Matches(AffineNear(a, 1e-12, 1e-9))(a));
  AffineTransform b = a;
  b.linear(2, 0) += 1e-11;
  EXPECT_FALSE(::testing::Matches(AffineNear(a, 1e-12, 1e-9))(b));
  b = a;
  b.translation(1) = std::nan("");
  EXPECT_FALSE(::testing::Matches(AffineNear(a, 1e-12, 1e-9))(b));
}

}  // namespace
}  // namespace georient
