// The same case list for every closed-form method: minimal, over-determined, noise-free,
// noisy, planar, collinear, coincident, too few, non-finite, det M < 0, large offsets,
// weights, and a cross-check against Eigen::umeyama.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cstdint>
#include <initializer_list>
#include <random>
#include <string>
#include <vector>

#include "georient/closed_form.hpp"
#include "georient/error.hpp"
#include "test_util.hpp"

namespace georient {
namespace {

using testing::add_noise;
using testing::AffineNear;
using testing::max_abs_diff;
using testing::random_points;
using testing::random_rotation;
using ::testing::ScopedTrace;
using testing::SimilarityNear;

bool is_affine(Method m) { return method_group(m) == Group::kGL3; }
// Methods that determine a rotation from planar data (rank M = 2).
bool handles_planar(Method m) {
  return m == Method::kArunSvd || m == Method::kHornMatrix || m == Method::kHornQuaternion ||
         m == Method::kWalkerDualQuaternion || m == Method::kExactSO3Svd;
}

struct Truth {
  double scale = 1.0;
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;
  Eigen::Matrix3Xd apply(const Eigen::Matrix3Xd& p) const {
    return ((scale * rotation) * p).colwise() + translation;
  }
  SimilarityTransform similarity() const { return {scale, rotation, translation}; }
};

Truth random_truth(std::mt19937_64& rng, double translation_range = 10.0) {
  std::uniform_real_distribution<double> u(-translation_range, translation_range);
  return {1.0, random_rotation(rng), Eigen::Vector3d(u(rng), u(rng), u(rng))};
}

// The linear part an estimate stands for (sR, or A for the affine method).
Eigen::Matrix3d linear_of(const Estimate& e) { return e.affine.linear; }

class ClosedFormMethods : public ::testing::TestWithParam<Method> {
 protected:
  static constexpr std::uint64_t kSeed = 20261212;
  Method method() const { return GetParam(); }
  std::mt19937_64 rng_{kSeed};
  // Every failure of a test names the method and the seed of its data.
  ScopedTrace trace_{
      __FILE__, __LINE__,
      std::string("method ") + method_name(GetParam()) + ", seed " + std::to_string(kSeed)};
};

TEST_P(ClosedFormMethods, MinimalSet) {
  // 3 points for the orthogonal methods (always coplanar), 4 non-coplanar for the affine ones.
  const Eigen::Index n = minimum_points(method());
  const Eigen::Matrix3Xd p = random_points(rng_, n, 1.0);
  const Truth truth = random_truth(rng_);
  const Estimate e = solve(method(), p, truth.apply(p));
  if (n == 3 && !handles_planar(method())) {
    EXPECT_EQ(e.status, Status::kPlanar) << e.reason;
    EXPECT_FALSE(e.reason.empty());
    return;
  }
  ASSERT_EQ(e.status, Status::kOk) << e.reason;
  EXPECT_THAT(e.affine, AffineNear(AffineTransform(truth.similarity()), 1e-12, 1e-9));
}

TEST_P(ClosedFormMethods, OverDeterminedNoiseFree) {
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix3Xd p = random_points(rng_, 50, 1.0);
    const Truth truth = random_truth(rng_);
    const Estimate e = solve(method(), p, truth.apply(p));
    ASSERT_EQ(e.status, Status::kOk) << e.reason << " trial " << trial;
    // Rotation within 1e-12, translation within 1e-9 of the extent (2).
    EXPECT_THAT(e.affine, AffineNear(AffineTransform(truth.similarity()), 1e-12, 2e-9))
        << "trial " << trial;
    if (!is_affine(method())) {
      EXPECT_TRUE(is_rotation(e.similarity.rotation, 1e-12));
      EXPECT_EQ(e.similarity.scale, 1.0);
    }
  }
}

TEST_P(ClosedFormMethods, NoisyErrorConsistentWithNoise) {
  // N points in a 100 m cube with sigma = 1 cm: the rotation error of a least-squares fit is about
  // sigma / (rms extent * sqrt(N)) and the translation error about sigma * sqrt(3 / N).
  const Eigen::Index n = 400;
  const double sigma = 0.01, half = 50.0;
  const double rms_extent = half / std::sqrt(3.0) * std::sqrt(2.0);  // perpendicular spread
  double sum_rot = 0.0, sum_trans = 0.0;
  const int trials = 30;
  for (int trial = 0; trial < trials; ++trial) {
    const Eigen::Matrix3Xd p = random_points(rng_, n, half);
    const Truth truth = random_truth(rng_, 1000.0);
    const Eigen::Matrix3Xd q = add_noise(rng_, truth.apply(p), sigma);
    const Estimate e = solve(method(), p, q);
    ASSERT_TRUE(e.ok()) << e.reason;
    if (is_affine(method())) {
      sum_rot += (linear_of(e) - truth.rotation).norm() / 3.0;
    } else {
      sum_rot += rotation_angle_between(e.similarity.rotation, truth.rotation);
    }
    // Translation at the centroid (the parameter the data determine; t itself trades off
    // against the rotation times the centroid).
    const Eigen::Vector3d c = p.rowwise().mean();
    sum_trans += (e.affine * c - truth.apply(c)).norm();
  }
  const double expected_rot = sigma / (rms_extent * std::sqrt(static_cast<double>(n)));
  const double expected_trans = sigma * std::sqrt(3.0 / static_cast<double>(n));
  const double mean_rot = sum_rot / trials, mean_trans = sum_trans / trials;
  EXPECT_GT(mean_rot, 0.2 * expected_rot);
  EXPECT_LT(mean_rot, 3.0 * expected_rot);
  EXPECT_GT(mean_trans, 0.2 * expected_trans);
  EXPECT_LT(mean_trans, 3.0 * expected_trans);
}

TEST_P(ClosedFormMethods, Planar) {
  Eigen::Matrix3Xd p = random_points(rng_, 30, 1.0);
  p.row(2).setZero();
  const Eigen::Matrix3d tilt = random_rotation(rng_);
  p = tilt * p;  // an arbitrary plane, exactly planar up to rounding
  const Truth truth = random_truth(rng_);
  const Estimate e = solve(method(), p, truth.apply(p));
  EXPECT_LT(e.diagnostics.source_extent(2), 1e-7 * e.diagnostics.source_extent(0));
  if (!handles_planar(method())) {
    EXPECT_EQ(e.status, Status::kPlanar) << e.reason;
    return;
  }
  ASSERT_EQ(e.status, Status::kOk) << e.reason;
  EXPECT_LE(max_abs_diff(e.similarity.rotation, truth.rotation), 1e-12);
  EXPECT_LE(max_abs_diff(e.similarity.translation, truth.translation), 1e-9);
}

TEST_P(ClosedFormMethods, Collinear) {
  const Eigen::Vector3d dir = Eigen::Vector3d(1.0, 2.0, -0.5).normalized();
  Eigen::Matrix3Xd p(3, 10);
  for (int i = 0; i < 10; ++i) p.col(i) = Eigen::Vector3d(3, 1, 2) + (0.7 * i - 2.0) * dir;
  const Truth truth = random_truth(rng_);
  const Estimate e = solve(method(), p, truth.apply(p));
  EXPECT_EQ(e.status, Status::kCollinear) << e.reason;
  EXPECT_FALSE(e.ok());
  EXPECT_NE(e.reason.find("collinear"), std::string::npos) << e.reason;
}

TEST_P(ClosedFormMethods, Coincident) {
  const Eigen::Matrix3Xd p = Eigen::Vector3d(6.4e6, 1.0, 2.0).replicate(1, 8);
  const Eigen::Matrix3Xd q = random_points(rng_, 8, 1.0);
  EXPECT_EQ(solve(method(), p, q).status, Status::kCoincident);
  EXPECT_EQ(solve(method(), q, p).status, Status::kCoincident);
}

TEST_P(ClosedFormMethods, TooFewPoints) {
  const Eigen::Index n = minimum_points(method()) - 1;
  const Eigen::Matrix3Xd p = random_points(rng_, n, 1.0);
  const Estimate e = solve(method(), p, p);
  EXPECT_EQ(e.status, Status::kTooFewPoints) << e.reason;
  // Zero weights do not count as points.
  const Eigen::Matrix3Xd p6 = random_points(rng_, 6, 1.0);
  Eigen::VectorXd w = Eigen::VectorXd::Zero(6);
  w.head(n).setOnes();
  EXPECT_EQ(solve(method(), p6, p6, w).status, Status::kTooFewPoints);
}

TEST_P(ClosedFormMethods, NonFiniteInput) {
  Eigen::Matrix3Xd p = random_points(rng_, 10, 1.0);
  Eigen::Matrix3Xd q = p;
  q(1, 7) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solve(method(), p, q).status, Status::kNonFiniteInput);
  p(0, 0) = HUGE_VAL;
  EXPECT_EQ(solve(method(), p, p).status, Status::kNonFiniteInput);
  Eigen::VectorXd w = Eigen::VectorXd::Ones(10);
  w(3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solve(method(), q.leftCols(5), q.leftCols(5), w.head(5)).status,
            Status::kNonFiniteInput);
}

