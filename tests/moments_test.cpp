// The statistics pass: agreement with a two-pass long-double reference, invariance to large
// offsets, weights, and the caller-error checks.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#if defined(__unix__) || defined(__APPLE__)
#include <sys/mman.h>
#include <unistd.h>
#define GEORIENT_TEST_GUARD_PAGE 1
#endif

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

// The vector loops of the unit-weight pass (moments.hpp, detail::MomentsKernel) available here
// (kScalar, the reference loop, is not blocked and is checked against them below).
std::vector<detail::MomentsKernel> kernels() {
  std::vector<detail::MomentsKernel> k = {detail::MomentsKernel::kPortable};
  for (detail::MomentsKernel kernel :
       {detail::MomentsKernel::kAvx2Fma, detail::MomentsKernel::kAvx512}) {
    if (detail::moments_kernel_available(kernel)) k.push_back(kernel);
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
      // Strided storage runs the same loop (the AVX-512 one hands it to the AVX2 loop).
      const PointMoments same_loop =
          kernel == detail::MomentsKernel::kAvx512
              ? detail::compute_moments(p, q, detail::MomentsKernel::kAvx2Fma)
              : m;
      EXPECT_EQ(strided.cross_covariance, same_loop.cross_covariance) << name << " " << n;
      EXPECT_EQ(strided.source_scatter, same_loop.source_scatter) << name << " " << n;
    }
  }
}

// The 27 raw sums of a pass (sum x, sum y, sum y x^T, sum x x^T, sum y y^T of the shifted
// points) and, for each, the sum of its terms' moduli, in long double from the same shifted
// doubles x = p - p_ref, y = q - q_ref that every loop forms.
struct RawSums {
  Eigen::Matrix<long double, 3, 1> abs_sx, abs_sy;
  Eigen::Matrix<long double, 3, 3> abs_cross, abs_sp, abs_sq;
};
template <typename P, typename Q>
RawSums moduli_of_terms(const P& p, const Q& q) {
  RawSums r;
  r.abs_sx.setZero(), r.abs_sy.setZero(), r.abs_cross.setZero(), r.abs_sp.setZero();
  r.abs_sq.setZero();
  for (Eigen::Index k = 0; k < p.cols(); ++k) {
    const Eigen::Vector3d x = p.col(k) - p.col(0), y = q.col(k) - q.col(0);
    const Eigen::Matrix<long double, 3, 1> ax = x.cwiseAbs().cast<long double>(),
                                           ay = y.cwiseAbs().cast<long double>();
    r.abs_sx += ax, r.abs_sy += ay;
    r.abs_cross += ay * ax.transpose(), r.abs_sp += ax * ax.transpose();
    r.abs_sq += ay * ay.transpose();
  }
  return r;
}

