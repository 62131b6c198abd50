// Closed-form absolute orientation. Notation as in moments.hpp:
//   M  = sum w q' p'^T   (target x source^T; [M] eq. 11; [L] eq. 2 has H = M^T)
//   Sp = sum w p' p'^T   (source scatter, [M] P'P'^t)
// Every orthogonal method maximises <R, M> ([M] eq. 12); the translation is always
// t = q̄ - s R p̄ ([M] eq. 4, with the scale of a similarity), except for the dual quaternion method,
// which yields its own translation from the dual part.
// Note: [M] eq. 6 prints q'_i = q_i - (1/s) sum_j p_j; the centroid of Q is meant (a typo, as
// eq. 5 shows), and moments.cpp subtracts q̄ from the target points.
#include "georient/closed_form.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "georient/error.hpp"

namespace georient {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// Forces inlining of the small helpers of the quartic path: called out of line they hand their
// results back through memory written element by element and read back as vectors, a store-
// forwarding stall each time (measured with perf: ~15 % of a status-only solve at N = 4).
#if defined(__GNUC__) || defined(__clang__)
#define GEORIENT_ALWAYS_INLINE __attribute__((always_inline)) inline
#else
#define GEORIENT_ALWAYS_INLINE inline
#endif

struct MethodInfo {
  Method method;
  const char* name;
  Group group;
};

constexpr std::array<MethodInfo, 13> kMethods = {{
    {Method::kArunSvd, "arun_svd", Group::kSO3},
    {Method::kArunSvdO3, "arun_svd_o3", Group::kO3},
    {Method::kHornMatrix, "horn_matrix", Group::kSO3},
    {Method::kHornQuaternion, "horn_quaternion", Group::kSO3},
    {Method::kWalkerDualQuaternion, "walker_dual_quaternion", Group::kSO3},
    {Method::kAffine, "affine", Group::kGL3},
    {Method::kAffineProjectedO3, "affine_o3", Group::kO3},
    {Method::kAffineProjectedO3Svd, "affine_o3_svd", Group::kO3},
    {Method::kAffineProjectedSO3, "affine_so3", Group::kSO3},
    {Method::kExactO3, "exact_o3", Group::kO3},
    {Method::kExactO3Svd, "exact_o3_svd", Group::kO3},
    {Method::kExactSO3, "exact_so3", Group::kSO3},
    {Method::kExactSO3Svd, "exact_so3_svd", Group::kSO3},
}};

const MethodInfo& info(Method method) {
  for (const auto& m : kMethods) {
    if (m.method == method) return m;
  }
  throw Error("unknown georient::Method value");
}

bool is_affine_family(Method method) {
  return method == Method::kAffine || method == Method::kAffineProjectedO3 ||
         method == Method::kAffineProjectedO3Svd || method == Method::kAffineProjectedSO3;
}

std::string format(const char* fmt, double a, double b = 0.0) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, fmt, a, b);
  return buffer;
}

// Principal RMS extents sqrt(eig(S / W)), descending. Negative rounding of a zero eigenvalue is
// clamped to 0 (the scatter is positive semi-definite).
Eigen::Vector3d principal_extents(const Eigen::Matrix3d& scatter, double weight_sum) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter / weight_sum, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d& ev = eig.eigenvalues();  // ascending
  return {std::sqrt(std::max(ev(2), 0.0)), std::sqrt(std::max(ev(1), 0.0)),
          std::sqrt(std::max(ev(0), 0.0))};
}

// Eq. 30 of [M] (and the Umeyama/Kanatani correction of [L] §2.1): the orthogonal matrix nearest to
// A = U D V^t, R = U diag(1, 1, d) V^t with d = sgn det(U V^t) for SO(3), d = 1 for O(3) (eq. 22).
Eigen::Matrix3d nearest_orthogonal_svd(const Eigen::JacobiSVD<Eigen::Matrix3d>& svd, bool proper) {
  const Eigen::Matrix3d& u = svd.matrixU();
  const Eigen::Matrix3d& v = svd.matrixV();
  Eigen::Vector3d d(1.0, 1.0, 1.0);
  // sgn det(U) != sgn det(V) <=> det(U V^t) < 0; the smallest singular value's pair is flipped.
  if (proper && u.determinant() * v.determinant() < 0.0) d(2) = -1.0;
  return u * d.asDiagonal() * v.transpose();
}