TEST_P(ClosedFormMethods, MirroredDataNegativeDetM) {
  // Target = a mirror image of the source: det M < 0.
  const Eigen::Matrix3Xd p = random_points(rng_, 40, 1.0);
  const Truth truth = random_truth(rng_);
  const Eigen::Matrix3d mirror = truth.rotation * Eigen::Vector3d(1.0, 1.0, -1.0).asDiagonal();
  const Eigen::Matrix3Xd q = (mirror * p).colwise() + truth.translation;
  const Estimate e = solve(method(), p, q);
  const PointMoments m = compute_moments(p, q);
  ASSERT_LT(m.cross_covariance.determinant(), 0.0);
  EXPECT_EQ(e.diagnostics.cross_det_sign, -1);
  switch (method_group(method())) {
    case Group::kGL3:  // the affine map reproduces the mirror exactly
      ASSERT_EQ(e.status, Status::kOk) << e.reason;
      EXPECT_LE(max_abs_diff(e.affine.linear, mirror), 1e-12);
      break;
    case Group::kO3:  // the O(3) optimum is the reflection itself
      ASSERT_EQ(e.status, Status::kReflection) << e.reason;
      EXPECT_NEAR(e.similarity.rotation.determinant(), -1.0, 1e-12);
      EXPECT_LE(max_abs_diff(e.similarity.rotation, mirror), 1e-12);
      break;
    case Group::kSO3: {  // a proper rotation maximising <R, M> among rotations
      if (method() == Method::kAffineProjectedSO3) {
        // R_a is the mirror itself, all singular values 1: its nearest rotation is not unique.
        EXPECT_EQ(e.status, Status::kAmbiguous) << e.reason;
        return;
      }
      ASSERT_EQ(e.status, Status::kReflectionCorrected) << e.reason;
      const Eigen::Matrix3d& r = e.similarity.rotation;
      EXPECT_TRUE(is_rotation(r, 1e-12));
      const double best = (r.array() * m.cross_covariance.array()).sum();
      std::mt19937_64 rng(7);
      for (int i = 0; i < 2000; ++i) {
        const Eigen::Matrix3d other = random_rotation(rng);
        ASSERT_LE((other.array() * m.cross_covariance.array()).sum(), best + 1e-12);
      }
      for (int i = 0; i < 200; ++i) {  // and locally: small perturbations do not improve it
        const Eigen::Vector3d axis = Eigen::Vector3d::Random().normalized();
        const Eigen::Matrix3d other = Eigen::AngleAxisd(1e-4, axis).toRotationMatrix() * r;
        ASSERT_LE((other.array() * m.cross_covariance.array()).sum(), best + 1e-12);
      }
      const Estimate reference = solve(Method::kArunSvd, p, q);  // the exact methods agree
      EXPECT_LE(max_abs_diff(r, reference.similarity.rotation), 1e-9);
      break;
    }
  }
}

