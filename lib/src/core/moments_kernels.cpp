// The vector kernels of the unit-weight moments pass (moments_internal.hpp): a portable two-lane
// loop and, on x86-64, an AVX2 + FMA and an AVX-512 loop, compiled with function-level target
// attributes. Each forms the same 27 sums as the scalar reference scalar_sums() (moments.cpp),
// only the order of the roundings differs; tests/moments_test.cpp checks them against it.
#include <algorithm>

#include "georient/moments.hpp"
#include "moments_internal.hpp"

#if GEORIENT_MOMENTS_AVX2
#include <immintrin.h>
#endif

namespace georient::moments_internal {

// Unit weights, portable: two points per step, one in each lane of a 2-vector (one SSE2
// register), which halves the scalar loop's instruction count per point.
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
    double w_sum = 0.0;
    Eigen::Index count = 0;
    bool finite = true;
    scalar_sums(p, ps_stride, q, qs_stride, nullptr, start, n, ps, qs, total, w_sum, count, finite);
  }
}

#if GEORIENT_MOMENTS_AVX2
// Unit weights, AVX2 + FMA: one point per step as a 4-vector (x, y, z, 1) of each set; each
// product row is one fused multiply-add with a broadcast coordinate. The 1 in the fourth lane
// makes the fourth lane of every row the plain sum of the broadcast coordinate (sum 1 * x_j), so
// nine accumulators carry all 27 sums and everything stays in the 16 registers (a spilled
// accumulator would chain every step through memory). The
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
  BlockedSums blocked(total);  // (at most kBlock points go to single_block_avx2() instead)
  for (Eigen::Index i = first; i < n; i += kBlock) {
    acc.clear();
    acc.run(p, ps_stride, q, qs_stride, i, std::min(n, i + kBlock), n, P, Q);
    blocked.add(acc.sums());
  }
  blocked.flush();
}

// Unit weights, AVX-512: eight points per step, for arrays stored x y z x y z ... (outer stride
// 3). The three 8-vectors of each array's 24 coordinates are transposed to x, y and z of the eight
// points (two two-source permutes per vector), shifted, and each of the 27 sums gets its own
// 8-lane accumulator: 12 permutes, 6 subtractions, 6 additions and 21 fused multiply-adds per eight
// points, against 19 operations per point in the AVX2 loop. 27 accumulators, 6 data vectors and
// 12 shift and index vectors do not fit the 32 registers: GCC reads the shifts, the indices and
// the data again as memory operands and spills two accumulators, which costs a load and a store
// per step but no time, because a step outlasts their store-to-load chains (docs/PERFORMANCE.md
// has the times, and the two-pass variant that was dropped). Every lane sums at most kBlock points
// (blocks of 8 * kBlock points), then the lanes are added in a tree: no running sum adds more than
// kBlock terms, as in the other loops. The last n % 8 points are read with masked loads (which do
// not fault on the lanes left out) and shifted with a zeroing mask, so the missing points' lanes
// are exactly 0 and add nothing.
struct Avx512Index {
  __m512i x1, x2, y1, y2, z1, z2;
};

// x, y, z of eight points from their 24 coordinates a (x0 y0 z0 x1 .. y2), b (z2 .. x5),
// c (y5 .. z7): the first permute gathers the lanes from a and b, the second those from c.
__attribute__((target("avx512f"), always_inline)) inline void transpose8(
    __m512d a, __m512d b, __m512d c, const Avx512Index& ix, __m512d& x, __m512d& y, __m512d& z) {
  x = _mm512_permutex2var_pd(_mm512_permutex2var_pd(a, ix.x1, b), ix.x2, c);
  y = _mm512_permutex2var_pd(_mm512_permutex2var_pd(a, ix.y1, b), ix.y2, c);
  z = _mm512_permutex2var_pd(_mm512_permutex2var_pd(a, ix.z1, b), ix.z2, c);
}