// Horn et al.'s polar factor A (A^t A)^{-1/2} = sum_i (A r_i / sqrt(lambda_i)) r_i^t, with
// (lambda_i, r_i) the eigen-pairs of A^t A in descending order ([M] eq. 13-15, 17, 21; [L] §2.2).
// Numerical trick: A r_i is divided by its own computed norm, equal to sqrt(lambda_i) in exact
// arithmetic. The norm is accurate to eps*sigma_1 absolute, the eigenvalue only to eps*sigma_1^2,
// so for a thin configuration this keeps the columns unit length where sqrt(lambda_3) would not.
// `flip_last` multiplies the last term by -1: [M] eq. 27, R = U R diag(1, 1, -1) R^t.
// `complete_last` replaces the last column by the unit normal of the first two, with the sign
// that makes det R = +1: the corrected planar formula of [L] §2.2 (see horn_matrix below).
Eigen::Matrix3d horn_polar(const Eigen::Matrix3d& a, bool flip_last, bool complete_last) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(a.transpose() * a);
  // Eigen sorts ascending; column 2 is lambda_1 (largest), column 0 is lambda_3 (smallest).
  const Eigen::Matrix3d& r = eig.eigenvectors();
  const Eigen::Vector3d r1 = r.col(2), r2 = r.col(1), r3 = r.col(0);
  const Eigen::Vector3d c1 = (a * r1).normalized();
  const Eigen::Vector3d c2 = (a * r2).normalized();
  Eigen::Vector3d c3;
  if (complete_last) {
    // (c1, c2, c1 x c2) is right-handed, so det R = det[r1 r2 r3] for this choice: take the sign
    // that makes it +1.
    const double handedness =
        Eigen::Matrix3d((Eigen::Matrix3d() << r1, r2, r3).finished()).determinant();
    c3 = (handedness > 0.0 ? 1.0 : -1.0) * c1.cross(c2).normalized();
  } else {
    c3 = (a * r3).normalized();
    if (flip_last) c3 = -c3;
  }
  return c1 * r1.transpose() + c2 * r2.transpose() + c3 * r3.transpose();
}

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

