// The methods of [L] (Lorusso, Eggert, Fisher 1995): Arun et al.'s SVD (§2.1), Horn et al.'s
// orthonormal matrix (§2.2), Horn's unit quaternion (§2.3) with its fast path by the
// characteristic quartic, and Walker et al.'s dual quaternion (§2.4). Notation in
// closed_form_internal.hpp.
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "closed_form_internal.hpp"
#include "georient/error.hpp"

namespace georient {
namespace closed_form_internal {
namespace {

// 4x4 matrices of quaternion multiplication, quaternions stored vector part first, [v; v0], as
// in Walker et al.: Q(a) b = a ⊗ b and W(a) b = b ⊗ a (Hamilton product).
Eigen::Matrix4d quat_left(const Eigen::Vector3d& v, double v0 = 0.0) {
  Eigen::Matrix4d m;
  m << v0, -v(2), v(1), v(0),  //
      v(2), v0, -v(0), v(1),   //
      -v(1), v(0), v0, v(2),   //
      -v(0), -v(1), -v(2), v0;
  return m;
}
Eigen::Matrix4d quat_right(const Eigen::Vector3d& v, double v0 = 0.0) {
  Eigen::Matrix4d m;
  m << v0, v(2), -v(1), v(0),  //
      -v(2), v0, v(0), v(1),   //
      v(1), -v(0), v0, v(2),   //
      -v(0), -v(1), -v(2), v0;
  return m;
}

// sum_i w_i Q(a_i)^t W(b_i) for a bilinear sum given as C = sum_i w_i a_i b_i^t: Q^t W is bilinear
// in (a, b), so the sum needs only C.
Eigen::Matrix4d sum_qt_w(const Eigen::Matrix3d& c) {
  Eigen::Matrix4d s = Eigen::Matrix4d::Zero();
  for (int j = 0; j < 3; ++j) {
    const Eigen::Matrix4d qt = quat_left(Eigen::Vector3d::Unit(j)).transpose();
    for (int k = 0; k < 3; ++k) s += c(j, k) * qt * quat_right(Eigen::Vector3d::Unit(k));
  }
  return s;
}

// with these in registers: a Matrix4d written element by element and read back as vectors
// stalls on store forwarding (docs/PERFORMANCE.md).
struct Sym4 {
  double a00, a01, a02, a03, a11, a12, a13, a22, a23, a33;

