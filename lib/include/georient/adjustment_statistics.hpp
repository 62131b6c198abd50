// georient: precision and blunder statistics of a least-squares absolute orientation.
//
// Model (the convention of transform.hpp), for corresponding points i = 1..n:
//
//     target_i = s R source_i + t + e_i,   e_i ~ N(0, C_i),
//     C_i = Sigma_target_i + (sR) Sigma_source_i (sR)^T      (errors in both sets, see refine.hpp)
//
// (for the affine type A replaces sR). Sigma_target_i is the full 3x3 a-priori covariance of
// target point i in m^2 (or I / w_i for a scalar weight w_i in 1/m^2); Sigma_source_i is optional.
// Linearised at the estimate, with the parameter increments
//
//     x = (omega_x, omega_y, omega_z, dT0_x, dT0_y, dT0_z, dlog s)        similarity (u = 7)
//     x = (omega, dT0)                                                     rigid      (u = 6)
//     x = (dA_11, dA_12, ..., dA_33, dT0)                                  affine     (u = 12)
//
// where omega is a small rotation about the x, y, z axes of the TARGET frame (R <- exp([omega]x)
// R), T0 = s R p0 + t is the image of the source reference point p0 (the source centroid weighted
// by 1/(tr C_i / 3)) and log s the natural log of the scale, the design matrix of point i is
//
//     A_i = [ -s [R (p_i - p0)]x ,  I ,  s R (p_i - p0) ]        (similarity; rigid drops the last)
//
// Every quantity below is formed on whitened blocks (C_i = L_i L_i^T, A~_i = L_i^-1 A_i,
// v~_i = L_i^-1 v_i) — the standard Gauss-Markov (and, with source covariances, Gauss-Helmert with
// condition equations target - sR source - t = 0) formulas (Niemeier, "Ausgleichungsrechnung",
// §§ 4, 6, 13; Ghilani, "Adjustment Computations", ch. 21):
//
//     N = sum A~_i^T A~_i,  Q_xx = N^-1,   v~ = residuals,   Omega = v^T P v = sum |v~_i|^2
//     redundancy r = m - u (m = 3n observed components; fewer with partial points, below),
//     a-posteriori variance factor sigma0^2 = Omega / r
//     Cov(x) = sigma0^2 Q_xx                                       (a posteriori)
//     Q_v~v~,ii = I - A~_i Q_xx A~_i^T,  redundancy number r_i = tr(Q_v~v~,ii), sum r_i = r
//     global test:      Omega ~ chi^2(r) under H0 (a-priori variance factor 1)
//
// (the w-test, the 3-D point test and the reliability figures below are formed on P and Q_vv)
//
// The redundancy number r_i is the trace of the point's 3x3 block of R = I - A (A^T P A)^-1 A^T P;
// it is invariant under the whitening.
//
// Reliability (Baarda; Teunissen, "Testing theory", §§ 3-4; the figures of GNU Gama and JAG3D) is
// written on the 3x3 blocks of P (P_i = C_i^-1, positive SEMI-definite: a component with zero
// weight is not observed) and of Q_vv = Q_ll - A Q_xx A^T, never on a Cholesky whitening, so that
// no figure depends on the order of the axes. For the blunder model l_i += c nabla (c a unit
// vector along one axis of the point's component frame, see StatisticsOptions::component_axes):
//
//     M_i = (P Q_vv P)_ii = P_i - P_i A_i Q_xx A_i^T P_i,   g_i = (P v)_i = P_i v_i
//     redundancy numbers  r_ij = (Q_vv P)_jj = (P_i^+ P_i - A_i Q_xx A_i^T P_i)_jj   in [0, 1]
//                         for uncorrelated components; sum_j r_ij = r_i, sum_ij r_ij = r
//     w-test              w_ij = g_ij / sqrt(M_i,jj)                  ~ N(0, 1) under H0
//     3-D point test      T_i = g_i^T M_i^+ g_i                       ~ chi^2(rank M_i) under H0
//     MDB                 nabla0_ij = delta0 / sqrt(M_i,jj)  (= sigma_ij delta0 / sqrt(r_ij) for
//                         uncorrelated components), delta0 = z(1 - alpha0/2) + z(power)
//                         (one-dimensional test; 4.13 for alpha0 = 0.001, power 0.80)
//     external reliability  nabla x_ij = Q_xx A_i^T P_i c nabla0_ij (the parameters an undetected
//                         blunder of MDB size would shift, reported as the shift of T0 in metres,
//                         of the rotation in arc-seconds and of the scale in ppm), and Baarda's
//                         delta-bar_ij = sqrt(nabla x^T Q_xx^-1 nabla x) = nabla0_ij
//                         sqrt(P_i,jj - M_i,jj) (= delta0 sqrt((1 - r_ij) / r_ij) uncorrelated):
//                         the largest shift of ANY function of the parameters, in its own sigmas
//     gross error         per component nabla^_ij = g_ij / M_i,jj (sd 1 / sqrt(M_i,jj)); per point
//                         the 3-D estimate nabla^_i = M_i^+ g_i (covariance M_i^+), the blunder in
//                         the target point (v = target - model, so a blunder b gives v ~ r b)
//     point precision     Sigma_i = sigma0^2 A_i Q_xx A_i^T: the a-posteriori covariance of the
//                         ADJUSTED point (the transformed source point s R p_i + t as the
//                         parameters determine it; the source point's own error, with source
//                         covariances, is not included); the 95 % horizontal error ellipse has
//                         the semi-axes 2.4477 sqrt(eigenvalues) of the 2x2 horizontal block
//                         (2.4477 = sqrt(chi^2_2(0.95))) and the vertical 95 % interval is
//                         +-1.96 sigma_z (component frame axes 1, 2 horizontal, 3 vertical).
//
// All of these are invariant under a permutation of the axes (each component's figure moves with
// its axis); the 3-D test and r_i under any rotation. For diagonal covariances the w-test is the
// classic per-coordinate test. Data snooping (robust.hpp) removes the point whose configured test
// has the smallest p-value: for the per-component test the largest |w_ij| over all components of
// all points (every w is N(0, 1)); for the 3-D test the smallest chi^2 upper-tail probability of
// T_i, which compares points with different numbers of observed components fairly. Components
// with zero weight or no redundancy (M_i,jj ~ 0) get no test: their w, r, MDB and gross error are
// NaN (absent in the reports).
//
// Partial points (Observations::observed): a point known only horizontally or only in height has
// the rank-2 or rank-1 weight P_i = W_i^T W_i (Observations::sqrt_weight: the inverse marginal
// covariance of its observed components along its observed axes, zero elsewhere). It adds only its
// observed components to m, to Omega and to the RMS; along component axes that are its observed
// axes, the unobserved component has no redundancy number, w, MDB or gross error (NaN: "not
// observed"); its adjusted-point precision is still given for all three axes.
//
// Units: translation standard deviations in metres (target units), rotation in arc-seconds, scale
// in ppm (parts per million of s, i.e. of d log s). Statistics are first order (linearised at the
// estimate); for survey geometries the nonlinearity is below 1e-6 relative.
//
// Failure modes: too few points for the redundancy (r <= 0) or a singular normal matrix (collinear
// target points) give `ok() == false` with a reason; a non-positive-definite covariance throws
// Error. Layer: refine (target georient_refine, sources in lib/src/refine/; docs/ARCHITECTURE.md).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "georient/observations.hpp"
#include "georient/parameter_constraints.hpp"
#include "georient/transform.hpp"