struct Prepared {
  Diagnostics diagnostics;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd;  // of M, when has_svd
  bool has_svd = false;
  // The SVD of M, computed on first use (a status-only solve reaches the SVD methods without it).
  const Eigen::JacobiSVD<Eigen::Matrix3d>& svd_of(const Eigen::Matrix3d& m) {
    if (!has_svd) svd.compute(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
    has_svd = true;
    return svd;
  }
};

Estimate failure(Method method, Status status, std::string reason, const Diagnostics& d) {
  Estimate e;
  e.method = method;
  e.status = status;
  e.reason = std::move(reason);
  e.diagnostics = d;
  return e;
}

// Diagnostics and the checks every method shares. Returns a non-usable Estimate when the data
// cannot determine the transform for this method.
std::optional<Estimate> check_data(Method method, const PointMoments& m, const SolveOptions& opt,
                                   Prepared& prep) {
  Diagnostics& d = prep.diagnostics;
  d.num_points = m.num_points;
  d.weight_sum = m.weight_sum;
  if (!m.finite) {
    return failure(method, Status::kNonFiniteInput, "a coordinate or weight is NaN or infinite", d);
  }
  if (m.num_points < minimum_points(method)) {
    return failure(method, Status::kTooFewPoints,
                   std::to_string(m.num_points) + " points with positive weight; " +
                       method_name(method) + " needs at least " +
                       std::to_string(minimum_points(method)),
                   d);
  }
  const double w = m.weight_sum;
  d.source_extent = principal_extents(m.source_scatter, w);
  d.target_extent = principal_extents(m.target_scatter, w);
  const Eigen::Vector3d sv = prep.svd_of(m.cross_covariance).singularValues();
  d.cross_singular_values = sv / w;
  const double tol = opt.degeneracy_tolerance;
  const double det_sign = prep.svd.matrixU().determinant() * prep.svd.matrixV().determinant() *
                          (sv(2) > 0.0 ? 1.0 : 0.0);
  d.cross_det_sign = sv(2) <= tol * sv(0) ? 0 : (det_sign > 0.0 ? 1 : -1);
  d.uniqueness_gap = sv(0) > 0.0 ? (sv(1) + (det_sign < 0.0 ? -sv(2) : sv(2))) / sv(0) : 0.0;
  d.source_condition =
      d.source_extent(2) > 0.0 ? d.source_extent(0) / d.source_extent(2) : HUGE_VAL;

  // Coincident: a spread below the rounding of the coordinates themselves is no spread.
  auto coincident = [](const Eigen::Vector3d& extent, const Eigen::Vector3d& reference) {
    return extent(0) <= 64.0 * kEps * std::max(1.0, reference.cwiseAbs().maxCoeff());
  };
  if (coincident(d.source_extent, m.source_reference)) {
    return failure(method, Status::kCoincident,
                   format("all source points coincide (spread %.3g)", d.source_extent(0)), d);
  }
  if (coincident(d.target_extent, m.target_reference)) {
    return failure(method, Status::kCoincident,
                   format("all target points coincide (spread %.3g)", d.target_extent(0)), d);
  }
  if (d.source_extent(1) <= tol * d.source_extent(0)) {
    return failure(method, Status::kCollinear,
                   format("source points are collinear (extent ratio %.3g <= %.3g): the rotation "
                          "about the line is undetermined",
                          d.source_extent(1) / d.source_extent(0), tol),
                   d);
  }
  if (d.target_extent(1) <= tol * d.target_extent(0)) {
    return failure(method, Status::kCollinear,
                   format("target points are collinear (extent ratio %.3g <= %.3g): the rotation "
                          "about the line is undetermined",
                          d.target_extent(1) / d.target_extent(0), tol),
                   d);
  }
  if (is_affine_family(method) && d.source_extent(2) <= tol * d.source_extent(0)) {
    return failure(method, Status::kPlanar,
                   format("source points are coplanar (extent ratio %.3g <= %.3g): the affine map "
                          "is undetermined off the plane",
                          d.source_extent(2) / d.source_extent(0), tol),
                   d);
  }
  // The affine solution solves with Sp, whose condition is source_condition^2: its rounding
  // error is about eps * source_condition^2. Refuse where that exceeds 1e-9 (thinner than about
  // 1 : 2100), where the affine map is numerically, not only statistically, undetermined.
  if (is_affine_family(method) && kEps * d.source_condition * d.source_condition > 1e-9) {
    return failure(method, Status::kPlanar,
                   format("source points are nearly coplanar for the affine map (condition %.3g): "
                          "its linear part would carry rounding errors of %.1g",
                          d.source_condition, kEps * d.source_condition * d.source_condition),
                   d);
  }
  if (!is_affine_family(method) && d.uniqueness_gap <= tol) {
    return failure(
        method, Status::kAmbiguous,
        format("M is rank deficient (uniqueness gap %.3g <= %.3g): several rotations fit "
               "equally well; are the correspondences right?",
               d.uniqueness_gap, tol),
        d);
  }
  // The methods that go through eig(M^t M) ([L] §2.2, [M] eq. 13-17, 27) square M's condition:
  // the eigenvectors that carry the rotation about M's dominant direction are accurate only to
  // about eps (sigma1 / sigma2)^2 (a thin, nearly collinear configuration). Refuse where that
  // bound exceeds 1e-9 rather than return a rotation wrong in the third digit.
  const bool via_eig =
      method == Method::kHornMatrix || method == Method::kExactO3 || method == Method::kExactSO3;
  if (via_eig && kEps * (sv(0) / sv(1)) * (sv(0) / sv(1)) > 1e-9) {
    return failure(
        method, Status::kCollinear,
        format("nearly collinear for this method (sigma2/sigma1 of M = %.3g): eig(M^t M) "
               "would resolve the rotation only to %.1g; arun_svd or horn_quaternion "
               "solve this case",
               sv(1) / sv(0), kEps * (sv(0) / sv(1)) * (sv(0) / sv(1))),
        d);
  }
  const bool m_rank2 = sv(2) <= tol * sv(0);
  if ((method == Method::kExactO3 || method == Method::kExactSO3) && m_rank2) {
    return failure(method, Status::kPlanar,
                   format("M has rank 2 (sigma3/sigma1 = %.3g, planar data): [M] eq. 17/27 need "
                          "rank 3; exact_so3_svd or arun_svd solve this case",
                          sv(2) / sv(0)),
                   d);
  }
  // Their third column, M r3 / |M r3|, is resolved only to about eps sigma1 / sigma3 (a nearly
  // planar configuration): refuse where that exceeds 1e-9. (horn_matrix switches to the planar
  // formula of [L] instead, see solve_impl.)
  if ((method == Method::kExactO3 || method == Method::kExactSO3) && kEps * sv(0) > 1e-9 * sv(2)) {
    return failure(method, Status::kPlanar,
                   format("nearly planar for this method (sigma3/sigma1 of M = %.3g): [M] eq. "
                          "17/27 would resolve the rotation only to %.1g; exact_so3_svd or "
                          "arun_svd solve this case",
                          sv(2) / sv(0), kEps * sv(0) / sv(2)),
                   d);
  }
  const bool o3_result = method_group(method) == Group::kO3;
  if (o3_result && m_rank2) {
    return failure(method, Status::kPlanar,
                   format("M has rank 2 (sigma3/sigma1 = %.3g, planar data): the O(3) optimum is "
                          "not unique (the mirror image through the plane fits equally well)",
                          sv(2) / sv(0)),
                   d);
  }
  return std::nullopt;
}

// Status-only solves (SolveOptions::diagnostics == false): instead of the eigenvalues and
// singular values of check_data(), bounds from the coefficients of the characteristic
// polynomials, a few dozen flops. For a scatter S with eigenvalues l1 >= l2 >= l3 >= 0, trace t,
// sum of principal 2x2 minors i2 = l1 l2 + l1 l3 + l2 l3 <= 3 l1 l2 and det d = l1 l2 l3:
//     l1 >= t / 3,    l2 / l1 >= i2 / (3 t^2),    l3 / l1 >= d / (t i2);
// for M with singular values s1 >= s2 >= s3, ||M||_F^2 = tm >= s1^2, ||cof M||_F^2 = gm =
// s1^2 s2^2 + s1^2 s3^2 + s2^2 s3^2 <= 3 s1^2 s2^2 (Cauchy-Binet: the invariants of M^t M) and
// det M = +-s1 s2 s3:
//     (s2 / s1)^2 >= gm / (3 tm^2),    s3 / s1 >= |det M| / sqrt(gm tm).
// `certified` is true only when these bounds, less a rounding allowance of kSlack times the size
// of each coefficient, prove that every check of check_data() passes and det M > 0 (so the
// status can only be kOk). Anything else (a degenerate, thin, mirrored or unclear case) goes the
// full way, so both kinds of solve reach the same status with the same reason.
constexpr double kSlack = 64.0 * kEps;

struct ScatterBounds {
  double trace, minors, det;
};
ScatterBounds scatter_bounds(const Eigen::Matrix3d& s) {
  const Eigen::Vector3d c0 = s.col(1).cross(s.col(2)), c1 = s.col(2).cross(s.col(0)),
                        c2 = s.col(0).cross(s.col(1));  // the columns of cof S
  return {s.trace(), c0(0) + c1(1) + c2(2), s.col(0).dot(c0)};
}

// ||M||_F^2, ||cof M||_F^2 and det M: the coefficients of det(lambda I - M^t M) (lambda^3 - tm
// lambda^2 + gm lambda - det^2) and, with them, of Horn's quartic (horn_eigenvector_by_quartic()).
struct CrossInvariants {
  double tm, gm, det;
};
GEORIENT_ALWAYS_INLINE CrossInvariants cross_invariants(const Eigen::Matrix3d& c) {
  const Eigen::Vector3d c0 = c.col(1).cross(c.col(2)), c1 = c.col(2).cross(c.col(0)),
                        c2 = c.col(0).cross(c.col(1));  // the columns of cof M
  return {c.squaredNorm(), c0.squaredNorm() + c1.squaredNorm() + c2.squaredNorm(),
          c.col(0).dot(c0)};
}

bool certified(Method method, const PointMoments& m, const SolveOptions& opt,
               const CrossInvariants& invariants) {
  if (!m.finite || m.num_points < minimum_points(method)) return false;
  const double tol2 = opt.degeneracy_tolerance * opt.degeneracy_tolerance;
  const auto spread = [&](const Eigen::Matrix3d& scatter, const Eigen::Vector3d& reference,
                          bool need_volume) {
    // The bounds as products, not quotients (the denominators are positive once the previous
    // test passed; NaN fails every test either way): no divisions in the chain.
    const ScatterBounds b = scatter_bounds(scatter);
    const double floor = 64.0 * kEps * std::max(1.0, reference.cwiseAbs().maxCoeff());
    if (!(b.trace > 3.0 * m.weight_sum * floor * floor)) return false;  // coincident?
    const double t2 = b.trace * b.trace;
    if (!(b.minors - kSlack * t2 > 3.0 * t2 * tol2)) return false;  // collinear?
    // Planar, or so thin that the affine solve would round to > 1e-9 (check_data())?
    return !need_volume ||
           b.det - kSlack * t2 * b.trace > 1.01 * std::max(tol2, kEps / 1e-9) * b.trace * b.minors;
  };
  const bool affine = is_affine_family(method);
  if (!spread(m.source_scatter, m.source_reference, affine) ||
      !spread(m.target_scatter, m.target_reference, false)) {
    return false;
  }
  if (method == Method::kAffine) return true;  // no orthogonal factor, no statement about M
  const auto [tm, gm, det] = invariants;
  // det M > 0 with s3 / s1 > tol: not rank deficient, no reflection, uniqueness gap > tol. As
  // above without quotients: with v = det M less its rounding allowance, v / sqrt(gm tm) > c
  // <=> v > 0 and v^2 > c^2 gm tm (c > 0).
  const double volume = det - kSlack * tm * std::sqrt(tm);
  const double tol = opt.degeneracy_tolerance;
  if (!(volume > 0.0 && volume * volume > tol * tol * gm * tm)) return false;
  // The eig(M^t M) methods also need eps (s1 / s2)^2 <= 1e-9 and eps s1 / s3 <= 1e-9
  // (check_data(), solve_impl()).
  const bool via_eig =
      method == Method::kHornMatrix || method == Method::kExactO3 || method == Method::kExactSO3;
  constexpr double kThin = 1.01 * kEps / 1e-9;
  return !via_eig || (gm - kSlack * tm * tm > 3.0 * kThin * tm * tm &&
                      volume * volume > kThin * kThin * gm * tm);
}

// A symmetric 4x4 matrix as the ten scalars of its upper triangle. The quartic path computes
// with these in registers: a Matrix4d written element by element and read back as vectors
// stalls on store forwarding, which at N = 4 cost as much as the arithmetic.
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

// [L] §2.4 and eq. 3: Walker, Shao & Volz. With r the rotation quaternion and s the dual part,
// the residual of a point pair, multiplied on the right by r (which preserves its norm), is
//   (d - R m - T) ⊗ r = (Q(d) - W(m)) r - 2 s,   with s = T ⊗ r / 2,
// so   E(r, s) = r^t C1 r - 4 s^t C3 r + 4 W s^t s  (+ the normal term, which has no s),
//   C1 = sum b (Q(d) - W(m))^t (Q(d) - W(m)) + sum a (Q(n1) - W(n2))^t (Q(n1) - W(n2)),
//   C3 = sum b (Q(d) - W(m)).
// Minimising over s under r^t s = 0 gives s = C3 r / (2 W) (r^t C3 r = 0 for pure quaternions),
// and then E = r^t (C1 - C3^t C3 / W) r: r is the eigenvector of the smallest eigenvalue of that
// matrix (equivalently the largest of Walker's A = C3^t C3 / W - C1). T = 2 s ⊗ r* = 2 W(r)^t s.
// The points are those of the moments pass, shifted by a reference data point (not the centroid:
// with centred data C3 = 0 and the method would reduce to Horn's). The shift bounds the
// magnitudes by the extent of the data, so UTM/ECEF coordinates lose nothing.
Eigen::Quaterniond walker_rotation(const PointMoments& m, const NormalPairs* normals,
                                   Eigen::Vector3d& shifted_translation, double& eigen_gap) {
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
  const Eigen::Vector4d r = eig.eigenvectors().col(0);  // smallest eigenvalue
  eigen_gap = eig.eigenvalues()(1) - eig.eigenvalues()(0);
  const Eigen::Vector4d s = c3 * r / (2.0 * w);
  const Eigen::Vector4d t = 2.0 * quat_right(r.head<3>(), r(3)).transpose() * s;
  shifted_translation = t.head<3>();
  return Eigen::Quaterniond(r(3), r(0), r(1), r(2)).normalized();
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

// 2^-e for 2^e <= x < 2^(e+1), x positive and normal with 2^-e normal too; 1 otherwise.
// Multiplying by a power of two is exact, so scaling by it changes no rounding.
double inverse_power_of_two(double x) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &x, sizeof bits);
  const auto biased = static_cast<int>(bits >> 52);  // sign bit 0 for x > 0
  if (!(x > 0.0) || biased < 1 || biased > 2045) return 1.0;
  const std::uint64_t inverse = static_cast<std::uint64_t>(2046 - biased) << 52;
  double f = 1.0;
  std::memcpy(&f, &inverse, sizeof f);
  return f;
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
// callers read back without a store-forwarding stall (~5 % of a status-only solve at N = 4).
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

// [M] eq. 23: R_a = M (P'P'^t)^{-1}, solved as Sp R_a^t = M^t with a Cholesky (LDL^t) of the
// symmetric positive definite scatter instead of forming its inverse.
Eigen::Matrix3d affine_linear(const PointMoments& m) {
  return m.source_scatter.ldlt().solve(m.cross_covariance.transpose()).transpose();
}

double scale_for(const PointMoments& m, const Eigen::Matrix3d& r, ScaleMode mode) {
  switch (mode) {
    case ScaleMode::kFixed:
      return 1.0;
    case ScaleMode::kUmeyama:  // minimises sum w |q' - s R p'|^2 over s: s = <R, M> / tr(Sp)
      return (r.array() * m.cross_covariance.array()).sum() / m.source_scatter.trace();
    case ScaleMode::kHornSymmetric:  // ratio of RMS spreads: swapping the sets gives 1/s
      return std::sqrt(m.target_scatter.trace() / m.source_scatter.trace());
  }
  return 1.0;
}

}  // namespace

