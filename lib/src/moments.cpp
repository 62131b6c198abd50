#include "georient/moments.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "georient/error.hpp"

// The AVX2 + FMA kernel is compiled for x86-64 with GCC or Clang (function-level target
// attribute, so the rest of the build stays portable) and chosen at run time by CPU check.
#if (defined(__x86_64__) || defined(_M_X64)) && (defined(__GNUC__) || defined(__clang__))
#define GEORIENT_MOMENTS_AVX2 1
#include <immintrin.h>
#else
#define GEORIENT_MOMENTS_AVX2 0
#endif

namespace georient {
namespace {

void check_sizes(Eigen::Index source_cols, Eigen::Index target_cols) {
  if (source_cols != target_cols) {
    throw Error("compute_moments: source has " + std::to_string(source_cols) +
                " points but target has " + std::to_string(target_cols));
  }
}

// The 27 raw sums of one pass over the shifted coordinates x = p - p_ref, y = q - q_ref:
// sum x (3), sum y (3), sum y x^T row by row (9), the upper triangle of sum x x^T (00 01 02 11
// 12 22) and of sum y y^T.
struct Sums {
  double v[27] = {};
};
enum : int { kSx = 0, kSy = 3, kCross = 6, kSp = 15, kSq = 21 };

// Blocked summation: the loops sum at most kBlock points into fresh accumulators, each block's
// sums go into a running sum of at most kBlock blocks, and only those into the totals. No running
// sum adds more than kBlock terms (or N / kBlock^2 at the top), so the rounding of the 1e6-point
// sums stays at a few hundred ulp instead of growing with N.
constexpr Eigen::Index kBlock = 256;

class BlockedSums {
 public:
  explicit BlockedSums(Sums& total) : total_(total) {}
  BlockedSums(const BlockedSums&) = delete;
  BlockedSums& operator=(const BlockedSums&) = delete;
  // Adds the 27 sums of one block; call flush() after the last.
  void add(const Sums& block) {
    for (int k = 0; k < 27; ++k) mid_.v[k] += block.v[k];
    if (++blocks_ == kBlock) flush();
  }
  void flush() {
    for (int k = 0; k < 27; ++k) total_.v[k] += mid_.v[k];
    mid_ = Sums();
    blocks_ = 0;
  }

