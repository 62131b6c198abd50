// The statistics pass: agreement with a two-pass long-double reference, invariance to large
// offsets, weights, and the caller-error checks.
#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <string>
#include <vector>

#include "georient/error.hpp"
#include "georient/moments.hpp"
#include "test_util.hpp"

namespace georient {
namespace {

using testing::max_abs_diff;
using testing::random_points;

// Reference: centroids first, then centred products, all in long double.
struct Reference {
  Eigen::Vector3d pc, qc;
  Eigen::Matrix3d cross, sp, sq;
};
Reference two_pass(const Eigen::Matrix3Xd& p, const Eigen::Matrix3Xd& q, const Eigen::VectorXd& w) {
  using LV = Eigen::Matrix<long double, 3, 1>;
  using LM = Eigen::Matrix<long double, 3, 3>;
  long double ws = 0;
  LV ps = LV::Zero(), qs = LV::Zero();
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    ws += w(i);
    ps += static_cast<long double>(w(i)) * p.col(i).cast<long double>();
    qs += static_cast<long double>(w(i)) * q.col(i).cast<long double>();
  }
  ps /= ws;
  qs /= ws;
  LM c = LM::Zero(), a = LM::Zero(), b = LM::Zero();
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    const LV x = p.col(i).cast<long double>() - ps, y = q.col(i).cast<long double>() - qs;
    const long double wi = w(i);
    c += wi * y * x.transpose();
    a += wi * x * x.transpose();
    b += wi * y * y.transpose();
  }
  return {ps.cast<double>(), qs.cast<double>(), c.cast<double>(), a.cast<double>(),
          b.cast<double>()};
}

TEST(Moments, MatchesTwoPassReferenceAtEcefMagnitude) {
  std::mt19937_64 rng(42);
  const Eigen::Vector3d ecef(4.2e6, 0.9e6, 4.7e6);
  for (double half : {1.0, 100.0, 5000.0}) {
    const Eigen::Matrix3Xd p = random_points(rng, 500, half, ecef);
    const Eigen::Matrix3Xd q = random_points(rng, 500, half, Eigen::Vector3d(5e5, 5.2e6, 300.0));
    Eigen::VectorXd w = (Eigen::VectorXd::Random(500).array() + 1.5).matrix();
    const PointMoments m = compute_moments(p, q, w);
    const Reference ref = two_pass(p, q, w);
    const double scale = half * half * w.sum();
    EXPECT_LE(max_abs_diff(m.source_centroid, ref.pc), 2e-9) << half;
    EXPECT_LE(max_abs_diff(m.target_centroid, ref.qc), 2e-9) << half;
    // Relative to the size of the sums: a few ulp, independent of the 6.4e6 m offset.
    EXPECT_LE(max_abs_diff(m.cross_covariance, ref.cross) / scale, 1e-14) << half;
    EXPECT_LE(max_abs_diff(m.source_scatter, ref.sp) / scale, 1e-14) << half;
    EXPECT_LE(max_abs_diff(m.target_scatter, ref.sq) / scale, 1e-14) << half;
    EXPECT_TRUE(m.finite);
    EXPECT_EQ(m.num_points, 500);
  }
}

// The unit-weight loops (moments.hpp, detail::MomentsKernel) available here.
std::vector<detail::MomentsKernel> kernels() {
  std::vector<detail::MomentsKernel> k = {detail::MomentsKernel::kPortable};
  if (detail::moments_kernel_available(detail::MomentsKernel::kAvx2Fma)) {
    k.push_back(detail::MomentsKernel::kAvx2Fma);
  }
  return k;
}