TEST_P(ClosedFormMethods, LargeCoordinatesLoseNothing) {
  // The same configuration centred and at ECEF magnitude (6.4e6 m): a 200 m block.
  const Eigen::Matrix3Xd local = random_points(rng_, 30, 100.0);
  const Eigen::Vector3d offset(4.2e6, 0.9e6, 4.7e6);
  const Truth truth = random_truth(rng_, 1000.0);
  const Eigen::Matrix3Xd p = local.colwise() + offset;
  const Eigen::Matrix3Xd q = truth.apply(p);
  const Estimate e = solve(method(), p, q);
  ASSERT_EQ(e.status, Status::kOk) << e.reason;
  // The input itself is rounded to ulp(6.4e6) = 9.3e-10 m, i.e. 5e-12 rad over 200 m.
  EXPECT_LE(max_abs_diff(linear_of(e), truth.rotation), 1e-10);
  const Eigen::Matrix3Xd mapped = e.affine.apply(p);
  EXPECT_LE(max_abs_diff(mapped, q), 1e-8);  // 10 nm: nothing near a millimetre is lost
}

TEST_P(ClosedFormMethods, ZeroWeightRemovesPointExactly) {
  const Eigen::Matrix3Xd p = random_points(rng_, 20, 1.0);
  const Truth truth = random_truth(rng_);
  Eigen::Matrix3Xd q = add_noise(rng_, truth.apply(p), 0.01);
  q.col(5) += Eigen::Vector3d(3.0, -2.0, 1.0);  // a blunder, weighted out
  Eigen::VectorXd w = Eigen::VectorXd::Ones(20);
  w(5) = 0.0;
  Eigen::Matrix3Xd p19(3, 19), q19(3, 19);
  p19 << p.leftCols(5), p.rightCols(14);
  q19 << q.leftCols(5), q.rightCols(14);
  const Estimate weighted = solve(method(), p, q, w);
  const Estimate removed = solve(method(), p19, q19);
  ASSERT_TRUE(weighted.ok() && removed.ok()) << weighted.reason << removed.reason;
  EXPECT_THAT(weighted.affine, AffineNear(removed.affine, 1e-12, 1e-11));
  EXPECT_EQ(weighted.diagnostics.num_points, 19);
}

TEST_P(ClosedFormMethods, IntegerWeightsEqualRepeatedPoints) {
  const Eigen::Matrix3Xd p = random_points(rng_, 12, 1.0);
  const Truth truth = random_truth(rng_);
  const Eigen::Matrix3Xd q = add_noise(rng_, truth.apply(p), 0.02);
  Eigen::VectorXd w = Eigen::VectorXd::Ones(12);
  w(2) = 3.0;
  w(9) = 2.0;
  Eigen::Matrix3Xd pr(3, 15), qr(3, 15);
  pr << p, p.col(2), p.col(2), p.col(9);
  qr << q, q.col(2), q.col(2), q.col(9);
  const Estimate weighted = solve(method(), p, q, w);
  const Estimate repeated = solve(method(), pr, qr);
  ASSERT_TRUE(weighted.ok() && repeated.ok());
  EXPECT_THAT(weighted.affine, AffineNear(repeated.affine, 1e-12, 1e-11));
}

TEST_P(ClosedFormMethods, NegativeWeightIsACallerError) {
  const Eigen::Matrix3Xd p = random_points(rng_, 5, 1.0);
  Eigen::VectorXd w = Eigen::VectorXd::Ones(5);
  w(2) = -1.0;
  EXPECT_THROW(solve(method(), p, p, w), Error);
  EXPECT_THROW(solve(method(), p, p.leftCols(4)), Error);
}