namespace georient {

/// A transform in the form any transform type can use: the affine map target = linear * source +
/// t, and the similarity parts when the type is rigid or similarity.
struct AdjustedTransform {
  TransformType type = TransformType::kSimilarity;
  SimilarityTransform similarity;  ///< valid for kRigid / kSimilarity
  AffineTransform affine;          ///< always valid (= similarity for kRigid / kSimilarity)
};

/// Per-point results. Indices refer to the columns of the Observations.
struct PointStatistics {
  Eigen::Index index = 0;
  bool used = false;                                   ///< false: excluded (zero weight)
  Eigen::Vector3d residual = Eigen::Vector3d::Zero();  ///< v = target - T(source), metres
  double residual_norm = 0.0;                          ///< |v|, metres
  /// r_ij = (Q_vv P)_jj along the component axes, in [0, 1] for uncorrelated components; NaN
  /// for a component with zero weight.
  Eigen::Vector3d redundancy_components = Eigen::Vector3d::Zero();
  double redundancy_number = 0.0;  ///< r_i = tr (Q_vv P)_ii, in [0, 3]
  /// Baarda's w per component, w_ij = (Pv)_ij / sqrt((P Q_vv P)_jj) (a-priori sigma0 = 1); NaN
  /// for a component without weight or redundancy.
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  double w_max = 0.0;  ///< max |w_ij| over the tested components (0 when none is tested)
  /// Studentised residuals w / sigma0_hat (Pope's tau, a-posteriori variance factor).
  Eigen::Vector3d studentized = Eigen::Vector3d::Zero();
  double point_test = 0.0;    ///< T_i = (Pv)_i^T (P Q_vv P)_ii^+ (Pv)_i, ~chi^2(point_test_dof)
  int point_test_dof = 3;     ///< rank of (P Q_vv P)_ii: 3 for a point with full redundancy
  double point_test_p = 1.0;  ///< upper-tail probability of T_i (its p-value)
  /// Natural log of the p-value of the configured test (per component: of |w_max|, two-sided),
  /// the statistic snooping ranks by; finite even when the p-value underflows.
  double log_p = 0.0;
  bool rejected = false;  ///< the configured test rejects this point