TEST(Moments, EveryKernelMatchesReferenceAtAnyCountAndStride) {
  // Counts below, at and across the 256-point blocks (and the 256-block level above them), odd
  // and even; contiguous and strided storage (the AVX2 loop reads a fourth lane past each point).
  std::mt19937_64 rng(11);
  for (detail::MomentsKernel kernel : kernels()) {
    const std::string name = detail::moments_kernel_name(kernel);
    for (Eigen::Index n : {1, 2, 3, 4, 5, 255, 256, 257, 1023, 65537}) {
      Eigen::Matrix<double, 6, Eigen::Dynamic> records(6, n);
      records.topRows(3) = random_points(rng, n, 50.0, Eigen::Vector3d(6.4e6, 0, 0));
      records.bottomRows(3) = random_points(rng, n, 50.0, Eigen::Vector3d(0, 4.4e6, 1e6));
      const Eigen::Matrix3Xd p = records.topRows(3), q = records.bottomRows(3);
      Eigen::Map<const Eigen::Matrix3Xd, 0, Eigen::OuterStride<>> ps(records.data(), 3, n,
                                                                     Eigen::OuterStride<>(6));
      const PointMoments m = detail::compute_moments(p, q, kernel);
      const PointMoments strided = detail::compute_moments(ps, q, kernel);
      const Reference ref = two_pass(p, q, Eigen::VectorXd::Ones(n));
      const double scale = 2500.0 * static_cast<double>(n);
      EXPECT_EQ(m.num_points, n) << name;
      EXPECT_LE(max_abs_diff(m.source_centroid, ref.pc), 2e-9) << name << " " << n;
      EXPECT_LE(max_abs_diff(m.target_centroid, ref.qc), 2e-9) << name << " " << n;
      EXPECT_LE(max_abs_diff(m.cross_covariance, ref.cross) / scale, 1e-14) << name << " " << n;
      EXPECT_LE(max_abs_diff(m.source_scatter, ref.sp) / scale, 1e-14) << name << " " << n;
      EXPECT_LE(max_abs_diff(m.target_scatter, ref.sq) / scale, 1e-14) << name << " " << n;
      EXPECT_EQ(m.source_scatter, m.source_scatter.transpose()) << name;
      EXPECT_EQ(strided.cross_covariance, m.cross_covariance) << name << " " << n;
      EXPECT_EQ(strided.source_scatter, m.source_scatter) << name << " " << n;
    }
  }
}

TEST(Moments, EveryKernelFlagsANonFiniteCoordinateAnywhere) {
  for (detail::MomentsKernel kernel : kernels()) {
    for (double bad : {std::numeric_limits<double>::quiet_NaN(),
                       std::numeric_limits<double>::infinity(), 1e200 /* square overflows */}) {
      for (Eigen::Index n : {1, 4, 7}) {
        // A single point is its own reference, so 1e200 there is shifted to 0: finite, rightly.
        if (n == 1 && std::isfinite(bad)) continue;
        for (Eigen::Index k = 0; k < 3 * n; ++k) {
          Eigen::Matrix3Xd p = Eigen::Matrix3Xd::Random(3, n), q = Eigen::Matrix3Xd::Random(3, n);
          p.data()[k] = bad;
          EXPECT_FALSE(detail::compute_moments(p, q, kernel).finite)
              << detail::moments_kernel_name(kernel) << " source " << k << " of " << n;
          p.data()[k] = 0.5;
          q.data()[k] = bad;
          EXPECT_FALSE(detail::compute_moments(p, q, kernel).finite)
              << detail::moments_kernel_name(kernel) << " target " << k << " of " << n;
        }
      }
    }
  }
}

TEST(Moments, AutoKernelIsTheBestAvailable) {
  const bool avx2 = detail::moments_kernel_available(detail::MomentsKernel::kAvx2Fma);
  EXPECT_STREQ(detail::moments_kernel_name(detail::MomentsKernel::kAuto),
               avx2 ? "avx2_fma" : "portable");
  if (!avx2) {
    const Eigen::Matrix3Xd p = Eigen::Matrix3Xd::Random(3, 4);
    EXPECT_THROW(detail::compute_moments(p, p, detail::MomentsKernel::kAvx2Fma), Error);
  }
}

