// The one statistics pass (moments.hpp): the scalar reference loop of the 27 sums, which is also
// the weighted pass, the finalisation of the sums into PointMoments, and the run-time choice of
// the unit-weight loop among the vector kernels (moments_kernels.cpp).
#include "georient/moments.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <new>
#include <string>
#include <vector>

#include "georient/error.hpp"
#include "moments_internal.hpp"

namespace georient {

namespace {

[[noreturn]] void negative_weight(Eigen::Index i, double w) {
  throw Error("compute_moments: weight " + std::to_string(i) + " is negative (" +
              std::to_string(w) + ")");
}

}  // namespace

namespace moments_internal {

namespace {

// The reference loop of scalar_sums(), with the weights' presence fixed at compile time. For each
// point with positive weight w, shifted by the reference point before any product (x = p - ps,
// y = q - qs, see moments.hpp), it adds to the sums of Sums (moments_internal.hpp)
//     w x_j       to t[0..2]    sum x
//     w y_j       to t[3..5]    sum y
//     w y_j x_i   to t[6..14]   sum y x^T, row j, column i
//     w x_j x_i   to t[15..20]  sum x x^T, upper triangle 00 01 02 11 12 22
//     w y_j y_i   to t[21..26]  sum y y^T, likewise
// with one rounding per product and per addition, over all the points in order, unblocked: each
// sum carries at most (count - 1) eps times the sum of its terms' moduli (recursive summation,
// Higham, Accuracy and Stability of Numerical Algorithms, §4.2), the bound moments_test checks
// the kernels against. (w * x_j is x_j exactly for w = 1: with unit weights these are the plain
// sums.) Written out rather than as loops over j and i, which the compiler schedules worse.
template <bool kWeighted>
void scalar_loop(const double* p, Eigen::Index ps_stride, const double* q, Eigen::Index qs_stride,
                 const double* weights, Eigen::Index first, Eigen::Index n,
                 const Eigen::Vector3d& ps, const Eigen::Vector3d& qs, Sums& total, double& w_sum,
                 Eigen::Index& count, bool& finite) {
  double* t = total.v;
  for (Eigen::Index i = first; i < n; ++i) {
    const double w = kWeighted ? weights[i] : 1.0;
    if (!(w > 0.0)) {
      if (w < 0.0) negative_weight(i, w);
      if (std::isnan(w)) finite = false;
      continue;  // a zero weight removes the point exactly
    }
    const double* pi = p + i * ps_stride;
    const double* qi = q + i * qs_stride;
    // Shift by the reference point before any product (see moments.hpp).
    const double x0 = pi[0] - ps(0), x1 = pi[1] - ps(1), x2 = pi[2] - ps(2);
    const double y0 = qi[0] - qs(0), y1 = qi[1] - qs(1), y2 = qi[2] - qs(2);
    const double wx0 = w * x0, wx1 = w * x1, wx2 = w * x2;
    const double wy0 = w * y0, wy1 = w * y1, wy2 = w * y2;
    w_sum += w;
    ++count;
    t[0] += wx0, t[1] += wx1, t[2] += wx2;                 // sum x
    t[3] += wy0, t[4] += wy1, t[5] += wy2;                 // sum y
    t[6] += wy0 * x0, t[7] += wy0 * x1, t[8] += wy0 * x2;  // sum y x^T
    t[9] += wy1 * x0, t[10] += wy1 * x1, t[11] += wy1 * x2;
    t[12] += wy2 * x0, t[13] += wy2 * x1, t[14] += wy2 * x2;
    t[15] += wx0 * x0, t[16] += wx0 * x1, t[17] += wx0 * x2;  // sum x x^T
    t[18] += wx1 * x1, t[19] += wx1 * x2, t[20] += wx2 * x2;
    t[21] += wy0 * y0, t[22] += wy0 * y1, t[23] += wy0 * y2;  // sum y y^T
    t[24] += wy1 * y1, t[25] += wy1 * y2, t[26] += wy2 * y2;
  }
}

}  // namespace

void scalar_sums(const double* p, Eigen::Index ps_stride, const double* q, Eigen::Index qs_stride,
                 const double* weights, Eigen::Index first, Eigen::Index n,
                 const Eigen::Vector3d& ps, const Eigen::Vector3d& qs, Sums& total, double& w_sum,
                 Eigen::Index& count, bool& finite) {
  if (weights != nullptr) {
    scalar_loop<true>(p, ps_stride, q, qs_stride, weights, first, n, ps, qs, total, w_sum, count,
                      finite);
  } else {
    scalar_loop<false>(p, ps_stride, q, qs_stride, weights, first, n, ps, qs, total, w_sum, count,
                       finite);
  }
}

}  // namespace moments_internal

using namespace moments_internal;

namespace {

void check_sizes(Eigen::Index source_cols, Eigen::Index target_cols) {
  if (source_cols != target_cols) {
    throw Error("compute_moments: source has " + std::to_string(source_cols) +
                " points but target has " + std::to_string(target_cols));
  }
}

// The single pass. weights == nullptr means unit weights (then `kernel` picks the loop); weighted
// points always take the scalar loop.
PointMoments accumulate(const Eigen::Ref<const Eigen::Matrix3Xd>& source,
                        const Eigen::Ref<const Eigen::Matrix3Xd>& target, const double* weights,
                        detail::MomentsKernel kernel) {
  PointMoments m;
  const Eigen::Index n = source.cols();
  Eigen::Index first = 0;
  if (weights != nullptr) {
    while (first < n && !(weights[first] > 0.0)) {
      if (weights[first] < 0.0) negative_weight(first, weights[first]);
      if (std::isnan(weights[first])) m.finite = false;
      ++first;
    }
  }
  if (first == n) return m;
#if GEORIENT_MOMENTS_AVX2
  // Unit weights, at most one block, and the AVX2 loop (kAvx2Fma, or kAvx512 with strides other
  // than 3): the sums are finalised in registers.
  const bool avx2_loop = kernel == detail::MomentsKernel::kAvx2Fma ||
                         (kernel == detail::MomentsKernel::kAvx512 &&
                          (source.outerStride() != 3 || target.outerStride() != 3));
  if (weights == nullptr && avx2_loop && n <= kBlock) {
    single_block_avx2(source.data(), source.outerStride(), target.data(), target.outerStride(), n,
                      m);
    return m;
  }
#endif
  const Eigen::Vector3d ps = source.col(first);
  const Eigen::Vector3d qs = target.col(first);
  m.source_reference = ps;
  m.target_reference = qs;

  Sums sums;
  double w_sum = 0.0;
  Eigen::Index count = 0;
  const double* p = source.data();
  const double* q = target.data();
  const Eigen::Index p_stride = source.outerStride();
  const Eigen::Index q_stride = target.outerStride();
  if (weights != nullptr) {  // (inlined here: into the local sums, which nothing aliases)
    scalar_loop<true>(p, p_stride, q, q_stride, weights, first, n, ps, qs, sums, w_sum, count,
                      m.finite);
  } else if (kernel == detail::MomentsKernel::kScalar) {
    scalar_loop<false>(p, p_stride, q, q_stride, nullptr, first, n, ps, qs, sums, w_sum, count,
                       m.finite);
  } else {
    if (kernel == detail::MomentsKernel::kAvx512 && p_stride == 3 && q_stride == 3) {
#if GEORIENT_MOMENTS_AVX2
      unweighted_avx512(p, q, first, n, ps, qs, sums);
#endif
    } else if (kernel == detail::MomentsKernel::kAvx2Fma ||
               kernel == detail::MomentsKernel::kAvx512) {  // other strides: the AVX2 loop
#if GEORIENT_MOMENTS_AVX2
      unweighted_avx2(p, p_stride, q, q_stride, first, n, ps, qs, sums);
#endif
    } else {
      unweighted_portable(p, p_stride, q, q_stride, first, n, ps, qs, sums);
    }
    count = n - first;
    w_sum = static_cast<double>(count);
  }

  // Written straight into the members' storage (Eigen matrices are column-major): at small N
  // this part weighs as much as the loop, Eigen's small-matrix expressions more.
  const double* v = sums.v;
  constexpr int kUpper[9] = {0, 1, 2, 1, 3, 4, 2, 4, 5};  // (j, i) -> index of the upper triangle
  m.num_points = count;
  m.weight_sum = w_sum;
  double* ssp = m.shifted_source_scatter.data();
  double* ssq = m.shifted_target_scatter.data();
  double* scr = m.shifted_cross.data();
  for (int j = 0; j < 3; ++j) {
    m.shifted_source_sum(j) = v[kSx + j];
    m.shifted_target_sum(j) = v[kSy + j];
    for (int i = 0; i < 3; ++i) {
      scr[3 * i + j] = v[kCross + 3 * j + i];
      ssp[3 * i + j] = v[kSp + kUpper[3 * j + i]];
      ssq[3 * i + j] = v[kSq + kUpper[3 * j + i]];
    }
  }
  // NaN and infinity propagate into the sums, so one check at the end finds any bad coordinate.
  // (x * 0 is 0 for finite x and NaN otherwise; Eigen's vectorised sum probes all 27 at once.)
  const double probe = (Eigen::Map<const Eigen::Array<double, 27, 1>>(v) * 0.0).sum();
  m.finite = m.finite && probe == 0.0 && std::isfinite(w_sum) && ps.allFinite() && qs.allFinite();
  if (!m.finite || !(w_sum > 0.0)) return m;

  // Centred sums from shifted ones: sum w (x - x̄)(y - ȳ)^T = sum w x y^T - (sum w x)(sum w y)^T /
  // W; each scatter element with the mean of its two triangles' corrections, so the result is
  // exactly symmetric.
  const double inv_w = 1.0 / w_sum;
  const double* sx = v + kSx;
  const double* sy = v + kSy;
  const double dp[3] = {sx[0] * inv_w, sx[1] * inv_w, sx[2] * inv_w};
  const double dq[3] = {sy[0] * inv_w, sy[1] * inv_w, sy[2] * inv_w};
  double* cr = m.cross_covariance.data();
  double* sp = m.source_scatter.data();
  double* sq = m.target_scatter.data();
  for (int j = 0; j < 3; ++j) {
    m.source_centroid(j) = ps(j) + dp[j];
    m.target_centroid(j) = qs(j) + dq[j];
    for (int i = 0; i < 3; ++i) cr[3 * i + j] = scr[3 * i + j] - sy[j] * dp[i];
    for (int i = j; i < 3; ++i) {  // one value for both triangles, whatever the compiler fuses
      sp[3 * i + j] = sp[3 * j + i] = ssp[3 * i + j] - 0.5 * (sx[j] * dp[i] + sx[i] * dp[j]);
      sq[3 * i + j] = sq[3 * j + i] = ssq[3 * i + j] - 0.5 * (sy[j] * dq[i] + sy[i] * dq[j]);
    }
  }
  return m;
}

// Below this many points kAuto runs the AVX2 loop even where AVX-512 is available: the AVX-512
// loop's fixed cost (27 eight-lane sums, a masked last step) outweighs its speed there (the
// crossover is measured in docs/PERFORMANCE.md).
constexpr Eigen::Index kAvx512MinPoints = 96;

// From this many points (12 MB of coordinates, more than the caches hold) kAuto runs the loop
// that the calibration measured fastest on arrays in main memory: on the AMD EPYC of
// docs/PERFORMANCE.md the AVX-512 loop is faster than the AVX2 one in cache (N = 1e5: 0.14 ms
// against 0.21 ms) but twice as slow from memory (N = 1e6: 3.7 - 5.1 ms against 2.2 ms; the
// read 1.6 ms), on the Intel Xeon there it is faster in both.
constexpr Eigen::Index kLargePoints = Eigen::Index(1) << 18;

detail::MomentsKernel resolve(detail::MomentsKernel kernel) {
  if (kernel == detail::MomentsKernel::kAuto) {
    for (detail::MomentsKernel k :
         {detail::MomentsKernel::kAvx512, detail::MomentsKernel::kAvx2Fma}) {
      if (detail::moments_kernel_available(k)) return k;
    }
    return detail::MomentsKernel::kPortable;
  }
  if (!detail::moments_kernel_available(kernel)) {
    throw Error("compute_moments: the requested kernel is not available on this CPU or build");
  }
  return kernel;
}

// This thread's CPU time in ns (other threads' and the machine's other processes' time does
// not count; memory stalls do), or the steady clock where POSIX thread clocks are missing.
double thread_ns() {
#if defined(CLOCK_THREAD_CPUTIME_ID)
  timespec ts{};
  if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) == 0) return ts.tv_sec * 1e9 + ts.tv_nsec;
#endif
  return std::chrono::duration<double, std::nano>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// The calibration (detail::moments_calibration()): both loops on two private arrays of
// kCalibrationPoints points (48 MB, beyond the last-level cache of the machines measured, as the
// arrays of a large call are), alternately, three times each; the best time of each counts.
// AVX-512 is chosen only when it is clearly faster (below kPreferAvx512 of the AVX2 loop's time),
// so the choice does not flip between runs on a machine where they are close.
constexpr Eigen::Index kCalibrationPoints = Eigen::Index(1) << 20;
constexpr double kPreferAvx512 = 0.9;

detail::MomentsCalibration calibrate() {
  detail::MomentsCalibration c;
  c.points = 0;
  c.large = resolve(detail::MomentsKernel::kAuto);
  if (c.large != detail::MomentsKernel::kAvx512) return c;  // nothing to choose between
  // Written, not only allocated: untouched pages all map to one zero page, which stays cached.
  Eigen::Matrix3Xd p, q;
  try {
    p.resize(3, kCalibrationPoints);
    q.resize(3, kCalibrationPoints);
  } catch (const std::bad_alloc&) {  // no 48 MB to spare: the AVX2 loop, fast everywhere
    c.large = detail::MomentsKernel::kAvx2Fma;
    return c;
  }
  for (Eigen::Index i = 0; i < kCalibrationPoints; ++i) {
    const double x = static_cast<double>(i % 1021);
    p.col(i) << x, 0.5 * x, 1.0 - x;
    q.col(i) << 2.0 - x, x, 0.25 * x;
  }
  const Eigen::Vector3d ps = p.col(0), qs = q.col(0);
  double best[2] = {HUGE_VAL, HUGE_VAL};
  volatile double sink = 0.0;  // keeps the sums alive
  for (int round = 0; round < 3; ++round) {
    for (int k = 0; k < 2; ++k) {
      Sums sums;
      const double start = thread_ns();
#if GEORIENT_MOMENTS_AVX2
      if (k == 0) {
        unweighted_avx2(p.data(), 3, q.data(), 3, 0, kCalibrationPoints, ps, qs, sums);
      } else {
        unweighted_avx512(p.data(), q.data(), 0, kCalibrationPoints, ps, qs, sums);
      }
#endif
      best[k] = std::min(best[k], thread_ns() - start);
      sink = sink + sums.v[kCross];
    }
  }
  c.points = kCalibrationPoints;
  c.avx2_ns = best[0];
  c.avx512_ns = best[1];
  c.large = best[1] < kPreferAvx512 * best[0] ? detail::MomentsKernel::kAvx512
                                              : detail::MomentsKernel::kAvx2Fma;
  return c;
}
}  // namespace