  // Reliability and precision (see the file comment), along the component axes; metres.
  Eigen::Vector3d mdb = Eigen::Vector3d::Zero();  ///< nabla0_ij; NaN: not testable
  /// Baarda's delta-bar_ij (dimensionless): the largest effect of an MDB-sized blunder on any
  /// function of the parameters, in units of that function's standard deviation.
  Eigen::Vector3d delta_bar = Eigen::Vector3d::Zero();
  /// The effect of an MDB-sized blunder in each component on the parameters: |shift of T0| in
  /// metres, |shift of the rotation vector| in arc-seconds, |shift of the scale| in ppm (NaN
  /// where the transform has no such parameter).
  Eigen::Vector3d mdb_translation_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d mdb_rotation_arcsec = Eigen::Vector3d::Zero();
  Eigen::Vector3d mdb_scale_ppm = Eigen::Vector3d::Zero();
  /// Estimated gross error of the point (3-D estimate M^+ (Pv)), metres, and the standard
  /// deviation of each component of that estimate (sqrt diag M^+); NaN where not estimable.
  Eigen::Vector3d gross_error = Eigen::Vector3d::Zero();
  Eigen::Vector3d gross_error_sd = Eigen::Vector3d::Zero();
  /// A-posteriori standard deviations of the adjusted point along the component axes, metres:
  /// sqrt diag sigma0^2 A_i Q_xx A_i^T (the full 3x3 is cofactor-propagated on demand).
  Eigen::Vector3d adjusted_sd = Eigen::Vector3d::Zero();
  /// The horizontal 95 % error ellipse of the adjusted point (axes 1, 2 of the component frame):
  /// semi-major and semi-minor axis in metres, and the azimuth of the major axis in degrees
  /// [0, 180), clockwise from axis 2 (north) towards axis 1 (east).
  double ellipse_a = 0.0;
  double ellipse_b = 0.0;
  double ellipse_azimuth_deg = 0.0;
  double vertical_95 = 0.0;  ///< half-width of the vertical 95 % interval, 1.96 sd(axis 3), m
};

/// How blunders are tested.
enum class BlunderTest {
  kPerComponent,  ///< |w_ij| > z(1 - alpha0/2) for any component (Baarda's data snooping)
  kPerPoint3D,    ///< T_i > chi^2_3(1 - alpha0) (one test per point for a 3-D blunder)
};

/// Options of compute_adjustment_statistics. Fields carry their defaults.
struct StatisticsOptions {
  /// Significance of the two-sided global chi-square test of sigma0^2 against 1.
  double global_alpha = 0.05;
  /// Significance alpha0 of each single blunder test (Baarda: 0.001, critical |w| = 3.29).
  double blunder_alpha = 0.001;
  BlunderTest blunder_test = BlunderTest::kPerComponent;
  /// Parameters held fixed (rigid/similarity; parameter_constraints.hpp). With any held, the
  /// rotation parameters are the angles rx ry rz of R = Rx Ry Rz (not omega), the translation
  /// parameters T0_k only for the free t_k, u the number of free parameters; the standard
  /// deviations of held parameters are NaN (not a parameter).
  ParameterConstraints fixed;
  /// Power of the one-dimensional test at the minimal detectable bias, (0, 1); 0.80 is the
  /// usual choice (Baarda's delta0 = 4.13 with alpha0 = 0.001).
  double power = 0.80;
  /// The axes along which per-component figures are given: empty for the target (fit) frame's
  /// axes, else a function of the observation column returning an orthonormal matrix whose ROWS
  /// are the axes in target coordinates (the workflow gives each point's east, north, up; a
  /// function, not a vector, so that a large problem holds no matrix per point). Rows 1, 2 are
  /// the horizontal plane of the error ellipse, row 3 the vertical. Not orthonormal: Error.
  std::function<Eigen::Matrix3d(Eigen::Index)> component_axes;
};

/// The precision report.
struct AdjustmentStatistics {
  /// Why the result is not ok; empty exactly when it is ok. A default-constructed result is not
  /// ok ("not computed").
  std::string reason = "not computed";
  bool ok() const { return reason.empty(); }
  TransformType type = TransformType::kSimilarity;  ///< the adjusted parameters
  Eigen::Index num_points = 0;                      ///< points used, n
  Eigen::Index num_observations = 0;                ///< m: observed components (3n when 3-D)
  int num_parameters = 0;                           ///< u
  Eigen::Index redundancy = 0;                      ///< r = m - u
  double weighted_square_sum = 0.0;                 ///< Omega = v^T P v
  double variance_factor = 0.0;                     ///< sigma0^2 = Omega / r
  double sigma0 = 0.0;                              ///< sqrt(sigma0^2)
  /// sqrt(3 sum v_ij^2 / m) over the observed components (= sqrt(sum |v_i|^2 / n) when 3-D), m
  double rms_residual = 0.0;

