// Observations (observations.hpp, its own header since issue 15): validation names the fault,
// weights and covariances combine as documented, the centroid keeps survey magnitudes exact.
#include "georient/observations.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "georient/error.hpp"

namespace georient {
namespace {

using ::testing::HasSubstr;

Observations three_points() {
  Observations o;
  o.source = (Eigen::Matrix3Xd(3, 3) << 0, 1, 0, 0, 0, 1, 0, 0, 0).finished();
  o.target = o.source;
  return o;
}

void expect_invalid(const Observations& o, const std::string& cause) {
  try {
    o.validate();
    ADD_FAILURE() << "no error, expected " << cause;
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(cause));
  }
}

TEST(Observations, ValidateNamesTheFault) {
  EXPECT_NO_THROW(three_points().validate());
  Observations o = three_points();
  o.target.resize(3, 2);
  expect_invalid(o, "3 source points but 2 target points");
  o = three_points();
  o.weights = Eigen::Vector2d(1, 1);
  expect_invalid(o, "2 weights for 3 points");
  o.weights = Eigen::Vector3d(1, -1, 1);
  expect_invalid(o, "weight 1 is negative or not finite");
  o = three_points();
  o.target_covariances.assign(3, Eigen::Matrix3d::Identity());
  o.target_covariances[2](0, 1) = 0.5;  // not symmetric
  expect_invalid(o, "target covariance 2 is not finite and symmetric");
  o = three_points();
  o.source_covariances.assign(2, Eigen::Matrix3d::Zero());
  expect_invalid(o, "2 source covariances for 3 points");
}

TEST(Observations, WeightsAndCovariancesCombine) {
  Observations o = three_points();
  o.weights = Eigen::Vector3d(4, 0, 1);
  o.target_covariances.assign(3, Eigen::Matrix3d::Identity() * 0.01);  // sigma 0.1 m
  o.source_covariances.assign(3, Eigen::Matrix3d::Identity() * 0.0025);
  EXPECT_TRUE(o.used(0));
  EXPECT_FALSE(o.used(1));                                           // zero weight: excluded
  const Eigen::Matrix3d linear = 2.0 * Eigen::Matrix3d::Identity();  // sR with s = 2
  // Sigma_target / w + sR Sigma_source (sR)^T = 0.01 / 4 + 4 * 0.0025 = 0.0125 on the diagonal.
  EXPECT_NEAR(o.residual_covariance(0, linear)(0, 0), 0.0125, 1e-15);
  EXPECT_NEAR(o.residual_covariance(0, linear)(0, 1), 0.0, 1e-15);
  const Eigen::VectorXd w = o.reference_weights();  // 3 w_i / tr(Sigma_target_i)
  EXPECT_NEAR(w[0], 4.0 * 3.0 / 0.03, 1e-9);
  EXPECT_EQ(w[1], 0.0);
  EXPECT_NEAR(w[2], 100.0, 1e-12);
}

TEST(Observations, WeightedCentroidAtUtmMagnitude) {
  Eigen::Matrix3Xd p(3, 3);
  p << 500000.1, 500000.2, 500000.6, 5200000.1, 5200000.1, 5200000.4, 400.0, 401.0, 405.0;
  const Eigen::Vector3d c = weighted_centroid(p, Eigen::Vector3d(1, 1, 0));  // third unused
  EXPECT_NEAR(c.x(), 500000.15, 1e-9);
  EXPECT_NEAR(c.y(), 5200000.1, 1e-9);
  EXPECT_NEAR(c.z(), 400.5, 1e-12);
  EXPECT_EQ(weighted_centroid(p, Eigen::Vector3d::Zero()), Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace georient