// Each loop differs from the scalar reference loop only in the order of its roundings. Any order
// of n - 1 additions of n terms errs by at most gamma_{n-1} times the sum of the terms' moduli,
// gamma_k = k u / (1 - k u), u = 2^-53 (Higham, Accuracy and Stability of Numerical Algorithms,
// §4.2); a rounded product adds one more u (the FMA loops do not round theirs). So two loops
// differ by at most 2 gamma_n times that sum, per sum: the tolerance here, element by element.
// A point missed or counted twice would exceed it by about 1e10 at every count below.
TEST(Moments, EveryKernelMatchesTheScalarReferenceWithinTheSummationBound) {
  // Around the AVX-512 step (8), the switch to it (96), the 256-point blocks, the AVX-512 blocks
  // (2048), the 256-block running sums (65536) and those of the AVX-512 loop (524288).
  const std::vector<Eigen::Index> counts = {
      1, 2, 3, 7, 8, 9, 95, 96, 97, 255, 256, 257, 2047, 2048, 2049, 65535, 65536, 65537, 524289};
  const std::uint64_t seed = 20261215;
  std::mt19937_64 rng(seed);
  for (Eigen::Index n : counts) {
    // Survey-sized offsets, so the shift matters; stride 3 and a record of 4 (strided loads).
    Eigen::Matrix<double, 4, Eigen::Dynamic> records(4, n);
    records.topRows(3) = random_points(rng, n, 50.0, Eigen::Vector3d(6.4e6, 0, 0));
    records.row(3).setConstant(1e300);  // never read as a coordinate
    const Eigen::Matrix3Xd p = records.topRows(3);
    const Eigen::Matrix3Xd q = random_points(rng, n, 30.0, Eigen::Vector3d(0, 4.4e6, 1e6));
    Eigen::Map<const Eigen::Matrix3Xd, 0, Eigen::OuterStride<>> p_strided(records.data(), 3, n,
                                                                          Eigen::OuterStride<>(4));
    const PointMoments ref = detail::compute_moments(p, q, detail::MomentsKernel::kScalar);
    const RawSums moduli = moduli_of_terms(p, q);
    const long double u = std::numeric_limits<double>::epsilon() / 2.0L;
    const long double gamma = static_cast<long double>(n) * u / (1.0L - n * u);
    const auto within = [&](const auto& got, const auto& want, const auto& abs_terms) {
      const Eigen::ArrayXXd bound = (2.0L * gamma * abs_terms.array()).template cast<double>();
      const Eigen::ArrayXXd err = (got - want).array().abs();
      return (err <= bound).all();  // false on NaN
    };
    for (detail::MomentsKernel kernel : kernels()) {
      for (bool strided : {false, true}) {
        SCOPED_TRACE(std::string(detail::moments_kernel_name(kernel)) +
                     " n = " + std::to_string(n) + (strided ? " stride 4" : " stride 3") +
                     " seed " + std::to_string(seed));
        const PointMoments m = strided ? detail::compute_moments(p_strided, q, kernel)
                                       : detail::compute_moments(p, q, kernel);
        EXPECT_EQ(m.num_points, n);
        EXPECT_EQ(m.weight_sum, ref.weight_sum);
        EXPECT_TRUE(m.finite);
        EXPECT_EQ(m.source_reference, ref.source_reference);
        EXPECT_EQ(m.target_reference, ref.target_reference);
        EXPECT_TRUE(within(m.shifted_source_sum, ref.shifted_source_sum, moduli.abs_sx));
        EXPECT_TRUE(within(m.shifted_target_sum, ref.shifted_target_sum, moduli.abs_sy));
        EXPECT_TRUE(within(m.shifted_cross, ref.shifted_cross, moduli.abs_cross));
        EXPECT_TRUE(within(m.shifted_source_scatter, ref.shifted_source_scatter, moduli.abs_sp));
        EXPECT_TRUE(within(m.shifted_target_scatter, ref.shifted_target_scatter, moduli.abs_sq));
      }
    }
  }
}

// The weighted pass is the scalar reference loop: unit weights give its sums exactly.
TEST(Moments, UnitWeightsGiveTheScalarReferenceExactly) {
  std::mt19937_64 rng(5);
  for (Eigen::Index n : {1, 2, 257, 70000}) {
    const Eigen::Matrix3Xd p = random_points(rng, n, 10.0, Eigen::Vector3d(5e5, 5.5e6, 80.0));
    const Eigen::Matrix3Xd q = random_points(rng, n, 10.0);
    const PointMoments a = detail::compute_moments(p, q, detail::MomentsKernel::kScalar);
    const PointMoments b = compute_moments(p, q, Eigen::VectorXd::Ones(n));
    EXPECT_EQ(a.shifted_cross, b.shifted_cross) << n;
    EXPECT_EQ(a.shifted_source_scatter, b.shifted_source_scatter) << n;
    EXPECT_EQ(a.cross_covariance, b.cross_covariance) << n;
    EXPECT_EQ(a.target_scatter, b.target_scatter) << n;
  }
}