// The sum of the eight lanes, as a tree. (The zero-masking forms with a full mask are the same
// instructions; GCC 12 warns of an uninitialised value in the plain ones and in
// _mm512_reduce_add_pd.)
__attribute__((target("avx512f"), always_inline)) inline double sum8(__m512d a) {
  const __mmask8 all = 0xFF;
  a = _mm512_add_pd(a, _mm512_maskz_shuffle_f64x2(all, a, a, 0x4E));  // + the other 256 bits
  a = _mm512_add_pd(a, _mm512_maskz_shuffle_f64x2(all, a, a, 0xB1));  // + the next 128 bits
  a = _mm512_add_pd(a, _mm512_maskz_permute_pd(all, a, 0x55));        // + the other lane
  return _mm512_cvtsd_f64(a);
}

struct Avx512Shift {
  __m512d x, y, z;
};

// The 27 accumulators of the AVX-512 loop, in the order of Sums: sums of x, of y, rows of the
// cross sums y x^T, upper triangles of x x^T and y y^T. Named members, not an array: GCC keeps
// the members of a local copy in registers, but stores an array back on every step.
struct Avx512Sums {
  __m512d s0, s1, s2, t0, t1, t2;
  __m512d c00, c01, c02, c10, c11, c12, c20, c21, c22;
  __m512d a00, a01, a02, a11, a12, a22, b00, b01, b02, b11, b12, b22;