const std::vector<Method>& all_methods() {
  static const std::vector<Method> methods = [] {
    std::vector<Method> v;
    v.reserve(kMethods.size());
    for (const auto& m : kMethods) v.push_back(m.method);
    return v;
  }();
  return methods;
}

const char* method_name(Method method) { return info(method).name; }

std::optional<Method> method_from_name(std::string_view name) {
  for (const auto& m : kMethods) {
    if (name == m.name) return m.method;
  }
  return std::nullopt;
}

Group method_group(Method method) { return info(method).group; }

int minimum_points(Method method) { return is_affine_family(method) ? 4 : 3; }

const char* scale_mode_name(ScaleMode mode) {
  switch (mode) {
    case ScaleMode::kFixed:
      return "fixed";
    case ScaleMode::kUmeyama:
      return "umeyama";
    case ScaleMode::kHornSymmetric:
      return "horn_symmetric";
  }
  return "fixed";
}

bool is_usable(Status status) {
  return status == Status::kOk || status == Status::kReflectionCorrected ||
         status == Status::kReflection;
}

const char* status_name(Status status) {
  switch (status) {
    case Status::kOk:
      return "ok";
    case Status::kReflectionCorrected:
      return "reflection_corrected";
    case Status::kReflection:
      return "reflection";
    case Status::kPlanar:
      return "planar";
    case Status::kCollinear:
      return "collinear";
    case Status::kAmbiguous:
      return "ambiguous";
    case Status::kCoincident:
      return "coincident";
    case Status::kTooFewPoints:
      return "too_few_points";
    case Status::kNonFiniteInput:
      return "non_finite_input";
  }
  return "unknown";
}

