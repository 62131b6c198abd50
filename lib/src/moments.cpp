#include "georient/moments.hpp"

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
  for (Eigen::Index i = first; i < n; ++i) {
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