  __attribute__((target("avx512f"))) void clear() {
    s0 = s1 = s2 = t0 = t1 = t2 = _mm512_setzero_pd();
    c00 = c01 = c02 = c10 = c11 = c12 = c20 = c21 = c22 = _mm512_setzero_pd();
    a00 = a01 = a02 = a11 = a12 = a22 = b00 = b01 = b02 = b11 = b12 = b22 = _mm512_setzero_pd();
  }
  // Adds eight shifted point pairs: x, y, z of the sources, u, v, w of the targets.
  __attribute__((target("avx512f"), always_inline)) inline void add(__m512d x, __m512d y, __m512d z,
                                                                    __m512d u, __m512d v,
                                                                    __m512d w) {
    s0 = _mm512_add_pd(s0, x), s1 = _mm512_add_pd(s1, y), s2 = _mm512_add_pd(s2, z);
    t0 = _mm512_add_pd(t0, u), t1 = _mm512_add_pd(t1, v), t2 = _mm512_add_pd(t2, w);
    c00 = _mm512_fmadd_pd(u, x, c00), c01 = _mm512_fmadd_pd(u, y, c01);
    c02 = _mm512_fmadd_pd(u, z, c02), c10 = _mm512_fmadd_pd(v, x, c10);
    c11 = _mm512_fmadd_pd(v, y, c11), c12 = _mm512_fmadd_pd(v, z, c12);
    c20 = _mm512_fmadd_pd(w, x, c20), c21 = _mm512_fmadd_pd(w, y, c21);
    c22 = _mm512_fmadd_pd(w, z, c22);
    a00 = _mm512_fmadd_pd(x, x, a00), a01 = _mm512_fmadd_pd(x, y, a01);
    a02 = _mm512_fmadd_pd(x, z, a02), a11 = _mm512_fmadd_pd(y, y, a11);
    a12 = _mm512_fmadd_pd(y, z, a12), a22 = _mm512_fmadd_pd(z, z, a22);
    b00 = _mm512_fmadd_pd(u, u, b00), b01 = _mm512_fmadd_pd(u, v, b01);
    b02 = _mm512_fmadd_pd(u, w, b02), b11 = _mm512_fmadd_pd(v, v, b11);
    b12 = _mm512_fmadd_pd(v, w, b12), b22 = _mm512_fmadd_pd(w, w, b22);
  }
  // Points [i, stop): the whole steps of eight, then the last 1..7 points, whose lanes past the
  // array are loaded as 0 and kept at 0.
  __attribute__((target("avx512f"))) void run(const double* p, const double* q, Eigen::Index i,
                                              Eigen::Index stop, const Avx512Shift& P,
                                              const Avx512Shift& Q, const Avx512Index& ix) {
    // On a local copy, so the accumulators live in registers, not behind `this`.
    Avx512Sums local = *this;
    __m512d x, y, z, u, v, w;
    for (; i + 8 <= stop; i += 8) {
      const double* a = p + 3 * i;
      const double* b = q + 3 * i;
      transpose8(_mm512_loadu_pd(a), _mm512_loadu_pd(a + 8), _mm512_loadu_pd(a + 16), ix, x, y, z);
      transpose8(_mm512_loadu_pd(b), _mm512_loadu_pd(b + 8), _mm512_loadu_pd(b + 16), ix, u, v, w);
      local.add(_mm512_sub_pd(x, P.x), _mm512_sub_pd(y, P.y), _mm512_sub_pd(z, P.z),
                _mm512_sub_pd(u, Q.x), _mm512_sub_pd(v, Q.y), _mm512_sub_pd(w, Q.z));
    }
    if (i < stop) {
      const int c = static_cast<int>(3 * (stop - i));  // coordinates left, 3..21
      const __mmask8 m0 = static_cast<__mmask8>(c >= 8 ? 0xFF : (1u << c) - 1);
      const __mmask8 m1 = static_cast<__mmask8>(c >= 16 ? 0xFF : c <= 8 ? 0 : (1u << (c - 8)) - 1);
      const __mmask8 m2 = static_cast<__mmask8>(c <= 16 ? 0 : (1u << (c - 16)) - 1);
      const __mmask8 mp = static_cast<__mmask8>((1u << (stop - i)) - 1);  // lanes of real points
      const double* a = p + 3 * i;
      const double* b = q + 3 * i;
      // A vector with no coordinate left is loaded (mask 0: nothing read) from the step's start,
      // so no pointer past the end of the array is formed.
      const Eigen::Index o1 = m1 != 0 ? 8 : 0, o2 = m2 != 0 ? 16 : 0;
      transpose8(_mm512_maskz_loadu_pd(m0, a), _mm512_maskz_loadu_pd(m1, a + o1),
                 _mm512_maskz_loadu_pd(m2, a + o2), ix, x, y, z);
      transpose8(_mm512_maskz_loadu_pd(m0, b), _mm512_maskz_loadu_pd(m1, b + o1),
                 _mm512_maskz_loadu_pd(m2, b + o2), ix, u, v, w);
      local.add(_mm512_maskz_sub_pd(mp, x, P.x), _mm512_maskz_sub_pd(mp, y, P.y),
                _mm512_maskz_sub_pd(mp, z, P.z), _mm512_maskz_sub_pd(mp, u, Q.x),
                _mm512_maskz_sub_pd(mp, v, Q.y), _mm512_maskz_sub_pd(mp, w, Q.z));
    }
    *this = local;
  }
  __attribute__((target("avx512f"))) Sums sums() const {
    const __m512d acc[27] = {s0,  s1,  s2,  t0,  t1,  t2,  c00, c01, c02, c10, c11, c12, c20, c21,
                             c22, a00, a01, a02, a11, a12, a22, b00, b01, b02, b11, b12, b22};
    Sums block;
    for (int k = 0; k < 27; ++k) block.v[k] = sum8(acc[k]);
    return block;
  }
};

__attribute__((target("avx512f"))) void unweighted_avx512(const double* p, const double* q,
                                                          Eigen::Index first, Eigen::Index n,
                                                          const Eigen::Vector3d& ps,
                                                          const Eigen::Vector3d& qs, Sums& total) {
  const Avx512Shift P = {_mm512_set1_pd(ps(0)), _mm512_set1_pd(ps(1)), _mm512_set1_pd(ps(2))};
  const Avx512Shift Q = {_mm512_set1_pd(qs(0)), _mm512_set1_pd(qs(1)), _mm512_set1_pd(qs(2))};
  // Lane indices into (a, b) = 0..15, then into (first result, c); x sits at 0, 3, .., 21 of 24.
  const Avx512Index ix = {
      _mm512_setr_epi64(0, 3, 6, 9, 12, 15, 0, 0), _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 10, 13),
      _mm512_setr_epi64(1, 4, 7, 10, 13, 0, 0, 0), _mm512_setr_epi64(0, 1, 2, 3, 4, 8, 11, 14),
      _mm512_setr_epi64(2, 5, 8, 11, 14, 0, 0, 0), _mm512_setr_epi64(0, 1, 2, 3, 4, 9, 12, 15)};
  Avx512Sums acc;
  if (n - first <= 8 * kBlock) {  // one block: its sums are the totals
    acc.clear();
    acc.run(p, q, first, n, P, Q, ix);
    total = acc.sums();
    return;
  }
  BlockedSums blocked(total);
  for (Eigen::Index i = first; i < n; i += 8 * kBlock) {
    acc.clear();
    acc.run(p, q, i, std::min(n, i + 8 * kBlock), P, Q, ix);
    blocked.add(acc.sums());
  }
  blocked.flush();
}