 private:
  Sums& total_;
  Sums mid_;
  Eigen::Index blocks_ = 0;
};

// Unit weights, portable: two points per step, one in each lane of a 2-vector (one SSE2
// register). The scalar loop is bound by its ~50 flops per point, this one less so.
void unweighted_portable(const double* p, Eigen::Index ps_stride, const double* q,
                         Eigen::Index qs_stride, Eigen::Index first, Eigen::Index n,
                         const Eigen::Vector3d& ps, const Eigen::Vector3d& qs, Sums& total) {
  using L = Eigen::Array2d;
  const L P0 = L::Constant(ps(0)), P1 = L::Constant(ps(1)), P2 = L::Constant(ps(2));
  const L Q0 = L::Constant(qs(0)), Q1 = L::Constant(qs(1)), Q2 = L::Constant(qs(2));
  Eigen::Index start = first;
  BlockedSums blocked(total);
  while (start + 2 <= n) {
    L s[27];
    for (L& a : s) a.setZero();
    const Eigen::Index stop = std::min(n - 1, start + kBlock);
    for (; start < stop; start += 2) {
      const double* a = p + start * ps_stride;
      const double* b = q + start * qs_stride;
      const double* a1 = a + ps_stride;
      const double* b1 = b + qs_stride;
      const L x0 = L(a[0], a1[0]) - P0, x1 = L(a[1], a1[1]) - P1, x2 = L(a[2], a1[2]) - P2;
      const L y0 = L(b[0], b1[0]) - Q0, y1 = L(b[1], b1[1]) - Q1, y2 = L(b[2], b1[2]) - Q2;
      s[0] += x0, s[1] += x1, s[2] += x2, s[3] += y0, s[4] += y1, s[5] += y2;
      s[6] += y0 * x0, s[7] += y0 * x1, s[8] += y0 * x2;
      s[9] += y1 * x0, s[10] += y1 * x1, s[11] += y1 * x2;
      s[12] += y2 * x0, s[13] += y2 * x1, s[14] += y2 * x2;
      s[15] += x0 * x0, s[16] += x0 * x1, s[17] += x0 * x2;
      s[18] += x1 * x1, s[19] += x1 * x2, s[20] += x2 * x2;
      s[21] += y0 * y0, s[22] += y0 * y1, s[23] += y0 * y2;
      s[24] += y1 * y1, s[25] += y1 * y2, s[26] += y2 * y2;
    }
    Sums block;
    for (int k = 0; k < 27; ++k) block.v[k] = s[k](0) + s[k](1);
    blocked.add(block);
  }
  blocked.flush();
  if (start < n) {  // an odd count leaves one point
    const double* a = p + start * ps_stride;
    const double* b = q + start * qs_stride;
    const double x[3] = {a[0] - ps(0), a[1] - ps(1), a[2] - ps(2)};
    const double y[3] = {b[0] - qs(0), b[1] - qs(1), b[2] - qs(2)};
    int k = kSp;
    int l = kSq;
    for (int j = 0; j < 3; ++j) {
      total.v[kSx + j] += x[j];
      total.v[kSy + j] += y[j];
      for (int i = 0; i < 3; ++i) total.v[kCross + 3 * j + i] += y[j] * x[i];
      for (int i = j; i < 3; ++i) total.v[k++] += x[j] * x[i], total.v[l++] += y[j] * y[i];
    }
  }
}

#if GEORIENT_MOMENTS_AVX2
// Unit weights, AVX2 + FMA: one point per step as a 4-vector (x, y, z, 1) of each set; each
// product row is one fused multiply-add with a broadcast coordinate. The 1 in the fourth lane
// makes the fourth lane of every row the plain sum of the broadcast coordinate (sum 1 * x_j), so
// nine accumulators carry all 27 sums and everything stays in the 16 registers (a spilled
// accumulator would chain every step through memory, twice as slow; docs/PERFORMANCE.md). The
// loads read the next column's first coordinate into the fourth lane, which the blend replaces;
// the last point, whose fourth lane would lie past the array, is loaded element by element.
struct Avx2Sums {
  __m256d c0, c1, c2, a0, a1, a2, b0, b1, b2;