TEST_P(ClosedFormMethods, StatusOnlySolveChangesNothingButTheDiagnostics) {
  // SolveOptions::diagnostics = false must reach the full solve's status and reason and the very
  // same transform, on clear and on degenerate or borderline data alike; only the numbers of
  // Diagnostics may be left out (NaN), and then only where the cheap certificate applied.
  struct Case {
    const char* name;
    Eigen::Vector3d axes;  // the source is random_points scaled by these
    double noise = 0.0;
    bool mirror = false;
    ScaleMode scale = ScaleMode::kFixed;
  };
  const double tol = SolveOptions().degeneracy_tolerance;
  const std::vector<Case> cases = {
      {"cube", {1, 1, 1}},
      {"noisy", {1, 1, 1}, 0.05},
      {"flat 1e-2", {1, 1, 1e-2}},
      {"flat 1e-4 noisy", {1, 1, 1e-4}, 1e-3},
      {"thin 1e-3", {1, 1e-3, 1e-3}},
      {"planar", {1, 1, 0}},
      {"planar within tolerance", {1, 1, 0.5 * tol}},
      {"flat just above tolerance", {1, 1, 3 * tol}},
      {"collinear", {1, 0, 0}},
      {"nearly collinear at the tolerance", {1, 1.5 * tol, 1.5 * tol}},
      {"coincident", {0, 0, 0}},
      {"mirrored", {1, 0.5, 0.3}, 0.0, true},
      {"umeyama scale", {1, 0.7, 0.4}, 0.01, false, ScaleMode::kUmeyama},
      {"symmetric scale", {1, 0.7, 0.4}, 0.01, false, ScaleMode::kHornSymmetric},
  };
  int certified = 0;
  for (const Case& c : cases) {
    if (method() == Method::kAffine && c.scale != ScaleMode::kFixed) continue;  // no such mode
    for (Eigen::Index n : {4, 7, 60}) {
      const Eigen::Matrix3Xd p = c.axes.asDiagonal() * random_points(rng_, n, 1.0) +
                                 Eigen::Vector3d(5e5, 5.2e6, 300.0).replicate(1, n);
      const Truth truth = random_truth(rng_);
      Eigen::Matrix3d linear = (c.scale == ScaleMode::kFixed ? 1.0 : 2.5) * truth.rotation;
      if (c.mirror) linear = linear * Eigen::Vector3d(1.0, 1.0, -1.0).asDiagonal();
      const Eigen::Matrix3Xd q =
          add_noise(rng_, (linear * p).colwise() + truth.translation, c.noise);
      Eigen::VectorXd w = Eigen::VectorXd::Ones(n);
      w(n / 2) = n > 4 ? 0.0 : 1.0;  // a weighted-out point where there are enough
      SolveOptions full;
      full.scale = c.scale;
      SolveOptions quick = full;
      quick.diagnostics = false;
      const Estimate a = solve(method(), p, q, w, full);
      const Estimate b = solve(method(), p, q, w, quick);
      const std::string where = std::string(c.name) + ", n = " + std::to_string(n);
      ASSERT_EQ(a.status, b.status) << where << ": " << a.reason << " / " << b.reason;
      EXPECT_EQ(a.reason, b.reason) << where;
      EXPECT_EQ(a.summary, b.summary) << where;
      EXPECT_EQ(a.ok(), a.reason.empty()) << where;  // the result idiom: reason iff not ok
      EXPECT_EQ(a.ok(), !a.summary.empty()) << where;
      EXPECT_EQ(a.affine.linear, b.affine.linear) << where;
      EXPECT_EQ(a.affine.translation, b.affine.translation) << where;
      EXPECT_EQ(a.similarity.scale, b.similarity.scale) << where;
      EXPECT_EQ(a.diagnostics.num_points, b.diagnostics.num_points) << where;
      if (std::isnan(b.diagnostics.source_extent(0))) {
        ++certified;  // the cheap path: it answers only clearly determined cases with kOk
        EXPECT_EQ(b.status, Status::kOk) << where;
        // det M > 0 is part of the certificate; the affine method does not look at M.
        EXPECT_EQ(b.diagnostics.cross_det_sign, method() == Method::kAffine ? 0 : 1) << where;
        if (method() != Method::kAffine) {
          EXPECT_EQ(a.diagnostics.cross_det_sign, 1) << where;
        }
      } else {  // the full path: every number as in the full solve
        EXPECT_EQ(a.diagnostics.source_extent, b.diagnostics.source_extent) << where;
        EXPECT_EQ(a.diagnostics.cross_singular_values, b.diagnostics.cross_singular_values)
            << where;
      }
    }
  }
  // The certificate does apply to the clear cases (cube, noisy, flat 1e-2, scale modes, ...).
  EXPECT_GE(certified, 10);
}

INSTANTIATE_TEST_SUITE_P(AllMethods, ClosedFormMethods, ::testing::ValuesIn(all_methods()),
                         [](const auto& param_info) {
                           return std::string(method_name(param_info.param));
                         });

// ---- method-specific properties ------------------------------------------------------------

TEST(ClosedForm, AffineProjectionOfAStretchedMirror) {
  // A mirror with unequal stretches: the SO(3) projection of R_a is unique and is the rotation
  // nearest to R_a (maximises <R, R_a>), which differs from the rigid optimum of <R, M>.
  std::mt19937_64 rng(21);
  const Eigen::Matrix3Xd p = random_points(rng, 40, 1.0);
  const Eigen::Matrix3d rot = random_rotation(rng);
  const Eigen::Matrix3d a = rot * Eigen::Vector3d(1.3, 1.0, -0.7).asDiagonal();
  const Eigen::Matrix3Xd q = a * p;
  const Estimate e = solve(Method::kAffineProjectedSO3, p, q);
  ASSERT_EQ(e.status, Status::kReflectionCorrected) << e.reason;
  EXPECT_TRUE(is_rotation(e.similarity.rotation, 1e-12));
  const double best = (e.similarity.rotation.array() * a.array()).sum();
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Matrix3d other = random_rotation(rng);
    ASSERT_LE((other.array() * a.array()).sum(), best + 1e-12);
  }
  const Estimate o3 = solve(Method::kAffineProjectedO3, p, q);
  const Estimate o3_svd = solve(Method::kAffineProjectedO3Svd, p, q);
  ASSERT_EQ(o3.status, Status::kReflection);
  EXPECT_LE(max_abs_diff(o3.similarity.rotation, rot * Eigen::Vector3d(1, 1, -1).asDiagonal()),
            1e-12);
  EXPECT_LE(max_abs_diff(o3.similarity.rotation, o3_svd.similarity.rotation),
            1e-12);  // §6.2 = §6.3
}