// Lanes 0-2 of v to d[0..2].
__attribute__((target("avx2,fma"), always_inline)) inline void store3(double* d, __m256d v) {
  _mm_storeu_pd(d, _mm256_castpd256_pd128(v));
  _mm_store_sd(d + 2, _mm256_extractf128_pd(v, 1));
}
// Lanes 0-2 of three vectors as the columns of a column-major 3x3 matrix: each full store's
// lane 3 lands on the next column's first element, which the next store then writes.
__attribute__((target("avx2,fma"), always_inline)) inline void store_columns(double* d, __m256d c0,
                                                                             __m256d c1,
                                                                             __m256d c2) {
  _mm256_storeu_pd(d, c0);
  _mm256_storeu_pd(d + 3, c1);
  store3(d + 6, c2);
}
// A column-major 3x3 scatter made exactly symmetric: the upper triangle copied to the lower.
inline void mirror_upper(double* d) { d[1] = d[3], d[2] = d[6], d[5] = d[7]; }

// At most kBlock unit-weight points (every small problem) straight into `m`: the nine
// accumulators are finalised in registers, with no trip through Sums, which costs more than the
// loop itself at small N. Accumulators (lane 3 carries the plain sums, as in Avx2Sums):
//   c_i = sum x_i (y, 1): column i of the shifted cross sum y x^T, and sum x_i;
//   a_j = sum x_j (x, 1): column j of sum x x^T, and sum x_j;  b_j the same for y.
// Centring as in accumulate(): column i of M is c_i - (sum y) (sum x_i) / W, and so on.
__attribute__((target("avx2,fma"))) void single_block_avx2(const double* p, Eigen::Index ps_stride,
                                                           const double* q, Eigen::Index qs_stride,
                                                           Eigen::Index n, PointMoments& m) {
  const __m256i first3 = _mm256_set_epi64x(0, -1, -1, -1);
  const __m256d one = _mm256_set1_pd(1.0);
  const __m256d P = _mm256_maskload_pd(p, first3);  // the reference points, lane 3 = 0
  const __m256d Q = _mm256_maskload_pd(q, first3);
  __m256d c0 = _mm256_setzero_pd(), c1 = c0, c2 = c0, a0 = c0, a1 = c0, a2 = c0, b0 = c0, b1 = c0,
          b2 = c0;
  // Full loads read the next column's first coordinate into lane 3 (replaced by the blend); the
  // last point, whose lane 3 would lie past the array, is read with a masked load.
  for (Eigen::Index i = 0; i < n; ++i) {
    const __m256d pi = i + 1 < n ? _mm256_loadu_pd(p + i * ps_stride)
                                 : _mm256_maskload_pd(p + i * ps_stride, first3);
    const __m256d qi = i + 1 < n ? _mm256_loadu_pd(q + i * qs_stride)
                                 : _mm256_maskload_pd(q + i * qs_stride, first3);
    const __m256d x = _mm256_blend_pd(_mm256_sub_pd(pi, P), one, 0x8);
    const __m256d y = _mm256_blend_pd(_mm256_sub_pd(qi, Q), one, 0x8);
    const __m256d x0 = _mm256_permute4x64_pd(x, 0x00), x1 = _mm256_permute4x64_pd(x, 0x55),
                  x2 = _mm256_permute4x64_pd(x, 0xAA);
    c0 = _mm256_fmadd_pd(y, x0, c0), c1 = _mm256_fmadd_pd(y, x1, c1);
    c2 = _mm256_fmadd_pd(y, x2, c2);
    a0 = _mm256_fmadd_pd(x, x0, a0), a1 = _mm256_fmadd_pd(x, x1, a1);
    a2 = _mm256_fmadd_pd(x, x2, a2);
    b0 = _mm256_fmadd_pd(y, _mm256_permute4x64_pd(y, 0x00), b0);
    b1 = _mm256_fmadd_pd(y, _mm256_permute4x64_pd(y, 0x55), b1);
    b2 = _mm256_fmadd_pd(y, _mm256_permute4x64_pd(y, 0xAA), b2);
  }
  const double w = static_cast<double>(n);
  m.num_points = n;
  m.weight_sum = w;
  store3(m.source_reference.data(), P);
  store3(m.target_reference.data(), Q);
  // (sum x_0, sum x_1, sum x_2, W) from the fourth lanes of a_j (and of b_j for y).
  const __m256d wv = _mm256_set1_pd(w);
  const __m256d sx =
      _mm256_permute2f128_pd(_mm256_unpackhi_pd(a0, a1), _mm256_unpackhi_pd(a2, wv), 0x31);
  const __m256d sy =
      _mm256_permute2f128_pd(_mm256_unpackhi_pd(b0, b1), _mm256_unpackhi_pd(b2, wv), 0x31);
  store3(m.shifted_source_sum.data(), sx);
  store3(m.shifted_target_sum.data(), sy);
  store_columns(m.shifted_cross.data(), c0, c1, c2);
  store_columns(m.shifted_source_scatter.data(), a0, a1, a2);
  store_columns(m.shifted_target_scatter.data(), b0, b1, b2);
  // NaN and infinity propagate into the sums (and P, Q); x * 0 is 0 only for finite x.
  const __m256d zero = _mm256_setzero_pd();
  const __m256d all =
      _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(_mm256_add_pd(c0, c1), _mm256_add_pd(c2, a0)),
                                  _mm256_add_pd(_mm256_add_pd(a1, a2), _mm256_add_pd(b0, b1))),
                    _mm256_add_pd(b2, _mm256_add_pd(P, Q)));
  m.finite = _mm256_movemask_pd(_mm256_cmp_pd(_mm256_mul_pd(all, zero), zero, _CMP_EQ_OQ)) == 0xF;
  if (!m.finite) return;
  const __m256d dp = _mm256_div_pd(sx, wv);  // (p̄ - p_ref, 1)
  const __m256d dq = _mm256_div_pd(sy, wv);
  store3(m.source_centroid.data(), _mm256_add_pd(P, dp));
  store3(m.target_centroid.data(), _mm256_add_pd(Q, dq));
  const __m256d dp0 = _mm256_permute4x64_pd(dp, 0x00), dp1 = _mm256_permute4x64_pd(dp, 0x55),
                dp2 = _mm256_permute4x64_pd(dp, 0xAA);
  const __m256d dq0 = _mm256_permute4x64_pd(dq, 0x00), dq1 = _mm256_permute4x64_pd(dq, 0x55),
                dq2 = _mm256_permute4x64_pd(dq, 0xAA);
  store_columns(m.cross_covariance.data(), _mm256_fnmadd_pd(sy, dp0, c0),
                _mm256_fnmadd_pd(sy, dp1, c1), _mm256_fnmadd_pd(sy, dp2, c2));
  store_columns(m.source_scatter.data(), _mm256_fnmadd_pd(sx, dp0, a0),
                _mm256_fnmadd_pd(sx, dp1, a1), _mm256_fnmadd_pd(sx, dp2, a2));
  store_columns(m.target_scatter.data(), _mm256_fnmadd_pd(sy, dq0, b0),
                _mm256_fnmadd_pd(sy, dq1, b1), _mm256_fnmadd_pd(sy, dq2, b2));
  mirror_upper(m.source_scatter.data());
  mirror_upper(m.target_scatter.data());
}

bool cpu_has_avx512() {
  static const bool has = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512f");
  }();
  return has;
}

bool cpu_has_avx2_fma() {
  static const bool has = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  }();
  return has;
}
#endif

}  // namespace georient::moments_internal