  Eigen::Vector4d operator*(const Eigen::Vector4d& v) const {
    return {a00 * v(0) + a01 * v(1) + a02 * v(2) + a03 * v(3),
            a01 * v(0) + a11 * v(1) + a12 * v(2) + a13 * v(3),
            a02 * v(0) + a12 * v(1) + a22 * v(2) + a23 * v(3),
            a03 * v(0) + a13 * v(1) + a23 * v(2) + a33 * v(3)};
  }
  double squared_norm() const {  // Frobenius
    return a00 * a00 + a11 * a11 + a22 * a22 + a33 * a33 +
           2.0 * (a01 * a01 + a02 * a02 + a03 * a03 + a12 * a12 + a13 * a13 + a23 * a23);
  }
  Eigen::Matrix4d matrix() const {
    Eigen::Matrix4d k;
    k << a00, a01, a02, a03, a01, a11, a12, a13, a02, a12, a22, a23, a03, a13, a23, a33;
    return k;
  }
};

// The eigenvector of a simple eigenvalue lambda1 of a symmetric 4x4 K, given lambda ~ lambda1:
// from the adjugate of A = K - lambda I. With (lambda_i, u_i) the eigen-pairs of K,
// adj A = sum_i prod_{k != i} (lambda_k - lambda) u_i u_i^t, whose first term is c u_1 u_1^t and
// whose others carry the factor lambda1 - lambda: a column of adj A is u_1 up to a relative error
// |lambda1 - lambda| / gap, and multiplying it by adj A once more (a step of inverse iteration,
// adj A being det A times the inverse) squares that error. One step suffices wherever the first
// column is good to ~1e-7 (the root's rounding over the eigen-gap): the square is then below the
// residual test of top_eigenpair_quartic(), which hands every other case to the general solver.
// The vector is then as accurate as its cofactors (eps sigma1 / sigma2 of M, the accuracy of a
// general symmetric eigen-solver; measured: more accurate than Eigen's on random sets). The
// column is that of the largest diagonal cofactor (|c| u_1j^2 largest); the cofactors come from
// the 2x2 minors of rows 0-1 (s) and rows 2-3 (c) of A (Laplace expansion). q is left
// unnormalised (the callers divide by q^t q where they need unit length: no square roots).
// Returns false when that diagonal cofactor is below 1e-6 scale^3 (`scale` bounds the magnitude
// of every eigenvalue): lambda1 is not simple, or so nearly double (relative eigen-gap below
// ~2e-6) that the root's own rounding, ~sqrt(eps) at a double and ~eps^(1/3) at a triple root,
// could pass for a gap, and any vector of the eigenspace would pass the residual test. (solve()
// refuses gaps below its degeneracy tolerance before; the general solver answers the rest.)
GEORIENT_ALWAYS_INLINE bool adjugate_eigenvector(const Sym4& k, double lambda, double scale,
                                                 Eigen::Vector4d& q) {
  const double a00 = k.a00 - lambda, a11 = k.a11 - lambda, a22 = k.a22 - lambda,
               a33 = k.a33 - lambda;
  const double a01 = k.a01, a02 = k.a02, a03 = k.a03, a12 = k.a12, a13 = k.a13, a23 = k.a23;
  const double s0 = a00 * a11 - a01 * a01, s1 = a00 * a12 - a01 * a02;
  const double s2 = a00 * a13 - a01 * a03, s3 = a01 * a12 - a11 * a02;
  const double s4 = a01 * a13 - a11 * a03;
  const double c5 = a22 * a33 - a23 * a23, c4 = a12 * a33 - a13 * a23;
  const double c3 = a12 * a23 - a13 * a22, c2 = a02 * a33 - a03 * a23;
  const double c1 = a02 * a23 - a03 * a22, c0 = a02 * a13 - a03 * a12;
  // The ten entries of the symmetric adjugate.
  const Sym4 adj = {a11 * c5 - a12 * c4 + a13 * c3, a12 * c2 - a01 * c5 - a13 * c1,
                    a01 * c4 - a11 * c2 + a13 * c0, a11 * c1 - a01 * c3 - a12 * c0,
                    a00 * c5 - a02 * c2 + a03 * c1, a01 * c2 - a00 * c4 - a03 * c0,
                    a00 * c3 - a01 * c1 + a02 * c0, a03 * s4 - a13 * s2 + a33 * s0,
                    a13 * s1 - a03 * s3 - a23 * s0, a02 * s3 - a12 * s1 + a22 * s0};
  const double d[4] = {adj.a00, adj.a11, adj.a22, adj.a33};
  int j = 0;
  for (int i = 1; i < 4; ++i) {
    if (std::abs(d[i]) > std::abs(d[j])) j = i;
  }
  if (!(std::abs(d[j]) > 1e-6 * scale * scale * scale)) return false;
  Eigen::Vector4d column;
  switch (j) {  // column j of adj A
    case 0:
      column << adj.a00, adj.a01, adj.a02, adj.a03;
      break;
    case 1:
      column << adj.a01, adj.a11, adj.a12, adj.a13;
      break;
    case 2:
      column << adj.a02, adj.a12, adj.a22, adj.a23;
      break;
    default:
      column << adj.a03, adj.a13, adj.a23, adj.a33;
      break;
  }
  q = adj * column;
  return true;
}

// Horn (1987, §4.C) finds the largest eigenvalue of his 4x4 matrix as the largest root of its
// characteristic quartic. Here: Newton's method from an upper bound (monotone: above the largest
// root the quartic is increasing and convex), then the eigenvector from the adjugate with one
// step of inverse iteration (adjugate_eigenvector()). Returns false when the iteration does not
// settle, the root is not simple or the vector fails the residual test below (the caller then
// uses the general solver). `second`, if given, receives the next eigenvalue (the largest root of
// the deflated cubic, by Newton's method from lambda1).
bool top_eigenpair_quartic(const Sym4& k, const double (&coefficients)[4], double upper,
                           Eigen::Vector4d& q, double& lambda1, double* second) {
  // det(lambda I - K) = lambda^4 + a3 lambda^3 + a2 lambda^2 + a1 lambda + a0.
  const double a3 = coefficients[0], a2 = coefficients[1], a1 = coefficients[2],
               a0 = coefficients[3];
  double lambda = upper;
  bool settled = false;
  for (int it = 0; it < 100; ++it) {
    const double p = (((lambda + a3) * lambda + a2) * lambda + a1) * lambda + a0;
    const double dp = ((4.0 * lambda + 3.0 * a3) * lambda + 2.0 * a2) * lambda + a1;
    if (!(p > 0.0)) {  // at the root within rounding (or NaN: refused below)
      settled = true;
      break;
    }
    if (!(dp > 0.0)) break;  // not above the largest root after all
    const double step = p / dp;
    lambda -= step;
    // Near the root Newton's error squares with each step (e' ~ e^2 p'' / 2p'), so after a step
    // of at most 16 ulp what remains is below the root's own rounding, which the inverse
    // iteration in adjugate_eigenvector() removes from the vector.
    if (step <= 16.0 * kEps * std::abs(lambda)) {
      settled = true;
      break;
    }
  }
  if (!settled || !std::isfinite(lambda)) return false;
  if (!adjugate_eigenvector(k, lambda, upper, q)) return false;
  // Accept only what a backward-stable solver would give: q an exact eigenvector of a matrix
  // within a few dozen ulp of K, |K q - rho q| <= 64 eps |K| |q| with rho = q^t K q / q^t q the
  // Rayleigh quotient; multiplied through by q^t q and squared, so neither a division nor a
  // square root lies on the way. (Otherwise, e.g. for a thin configuration, the general solver.)
  const Eigen::Vector4d kq = k * q;
  const double qq = q.squaredNorm();
  const double qkq = q.dot(kq);
  constexpr double kResidual = 64.0 * kEps;
  if (!((qq * kq - qkq * q).squaredNorm() <=
        kResidual * kResidual * k.squared_norm() * qq * qq * qq)) {
    return false;
  }
  lambda1 = qkq / qq;
  if (second != nullptr) {
    // (lambda - lambda1)(lambda^3 + b2 lambda^2 + b1 lambda + b0) = the quartic.
    const double b2 = a3 + lambda1, b1 = a2 + lambda1 * b2, b0 = a1 + lambda1 * b1;
    double mu = lambda1;
    for (int it = 0; it < 100; ++it) {
      const double p = ((mu + b2) * mu + b1) * mu + b0;
      const double dp = (3.0 * mu + 2.0 * b2) * mu + b1;
      const double step = p / dp;
      if (!(step > 0.0) || !(dp > 0.0)) break;
      mu -= step;
      if (step <= 4.0 * kEps * std::abs(mu)) break;
    }
    *second = mu;
  }
  return true;
}

// [L] §2.3: Horn's unit quaternion; the eigenvector of the largest eigenvalue of P, built from
// H = M^t exactly as printed in [L] (scalar part first). `upper` bounds that eigenvalue from
// above: max <R, M> <= sum |q'| |p'| <= sqrt(tr Sp tr Sq) (Cauchy-Schwarz; equal for noise-free
// data, so Newton's method starts at the root). eigen_gap is computed when asked for (non-null).
// P times a factor f, from M = H^t: P(i, j) in the comments is Horn's/[L]'s matrix.
Sym4 horn_p(const Eigen::Matrix3d& m, double f = 1.0) {
  const double h00 = m(0, 0), h01 = m(1, 0), h02 = m(2, 0);  // h(i, j) = H(i, j) = M(j, i)
  const double h10 = m(0, 1), h11 = m(1, 1), h12 = m(2, 1);
  const double h20 = m(0, 2), h21 = m(1, 2), h22 = m(2, 2);
  return {f * (h00 + h11 + h22), f * (h12 - h21),      f * (h20 - h02), f * (h01 - h10),
          f * (h00 - h11 - h22), f * (h01 + h10),      f * (h20 + h02), f * (h11 - h00 - h22),
          f * (h12 + h21),       f * (h22 - h11 - h00)};
}

// The quartic path for P = horn_p(m); false where the general solver must take over. q comes
// back unnormalised (rotation_from_quaternion() needs no unit length).
bool horn_eigenvector_by_quartic(const Eigen::Matrix3d& m, const CrossInvariants& invariants,
                                 double upper, Eigen::Vector4d& q, double* eigen_gap) {
  // P has eigenvalues s1 + s2 + s3', s1 - s2 - s3', -s1 + s2 - s3', -s1 - s2 + s3' (s3' = sgn(det
  // M) s3), so with Newton's identities its characteristic polynomial is
  //     lambda^4 - 2 tm lambda^2 - 8 det M lambda + tm^2 - 4 gm        (cross_invariants()).
  // Everything is scaled exactly by f = 2^-e, so that the largest eigenvalue lies in [0, 2]:
  // the cofactors (cubic in P) and the squared residuals stay far from overflow and underflow
  // whatever the units of the data.
  const double f = inverse_power_of_two(upper);
  const double f2 = f * f;
  const double tm = invariants.tm * f2, gm = invariants.gm * f2 * f2, det = invariants.det * f2 * f;
  const double coefficients[4] = {0.0, -2.0 * tm, -8.0 * det, tm * tm - 4.0 * gm};
  double lambda1 = 0.0, lambda2 = 0.0;
  if (!top_eigenpair_quartic(horn_p(m, f), coefficients, upper * f * (1.0 + 8.0 * kEps), q, lambda1,
                             eigen_gap != nullptr ? &lambda2 : nullptr)) {
    return false;
  }
  if (eigen_gap != nullptr) *eigen_gap = (lambda1 - lambda2) / f;
  return true;
}

// The rotation of the quaternion q = (w, x, y, z) (scalar part first) of any nonzero length:
// the usual formula with 2 / |q|^2 in place of 2, so q needs no normalisation (no square root).
// Written column by column, so the compiler can store pairs that the vector loads of the
// callers read back without a store-forwarding stall.
GEORIENT_ALWAYS_INLINE Eigen::Matrix3d rotation_from_quaternion(const Eigen::Vector4d& q) {
  const double s = 2.0 / q.squaredNorm();
  const double w = q(0), x = q(1), y = q(2), z = q(3);
  const double xs = x * s, ys = y * s, zs = z * s;
  const double wx = w * xs, wy = w * ys, wz = w * zs;
  const double xx = x * xs, xy = x * ys, xz = x * zs;
  const double yy = y * ys, yz = y * zs, zz = z * zs;
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d(1.0 - (yy + zz), xy + wz, xz - wy);
  r.col(1) = Eigen::Vector3d(xy - wz, 1.0 - (xx + zz), yz + wx);
  r.col(2) = Eigen::Vector3d(xz + wy, yz - wx, 1.0 - (xx + yy));
  return r;
}

// Horn's rotation for M: the quartic path, or the general symmetric eigen-solver where that
// path declines.
GEORIENT_ALWAYS_INLINE Eigen::Matrix3d horn_rotation(const Eigen::Matrix3d& m,
                                                     const CrossInvariants& invariants,
                                                     double upper, double* eigen_gap) {
  Eigen::Vector4d q;
  if (!horn_eigenvector_by_quartic(m, invariants, upper, q, eigen_gap)) {
    // Not a simple root, or the iteration did not settle: the general solver.
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(horn_p(m).matrix());
    q = eig.eigenvectors().col(3);  // largest eigenvalue
    if (eigen_gap != nullptr) *eigen_gap = eig.eigenvalues()(3) - eig.eigenvalues()(2);
  }
  return rotation_from_quaternion(q);
}

// [L] §2.4 and eq. 3: Walker, Shao & Volz. With r the rotation quaternion and s the dual part,
// the residual of a point pair, multiplied on the right by r (which preserves its norm), is
//   (d - R m - T) ⊗ r = (Q(d) - W(m)) r - 2 s,   with s = T ⊗ r / 2,
// so   E(r, s) = r^t C1 r - 4 s^t C3 r + 4 W s^t s  (+ the normal term, which has no s),
//   C1 = sum b (Q(d) - W(m))^t (Q(d) - W(m)) + sum a (Q(n1) - W(n2))^t (Q(n1) - W(n2)),
//   C3 = sum b (Q(d) - W(m)).
// Minimising over s under r^t s = 0 gives s = C3 r / (2 W) (r^t C3 r = 0 for pure quaternions),
// and then E = r^t (C1 - C3^t C3 / W) r: r is the eigenvector of the smallest eigenvalue of that
// matrix (equivalently the largest of Walker's A = C3^t C3 / W - C1). T = 2 s ⊗ r* = 2 W(r)^t s.
// The points are those of the moments pass, shifted by a reference data point; the shift bounds
// the magnitudes by the extent of the data, so UTM/ECEF coordinates lose nothing. (With centred
// data C3 = 0 and the matrix is Horn's up to a shift and a factor: walker_rotation() below.)
//
// Walker's matrix by its definition, and its eigenvector r of the smallest eigenvalue (vector part
// first): the general path, where the quartic declines. Returns C3.
Eigen::Matrix4d walker_eigenvector_general(const PointMoments& m, const NormalPairs* normals,
                                           Eigen::Vector4d& r, double* eigen_gap) {
  const double w = m.weight_sum;
  const double sum_sq = m.shifted_source_scatter.trace() + m.shifted_target_scatter.trace();
  // Q(a)^t Q(a) = W(a)^t W(a) = |a|^2 I for pure a; the cross terms come from sum_qt_w.
  const Eigen::Matrix4d qtw = sum_qt_w(m.shifted_cross);
  Eigen::Matrix4d c1 = sum_sq * Eigen::Matrix4d::Identity() - qtw - qtw.transpose();
  if (normals != nullptr) {
    for (Eigen::Index i = 0; i < normals->source.cols(); ++i) {
      const double a = normals->weights.size() == 0 ? 1.0 : normals->weights(i);
      const Eigen::Matrix4d e =
          quat_left(normals->target.col(i)) - quat_right(normals->source.col(i));
      c1 += a * e.transpose() * e;
    }
  }
  const Eigen::Matrix4d c3 = quat_left(m.shifted_target_sum) - quat_right(m.shifted_source_sum);
  const Eigen::Matrix4d b = c1 - c3.transpose() * c3 / w;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(0.5 * (b + b.transpose()));
  r = eig.eigenvectors().col(0);  // smallest eigenvalue
  if (eigen_gap != nullptr) *eigen_gap = eig.eigenvalues()(1) - eig.eigenvalues()(0);
  return c3;
}

// Walker's rotation and, from its dual part, the translation T~ between the shifted frames.
// Expanding the definitions above, C1 - C3^t C3 / W = alpha I - 2 P(M') exactly (in Walker's
// order, vector part first), with alpha = tr Sp + tr Sq + sum a (|n1|^2 + |n2|^2), P Horn's matrix
// (horn_p()) and M' = M + sum a n1 n2^t the cross covariance with the normal pairs added (C3^t C3 /
// W is the centring of the shifted sums, as in moments.cpp). So r is Horn's eigenvector of the
// largest eigenvalue of P(M'), found by the quartic path like horn_quaternion's, and the
// eigen-gap of Walker's matrix is twice P's. Where the quartic declines, the general path above.
GEORIENT_ALWAYS_INLINE Eigen::Matrix3d walker_rotation(const PointMoments& m,
                                                       const NormalPairs* normals,
                                                       const CrossInvariants& invariants,
                                                       Eigen::Vector3d& shifted_translation,
                                                       double* eigen_gap) {
  Eigen::Matrix3d cross = m.cross_covariance;
  // Cauchy-Schwarz as for horn_quaternion, plus each normal pair's |n1| |n2|.
  double upper = std::sqrt(m.source_scatter.trace() * m.target_scatter.trace());
  CrossInvariants inv = invariants;
  if (normals != nullptr && normals->source.cols() > 0) {
    for (Eigen::Index i = 0; i < normals->source.cols(); ++i) {
      const double a = normals->weights.size() == 0 ? 1.0 : normals->weights(i);
      cross += a * normals->target.col(i) * normals->source.col(i).transpose();
      upper += a * normals->target.col(i).norm() * normals->source.col(i).norm();
    }
    inv = cross_invariants(cross);
  }
  Eigen::Vector4d q;  // Horn's order, scalar part first
  Eigen::Vector4d r;  // Walker's order, vector part first
  Eigen::Matrix4d c3;
  if (horn_eigenvector_by_quartic(cross, inv, upper, q, eigen_gap)) {
    r << q(1), q(2), q(3), q(0);
    r /= std::sqrt(r.squaredNorm());
    if (eigen_gap != nullptr) *eigen_gap *= 2.0;
    c3 = quat_left(m.shifted_target_sum) - quat_right(m.shifted_source_sum);
  } else {
    c3 = walker_eigenvector_general(m, normals, r, eigen_gap);
  }
  const Eigen::Vector4d s = c3 * r / (2.0 * m.weight_sum);
  const Eigen::Vector4d t = 2.0 * quat_right(r.head<3>(), r(3)).transpose() * s;
  shifted_translation = t.head<3>();
  return Eigen::Quaterniond(r(3), r(0), r(1), r(2)).normalized().toRotationMatrix();
}

}  // namespace

Estimate solve_lorusso(Method method, const PointMoments& m, const NormalPairs* normals,
                       const SolveOptions& options, const CrossInvariants& invariants,
                       Prepared& prep) {
  Estimate e = started(method, prep);
  const Diagnostics& d = prep.diagnostics;
  const Eigen::Matrix3d& cross = m.cross_covariance;
  Eigen::Matrix3d r;
  std::optional<Eigen::Vector3d> dq_translation;  // only the dual quaternion method has its own
  switch (method) {
    case Method::kArunSvd:
      // [L] §2.1: H = U A V^t, R = V U^t, with V' = [v1 v2 -v3] when det R = -1 (Umeyama's
      // general form). The SVD of M = H^t is H's with U and V swapped, so R = U_M diag V_M^t.
      r = nearest_orthogonal_svd(prep.svd_of(cross), true);
      break;
    case Method::kArunSvdO3:  // [L] §2.1 without the correction
      r = nearest_orthogonal_svd(prep.svd_of(cross), false);
      break;
    case Method::kHornMatrix:
      // [L] §2.2: R = H^t (sum u_i u_i^t / sqrt(lambda_i)), (lambda, u) = eig(H H^t) = eig(M^t M).
      // When lambda_3 is negligible (planar) or det H < 0 the third term is replaced as in the
      // corrected formula of [L]: R = H^t S+ ± X / sqrt|tr X|, X = [(H^t S+)(H^t S+)^t - I] u3
      // u3^t. There (H^t S+)(H^t S+)^t - I = -n n^t, n the unit normal of the span of H^t u1, H^t
      // u2, so X / sqrt|tr X| = ∓ n u3^t exactly; we use n u3^t directly, because the printed
      // quotient is 0/0 when n ⟂ u3 (the plane's normal turned by 90 degrees) and inaccurate near
      // it.
      // Also when M r3 would be resolved only to eps sigma1 / sigma3 > 1e-9 (nearly planar; the
      // status-only certificate excludes that case, so it never needs the SVD here).
      r = horn_polar(
          cross, false,
          d.cross_det_sign <= 0 || (prep.has_svd && kEps * prep.svd.singularValues()(0) >
                                                        1e-9 * prep.svd.singularValues()(2)));
      break;
    case Method::kHornQuaternion: {
      const double upper = std::sqrt(m.source_scatter.trace() * m.target_scatter.trace());
      double gap = 0.0;
      r = horn_rotation(cross, invariants, upper, options.diagnostics ? &gap : nullptr);
      if (options.diagnostics) e.diagnostics.eigen_gap = gap / (2.0 * prep.svd.singularValues()(0));
      break;
    }
    case Method::kWalkerDualQuaternion: {
      Eigen::Vector3d t_shifted;
      double gap = 0.0;
      r = walker_rotation(m, normals, invariants, t_shifted, options.diagnostics ? &gap : nullptr);
      // The eigen-gap of C1 - C3^t C3 / W is twice that of Horn's P (see the header).
      if (options.diagnostics) e.diagnostics.eigen_gap = gap / (4.0 * prep.svd.singularValues()(0));
      // Back from the shifted frames: q - q_ref = R (p - p_ref) + T~.
      dq_translation = m.target_reference - r * m.source_reference + t_shifted;
      break;
    }
    default:
      throw Error("solve_lorusso: not a method of [L]");
  }
  finish_orthogonal(e, m, options, r, dq_translation ? &*dq_translation : nullptr);
  return e;
}

}  // namespace closed_form_internal

namespace detail {

std::optional<Eigen::Vector4d> horn_quaternion_by_quartic(const Eigen::Matrix3d& m, double upper) {
  using namespace closed_form_internal;
  Eigen::Vector4d q;
  if (!horn_eigenvector_by_quartic(m, cross_invariants(m), upper, q, nullptr)) {
    return std::nullopt;
  }
  return q / std::sqrt(q.squaredNorm());
}

}  // namespace detail

}  // namespace georient