TEST(ClosedForm, LeastSquaresMethodsAgreeOnNoisyData) {
  // Every exact SO(3) method solves the same problem, so on noisy data they agree to rounding.
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix3Xd p = random_points(rng, 25, 1.0);
    const Truth truth = random_truth(rng);
    const Eigen::Matrix3Xd q = add_noise(rng, truth.apply(p), 0.05);
    const PointMoments m = compute_moments(p, q);
    const Estimate ref = solve(Method::kArunSvd, m);
    for (Method method : {Method::kHornMatrix, Method::kHornQuaternion,
                          Method::kWalkerDualQuaternion, Method::kExactSO3, Method::kExactSO3Svd,
                          Method::kExactO3, Method::kExactO3Svd, Method::kArunSvdO3}) {
      const Estimate e = solve(method, m);
      SCOPED_TRACE(std::string(method_name(method)) + ", trial " + std::to_string(trial));
      ASSERT_EQ(e.status, Status::kOk) << e.reason;
      EXPECT_THAT(e.similarity, SimilarityNear(ref.similarity, 0.0, 1e-12, 1e-11));
    }
  }
}

TEST(ClosedForm, MatchesEigenUmeyama) {
  std::mt19937_64 rng(3);
  for (bool with_scale : {false, true}) {
    const Eigen::Matrix3Xd p = random_points(rng, 60, 5.0);
    Truth truth = random_truth(rng);
    truth.scale = 1.7;
    const Eigen::Matrix3Xd q = add_noise(rng, truth.apply(p), 0.1);
    SolveOptions options;
    options.scale = with_scale ? ScaleMode::kUmeyama : ScaleMode::kFixed;
    const Estimate e = solve(Method::kArunSvd, p, q, options);
    const Eigen::Matrix4d eigen = Eigen::umeyama(p, q, with_scale);
    EXPECT_LE(max_abs_diff(e.similarity.matrix(), eigen), 1e-11) << "with_scale " << with_scale;
  }
}

TEST(ClosedForm, ScaleModes) {
  std::mt19937_64 rng(5);
  const Eigen::Matrix3Xd p = random_points(rng, 30, 2.0);
  Truth truth = random_truth(rng);
  truth.scale = 1.0 + 25e-6;  // 25 ppm, a typical Helmert scale
  // Noise-free: both estimators recover the scale.
  for (ScaleMode mode : {ScaleMode::kUmeyama, ScaleMode::kHornSymmetric}) {
    SolveOptions options;
    options.scale = mode;
    for (Method method : all_methods()) {
      if (method == Method::kAffine) continue;
      SCOPED_TRACE(std::string(method_name(method)) + ", scale " + scale_mode_name(mode));
      const Estimate e = solve(method, p, truth.apply(p), options);
      ASSERT_TRUE(e.ok()) << e.reason;
      EXPECT_THAT(e.similarity, SimilarityNear(truth.similarity(), 1e-13, 1e-12, 1e-9));
    }
  }
  // Noisy: Horn's scale is symmetric (swap gives exactly 1/s); Umeyama's is not, and the product
  // of the two directions is <R, M>^2 / (tr Sp tr Sq) <= 1 (Cauchy-Schwarz).
  const Eigen::Matrix3Xd q = add_noise(rng, truth.apply(p), 0.2);
  SolveOptions horn, umeyama;
  horn.scale = ScaleMode::kHornSymmetric;
  umeyama.scale = ScaleMode::kUmeyama;
  const double h_ab = solve(Method::kHornQuaternion, p, q, horn).similarity.scale;
  const double h_ba = solve(Method::kHornQuaternion, q, p, horn).similarity.scale;
  EXPECT_NEAR(h_ab * h_ba, 1.0, 1e-14);
  const double u_ab = solve(Method::kArunSvd, p, q, umeyama).similarity.scale;
  const double u_ba = solve(Method::kArunSvd, q, p, umeyama).similarity.scale;
  EXPECT_LT(u_ab * u_ba, 1.0 - 1e-6);
  EXPECT_THROW(solve(Method::kAffine, p, q, umeyama), Error);
}

TEST(ClosedForm, DualQuaternionWithNormals) {
  std::mt19937_64 rng(9);
  const Eigen::Matrix3Xd p = random_points(rng, 10, 1.0);
  const Truth truth = random_truth(rng);
  NormalPairs normals;
  normals.source = Eigen::Matrix3Xd::Random(3, 6).colwise().normalized();
  normals.target = truth.rotation * normals.source;
  // Noise-free points and normals: the truth.
  const Estimate exact = solve_walker_dual_quaternion(compute_moments(p, truth.apply(p)), normals);
  ASSERT_EQ(exact.status, Status::kOk);
  EXPECT_LE(max_abs_diff(exact.similarity.rotation, truth.rotation), 1e-12);
  EXPECT_LE(max_abs_diff(exact.similarity.translation, truth.translation), 1e-11);
  // Noisy points, exact normals weighted heavily: the rotation follows the normals.
  const Eigen::Matrix3Xd q = add_noise(rng, truth.apply(p), 0.05);
  normals.weights = Eigen::VectorXd::Constant(6, 1e6);
  const Estimate with = solve_walker_dual_quaternion(compute_moments(p, q), normals);
  const Estimate without = solve(Method::kWalkerDualQuaternion, p, q);
  const double err_with = rotation_angle_between(with.similarity.rotation, truth.rotation);
  const double err_without = rotation_angle_between(without.similarity.rotation, truth.rotation);
  EXPECT_LT(err_with, 1e-6);
  EXPECT_GT(err_without, 1e-4);
  // Without normals the dual quaternion optimum is Horn's.
  const Estimate horn = solve(Method::kHornQuaternion, p, q);
  EXPECT_LE(max_abs_diff(without.similarity.rotation, horn.similarity.rotation), 1e-12);
  EXPECT_LE(max_abs_diff(without.similarity.translation, horn.similarity.translation), 1e-11);
  // Walker's matrix is alpha I - 2 P (Horn's P), so its eigen-gap, relative, is Horn's.
  EXPECT_NEAR(without.diagnostics.eigen_gap, horn.diagnostics.eigen_gap,
              1e-12 * horn.diagnostics.eigen_gap);
  EXPECT_GT(with.diagnostics.eigen_gap, 0.0);
}