namespace {

Estimate solve_impl(Method method, const PointMoments& m, const NormalPairs* normals,
                    const SolveOptions& options) {
  if (method == Method::kAffine && options.scale != ScaleMode::kFixed) {
    throw Error("solve: the affine method has no separate scale; use ScaleMode::kFixed");
  }
  Prepared prep;
  // A few dozen flops, shared by the certificate and Horn's quartic.
  const CrossInvariants invariants = cross_invariants(m.cross_covariance);
  if (!options.diagnostics && certified(method, m, options, invariants)) {
    // Status-only: certified() proved what check_data() would find; its numbers stay NaN.
    constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
    Diagnostics& d = prep.diagnostics;
    d.num_points = m.num_points;
    d.weight_sum = m.weight_sum;
    d.source_extent = d.target_extent = d.cross_singular_values = Eigen::Vector3d::Constant(kNaN);
    d.cross_det_sign = method == Method::kAffine ? 0 : 1;
    d.uniqueness_gap = d.source_condition = kNaN;
  } else if (auto fail = check_data(method, m, options, prep)) {
    return *std::move(fail);
  }
  const Diagnostics& d = prep.diagnostics;
  const Eigen::Matrix3d& cross = m.cross_covariance;

  Estimate e;
  e.method = method;
  e.diagnostics = d;
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  std::optional<Eigen::Vector3d> dq_translation;  // only the dual quaternion method has its own
  switch (method) {
    case Method::kArunSvd:
      // [L] §2.1: H = U A V^t, R = V U^t, with V' = [v1 v2 -v3] when det R = -1 (Umeyama's
      // general form). The SVD of M = H^t is H's with U and V swapped, so R = U_M diag V_M^t.
    case Method::kExactSO3Svd:  // [M] eq. 30: the same formula
      r = nearest_orthogonal_svd(prep.svd_of(cross), true);
      break;
    case Method::kArunSvdO3:   // [L] §2.1 without the correction
    case Method::kExactO3Svd:  // [M] eq. 22: R = U V^t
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
      r = walker_rotation(m, normals, t_shifted, gap).toRotationMatrix();
      // The eigen-gap of C1 - C3^t C3 / W is twice that of Horn's P (see the header).
      if (options.diagnostics) e.diagnostics.eigen_gap = gap / (4.0 * prep.svd.singularValues()(0));
      // Back from the shifted frames: q - q_ref = R (p - p_ref) + T~.
      dq_translation = m.target_reference - r * m.source_reference + t_shifted;
      break;
    }
    case Method::kExactO3:  // [M] eq. 17 via eq. 13-15
      r = horn_polar(cross, false, false);
      break;
    case Method::kExactSO3:  // [M] eq. 27: flip the smallest eigen-direction when det M < 0
      r = horn_polar(cross, d.cross_det_sign < 0, false);
      break;
    case Method::kAffine:
    case Method::kAffineProjectedO3:
    case Method::kAffineProjectedO3Svd:
    case Method::kAffineProjectedSO3: {
      const Eigen::Matrix3d ra = affine_linear(m);  // [M] eq. 23
      if (method == Method::kAffine) {
        e.affine = AffineTransform(ra, m.target_centroid - ra * m.source_centroid);  // eq. 4
        e.status = Status::kOk;
        e.reason =
            ra.determinant() < 0.0 ? "unique; det A < 0: the map mirrors" : "unique solution";
        return e;
      }
      if (method == Method::kAffineProjectedO3) {
        r = horn_polar(ra, false, false);  // [M] eq. 21 applied to R_a (§4.2, §6.2)
      } else {
        const Eigen::JacobiSVD<Eigen::Matrix3d> svd(ra, Eigen::ComputeFullU | Eigen::ComputeFullV);
        const Eigen::Vector3d& sa = svd.singularValues();
        // The nearest rotation to R_a is unique iff sigma2 + sgn(det R_a) sigma3 > 0 (the same
        // gap as for M): an exact mirror image (all sigma equal, det < 0) has a whole family.
        if (method == Method::kAffineProjectedSO3 && ra.determinant() < 0.0 &&
            sa(1) - sa(2) <= options.degeneracy_tolerance * sa(0)) {
          return failure(method, Status::kAmbiguous,
                         format("det R_a < 0 with sigma2 = sigma3 (gap %.3g): the nearest "
                                "rotation to the affine solution is not unique",
                                (sa(1) - sa(2)) / sa(0)),
                         d);
        }
        // §6.3: eq. 22 (O(3)); §5.4/§6.7: eq. 30 (SO(3))
        r = nearest_orthogonal_svd(svd, method == Method::kAffineProjectedSO3);
      }
      break;
    }
  }