  __attribute__((target("avx2,fma"))) void clear() {
    c0 = c1 = c2 = a0 = a1 = a2 = b0 = b1 = b2 = _mm256_setzero_pd();
  }
  // Points [i, stop) of n.
  __attribute__((target("avx2,fma"))) void run(const double* p, Eigen::Index ps_stride,
                                               const double* q, Eigen::Index qs_stride,
                                               Eigen::Index i, Eigen::Index stop, Eigen::Index n,
                                               __m256d P, __m256d Q) {
    // On a local copy, so the accumulators live in registers, not behind `this`.
    Avx2Sums local = *this;
    const Eigen::Index body = std::min(stop, n - 1);
    for (; i < body; ++i) {
      local.add(_mm256_loadu_pd(p + i * ps_stride), _mm256_loadu_pd(q + i * qs_stride), P, Q);
    }
    if (i < stop) {  // i == n - 1
      const double* a = p + i * ps_stride;
      const double* b = q + i * qs_stride;
      local.add(_mm256_set_pd(0.0, a[2], a[1], a[0]), _mm256_set_pd(0.0, b[2], b[1], b[0]), P, Q);
    }
    *this = local;
  }
  // One point: p, q as loaded (lanes 0-2), shifted by P, Q; the fourth lanes set to 1.
  __attribute__((target("avx2,fma"), always_inline)) inline void add(__m256d p, __m256d q,
                                                                     __m256d P, __m256d Q) {
    const __m256d one = _mm256_set1_pd(1.0);
    const __m256d x = _mm256_blend_pd(_mm256_sub_pd(p, P), one, 0x8);
    const __m256d y = _mm256_blend_pd(_mm256_sub_pd(q, Q), one, 0x8);
    c0 = _mm256_fmadd_pd(x, _mm256_permute4x64_pd(y, 0x00), c0);  // y0 (x0, x1, x2, 1)
    c1 = _mm256_fmadd_pd(x, _mm256_permute4x64_pd(y, 0x55), c1);
    c2 = _mm256_fmadd_pd(x, _mm256_permute4x64_pd(y, 0xAA), c2);
    a0 = _mm256_fmadd_pd(x, _mm256_permute4x64_pd(x, 0x00), a0);  // x0 (x0, x1, x2, 1)
    a1 = _mm256_fmadd_pd(x, _mm256_permute4x64_pd(x, 0x55), a1);
    a2 = _mm256_fmadd_pd(x, _mm256_permute4x64_pd(x, 0xAA), a2);
    b0 = _mm256_fmadd_pd(y, _mm256_permute4x64_pd(y, 0x00), b0);
    b1 = _mm256_fmadd_pd(y, _mm256_permute4x64_pd(y, 0x55), b1);
    b2 = _mm256_fmadd_pd(y, _mm256_permute4x64_pd(y, 0xAA), b2);
  }
  __attribute__((target("avx2,fma"))) Sums sums() const {
    Sums block;
    double lanes[9][4];
    const __m256d acc[9] = {c0, c1, c2, a0, a1, a2, b0, b1, b2};
    for (int k = 0; k < 9; ++k) _mm256_storeu_pd(lanes[k], acc[k]);
    for (int j = 0; j < 3; ++j) {
      block.v[kSx + j] = lanes[3 + j][3];  // sum x_j: the fourth lane of row j of sum x x^T
      block.v[kSy + j] = lanes[6 + j][3];
      for (int k = 0; k < 3; ++k) block.v[kCross + 3 * j + k] = lanes[j][k];
    }
    const int upper[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
    for (int k = 0; k < 6; ++k) {
      block.v[kSp + k] = lanes[3 + upper[k][0]][upper[k][1]];
      block.v[kSq + k] = lanes[6 + upper[k][0]][upper[k][1]];
    }
    return block;
  }
};

__attribute__((target("avx2,fma"))) void unweighted_avx2(const double* p, Eigen::Index ps_stride,
                                                         const double* q, Eigen::Index qs_stride,
                                                         Eigen::Index first, Eigen::Index n,
                                                         const Eigen::Vector3d& ps,
                                                         const Eigen::Vector3d& qs, Sums& total) {
  const __m256d P = _mm256_set_pd(0.0, ps(2), ps(1), ps(0));
  const __m256d Q = _mm256_set_pd(0.0, qs(2), qs(1), qs(0));
  Avx2Sums acc;
  acc.clear();
  if (n - first <= kBlock) {  // one block (every small problem): its sums are the totals
    acc.run(p, ps_stride, q, qs_stride, first, n, n, P, Q);
    total = acc.sums();
    return;
  }
  BlockedSums blocked(total);
  for (Eigen::Index i = first; i < n; i += kBlock) {
    acc.clear();
    acc.run(p, ps_stride, q, qs_stride, i, std::min(n, i + kBlock), n, P, Q);
    blocked.add(acc.sums());
  }
  blocked.flush();
}

bool cpu_has_avx2_fma() {
  static const bool has = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  }();
  return has;
}
#endif

// Per-point weights: a scalar loop, because a zero weight must skip a point exactly (NaN
// coordinates included) and a negative one must be reported with its index.
void weighted(const double* p, Eigen::Index ps_stride, const double* q, Eigen::Index qs_stride,
              const double* weights, Eigen::Index first, Eigen::Index n, const Eigen::Vector3d& ps,
              const Eigen::Vector3d& qs, Sums& total, double& w_sum, Eigen::Index& count,
              bool& finite) {
  double* t = total.v;
  for (Eigen::Index i = first; i < n; ++i) {
    const double w = weights[i];
    if (!(w > 0.0)) {
      if (w < 0.0) {
        throw Error("compute_moments: weight " + std::to_string(i) + " is negative (" +
                    std::to_string(w) + ")");
      }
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
    t[0] += wx0, t[1] += wx1, t[2] += wx2, t[3] += wy0, t[4] += wy1, t[5] += wy2;
    t[6] += wy0 * x0, t[7] += wy0 * x1, t[8] += wy0 * x2;
    t[9] += wy1 * x0, t[10] += wy1 * x1, t[11] += wy1 * x2;
    t[12] += wy2 * x0, t[13] += wy2 * x1, t[14] += wy2 * x2;
    t[15] += wx0 * x0, t[16] += wx0 * x1, t[17] += wx0 * x2;
    t[18] += wx1 * x1, t[19] += wx1 * x2, t[20] += wx2 * x2;
    t[21] += wy0 * y0, t[22] += wy0 * y1, t[23] += wy0 * y2;
    t[24] += wy1 * y1, t[25] += wy1 * y2, t[26] += wy2 * y2;
  }
}

// The single pass. weights == nullptr means unit weights (then `kernel` picks the loop).
PointMoments accumulate(const Eigen::Ref<const Eigen::Matrix3Xd>& source,
                        const Eigen::Ref<const Eigen::Matrix3Xd>& target, const double* weights,
                        detail::MomentsKernel kernel) {
  PointMoments m;
  const Eigen::Index n = source.cols();
  Eigen::Index first = 0;
  if (weights != nullptr) {
    while (first < n && !(weights[first] > 0.0)) {
      if (weights[first] < 0.0) {
        throw Error("compute_moments: weight " + std::to_string(first) + " is negative (" +
                    std::to_string(weights[first]) + ")");
      }
      if (std::isnan(weights[first])) m.finite = false;
      ++first;
    }
  }
  if (first == n) return m;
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
  if (weights != nullptr) {
    weighted(p, p_stride, q, q_stride, weights, first, n, ps, qs, sums, w_sum, count, m.finite);
  } else {
    if (kernel == detail::MomentsKernel::kAvx2Fma) {
#if GEORIENT_MOMENTS_AVX2
      unweighted_avx2(p, p_stride, q, q_stride, first, n, ps, qs, sums);
#endif
    } else {
      unweighted_portable(p, p_stride, q, q_stride, first, n, ps, qs, sums);
    }
    count = n - first;
    w_sum = static_cast<double>(count);
  }

  // Everything below writes the members' storage directly (Eigen matrices are column-major):
  // at N = 4 this part costs as much as the loop, and Eigen's small-matrix expressions more.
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

detail::MomentsKernel resolve(detail::MomentsKernel kernel) {
  if (kernel == detail::MomentsKernel::kAuto) {
    return detail::moments_kernel_available(detail::MomentsKernel::kAvx2Fma)
               ? detail::MomentsKernel::kAvx2Fma
               : detail::MomentsKernel::kPortable;
  }
  if (!detail::moments_kernel_available(kernel)) {
    throw Error("compute_moments: the requested kernel is not available on this CPU or build");
  }
  return kernel;
}

}  // namespace

namespace detail {

bool moments_kernel_available(MomentsKernel kernel) {
  switch (kernel) {
    case MomentsKernel::kAuto:
    case MomentsKernel::kPortable:
      return true;
    case MomentsKernel::kAvx2Fma:
#if GEORIENT_MOMENTS_AVX2
      return cpu_has_avx2_fma();
#else
      return false;
#endif
  }
  return false;
}

const char* moments_kernel_name(MomentsKernel kernel) {
  switch (resolve(kernel)) {
    case MomentsKernel::kAvx2Fma:
      return "avx2_fma";
    default:
      return "portable";
  }
}

PointMoments compute_moments(const Eigen::Ref<const Eigen::Matrix3Xd>& source,
                             const Eigen::Ref<const Eigen::Matrix3Xd>& target,
                             MomentsKernel kernel) {
  check_sizes(source.cols(), target.cols());
  return accumulate(source, target, nullptr, resolve(kernel));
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
  return accumulate(source, target, weights.data(), detail::MomentsKernel::kPortable);
}

}  // namespace georient