// Noise-free points, 200 in the unit cube with the axes in `thin_axes` divided by each aspect
// ratio, randomly rotated: every method, with and without diagnostics, either refuses (a
// status) or recovers the rotation to `tolerance`. Never a silent wrong answer.
void expect_accurate_or_refused(std::mt19937_64& rng, const std::vector<int>& thin_axes,
                                std::initializer_list<double> aspects, double tolerance) {
  for (double aspect : aspects) {
    for (int trial = 0; trial < 5; ++trial) {
      Eigen::Matrix3Xd p = random_points(rng, 200, 1.0);
      for (int axis : thin_axes) p.row(axis) /= aspect;
      p = random_rotation(rng) * p;
      const Truth truth = random_truth(rng);
      const PointMoments m = compute_moments(p, truth.apply(p));
      for (Method method : all_methods()) {
        for (bool diagnostics : {true, false}) {
          SolveOptions options;
          options.diagnostics = diagnostics;
          const Estimate e = solve(method, m, options);
          if (!e.ok()) continue;
          EXPECT_LE(max_abs_diff(linear_of(e), truth.rotation), tolerance)
              << method_name(method) << " aspect " << aspect << " trial " << trial << ": "
              << status_name(e.status) << ", " << e.reason;
        }
      }
    }
  }
}

TEST(ClosedForm, ThinLinesAreAnsweredAccuratelyOrRefused) {
  // The [L] §3.2 line degeneracy: a thin cylinder of aspect ratio 1e1 ... 1e6.
  std::mt19937_64 rng(23);
  expect_accurate_or_refused(rng, {1, 2}, {1e1, 1e2, 3e2, 1e3, 3e3, 1e4, 1e5, 1e6}, 1e-8);
}

TEST(ClosedForm, ThinPlanesAreAnsweredAccuratelyOrRefused) {
  // The [L] §3.2 plane degeneracy: a slab of aspect ratio 1e1 ... 1e7, to about 1e-9 (the bound
  // the refusals are set at; the eig(M^t M) methods resolve M r3 only to eps sigma1 / sigma3,
  // see check_data()).
  std::mt19937_64 rng(29);
  expect_accurate_or_refused(rng, {2}, {1e1, 1e2, 1e3, 3e3, 1e4, 3e4, 1e5, 1e7}, 2e-9);
}

TEST(ClosedForm, HornMatrixPlanarNormalTurnedNinetyDegrees) {
  // The printed correction of [L] §2.2 divides by sqrt|tr X| = |n . u3|, zero when the rotation
  // turns the plane's normal by 90 degrees. Our form must still give the rotation.
  std::mt19937_64 rng(13);
  Eigen::Matrix3Xd p = random_points(rng, 20, 1.0);
  p.row(2).setZero();  // plane z = 0, normal u3 = e_z
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3Xd q = r * p;
  const Estimate e = solve(Method::kHornMatrix, p, q);
  ASSERT_EQ(e.status, Status::kOk) << e.reason;
  EXPECT_LE(max_abs_diff(e.similarity.rotation, r), 1e-12);
}

TEST(ClosedForm, UnrelatedPointSetsAreAmbiguousNotGuessed) {
  // Target points that do not vary with the source in two directions: M has rank 1.
  Eigen::Matrix3Xd p(3, 6), q(3, 6);
  p << 1, -1, 0, 0, 0, 0,  //
      0, 0, 1, -1, 0, 0,   //
      0, 0, 0, 0, 1, -1;
  q << 1, -1, 0, 0, 0, 0,  //
      0, 0, 1, 1, 0, 0,    //
      0, 0, 0, 0, 1, 1;
  const Estimate e = solve(Method::kArunSvd, p, q);
  EXPECT_FALSE(e.ok());
  EXPECT_EQ(e.status, Status::kAmbiguous) << e.reason;
}

TEST(ClosedForm, DiagnosticsDescribeTheConfiguration) {
  std::mt19937_64 rng(17);
  Eigen::Matrix3Xd p = random_points(rng, 200, 1.0);
  p.row(0) *= 100.0;
  p.row(1) *= 10.0;  // extents ~ 100 : 10 : 1 (x uniform in ±100: RMS 57.7)
  const Truth truth = random_truth(rng);
  const Estimate e = solve(Method::kHornQuaternion, p, truth.apply(p));
  const Diagnostics& d = e.diagnostics;
  EXPECT_EQ(d.num_points, 200);
  EXPECT_DOUBLE_EQ(d.weight_sum, 200.0);
  EXPECT_NEAR(d.source_extent(0), 100.0 / std::sqrt(3.0), 6.0);
  EXPECT_NEAR(d.source_extent(1), 10.0 / std::sqrt(3.0), 0.6);
  EXPECT_NEAR(d.source_extent(2), 1.0 / std::sqrt(3.0), 0.06);
  EXPECT_NEAR(d.source_condition, d.source_extent(0) / d.source_extent(2), 1e-9);
  // Noise-free rigid motion: M / W has the source's variances as singular values.
  EXPECT_NEAR(d.cross_singular_values(0), d.source_extent(0) * d.source_extent(0), 1e-9);
  EXPECT_EQ(d.cross_det_sign, 1);
  // For Horn's quaternion the eigen-gap equals the uniqueness gap (see closed_form.hpp).
  EXPECT_NEAR(d.eigen_gap, d.uniqueness_gap, 1e-12);
  EXPECT_NEAR(
      d.uniqueness_gap,
      (d.cross_singular_values(1) + d.cross_singular_values(2)) / d.cross_singular_values(0),
      1e-12);
}