  /// Global test: Omega ~ chi^2(r); passes when lower <= Omega <= upper (two-sided, global_alpha).
  double global_alpha = 0.05;
  double chi2_lower = 0.0;
  double chi2_upper = 0.0;
  bool global_test_passed = false;

  /// The source reference point p0 that defines the translation parameter T0 = s R p0 + t.
  Eigen::Vector3d source_reference = Eigen::Vector3d::Zero();
  /// Parameter names in order, e.g. "omega_x", ..., "T0_x", ..., "log_scale" or "a11", ....
  std::vector<std::string> parameter_names;
  Eigen::MatrixXd cofactor;               ///< Q_xx = N^-1 (a-priori covariance, sigma0 = 1)
  Eigen::MatrixXd covariance;             ///< sigma0^2 Q_xx (a posteriori)
  Eigen::MatrixXd correlation;            ///< Q_xx(i,j) / sqrt(Q_xx(i,i) Q_xx(j,j))
  Eigen::VectorXd parameter_sd;           ///< sqrt(diag(covariance)), in parameter units
  Eigen::VectorXd parameter_sd_a_priori;  ///< sqrt(diag(cofactor))
  /// The a-posteriori covariance in the FULL model's parameters, the parameterization of the
  /// transform file's "covariance" (transform_file.hpp): omega_x omega_y omega_z T0_x T0_y T0_z
  /// (log_scale for a similarity), a11 ... a33 T0 for an affine map. Without held parameters
  /// these are parameter_names and covariance themselves. With held parameters (whose own
  /// parameters are the angles of R = Rx Ry Rz) it is J covariance J^T, J = d(full)/d(free) at
  /// the estimate: omega = E d(rx, ry, rz) (E the Euler-rate matrix of R = Rx Ry Rz), T0_k of a
  /// free t_k is the free T0_k, T0_k of a held t_k moves with rotation and scale as (s R p0)_k.
  /// A full parameter that the held ones fix has an exactly zero row and column: log_scale with
  /// the scale held, omega with all rotations held, omega_x and omega_y with rx and ry held (a
  /// held single angle other than that pair leaves omega free in general: omega is about the
  /// fit frame's axes after R, not an Euler angle).
  std::vector<std::string> full_parameter_names;
  Eigen::MatrixXd full_covariance;