TEST(Moments, OffsetInvariance) {
  // The centred sums of shifted data equal those of the unshifted data (up to the rounding of
  // the shifted input itself, ulp(6.4e6) ~ 1e-9 m on 10 m extents).
  std::mt19937_64 rng(1);
  const Eigen::Matrix3Xd p = random_points(rng, 100, 10.0);
  const Eigen::Matrix3Xd q = random_points(rng, 100, 10.0);
  const Eigen::Vector3d off(6.4e6, -6.4e6, 3e6);
  const PointMoments a = compute_moments(p, q);
  const PointMoments b = compute_moments(p.colwise() + off, q.colwise() + off);
  EXPECT_LE(max_abs_diff(a.cross_covariance, b.cross_covariance) / a.cross_covariance.norm(), 1e-9);
  EXPECT_LE(max_abs_diff(a.source_centroid + off, b.source_centroid), 1e-8);
}

TEST(Moments, SymmetricScatterAndZeroWeights) {
  std::mt19937_64 rng(2);
  const Eigen::Matrix3Xd p = random_points(rng, 10, 1.0);
  Eigen::VectorXd w = Eigen::VectorXd::Ones(10);
  w(0) = 0.0;  // the reference point becomes the first point with positive weight
  w(4) = 0.0;
  const PointMoments m = compute_moments(p, p, w);
  EXPECT_EQ(m.num_points, 8);
  EXPECT_DOUBLE_EQ(m.weight_sum, 8.0);
  EXPECT_EQ(m.source_reference, Eigen::Vector3d(p.col(1)));
  EXPECT_EQ(m.source_scatter, m.source_scatter.transpose());
  EXPECT_LE(max_abs_diff(m.cross_covariance, m.source_scatter), 1e-15);
}

TEST(Moments, EmptyAndAllZeroWeights) {
  const Eigen::Matrix3Xd none(3, 0);
  EXPECT_EQ(compute_moments(none, none).num_points, 0);
  const Eigen::Matrix3Xd p = Eigen::Matrix3Xd::Ones(3, 3);
  const PointMoments m = compute_moments(p, p, Eigen::VectorXd::Zero(3));
  EXPECT_EQ(m.num_points, 0);
  EXPECT_EQ(m.weight_sum, 0.0);
}

TEST(Moments, NonFiniteIsFlaggedNotThrown) {
  Eigen::Matrix3Xd p = Eigen::Matrix3Xd::Random(3, 5);
  p(2, 3) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(compute_moments(p, Eigen::Matrix3Xd::Random(3, 5)).finite);
  Eigen::Matrix3Xd big = Eigen::Matrix3Xd::Random(3, 5);
  big(0, 2) = 1e200;  // its square overflows
  EXPECT_FALSE(compute_moments(big, big).finite);
}

TEST(Moments, CallerErrorsThrow) {
  const Eigen::Matrix3Xd p = Eigen::Matrix3Xd::Random(3, 5);
  EXPECT_THROW(compute_moments(p, p.leftCols(4)), Error);
  EXPECT_THROW(compute_moments(p, p, Eigen::VectorXd::Ones(4)), Error);
  Eigen::VectorXd w = Eigen::VectorXd::Ones(5);
  w(3) = -0.5;
  EXPECT_THROW(compute_moments(p, p, w), Error);
  w(3) = 1.0;
  w(0) = -1.0;  // also before the first positive weight
  EXPECT_THROW(compute_moments(p, p, w), Error);
}

TEST(Moments, WorksOnMappedStridedData) {
  // An Eigen::Map over x y z rows of a larger buffer (e.g. x y z nx ny nz records) is accepted.
  Eigen::Matrix<double, 6, Eigen::Dynamic> records =
      Eigen::Matrix<double, 6, Eigen::Dynamic>::Random(6, 20);
  Eigen::Map<const Eigen::Matrix3Xd, 0, Eigen::OuterStride<>> xyz(records.data(), 3, 20,
                                                                  Eigen::OuterStride<>(6));
  const Eigen::Matrix3Xd copy = records.topRows(3);
  const PointMoments a = compute_moments(xyz, xyz);
  const PointMoments b = compute_moments(copy, copy);
  EXPECT_EQ(a.cross_covariance, b.cross_covariance);
}

}  // namespace
}  // namespace georient