TEST(ClosedForm, HornQuarticPathMatchesTheNearestRotation) {
  // kHornQuaternion's fast path (Newton on the characteristic quartic, eigenvector from the
  // adjugate) against the SVD solution of the same M, on clear and thin configurations; it must
  // answer well-spread sets and hand over (nullopt) where the top eigenvalue is not simple.
  std::mt19937_64 rng(99);
  for (double thin : {1.0, 0.3, 1e-2, 1e-3}) {
    for (int trial = 0; trial < 200; ++trial) {
      const Eigen::Matrix3Xd p =
          Eigen::Vector3d(1.0, thin, thin).asDiagonal() * random_points(rng, 4 + trial % 20, 1.0);
      const Truth truth = random_truth(rng);
      const Eigen::Matrix3Xd q = add_noise(rng, truth.apply(p), trial % 2 == 0 ? 0.0 : 1e-3 * thin);
      const PointMoments m = compute_moments(p, q);
      const double upper = std::sqrt(m.source_scatter.trace() * m.target_scatter.trace());
      const auto v = detail::horn_quaternion_by_quartic(m.cross_covariance, upper);
      // Thin sets may hand over (the residual test is strict); well-spread ones must not.
      if (thin < 0.3 && !v) continue;
      ASSERT_TRUE(v.has_value()) << "thin " << thin << " trial " << trial;
      EXPECT_NEAR(v->norm(), 1.0, 1e-15);
      const Eigen::Matrix3d r =
          Eigen::Quaterniond((*v)(0), (*v)(1), (*v)(2), (*v)(3)).toRotationMatrix();
      const Eigen::Matrix3d reference = solve(Method::kArunSvd, p, q).similarity.rotation;
      // Both are accurate to about eps sigma1 / sigma2 of M (the eigen-gap over the scale).
      EXPECT_LE(rotation_angle_between(r, reference), 2e-14 / thin) << thin << " " << trial;
    }
  }
  // Not simple: M = 0 (no data), rank 1 (a line: lambda1 = lambda2), and a mirror with equal
  // singular values (-I: a triple top eigenvalue).
  const Eigen::Matrix3d line = Eigen::Vector3d(1, 2, 3) * Eigen::Vector3d(0.5, -1, 2).transpose();
  EXPECT_FALSE(detail::horn_quaternion_by_quartic(Eigen::Matrix3d::Zero(), 1.0).has_value());
  EXPECT_FALSE(detail::horn_quaternion_by_quartic(line, line.norm()).has_value());
  EXPECT_FALSE(detail::horn_quaternion_by_quartic(-Eigen::Matrix3d::Identity(), 3.0).has_value());
}

TEST(ClosedForm, HornQuarticPathIsExactlyScaleInvariant) {
  // The quartic path scales P by a power of two (exact) before its cofactors (cubic in P) and
  // squared residual test (of degree eight), so M in any units gives the same answer bit for bit,
  // including the hand-overs of thin sets. (Unscaled, M ~ 1e30 makes both sides of the residual
  // test overflow to inf, and inf <= inf would accept any vector; M ~ 1e-30 underflows to 0 <= 0.)
  std::mt19937_64 rng(5);
  int handed_over = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const double thin = trial % 2 == 0 ? 1.0 : 1e-3;
    const Eigen::Matrix3Xd p =
        Eigen::Vector3d(1.0, thin, thin).asDiagonal() * random_points(rng, 4 + trial % 7, 1.0);
    const Eigen::Matrix3Xd q = add_noise(rng, random_truth(rng).apply(p), 1e-3 * thin);
    const PointMoments m = compute_moments(p, q);
    const double upper = std::sqrt(m.source_scatter.trace() * m.target_scatter.trace());
    const auto v = detail::horn_quaternion_by_quartic(m.cross_covariance, upper);
    if (thin == 1.0) {
      ASSERT_TRUE(v.has_value()) << trial;
    }
    handed_over += v.has_value() ? 0 : 1;
    for (int e : {-100, -60, 60, 100}) {
      const double f = std::ldexp(1.0, e);  // M from ~1e-30 to ~1e30
      const auto scaled = detail::horn_quaternion_by_quartic(f * m.cross_covariance, f * upper);
      ASSERT_EQ(scaled.has_value(), v.has_value()) << trial << " 2^" << e;
      if (v) {
        EXPECT_EQ(*scaled, *v) << trial << " 2^" << e;
      }
    }
  }
  EXPECT_GT(handed_over, 0);  // the thin sets did exercise the refusal
}

// The hard cases of a 3x3 SVD: random, repeated and near-zero singular values, reflections,
// rank 1 and 2, and magnitudes from 1e-150 to 1e150 (huge coordinates after centring).
std::vector<Eigen::Matrix3d> hard_matrices() {
  std::mt19937_64 rng(2020);
  std::normal_distribution<double> g;
  const auto random_matrix = [&] {
    Eigen::Matrix3d a;
    for (int i = 0; i < 9; ++i) a(i) = g(rng);
    return a;
  };
  std::vector<Eigen::Matrix3d> out = {Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Identity(),
                                      -Eigen::Matrix3d::Identity()};
  const std::vector<Eigen::Vector3d> spectra = {
      {3, 2, 1}, {1, 1, 1},    {2, 1, 1},    {2, 2, 1},       {1, 1e-8, 1e-16},  {1, 1, 0},
      {1, 0, 0}, {1, 1e-7, 0}, {1, 1, 1e-9}, {1, 1e-3, 1e-3}, {1, 1 + 1e-12, 1}, {5, 0, 0}};
  for (const Eigen::Vector3d& s : spectra) {
    for (int k = 0; k < 6; ++k) {
      Eigen::Matrix3d u = random_rotation(rng), v = random_rotation(rng);
      if (k % 2 == 1) u.col(2) = -u.col(2);  // a reflection: det < 0
      out.push_back(u * s.asDiagonal() * v.transpose());
    }
  }
  for (int k = 0; k < 200; ++k) out.push_back(random_matrix());
  for (int k = 0; k < 20; ++k) {  // rank 1 and rank 2 from outer products
    const Eigen::Vector3d a = random_matrix().col(0), b = random_matrix().col(1);
    out.push_back(a * b.transpose());
    out.push_back(a * b.transpose() + random_matrix().col(2) * a.transpose());
  }
  const std::size_t n = out.size();
  for (double f : {1e-150, 1e-12, 1e12, 1e150}) {
    for (std::size_t i = 0; i < n; i += 7) out.push_back(f * out[i]);
  }
  return out;
}