TEST(Moments, EveryKernelFlagsANonFiniteCoordinateAnywhere) {
  for (detail::MomentsKernel kernel : kernels()) {
    for (double bad : {std::numeric_limits<double>::quiet_NaN(),
                       std::numeric_limits<double>::infinity(), 1e200 /* square overflows */}) {
      // 1, 4, 7: only the AVX-512 loop's masked last step; 8: one whole step; 17: both.
      for (Eigen::Index n : {1, 4, 7, 8, 17}) {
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

TEST(Moments, EveryKernelMatchesReferenceAcrossStepAndBlockEnds) {
  // Every remainder modulo 8 (the AVX-512 loop's step; the last 1..7 points are read with masked
  // loads) at the start, around the 256-point blocks of the other loops and around the AVX-512
  // loop's 2048-point blocks (8 lanes of 256 points).
  std::vector<Eigen::Index> counts;
  for (Eigen::Index base : {0, 248, 504, 2040, 4088}) {
    for (Eigen::Index k = 1; k <= 17; ++k) counts.push_back(base + k);
  }
  std::mt19937_64 rng(12);
  for (detail::MomentsKernel kernel : kernels()) {
    const std::string name = detail::moments_kernel_name(kernel);
    for (Eigen::Index n : counts) {
      const Eigen::Matrix3Xd p = random_points(rng, n, 20.0, Eigen::Vector3d(4.2e6, 0.9e6, 4.7e6));
      const Eigen::Matrix3Xd q = random_points(rng, n, 20.0, Eigen::Vector3d(5e5, 5.2e6, 300.0));
      const PointMoments m = detail::compute_moments(p, q, kernel);
      const Reference ref = two_pass(p, q, Eigen::VectorXd::Ones(n));
      const double scale = 400.0 * static_cast<double>(n);
      EXPECT_EQ(m.num_points, n) << name << " " << n;
      EXPECT_TRUE(m.finite) << name << " " << n;
      EXPECT_LE(max_abs_diff(m.source_centroid, ref.pc), 2e-9) << name << " " << n;
      EXPECT_LE(max_abs_diff(m.target_centroid, ref.qc), 2e-9) << name << " " << n;
      EXPECT_LE(max_abs_diff(m.cross_covariance, ref.cross) / scale, 1e-14) << name << " " << n;
      EXPECT_LE(max_abs_diff(m.source_scatter, ref.sp) / scale, 1e-14) << name << " " << n;
      EXPECT_LE(max_abs_diff(m.target_scatter, ref.sq) / scale, 1e-14) << name << " " << n;
    }
  }
}

TEST(Moments, EveryKernelIgnoresWhatFollowsTheArrays) {
  // The arrays are the first n columns of larger buffers whose further columns hold NaN: a loop
  // that read a lane past the last point into its sums would turn them NaN. The sums must be
  // those of the same points in exact-sized arrays, bit for bit.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::mt19937_64 rng(13);
  for (detail::MomentsKernel kernel : kernels()) {
    const std::string name = detail::moments_kernel_name(kernel);
    for (Eigen::Index n = 1; n <= 40; ++n) {
      Eigen::Matrix3Xd p_buffer = Eigen::Matrix3Xd::Constant(3, n + 8, nan);
      Eigen::Matrix3Xd q_buffer = Eigen::Matrix3Xd::Constant(3, n + 8, nan);
      p_buffer.leftCols(n) = random_points(rng, n, 5.0, Eigen::Vector3d(6.4e6, 0, 0));
      q_buffer.leftCols(n) = random_points(rng, n, 5.0, Eigen::Vector3d(0, 0, 6.4e6));
      const Eigen::Matrix3Xd p = p_buffer.leftCols(n), q = q_buffer.leftCols(n);
      const PointMoments in_buffer =
          detail::compute_moments(p_buffer.leftCols(n), q_buffer.leftCols(n), kernel);
      const PointMoments exact = detail::compute_moments(p, q, kernel);
      EXPECT_TRUE(in_buffer.finite) << name << " " << n;
      EXPECT_EQ(in_buffer.shifted_source_sum, exact.shifted_source_sum) << name << " " << n;
      EXPECT_EQ(in_buffer.shifted_target_sum, exact.shifted_target_sum) << name << " " << n;
      EXPECT_EQ(in_buffer.shifted_cross, exact.shifted_cross) << name << " " << n;
      EXPECT_EQ(in_buffer.shifted_source_scatter, exact.shifted_source_scatter) << name << " " << n;
      EXPECT_EQ(in_buffer.shifted_target_scatter, exact.shifted_target_scatter) << name << " " << n;
    }
  }
}

#ifdef GEORIENT_TEST_GUARD_PAGE
// Two arrays whose last coordinate is the last double before an inaccessible page, so a read of
// a single byte past either array faults (the AVX-512 loop's masked loads must leave those lanes
// out; the AVX2 loop loads its last point element by element).
class GuardedArrays {
 public:
  explicit GuardedArrays(Eigen::Index n) : n_(n) {
    page_ = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
    bytes_ = 4 * page_;  // [data page, guard page] twice
    void* m = mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    base_ = m == MAP_FAILED ? nullptr : static_cast<char*>(m);
    if (base_ == nullptr || mprotect(base_ + page_, page_, PROT_NONE) != 0 ||
        mprotect(base_ + 3 * page_, page_, PROT_NONE) != 0) {
      ok_ = false;
    }
  }
  ~GuardedArrays() {
    if (base_ != nullptr) munmap(base_, bytes_);
  }
  GuardedArrays(const GuardedArrays&) = delete;
  GuardedArrays& operator=(const GuardedArrays&) = delete;
  bool ok() const { return ok_ && 3 * n_ * sizeof(double) <= page_; }
  double* source() { return end_of(base_ + page_); }
  double* target() { return end_of(base_ + 3 * page_); }

 private:
  double* end_of(char* guard) { return reinterpret_cast<double*>(guard) - 3 * n_; }
  Eigen::Index n_;
  std::size_t page_ = 0, bytes_ = 0;
  char* base_ = nullptr;
  bool ok_ = true;
};

TEST(Moments, EveryKernelReadsNothingPastTheArrays) {
  std::mt19937_64 rng(14);
  for (detail::MomentsKernel kernel : kernels()) {
    const std::string name = detail::moments_kernel_name(kernel);
    for (Eigen::Index n = 1; n <= 40; ++n) {
      GuardedArrays guarded(n);
      ASSERT_TRUE(guarded.ok());
      Eigen::Map<Eigen::Matrix3Xd> p(guarded.source(), 3, n), q(guarded.target(), 3, n);
      p = random_points(rng, n, 5.0, Eigen::Vector3d(6.4e6, 0, 0));
      q = random_points(rng, n, 5.0, Eigen::Vector3d(0, 0, 6.4e6));
      const Eigen::Matrix3Xd p_copy = p, q_copy = q;
      const PointMoments m = detail::compute_moments(p, q, kernel);  // would fault past the end
      const PointMoments copy = detail::compute_moments(p_copy, q_copy, kernel);
      EXPECT_EQ(m.shifted_cross, copy.shifted_cross) << name << " " << n;
      EXPECT_EQ(m.shifted_source_scatter, copy.shifted_source_scatter) << name << " " << n;
    }
  }
}
#endif

// Large arrays run the loop the one-time calibration measured fastest (moments_calibration()),
// bit for bit; the choice follows its own timings and rule.
TEST(Moments, LargeArraysRunTheCalibratedKernel) {
  const detail::MomentsCalibration& c = detail::moments_calibration();
  EXPECT_TRUE(detail::moments_kernel_available(c.large));
  const bool avx512 = detail::moments_kernel_available(detail::MomentsKernel::kAvx512);
  if (avx512 && c.points != 0) {  // (points = 0: the 48 MB could not be allocated)
    ASSERT_EQ(c.points, Eigen::Index(1) << 20);
    ASSERT_GT(c.avx2_ns, 0.0);
    ASSERT_GT(c.avx512_ns, 0.0);
    EXPECT_EQ(c.large, c.avx512_ns < 0.9 * c.avx2_ns ? detail::MomentsKernel::kAvx512
                                                     : detail::MomentsKernel::kAvx2Fma);
  } else if (avx512) {
    EXPECT_EQ(c.large, detail::MomentsKernel::kAvx2Fma);
  } else {
    EXPECT_EQ(c.points, 0);
    EXPECT_STREQ(detail::moments_kernel_name(c.large),
                 detail::moments_kernel_name(detail::MomentsKernel::kAuto));
  }
  const Eigen::Index n = Eigen::Index(1) << 18;
  const Eigen::Matrix3Xd p = Eigen::Matrix3Xd::Random(3, n);
  const Eigen::Matrix3Xd q = (2.0 * p).array() + 1e6;
  const PointMoments a = compute_moments(p, q);
  const PointMoments b = detail::compute_moments(p, q, c.large);
  EXPECT_EQ(a.shifted_cross, b.shifted_cross);
  EXPECT_EQ(a.shifted_source_scatter, b.shifted_source_scatter);
  EXPECT_EQ(a.shifted_target_sum, b.shifted_target_sum);
  if (avx512) {  // just below the limit, still the AVX-512 loop
    const PointMoments below = compute_moments(p.leftCols(n - 1), q.leftCols(n - 1));
    const PointMoments ref = detail::compute_moments(p.leftCols(n - 1), q.leftCols(n - 1),
                                                     detail::MomentsKernel::kAvx512);
    EXPECT_EQ(below.shifted_cross, ref.shifted_cross);
  }
}

TEST(Moments, AutoKernelIsTheBestAvailable) {
  const bool avx2 = detail::moments_kernel_available(detail::MomentsKernel::kAvx2Fma);
  const bool avx512 = detail::moments_kernel_available(detail::MomentsKernel::kAvx512);
  EXPECT_STREQ(detail::moments_kernel_name(detail::MomentsKernel::kAuto), avx512 ? "avx512"
                                                                          : avx2 ? "avx2_fma"
                                                                                 : "portable");
  const Eigen::Matrix3Xd p = Eigen::Matrix3Xd::Random(3, 4);
  if (!avx2) {
    EXPECT_THROW(detail::compute_moments(p, p, detail::MomentsKernel::kAvx2Fma), Error);
  }
  if (!avx512) {
    EXPECT_THROW(detail::compute_moments(p, p, detail::MomentsKernel::kAvx512), Error);
  } else {
    EXPECT_TRUE(avx2);  // the AVX-512 kernel hands strided arrays to the AVX2 loop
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