  /// A-posteriori standard deviations in survey units (rigid/similarity; NaN where not a
  /// parameter).
  Eigen::Vector3d translation_sd_m = Eigen::Vector3d::Zero();         ///< of T0 (at p0), metres
  Eigen::Vector3d origin_translation_sd_m = Eigen::Vector3d::Zero();  ///< of t (at source origin)
  Eigen::Vector3d rotation_sd_arcsec = Eigen::Vector3d::Zero();       ///< about target x, y, z
  double scale_sd_ppm = 0.0;                                          ///< of s, relative

  /// Blunder tests.
  BlunderTest blunder_test = BlunderTest::kPerComponent;
  double blunder_alpha = 0.001;
  double blunder_critical = 0.0;  ///< critical |w| or critical T_i (3 components)
  /// Reliability constants: the power, delta0 = z(1 - alpha0/2) + z(power) of the MDB, and the
  /// 95 % factors of the error ellipse (2.4477) and of the vertical interval (1.96).
  double power = 0.80;
  double delta0 = 0.0;
  double ellipse_factor = 0.0;
  double vertical_factor = 0.0;
  std::vector<PointStatistics> points;  ///< one per observation column
  Eigen::Index worst_point = -1;        ///< index of the largest test statistic, -1 if none
  bool any_rejected = false;
};

/// Computes the statistics of the adjustment at `transform` (normally the least-squares optimum
/// from refine(); at any other transform the numbers describe that transform's residuals with the
/// optimum's linearisation). Throws Error on malformed observations.
AdjustmentStatistics compute_adjustment_statistics(const Observations& observations,
                                                   const AdjustedTransform& transform,
                                                   const StatisticsOptions& options = {});

/// What a failed global test means and what to check, in a surveyor's words (one paragraph, no
/// trailing newline); empty when the test passed or the statistics are not usable. Reports print
/// it under the test's verdict.
std::string global_test_advice(const AdjustmentStatistics& statistics);

// ---------------------------------------------------------------------------------------------
// Distribution functions, implemented here (no Boost). Accuracy: ~1e-14 absolute for the
// cumulative functions, quantiles to ~1e-12 relative (bisection bracket then Newton).

/// Regularised lower incomplete gamma P(a, x) = gamma(a, x) / Gamma(a), a > 0, x >= 0.
/// Series for x < a + 1, Lentz continued fraction for Q otherwise (Numerical Recipes §6.2).
double regularized_gamma_p(double a, double x);
/// Chi-square cumulative distribution function with k > 0 degrees of freedom: P(k/2, x/2).
double chi_square_cdf(double x, double k);
/// Chi-square quantile: x with chi_square_cdf(x, k) = p, p in (0, 1). Throws Error otherwise.
double chi_square_quantile(double p, double k);
/// Natural log of the chi-square upper-tail probability 1 - chi_square_cdf(x, k), accurate where
/// the probability itself underflows (the continued fraction is summed in logs); 0 for x <= 0.
double chi_square_log_upper_tail(double x, double k);
/// Standard normal cumulative distribution function (via std::erfc, accurate in both tails).
double normal_cdf(double x);
/// Standard normal quantile, p in (0, 1). Throws Error otherwise.
double normal_quantile(double p);

}  // namespace georient
