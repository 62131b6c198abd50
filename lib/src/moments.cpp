#include "georient/moments.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "georient/error.hpp"

namespace georient {
namespace {

void check_sizes(Eigen::Index source_cols, Eigen::Index target_cols) {
  if (source_cols != target_cols) {
    throw Error("compute_moments: source has " + std::to_string(source_cols) +
                " points but target has " + std::to_string(target_cols));
  }
}

// The single pass. `Weighted` selects w_i from the array or 1. The 27 sums live in locals so the
// compiler keeps them in registers; nothing is allocated or copied.
template <bool Weighted>
PointMoments accumulate(const Eigen::Ref<const Eigen::Matrix3Xd>& source,
                        const Eigen::Ref<const Eigen::Matrix3Xd>& target, const double* weights) {
  PointMoments m;
  const Eigen::Index n = source.cols();
  Eigen::Index first = 0;
  if constexpr (Weighted) {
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

  double w_sum = 0.0;
  Eigen::Index count = 0;
  double sp0 = 0, sp1 = 0, sp2 = 0, sq0 = 0, sq1 = 0, sq2 = 0;
  double c00 = 0, c01 = 0, c02 = 0, c10 = 0, c11 = 0, c12 = 0, c20 = 0, c21 = 0, c22 = 0;
  double a00 = 0, a01 = 0, a02 = 0, a11 = 0, a12 = 0, a22 = 0;
  double b00 = 0, b01 = 0, b02 = 0, b11 = 0, b12 = 0, b22 = 0;
  const double* p = source.data();
  const double* q = target.data();
  const Eigen::Index ps_stride = source.outerStride();
  const Eigen::Index qs_stride = target.outerStride();
  Eigen::Index start = first;
  if constexpr (!Weighted) {
    // Two points per step, one in each lane of a 2-vector (one SSE2 register): the scalar loop
    // is bound by its ~50 flops per point, this one nearly by memory bandwidth (PERFORMANCE.md).
    // The lanes are flushed into the totals every kBlock pairs, so no running sum adds more than
    // kBlock + N / kBlock terms: the rounding grows like that, not like N (pairwise-style).
    using L = Eigen::Array2d;
    constexpr Eigen::Index kBlock = 256;
    const L P0 = L::Constant(ps(0)), P1 = L::Constant(ps(1)), P2 = L::Constant(ps(2));
    const L Q0 = L::Constant(qs(0)), Q1 = L::Constant(qs(1)), Q2 = L::Constant(qs(2));
    double* totals[27] = {&sp0, &sp1, &sp2, &sq0, &sq1, &sq2, &c00, &c01, &c02,
                          &c10, &c11, &c12, &c20, &c21, &c22, &a00, &a01, &a02,
                          &a11, &a12, &a22, &b00, &b01, &b02, &b11, &b12, &b22};
    while (start + 2 <= n) {
      L s[27];
      for (L& a : s) a.setZero();
      const Eigen::Index stop = std::min(n - 1, start + 2 * kBlock);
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
      for (int k = 0; k < 27; ++k) *totals[k] += s[k](0) + s[k](1);
    }
    count = start - first;
    w_sum = static_cast<double>(count);
  }
  for (Eigen::Index i = start; i < n; ++i) {
    double w = 1.0;
    if constexpr (Weighted) {
      w = weights[i];
      if (!(w > 0.0)) {
        if (w < 0.0) {
          throw Error("compute_moments: weight " + std::to_string(i) + " is negative (" +
                      std::to_string(w) + ")");
        }
        if (std::isnan(w)) m.finite = false;
        continue;  // a zero weight removes the point exactly
      }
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
    sp0 += wx0, sp1 += wx1, sp2 += wx2;
    sq0 += wy0, sq1 += wy1, sq2 += wy2;
    c00 += wy0 * x0, c01 += wy0 * x1, c02 += wy0 * x2;
    c10 += wy1 * x0, c11 += wy1 * x1, c12 += wy1 * x2;
    c20 += wy2 * x0, c21 += wy2 * x1, c22 += wy2 * x2;
    a00 += wx0 * x0, a01 += wx0 * x1, a02 += wx0 * x2;
    a11 += wx1 * x1, a12 += wx1 * x2, a22 += wx2 * x2;
    b00 += wy0 * y0, b01 += wy0 * y1, b02 += wy0 * y2;
    b11 += wy1 * y1, b12 += wy1 * y2, b22 += wy2 * y2;
  }

  m.num_points = count;
  m.weight_sum = w_sum;
  m.shifted_source_sum << sp0, sp1, sp2;
  m.shifted_target_sum << sq0, sq1, sq2;
  m.shifted_cross << c00, c01, c02, c10, c11, c12, c20, c21, c22;
  m.shifted_source_scatter << a00, a01, a02, a01, a11, a12, a02, a12, a22;
  m.shifted_target_scatter << b00, b01, b02, b01, b11, b12, b02, b12, b22;
  // NaN and infinity propagate into the sums, so one check at the end finds any bad coordinate.
  m.finite = m.finite && std::isfinite(w_sum) && ps.allFinite() && qs.allFinite() &&
             m.shifted_cross.allFinite() && m.shifted_source_scatter.allFinite() &&
             m.shifted_target_scatter.allFinite();
  if (!m.finite || !(w_sum > 0.0)) return m;

  // Centred sums from shifted ones: sum w (x - x̄)(y - ȳ)^T = sum w x y^T - (sum w x)(sum w y)^T /
  // W.
  const Eigen::Vector3d dp = m.shifted_source_sum / w_sum;
  const Eigen::Vector3d dq = m.shifted_target_sum / w_sum;
  m.source_centroid = ps + dp;
  m.target_centroid = qs + dq;
  m.cross_covariance = m.shifted_cross - m.shifted_target_sum * dp.transpose();
  m.source_scatter = m.shifted_source_scatter - m.shifted_source_sum * dp.transpose();
  m.target_scatter = m.shifted_target_scatter - m.shifted_target_sum * dq.transpose();
  // Re-symmetrise: the two products above round differently in their two triangles.
  m.source_scatter = 0.5 * (m.source_scatter + m.source_scatter.transpose()).eval();
  m.target_scatter = 0.5 * (m.target_scatter + m.target_scatter.transpose()).eval();
  return m;
}

}  // namespace

PointMoments compute_moments(const Eigen::Ref<const Eigen::Matrix3Xd>& source,
                             const Eigen::Ref<const Eigen::Matrix3Xd>& target) {
  check_sizes(source.cols(), target.cols());
  return accumulate<false>(source, target, nullptr);
}

PointMoments compute_moments(const Eigen::Ref<const Eigen::Matrix3Xd>& source,
                             const Eigen::Ref<const Eigen::Matrix3Xd>& target,
                             const Eigen::Ref<const Eigen::VectorXd>& weights) {
  check_sizes(source.cols(), target.cols());
  if (weights.size() != source.cols()) {
    throw Error("compute_moments: " + std::to_string(weights.size()) + " weights for " +
                std::to_string(source.cols()) + " points");
  }
  return accumulate<true>(source, target, weights.data());
}

}  // namespace georient