TEST(ClosedFormSmallEigen, SvdMatchesJacobiSvdToRounding) {
  constexpr double kTol = 16.0 * 2.220446049250313e-16;
  for (const Eigen::Matrix3d& m : hard_matrices()) {
    Eigen::Matrix3d u, v;
    Eigen::Vector3d s;
    detail::svd3(m, u, s, v);
    const Eigen::JacobiSVD<Eigen::Matrix3d> ref(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const double norm = m.norm();
    SCOPED_TRACE(::testing::Message() << "M =\n" << m << "\ns = " << s.transpose());
    EXPECT_LE((u * s.asDiagonal() * v.transpose() - m).norm(), kTol * norm);
    EXPECT_LE((u.transpose() * u - Eigen::Matrix3d::Identity()).norm(), kTol);
    EXPECT_LE((v.transpose() * v - Eigen::Matrix3d::Identity()).norm(), kTol);
    EXPECT_GE(s(0), s(1));
    EXPECT_GE(s(1), s(2));
    EXPECT_GE(s(2), 0.0);
    EXPECT_LE((s - ref.singularValues()).cwiseAbs().maxCoeff(), kTol * norm);
    // The sign of det M where it is resolved.
    if (ref.singularValues()(2) > 1e-10 * ref.singularValues()(0)) {
      // (det of M scaled to entries ~1: det M itself underflows at 1e-150.)
      EXPECT_EQ(u.determinant() * v.determinant() > 0.0,
                (m / m.cwiseAbs().maxCoeff()).determinant() > 0.0);
    }
    // The nearest rotation (Umeyama's correction), where it is unique: as JacobiSVD's, to the
    // rounding of its condition eps sigma1 / (sigma2 + sgn(det M) sigma3).
    const Eigen::Vector3d& rs = ref.singularValues();
    const double sign = ref.matrixU().determinant() * ref.matrixV().determinant();
    const double gap = rs(1) + (sign < 0.0 ? -rs(2) : rs(2));
    if (gap > 1e-6 * rs(0)) {
      Eigen::Vector3d d(1, 1, u.determinant() * v.determinant() < 0.0 ? -1.0 : 1.0);
      const Eigen::Matrix3d r = u * d.asDiagonal() * v.transpose();
      Eigen::Vector3d dr(1, 1, sign < 0.0 ? -1.0 : 1.0);
      const Eigen::Matrix3d rr = ref.matrixU() * dr.asDiagonal() * ref.matrixV().transpose();
      EXPECT_LE((r - rr).norm(), kTol * rs(0) / gap);
      EXPECT_NEAR(r.determinant(), 1.0, kTol);
    }
  }
}

TEST(ClosedFormSmallEigen, SymmetricEigenMatchesEigenToRounding) {
  constexpr double kTol = 16.0 * 2.220446049250313e-16;
  for (const Eigen::Matrix3d& m : hard_matrices()) {
    // Symmetric test matrices: M^t M (positive semi-definite, the scatters' kind, with squared
    // spectra down to 1e-32) and M + M^t (indefinite).
    for (const Eigen::Matrix3d& a :
         {Eigen::Matrix3d(m.transpose() * m), Eigen::Matrix3d(m + m.transpose())}) {
      Eigen::Vector3d l;
      Eigen::Matrix3d v;
      detail::symmetric_eigen3(a, l, v);
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> ref(a);
      // (No a.norm(): its squares underflow for the 1e-300 matrices. The absolute 1e-300 allows
      // for eigenvalues below the normal range, which no method resolves relatively.)
      const double norm = 3.0 * a.cwiseAbs().maxCoeff() + 1e-300 / kTol;
      SCOPED_TRACE(::testing::Message() << "A =\n" << a << "\nl = " << l.transpose());
      EXPECT_GE(l(0), l(1));
      EXPECT_GE(l(1), l(2));
      EXPECT_LE((l - ref.eigenvalues().reverse()).cwiseAbs().maxCoeff(), kTol * norm);
      const double f = a.cwiseAbs().maxCoeff() > 0.0 ? 1.0 / a.cwiseAbs().maxCoeff() : 1.0;
      EXPECT_LE(((f * a) * v - v * (f * l).asDiagonal()).norm(), kTol * (f * norm));
      EXPECT_LE((v.transpose() * v - Eigen::Matrix3d::Identity()).norm(), kTol);
    }
  }
}

TEST(ClosedForm, MethodNamesRoundTrip) {
  for (Method m : all_methods()) {
    ASSERT_TRUE(method_from_name(method_name(m)).has_value());
    EXPECT_EQ(*method_from_name(method_name(m)), m);
  }
  EXPECT_FALSE(method_from_name("svd").has_value());
  EXPECT_EQ(all_methods().size(), 13u);
}

}  // namespace
}  // namespace georient