namespace detail {

bool moments_kernel_available(MomentsKernel kernel) {
  switch (kernel) {
    case MomentsKernel::kAuto:
    case MomentsKernel::kPortable:
    case MomentsKernel::kScalar:
      return true;
    case MomentsKernel::kAvx2Fma:
#if GEORIENT_MOMENTS_AVX2
      return cpu_has_avx2_fma();
#else
      return false;
#endif
    case MomentsKernel::kAvx512:
#if GEORIENT_MOMENTS_AVX2
      return cpu_has_avx512() && cpu_has_avx2_fma();  // strides other than 3 run the AVX2 loop
#else
      return false;
#endif
  }
  return false;
}

namespace {

constexpr NameEntry<MomentsKernel> kMomentsKernelNames[] = {
    {MomentsKernel::kAuto, "auto"},        {MomentsKernel::kPortable, "portable"},
    {MomentsKernel::kAvx2Fma, "avx2_fma"}, {MomentsKernel::kAvx512, "avx512"},
    {MomentsKernel::kScalar, "scalar"},
};

}  // namespace

EnumNames<MomentsKernel> moments_kernel_names() { return names(kMomentsKernelNames); }
const char* moments_kernel_name(MomentsKernel kernel) {
  return moments_kernel_names().name(resolve(kernel));
}
std::optional<MomentsKernel> moments_kernel_from_name(std::string_view name) {
  return moments_kernel_names().from_name(name);
}

const MomentsCalibration& moments_calibration() {
  static const MomentsCalibration c = calibrate();  // once, thread-safe
  return c;
}

PointMoments compute_moments(const Eigen::Ref<const Eigen::Matrix3Xd>& source,
                             const Eigen::Ref<const Eigen::Matrix3Xd>& target,
                             MomentsKernel kernel) {
  check_sizes(source.cols(), target.cols());
  // kAuto is resolved once (the CPU does not change), so no CPU check lies on the per-call path.
  static const MomentsKernel best = resolve(MomentsKernel::kAuto);
  MomentsKernel resolved = kernel == MomentsKernel::kAuto ? best : resolve(kernel);
  if (kernel == MomentsKernel::kAuto && resolved == MomentsKernel::kAvx512) {
    if (source.cols() < kAvx512MinPoints) {
      resolved = MomentsKernel::kAvx2Fma;  // small counts: the AVX2 loop is faster
    } else if (source.cols() >= kLargePoints) {
      resolved = moments_calibration().large;  // from memory: the loop measured fastest here
    }
  }
  return accumulate(source, target, nullptr, resolved);
}

}  // namespace detail

PointMoments compute_moments(const Eigen::Ref<const Eigen::Matrix3Xd>& source,
                             const Eigen::Ref<const Eigen::Matrix3Xd>& target) {
  return detail::compute_moments(source, target, detail::MomentsKernel::kAuto);
}

PointMoments compute_moments(const Eigen::Ref<const Eigen::Matrix3Xd>& source,
                             const Eigen::Ref<const Eigen::Matrix3Xd>& target,
                             const Eigen::Ref<const Eigen::VectorXd>& weights) {
  check_sizes(source.cols(), target.cols());
  if (weights.size() != source.cols()) {
    throw Error("compute_moments: " + std::to_string(weights.size()) + " weights for " +
                std::to_string(source.cols()) + " points");
  }
  return accumulate(source, target, weights.data(), detail::MomentsKernel::kScalar);
}

}  // namespace georient