  const double s = scale_for(m, r, options.scale);
  e.similarity.scale = s;
  e.similarity.rotation = r;
  e.similarity.translation = (dq_translation && options.scale == ScaleMode::kFixed)
                                 ? *dq_translation
                                 : Eigen::Vector3d(m.target_centroid - s * (r * m.source_centroid));
  e.affine = AffineTransform(e.similarity);
  if (!e.similarity.rotation.allFinite() || !e.similarity.translation.allFinite() ||
      !std::isfinite(s)) {
    return failure(method, Status::kNonFiniteInput, "the solution overflowed", d);
  }
  // Only an O(3) method can return det R = -1 (the SO(3) ones build a rotation by construction).
  const bool reflection = method_group(method) == Group::kO3 && r.determinant() < 0.0;
  if (reflection) {
    e.status = Status::kReflection;
    e.reason =
        "det R = -1: the O(3) optimum is a reflection (mirrored model or wrong "
        "correspondences?); use an SO(3) method for a rotation";
  } else if (method_group(method) == Group::kSO3 && d.cross_det_sign < 0) {
    e.status = Status::kReflectionCorrected;
    e.reason =
        "det M < 0: returned the best proper rotation; the best orthogonal map would "
        "be a reflection";
  } else {
    e.status = Status::kOk;
    e.reason = "unique solution";
  }
  return e;
}

}  // namespace

