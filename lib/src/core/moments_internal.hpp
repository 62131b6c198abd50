// Private to the moments pass (not installed): the 27 raw sums, their blocked summation, and the
// loops that form them: the scalar reference (moments.cpp) and the vector kernels
// (moments_kernels.cpp), chosen at run time by moments.cpp.
#pragma once

#include <Eigen/Core>

#include "georient/moments.hpp"

// The AVX2 + FMA and AVX-512 kernels are compiled for x86-64 with GCC or Clang (function-level
// target attributes, so the rest of the build stays portable) and chosen at run time by CPU check.
#if (defined(__x86_64__) || defined(_M_X64)) && (defined(__GNUC__) || defined(__clang__))
#define GEORIENT_MOMENTS_AVX2 1
#else
#define GEORIENT_MOMENTS_AVX2 0
#endif

namespace georient::moments_internal {

// The 27 raw sums of one pass over the shifted coordinates x = p - p_ref, y = q - q_ref:
// sum x (3), sum y (3), sum y x^T row by row (9), the upper triangle of sum x x^T (00 01 02 11
// 12 22) and of sum y y^T.
struct Sums {
  double v[27] = {};
};
enum : int { kSx = 0, kSy = 3, kCross = 6, kSp = 15, kSq = 21 };

// Blocked summation: the loops sum at most kBlock points into each fresh accumulator (each lane
// of one, in the AVX-512 loop, whose blocks are therefore 8 * kBlock points long), each block's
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

/// The reference loop (moments.cpp): the 27 sums by their definition, one point at a time in
/// plain doubles, added to `total`; points [first, n) shifted by ps, qs. With weights == nullptr
/// every weight is 1 (detail::MomentsKernel::kScalar), else a zero weight skips its point exactly
/// (NaN coordinates included), a NaN weight clears `finite` and a negative one throws Error.
/// w_sum and count receive the weight and the number of the points summed.
void scalar_sums(const double* p, Eigen::Index ps_stride, const double* q, Eigen::Index qs_stride,
                 const double* weights, Eigen::Index first, Eigen::Index n,
                 const Eigen::Vector3d& ps, const Eigen::Vector3d& qs, Sums& total, double& w_sum,
                 Eigen::Index& count, bool& finite);

/// The vector kernels (moments_kernels.cpp), unit weights: the sums of points [first, n) shifted
/// by ps, qs, added to `total` in blocks of kBlock points. Any CPU: two points per step in
/// SSE2-width lanes.
void unweighted_portable(const double* p, Eigen::Index ps_stride, const double* q,
                         Eigen::Index qs_stride, Eigen::Index first, Eigen::Index n,
                         const Eigen::Vector3d& ps, const Eigen::Vector3d& qs, Sums& total);

#if GEORIENT_MOMENTS_AVX2
/// One point per step in 4-wide AVX2 registers with fused multiply-adds.
__attribute__((target("avx2,fma"))) void unweighted_avx2(const double* p, Eigen::Index ps_stride,
                                                         const double* q, Eigen::Index qs_stride,
                                                         Eigen::Index first, Eigen::Index n,
                                                         const Eigen::Vector3d& ps,
                                                         const Eigen::Vector3d& qs, Sums& total);
/// Eight points per step in 8-wide AVX-512 registers; arrays of outer stride 3 only.
__attribute__((target("avx512f"))) void unweighted_avx512(const double* p, const double* q,
                                                          Eigen::Index first, Eigen::Index n,
                                                          const Eigen::Vector3d& ps,
                                                          const Eigen::Vector3d& qs, Sums& total);
/// The whole pass for 1 <= n <= kBlock unit-weight points through the AVX2 loop, finalised in
/// registers straight into `m` (the reference points are the first points).
__attribute__((target("avx2,fma"))) void single_block_avx2(const double* p, Eigen::Index ps_stride,
                                                           const double* q, Eigen::Index qs_stride,
                                                           Eigen::Index n, PointMoments& m);
/// Run-time CPU checks, made once.
bool cpu_has_avx512();
bool cpu_has_avx2_fma();
#endif

}  // namespace georient::moments_internal
