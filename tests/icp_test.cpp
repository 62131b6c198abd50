// Tests for georient/icp.hpp. Synthetic clouds with fixed seeds; the true motion is known, so
// every accuracy assertion compares against it (no recorded outputs of our own code).
#include "georient/icp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "georient/error.hpp"

namespace georient {
namespace {

constexpr double kPi = 3.14159265358979323846;

// `n` points uniform in [-1, 1]^3 (a cloud without symmetries, so the registration is unique).
Eigen::Matrix3Xd random_cloud(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix3Xd cloud(3, n);
  for (int i = 0; i < n; ++i) cloud.col(i) << u(rng), u(rng), u(rng);
  return cloud;
}

SimilarityTransform motion(double angle, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  return SimilarityTransform(1.0, Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix(),
                             t);
}

// The result idiom: ok() only for a converged registration, reason empty exactly then; a
// max-iterations stop is not ok but keeps the last iterate (one solve here).
TEST(Icp, MaxIterationsIsNotOkButKeepsTheIterate) {
  const Eigen::Matrix3Xd source = random_cloud(300, 7);
  const SimilarityTransform truth =
      motion(10.0 * kPi / 180.0, Eigen::Vector3d(0, 1, 1), Eigen::Vector3d(0.1, 0.0, -0.05));
  IcpOptions options;
  options.max_iterations = 1;
  const IcpResult one = icp(source, truth.apply(source), options);
  EXPECT_EQ(one.status, IcpStatus::kMaxIterations);
  EXPECT_FALSE(one.ok());
  EXPECT_NE(one.reason.find("no convergence within 1 iterations"), std::string::npos) << one.reason;
  EXPECT_EQ(one.message(), one.reason);
  EXPECT_TRUE(one.summary.empty());
  EXPECT_EQ(one.iterations, 1);
  EXPECT_LT(one.rms, one.initial_rms);  // the one solve moved the source towards the target
  const IcpResult done = icp(source, truth.apply(source));
  ASSERT_TRUE(done.ok()) << done.reason;
  EXPECT_TRUE(done.reason.empty());
  EXPECT_NE(done.summary.find("converged after"), std::string::npos) << done.summary;
  EXPECT_FALSE(IcpResult().ok());
}

TEST(Icp, RecoversSmallMotionOfSyntheticCloud) {
  const Eigen::Matrix3Xd source = random_cloud(500, 1);
  const SimilarityTransform truth =
      motion(5.0 * kPi / 180.0, Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(0.05, -0.03, 0.02));
  const Eigen::Matrix3Xd target = truth.apply(source);

  const IcpResult result = icp(source, target);
  ASSERT_EQ(result.status, IcpStatus::kConverged) << result.reason;
  EXPECT_EQ(result.status, IcpStatus::kConverged);
  EXPECT_TRUE(result.ok() && result.reason.empty()) << result.reason;
  ASSERT_TRUE(result.similarity.has_value());
  // Once every point has found its true partner the closed form is exact to rounding.
  EXPECT_LT(rotation_angle_between(result.similarity->rotation, truth.rotation), 1e-12);
  EXPECT_LT((result.similarity->translation - truth.translation).norm(), 1e-12);
  EXPECT_LT(result.rms, 1e-12);
  EXPECT_GT(result.initial_rms, 1e-3);  // the start was really off
  EXPECT_EQ(result.num_correspondences, 500);
  EXPECT_GE(result.iterations, 2);
}

TEST(Icp, ExactAndProjectedSO3BothConvergeForSmallRotation) {
  const Eigen::Matrix3Xd source = random_cloud(400, 2);
  const SimilarityTransform truth =
      motion(10.0 * kPi / 180.0, Eigen::Vector3d(-1, 0.5, 2), Eigen::Vector3d(0.1, 0.0, -0.05));
  const Eigen::Matrix3Xd target = truth.apply(source);
  for (Method method : {Method::kExactSO3, Method::kAffineProjectedSO3}) {
    SCOPED_TRACE(method_name(method));
    IcpOptions options;
    options.method = method;
    const IcpResult result = icp(source, target, options);
    ASSERT_EQ(result.status, IcpStatus::kConverged) << result.reason;
    ASSERT_TRUE(result.similarity.has_value());
    EXPECT_TRUE(is_rotation(result.similarity->rotation));
    EXPECT_LT(rotation_angle_between(result.similarity->rotation, truth.rotation), 1e-10);
    EXPECT_LT((result.similarity->translation - truth.translation).norm(), 1e-10);
  }
}

TEST(Icp, AffineInnerStepRecoversAffineMap) {
  const Eigen::Matrix3Xd source = random_cloud(600, 3);
  Eigen::Matrix3d a;
  a << 1.02, 0.03, 0.0,   //
      -0.02, 0.98, 0.01,  //
      0.0, 0.02, 1.01;
  const AffineTransform truth(a, Eigen::Vector3d(0.02, 0.01, -0.03));
  const Eigen::Matrix3Xd target = truth.apply(source);
  IcpOptions options;
  options.method = Method::kAffine;
  const IcpResult result = icp(source, target, options);
  ASSERT_EQ(result.status, IcpStatus::kConverged) << result.reason;
  EXPECT_FALSE(result.similarity.has_value());  // not orthogonal: no similarity
  EXPECT_LT((result.transform.linear - a).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((result.transform.translation - truth.translation).norm(), 1e-10);
}

TEST(Icp, InitialTransformBringsLargeRotationIntoTheBasin) {
  const Eigen::Matrix3Xd source = random_cloud(300, 4);
  const SimilarityTransform truth =
      motion(150.0 * kPi / 180.0, Eigen::Vector3d(0, 1, 1), Eigen::Vector3d(0.3, 0.2, 0.1));
  const Eigen::Matrix3Xd target = truth.apply(source);
  // From the identity, 150 degrees is outside the basin: ICP settles in a wrong local minimum.
  const IcpResult from_identity = icp(source, target);
  ASSERT_TRUE(from_identity.ok()) << from_identity.reason;
  EXPECT_GT(rotation_angle_between(from_identity.similarity->rotation, truth.rotation), 0.1);
  IcpOptions options;
  // A start 3 degrees and a few centimetres away from the truth.
  options.initial_transform = AffineTransform(
      motion(3.0 * kPi / 180.0, Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0.02, 0, 0)) * truth);
  const IcpResult result = icp(source, target, options);
  ASSERT_EQ(result.status, IcpStatus::kConverged) << result.reason;
  EXPECT_LT(rotation_angle_between(result.similarity->rotation, truth.rotation), 1e-10);
}

TEST(Icp, DistanceLimitDropsSourceOutliers) {
  // 300 points with partners plus 30 far outliers that have none.
  const Eigen::Matrix3Xd inliers = random_cloud(300, 5);
  Eigen::Matrix3Xd source(3, 330);
  source.leftCols(300) = inliers;
  source.rightCols(30) = random_cloud(30, 6).array() + 10.0;
  const SimilarityTransform truth =
      motion(4.0 * kPi / 180.0, Eigen::Vector3d(3, -1, 1), Eigen::Vector3d(0.03, 0.02, 0.01));
  const Eigen::Matrix3Xd target = truth.apply(inliers);

  IcpOptions options;
  options.max_correspondence_distance = 0.5;
  const IcpResult result = icp(source, target, options);
  ASSERT_EQ(result.status, IcpStatus::kConverged) << result.reason;
  EXPECT_EQ(result.num_correspondences, 300);
  EXPECT_LT(rotation_angle_between(result.similarity->rotation, truth.rotation), 1e-10);
  EXPECT_LT((result.similarity->translation - truth.translation).norm(), 1e-10);

  // Without the limit the outliers pull the fit away from the truth.
  const IcpResult pulled = icp(source, target);
  ASSERT_TRUE(pulled.ok()) << pulled.reason;
  EXPECT_GT((pulled.similarity->translation - truth.translation).norm(), 1e-2);
}

TEST(Icp, SurveyMagnitudeCoordinatesKeepMillimetres) {
  // A 200 m block at UTM-like coordinates; the motion is 0.2 degrees and half a metre.
  Eigen::Matrix3Xd source = random_cloud(400, 7) * 100.0;
  source.colwise() += Eigen::Vector3d(500000.0, 5000000.0, 300.0);
  const SimilarityTransform truth =
      motion(0.2 * kPi / 180.0, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero());
  // Rotate about the block centre, then shift by half a metre.
  const Eigen::Vector3d centre(500000.0, 5000000.0, 300.0);
  const SimilarityTransform about_centre(
      1.0, truth.rotation, centre - truth.rotation * centre + Eigen::Vector3d(0.5, -0.3, 0.1));
  const Eigen::Matrix3Xd target = about_centre.apply(source);
  const IcpResult result = icp(source, target);
  ASSERT_TRUE(result.ok()) << result.reason;
  const Eigen::Matrix3Xd back = result.similarity->apply(source);
  EXPECT_LT((back - target).cwiseAbs().maxCoeff(), 1e-6);  // well below a millimetre
}

TEST(Icp, CollinearCloudFailsWithSolveStatus) {
  Eigen::Matrix3Xd source(3, 50);
  for (int i = 0; i < 50; ++i) source.col(i) = Eigen::Vector3d(1, 2, 3) * (0.02 * i);
  const Eigen::Matrix3Xd target =
      motion(0.1, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.1, 0, 0)).apply(source);
  for (Method method : {Method::kExactSO3, Method::kAffineProjectedSO3, Method::kArunSvd}) {
    SCOPED_TRACE(method_name(method));
    IcpOptions options;
    options.method = method;
    const IcpResult result = icp(source, target, options);
    EXPECT_EQ(result.status, IcpStatus::kSolveFailed);
    EXPECT_FALSE(result.ok());
    EXPECT_FALSE(is_usable(result.solve_status));
    EXPECT_FALSE(result.reason.empty());
    EXPECT_EQ(result.iterations, 0);
    // The transform is left at the (identity) start, never a guess.
    EXPECT_TRUE(result.transform.linear.isIdentity(0.0));
  }
}

TEST(Icp, CoincidentSourceFails) {
  const Eigen::Matrix3Xd source = Eigen::Matrix3Xd::Constant(3, 10, 0.5);
  const Eigen::Matrix3Xd target = random_cloud(10, 8);
  const IcpResult result = icp(source, target);
  EXPECT_EQ(result.status, IcpStatus::kSolveFailed);
  EXPECT_EQ(result.solve_status, Status::kCoincident);
}

TEST(Icp, EmptyOrNonFiniteInputIsAStatus) {
  const Eigen::Matrix3Xd source = random_cloud(20, 9);
  EXPECT_EQ(icp(source, Eigen::Matrix3Xd(3, 0)).status, IcpStatus::kEmptyTarget);
  Eigen::Matrix3Xd bad = source;
  bad(1, 7) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(icp(bad, source).status, IcpStatus::kNonFiniteInput);
  EXPECT_EQ(icp(source, bad).status, IcpStatus::kNonFiniteInput);
  EXPECT_EQ(icp(Eigen::Matrix3Xd(3, 0), source).status, IcpStatus::kTooFewCorrespondences);
}

TEST(Icp, TooFewCorrespondencesWithinTheLimit) {
  const Eigen::Matrix3Xd source = random_cloud(50, 10);
  const Eigen::Matrix3Xd target = source.array() + 5.0;  // every pair is ~8.7 apart
  IcpOptions options;
  options.max_correspondence_distance = 1.0;
  const IcpResult result = icp(source, target, options);
  EXPECT_EQ(result.status, IcpStatus::kTooFewCorrespondences);
  EXPECT_EQ(result.num_correspondences, 0);
}

TEST(Icp, InvalidOptionsThrow) {
  const Eigen::Matrix3Xd cloud = random_cloud(20, 11);
  IcpOptions options;
  options.max_iterations = 0;
  EXPECT_THROW(icp(cloud, cloud, options), Error);
  options = {};
  options.max_correspondence_distance = -1.0;
  EXPECT_THROW(icp(cloud, cloud, options), Error);
  options = {};
  options.relative_rms_tolerance = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(icp(cloud, cloud, options), Error);
  options = {};
  options.method = Method::kAffine;
  options.solve.scale = ScaleMode::kUmeyama;
  EXPECT_THROW(icp(cloud, cloud, options), Error);
}

TEST(Icp, TargetIsReusable) {
  const Eigen::Matrix3Xd target = random_cloud(300, 12);
  const IcpTarget tree(target);
  EXPECT_EQ(tree.size(), 300);
  for (int k = 0; k < 3; ++k) {
    const SimilarityTransform truth =
        motion(0.05 * (k + 1), Eigen::Vector3d(k, 1, 2), Eigen::Vector3d(0.01 * k, 0.02, 0));
    const Eigen::Matrix3Xd source = truth.inverse().apply(target);
    const IcpResult result = tree.align(source);
    ASSERT_EQ(result.status, IcpStatus::kConverged) << result.reason;
    EXPECT_LT(rotation_angle_between(result.similarity->rotation, truth.rotation), 1e-10);
  }
}

}  // namespace
}  // namespace georient