Estimate solve(Method method, const PointMoments& moments, const SolveOptions& options) {
  return solve_impl(method, moments, nullptr, options);
}

Estimate solve(Method method, const Eigen::Ref<const Eigen::Matrix3Xd>& source,
               const Eigen::Ref<const Eigen::Matrix3Xd>& target, const SolveOptions& options) {
  return solve_impl(method, compute_moments(source, target), nullptr, options);
}

Estimate solve(Method method, const Eigen::Ref<const Eigen::Matrix3Xd>& source,
               const Eigen::Ref<const Eigen::Matrix3Xd>& target,
               const Eigen::Ref<const Eigen::VectorXd>& weights, const SolveOptions& options) {
  return solve_impl(method, compute_moments(source, target, weights), nullptr, options);
}

Estimate solve_walker_dual_quaternion(const PointMoments& moments, const NormalPairs& normals,
                                      const SolveOptions& options) {
  if (normals.source.cols() != normals.target.cols() ||
      (normals.weights.size() != 0 && normals.weights.size() != normals.source.cols())) {
    throw Error("solve_walker_dual_quaternion: normal pairs and weights differ in length");
  }
  if (normals.weights.size() != 0 && (normals.weights.array() < 0.0).any()) {
    throw Error("solve_walker_dual_quaternion: a normal weight is negative");
  }
  return solve_impl(Method::kWalkerDualQuaternion, moments, &normals, options);
}

namespace detail {

std::optional<Eigen::Vector4d> horn_quaternion_by_quartic(const Eigen::Matrix3d& m, double upper) {
  Eigen::Vector4d q;
  if (!horn_eigenvector_by_quartic(m, cross_invariants(m), upper, q, nullptr)) {
    return std::nullopt;
  }
  return q / std::sqrt(q.squaredNorm());
}

}  // namespace detail

}  // namespace georient
