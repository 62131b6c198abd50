// Adjustment statistics: distribution functions against table values, precision against known
// answers, a finite-difference Jacobian and Monte Carlo, redundancy numbers, the w-test.
#include "georient/adjustment_statistics.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cstdio>
#include <random>

#include "georient/closed_form.hpp"
#include "georient/error.hpp"
#include "georient/refine.hpp"
#include "reliability_oracle.hpp"
#include "test_util.hpp"

namespace georient {
namespace {

using testing::add_noise;
using testing::random_points;
using testing::random_rotation;

// ---- Distribution functions ----------------------------------------------------------------

// Table values: NIST/SEMATECH e-Handbook of Statistical Methods, §1.3.6.7.4 "Critical values of
// the chi-square distribution" (3 decimals, so the tolerance is half a unit of the last decimal).
TEST(AdjustmentStatisticsDistributions, ChiSquareQuantilesMatchTheNistTable) {
  struct Row {
    double k, p, value;
  };
  const Row rows[] = {
      {1, 0.95, 3.841},      {1, 0.999, 10.828},  {3, 0.95, 7.815},     {3, 0.99, 11.345},
      {3, 0.999, 16.266},    {10, 0.90, 15.987},  {10, 0.95, 18.307},   {10, 0.975, 20.483},
      {10, 0.99, 23.209},    {10, 0.999, 29.588}, {10, 0.10, 4.865},    {10, 0.05, 3.940},
      {10, 0.025, 3.247},    {10, 0.01, 2.558},   {100, 0.95, 124.342}, {100, 0.99, 135.807},
      {100, 0.999, 149.449}, {100, 0.10, 82.358}, {100, 0.05, 77.929},  {100, 0.025, 74.222},
      {100, 0.01, 70.065},
  };
  for (const Row& r : rows) {
    SCOPED_TRACE("k = " + std::to_string(r.k) + ", p = " + std::to_string(r.p));
    EXPECT_NEAR(chi_square_quantile(r.p, r.k), r.value, 5.01e-4);
    EXPECT_NEAR(chi_square_cdf(r.value, r.k), r.p, 1e-4);
  }
}

// Normal quantiles to 15 digits: Abramowitz & Stegun, Table 26.5 / the standard values
// z(0.975) = 1.959963984540054, z(0.995) = 2.575829303548901, z(0.9995) = 3.290526731491926.
TEST(AdjustmentStatisticsDistributions, NormalQuantilesKnownValues) {
  EXPECT_NEAR(normal_quantile(0.975), 1.959963984540054, 1e-12);
  EXPECT_NEAR(normal_quantile(0.995), 2.575829303548901, 1e-12);
  EXPECT_NEAR(normal_quantile(0.9995), 3.290526731491926, 1e-12);
  EXPECT_NEAR(normal_quantile(0.025), -1.959963984540054, 1e-12);
  EXPECT_NEAR(normal_quantile(0.5), 0.0, 1e-15);
  EXPECT_NEAR(normal_cdf(1.959963984540054), 0.975, 1e-15);
  EXPECT_THROW(normal_quantile(0.0), Error);
  EXPECT_THROW(normal_quantile(1.0), Error);
  EXPECT_THROW(chi_square_quantile(0.5, 0.0), Error);
}

// Closed-form special cases of the incomplete gamma function: P(1, x) = 1 - e^-x,
// P(1/2, x) = erf(sqrt x) (so chi^2_1 is the square of a normal), chi^2_2 cdf = 1 - e^-x/2.
TEST(AdjustmentStatisticsDistributions, IncompleteGammaSpecialCases) {
  for (double x : {1e-8, 0.01, 0.5, 1.0, 2.0, 5.0, 20.0, 60.0}) {
    SCOPED_TRACE(x);
    EXPECT_NEAR(regularized_gamma_p(1.0, x), -std::expm1(-x), 1e-14);
    EXPECT_NEAR(regularized_gamma_p(0.5, x), std::erf(std::sqrt(x)), 1e-14);
    EXPECT_NEAR(chi_square_cdf(x, 2.0), -std::expm1(-0.5 * x), 1e-14);
    EXPECT_NEAR(chi_square_cdf(x * x, 1.0), 2.0 * normal_cdf(x) - 1.0, 1e-13);
  }
  // Round trip through the quantile, in both tails.
  for (double k : {1.0, 3.0, 17.0, 250.0}) {
    for (double p : {1e-6, 0.01, 0.5, 0.99, 1 - 1e-9}) {
      EXPECT_NEAR(chi_square_cdf(chi_square_quantile(p, k), k), p, 1e-12 * std::max(1.0, p));
    }
  }
}

// ---- Data -------------------------------------------------------------------------------------

struct Scene {
  SimilarityTransform truth;
  Observations obs;  // target noise free
};

// n model points in a 300 x 300 x 60 m block, control in UTM-sized coordinates.
Scene make_scene(std::mt19937_64& rng, Eigen::Index n, double scale = 1.25) {
  Scene sc;
  sc.obs.source = random_points(rng, n, 150.0, Eigen::Vector3d(1000, 2000, 100));
  sc.obs.source.row(2) = (sc.obs.source.row(2).array() - 100.0) * 0.2 + 100.0;
  sc.truth.scale = scale;
  sc.truth.rotation = random_rotation(rng);
  sc.truth.translation = Eigen::Vector3d(500000.0, 5500000.0, 300.0) -
                         scale * sc.truth.rotation * Eigen::Vector3d(1000, 2000, 100);
  sc.obs.target = sc.truth.apply(sc.obs.source);
  return sc;
}

// A random symmetric positive definite covariance with standard deviations in [lo, hi].
Eigen::Matrix3d random_covariance(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  const Eigen::Matrix3d g = random_rotation(rng);
  const Eigen::Vector3d sd(u(rng), u(rng), u(rng));
  return g * sd.cwiseAbs2().asDiagonal() * g.transpose();
}

AdjustedTransform adjusted(const SimilarityTransform& s, TransformType model) {
  AdjustedTransform t;
  t.type = model;
  t.similarity = s;
  t.affine = AffineTransform(s);
  return t;
}

// ---- Precision --------------------------------------------------------------------------------

// Known answers of the linear theory for isotropic sigma (every point the same): at the centroid
// the translation is uncorrelated with rotation and scale, so sd(T0) = sigma / sqrt(n) exactly,
// and sd(log s) = sigma / (s sqrt(sum |p_i - p0|^2)) (the columns of omega and log s are
// orthogonal: (a x e_k) . a = 0).
TEST(AdjustmentStatisticsPrecision, IsotropicKnownAnswers) {
  std::mt19937_64 rng(8001);
  Scene sc = make_scene(rng, 16);
  const double sigma = 0.02;
  sc.obs.weights = Eigen::VectorXd::Constant(16, 1.0 / (sigma * sigma));
  const AdjustmentStatistics st =
      compute_adjustment_statistics(sc.obs, adjusted(sc.truth, TransformType::kSimilarity));
  ASSERT_TRUE(st.ok()) << st.reason;
  EXPECT_EQ(st.redundancy, 3 * 16 - 7);
  for (int k = 3; k < 6; ++k) EXPECT_NEAR(st.parameter_sd_a_priori[k], sigma / 4.0, 1e-15);
  const Eigen::Vector3d p0 = sc.obs.source.rowwise().mean();
  EXPECT_LT((st.source_reference - p0).norm(), 1e-9);
  const double spread = (sc.obs.source.colwise() - p0).squaredNorm();
  EXPECT_NEAR(st.parameter_sd_a_priori[6], sigma / (sc.truth.scale * std::sqrt(spread)), 1e-15);
  EXPECT_NEAR(st.correlation(3, 6), 0.0, 1e-10);
  EXPECT_NEAR(st.correlation(0, 6), 0.0, 1e-10);
  // Noise-free: zero residuals, so the a-posteriori covariance vanishes.
  EXPECT_LT(st.weighted_square_sum, 1e-10);
}

// The cofactor matrix equals (J^T P J)^-1 with J by central differences of the residuals with
// respect to the documented parameters (rotation about the target axes, T0, log s) — an
// independent check of the analytic design matrix, with full correlated covariances.
TEST(AdjustmentStatisticsPrecision, CofactorMatchesFiniteDifferenceJacobian) {
  std::mt19937_64 rng(8002);
  Scene sc = make_scene(rng, 9);
  for (Eigen::Index i = 0; i < 9; ++i) {
    sc.obs.target_covariances.push_back(random_covariance(rng, 0.005, 0.05));
  }
  sc.obs.source_covariances.assign(9, Eigen::Matrix3d::Zero());
  sc.obs.source_covariances[2] = random_covariance(rng, 0.01, 0.02);  // one EIV point
  for (TransformType model : {TransformType::kRigid, TransformType::kSimilarity}) {
    SCOPED_TRACE(transform_type_name(model));
    const AdjustmentStatistics st =
        compute_adjustment_statistics(sc.obs, adjusted(sc.truth, model));
    ASSERT_TRUE(st.ok());
    const int u = parameter_count(model);
    const Eigen::Vector3d p0 = st.source_reference;
    auto model_points = [&](const Eigen::VectorXd& x) {
      const Eigen::Matrix3d r =
          Eigen::AngleAxisd(x.head<3>().norm(), x.head<3>().normalized()).toRotationMatrix() *
          sc.truth.rotation;
      const double s = sc.truth.scale * (u == 7 ? std::exp(x[6]) : 1.0);
      // Relative to the constant T0 of the truth, so that differences are not of UTM numbers.
      return Eigen::Matrix3Xd((s * r * (sc.obs.source.colwise() - p0)).colwise() +
                              Eigen::Vector3d(x.segment<3>(3)));
    };
    Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(u, u);
    const double h = 1e-6;
    for (Eigen::Index i = 0; i < 9; ++i) {
      Eigen::Matrix<double, 3, Eigen::Dynamic> j(3, u);
      for (int k = 0; k < u; ++k) {
        Eigen::VectorXd xp = Eigen::VectorXd::Zero(u);
        xp[k] = h;
        const Eigen::VectorXd xm = -xp;
        j.col(k) = (model_points(xp).col(i) - model_points(xm).col(i)) / (2 * h);
      }
      const Eigen::Matrix3d c = sc.obs.residual_covariance(i, sc.truth.linear());
      normal += j.transpose() * c.inverse() * j;
    }
    const Eigen::MatrixXd q = normal.inverse();
    for (int a = 0; a < u; ++a) {
      for (int b = 0; b < u; ++b) {
        EXPECT_NEAR(st.cofactor(a, b), q(a, b), 1e-6 * std::sqrt(q(a, a) * q(b, b)))
            << a << "," << b;
      }
    }
  }
}

// Property: redundancy numbers lie in [0, 3] per point and sum to r = 3n - u; every w is finite.
TEST(AdjustmentStatisticsPrecision, RedundancyNumbersSumToTheRedundancy) {
  std::mt19937_64 rng(8003);
  Scene sc = make_scene(rng, 8);
  for (Eigen::Index i = 0; i < 8; ++i) {
    sc.obs.target_covariances.push_back(random_covariance(rng, 0.005, 0.05));
  }
  sc.obs.target = add_noise(rng, sc.obs.target, 0.01);
  for (TransformType model :
       {TransformType::kRigid, TransformType::kSimilarity, TransformType::kAffine}) {
    SCOPED_TRACE(transform_type_name(model));
    const AdjustmentStatistics st =
        compute_adjustment_statistics(sc.obs, adjusted(sc.truth, model));
    ASSERT_TRUE(st.ok());
    double sum = 0.0;
    for (const PointStatistics& p : st.points) {
      EXPECT_GE(p.redundancy_number, -1e-12);
      EXPECT_LE(p.redundancy_number, 3.0 + 1e-12);
      EXPECT_TRUE(p.w.allFinite());
      sum += p.redundancy_number;
    }
    EXPECT_NEAR(sum, static_cast<double>(st.redundancy), 1e-9);
    EXPECT_EQ(st.redundancy, 24 - parameter_count(model));
  }
}

TEST(AdjustmentStatisticsPrecision, NotDeterminedIsAResultNotAnError) {
  std::mt19937_64 rng(8004);
  Scene sc = make_scene(rng, 2);
  AdjustmentStatistics st =
      compute_adjustment_statistics(sc.obs, adjusted(sc.truth, TransformType::kSimilarity));
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.reason.find("redundancy"), std::string::npos);
  // Collinear control: rotation about the line is not determined.
  Scene line = make_scene(rng, 6);
  for (Eigen::Index i = 0; i < 6; ++i) {
    line.obs.source.col(i) = Eigen::Vector3d(1000, 2000, 100) + i * Eigen::Vector3d(10, 5, 1);
  }
  line.obs.target = line.truth.apply(line.obs.source);
  st = compute_adjustment_statistics(line.obs, adjusted(line.truth, TransformType::kRigid));
  EXPECT_FALSE(st.ok());
  // Caller bug: a covariance that is not positive definite.
  Scene bad = make_scene(rng, 5);
  bad.obs.target_covariances.assign(5, Eigen::Matrix3d::Zero());
  EXPECT_THROW(compute_adjustment_statistics(bad.obs, adjusted(bad.truth, TransformType::kRigid)),
               Error);
}

// Monte Carlo: the reported standard deviations of every parameter match the sample standard
// deviations of the refined estimates within 10 % (1000 trials: the sampling error of a standard
// deviation is ~2.2 %), with full correlated covariances; the mean sigma0^2 is 1 and the global
// test rejects at its significance (binomial bound). Also with errors in the model points.
void monte_carlo(bool errors_in_variables, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::printf("[monte carlo] seed %llu, errors in variables %d\n",
              static_cast<unsigned long long>(seed), errors_in_variables ? 1 : 0);
  const Eigen::Index n = 10;
  Scene sc = make_scene(rng, n);
  std::vector<Eigen::Matrix3d> source_cov;
  for (Eigen::Index i = 0; i < n; ++i) {
    sc.obs.target_covariances.push_back(random_covariance(rng, 0.01, 0.05));
    if (errors_in_variables) source_cov.push_back(random_covariance(rng, 0.005, 0.02));
  }
  std::vector<Eigen::Matrix3d> target_chol, source_chol;
  for (Eigen::Index i = 0; i < n; ++i) {
    target_chol.emplace_back(sc.obs.target_covariances[i].llt().matrixL());
    if (errors_in_variables) source_chol.emplace_back(source_cov[i].llt().matrixL());
  }
  const int trials = 1000;
  const int u = 7;
  std::normal_distribution<double> g(0.0, 1.0);
  auto gauss = [&] { return Eigen::Vector3d(g(rng), g(rng), g(rng)); };
  Eigen::MatrixXd samples(u, trials);
  Eigen::VectorXd reported_a_priori = Eigen::VectorXd::Zero(u);
  Eigen::VectorXd reported_a_posteriori = Eigen::VectorXd::Zero(u);
  double variance_factor_sum = 0.0;
  int global_rejections = 0;
  RefineOptions options;
  options.type = TransformType::kSimilarity;
  for (int trial = 0; trial < trials; ++trial) {
    Observations obs = sc.obs;
    for (Eigen::Index i = 0; i < n; ++i) {
      obs.target.col(i) += target_chol[i] * gauss();
      if (errors_in_variables) obs.source.col(i) += source_chol[i] * gauss();
    }
    if (errors_in_variables) obs.source_covariances = source_cov;
    const Estimate est = solve(Method::kArunSvd, obs.source, obs.target, obs.reference_weights(),
                               SolveOptions{ScaleMode::kUmeyama});
    ASSERT_TRUE(est.ok());
    const RefineResult res = refine(obs, est, options);
    ASSERT_TRUE(res.ok() && res.statistics && res.statistics->ok());
    const AdjustmentStatistics& st = *res.statistics;
    const SimilarityTransform& e = res.transform.similarity;
    const Eigen::AngleAxisd da(e.rotation * sc.truth.rotation.transpose());
    samples.col(trial).head<3>() = da.angle() * da.axis();
    // T0 at this trial's reference point (the source centroid moves with EIV noise).
    samples.col(trial).segment<3>(3) = e * st.source_reference - sc.truth * st.source_reference;
    samples(6, trial) = std::log(e.scale / sc.truth.scale);
    reported_a_priori += st.parameter_sd_a_priori;
    reported_a_posteriori += st.parameter_sd;
    variance_factor_sum += st.variance_factor;
    global_rejections += st.global_test_passed ? 0 : 1;
  }
  reported_a_priori /= trials;
  reported_a_posteriori /= trials;
  const Eigen::VectorXd mean = samples.rowwise().mean();
  const Eigen::VectorXd sample_sd =
      ((samples.colwise() - mean).rowwise().squaredNorm() / (trials - 1)).cwiseSqrt();
  for (int k = 0; k < u; ++k) {
    std::printf(
        "[monte carlo] parameter %d: sample sd %.4e, reported a priori %.4e, a posteriori "
        "%.4e (ratio %.3f)\n",
        k, sample_sd[k], reported_a_priori[k], reported_a_posteriori[k],
        sample_sd[k] / reported_a_priori[k]);
    EXPECT_NEAR(sample_sd[k] / reported_a_priori[k], 1.0, 0.10) << "parameter " << k;
    // The a-posteriori sd averages sigma0 * sd, and E[sigma0] = 1 - O(1/r): within 10 % too.
    EXPECT_NEAR(sample_sd[k] / reported_a_posteriori[k], 1.0, 0.10) << "parameter " << k;
  }
  // E[sigma0^2] = 1 with sd sqrt(2/r) per trial (r = 23): the mean of 1000 is 1 +- 0.009.
  const double mean_variance_factor = variance_factor_sum / trials;
  std::printf("[monte carlo] mean sigma0^2 %.4f, global test rejections %d of %d (alpha 0.05)\n",
              mean_variance_factor, global_rejections, trials);
  EXPECT_NEAR(mean_variance_factor, 1.0, 0.05);
  // Binomial(1000, 0.05): mean 50, sd 6.9; 5 sd either side.
  EXPECT_GE(global_rejections, 15);
  EXPECT_LE(global_rejections, 85);
}

TEST(AdjustmentStatisticsPrecision, CovarianceMatchesMonteCarlo) { monte_carlo(false, 8005); }
TEST(AdjustmentStatisticsPrecision, ErrorsInVariablesCovarianceMatchesMonteCarlo) {
  monte_carlo(true, 8006);
}

// ---- Blunder tests ------------------------------------------------------------------------------

// On clean data each w_ij is N(0, 1) and each T_i chi^2(3): over many adjustments the tests reject
// no more often than their significance. alpha0 = 0.01 here so that the counts are informative;
// the binomial bound is the mean + 5 sd (the tests within one adjustment are slightly correlated,
// which widens the spread a little but leaves the mean).
TEST(AdjustmentStatisticsBlunderTest, CleanDataFlagsAtTheSignificanceLevel) {
  const std::uint64_t seed = 8007;
  std::mt19937_64 rng(seed);
  const int trials = 400;
  const Eigen::Index n = 20;
  const double sigma = 0.01;
  StatisticsOptions per_component;
  per_component.blunder_alpha = 0.01;
  StatisticsOptions per_point = per_component;
  per_point.blunder_test = BlunderTest::kPerPoint3D;
  long component_rejections = 0;
  long point_rejections = 0;
  for (int trial = 0; trial < trials; ++trial) {
    Scene sc = make_scene(rng, n, 1.0);
    sc.obs.target = add_noise(rng, sc.obs.target, sigma);
    sc.obs.weights = Eigen::VectorXd::Constant(n, 1.0 / (sigma * sigma));
    // Isotropic weights: the closed form is the least-squares optimum (refine_test certifies it).
    const Estimate est = solve(Method::kArunSvd, sc.obs.source, sc.obs.target, sc.obs.weights);
    const AdjustmentStatistics st = compute_adjustment_statistics(
        sc.obs, adjusted(est.similarity, TransformType::kRigid), per_component);
    const AdjustmentStatistics st3 = compute_adjustment_statistics(
        sc.obs, adjusted(est.similarity, TransformType::kRigid), per_point);
    ASSERT_TRUE(st.ok());
    for (const PointStatistics& p : st.points) {
      component_rejections += (p.w.cwiseAbs().array() > st.blunder_critical).count();
    }
    for (const PointStatistics& p : st3.points) point_rejections += p.rejected ? 1 : 0;
  }
  const double tests = 3.0 * n * trials;
  const double expected = 0.01 * tests;
  std::printf(
      "[w-test] seed %llu: %ld of %.0f component tests reject (expected %.0f); %ld of "
      "%d point tests (expected %.0f)\n",
      static_cast<unsigned long long>(seed), component_rejections, tests, expected,
      point_rejections, static_cast<int>(n * trials), 0.01 * n * trials);
  EXPECT_LE(component_rejections, expected + 5.0 * std::sqrt(expected));
  EXPECT_GE(component_rejections, expected - 5.0 * std::sqrt(expected));
  const double expected_points = 0.01 * n * trials;
  EXPECT_LE(point_rejections, expected_points + 5.0 * std::sqrt(expected_points));
  EXPECT_GE(point_rejections, expected_points - 5.0 * std::sqrt(expected_points));
}

// A 10-sigma blunder in the height of one control point: both tests flag that point, and it has
// the largest statistic.
TEST(AdjustmentStatisticsBlunderTest, FindsAPlantedTenSigmaBlunder) {
  std::mt19937_64 rng(8008);
  const Eigen::Index n = 20;
  const double sigma = 0.01;
  Scene sc = make_scene(rng, n, 1.0);
  sc.obs.target = add_noise(rng, sc.obs.target, sigma);
  sc.obs.target(2, 13) += 10.0 * sigma;
  sc.obs.weights = Eigen::VectorXd::Constant(n, 1.0 / (sigma * sigma));
  const Estimate est = solve(Method::kArunSvd, sc.obs.source, sc.obs.target, sc.obs.weights);
  for (BlunderTest test : {BlunderTest::kPerComponent, BlunderTest::kPerPoint3D}) {
    StatisticsOptions options;
    options.blunder_test = test;
    const AdjustmentStatistics st = compute_adjustment_statistics(
        sc.obs, adjusted(est.similarity, TransformType::kRigid), options);
    ASSERT_TRUE(st.ok());
    EXPECT_EQ(st.worst_point, 13);
    EXPECT_TRUE(st.points[13].rejected);
    EXPECT_GT(st.points[13].w.cwiseAbs().maxCoeff(), 8.0);  // 10 sqrt(r_ij), r_ij ~ 0.9
    EXPECT_FALSE(st.global_test_passed);
  }
  // The critical values: Baarda's 3.29 for alpha0 = 0.001 and chi^2_3(0.999) = 16.266.
  EXPECT_NEAR(normal_quantile(1.0 - 0.0005), 3.2905, 1e-4);
}

// The advice follows the side on which the global test failed, and is silent when it passed.
TEST(AdjustmentStatisticsGlobalTestAdvice, SaysWhatAFailureMeansOnEachSide) {
  AdjustmentStatistics st;
  st.reason.clear();  // ok()
  st.global_alpha = 0.05;
  st.chi2_lower = 10.0;
  st.chi2_upper = 30.0;
  st.global_test_passed = true;
  st.weighted_square_sum = 20.0;
  EXPECT_EQ(global_test_advice(st), "");
  st.global_test_passed = false;
  st.weighted_square_sum = 45.0;
  st.sigma0 = 1.3;
  const std::string high = global_test_advice(st);
  EXPECT_NE(high.find("larger than the a-priori sigmas predict (sigma0 1.30 > 1)"),
            std::string::npos)
      << high;
  EXPECT_NE(high.find("height system"), std::string::npos);
  EXPECT_NE(high.find("in 5 % of surveys"), std::string::npos) << high;
  st.weighted_square_sum = 5.0;
  st.sigma0 = 0.4;
  const std::string low = global_test_advice(st);
  EXPECT_NE(low.find("smaller than the a-priori sigmas predict (sigma0 0.40 < 1)"),
            std::string::npos)
      << low;
  st.reason = "no redundancy";  // not ok()
  EXPECT_EQ(global_test_advice(st), "");
}

// ---- Reliability (issue 19 items 3, 4) --------------------------------------------------------

using testing::dense_adjustment;
using testing::DenseAdjustment;

// Difference of two axis directions in degrees, modulo 180, in [-90, 90].
double axis_angle_diff(double a, double b) {
  double d = std::fmod(a - b, 180.0);
  if (d > 90.0) d -= 180.0;
  if (d < -90.0) d += 180.0;
  return d;
}

double rel_diff(double a, double b) {
  return std::fabs(a - b) / std::max({std::fabs(a), std::fabs(b), 1e-300});
}

// Known answer: the 8 vertices of a cube, isotropic sigma. The cube's symmetries that fix a vertex
// permute its axes, so all 24 components have the same redundancy number, r / 24 = 17/24 for a
// similarity (u = 7) and 18/24 for a rigid motion; along the cube's axes (component_axes = the
// rotation's columns) MDB = sigma delta0 / sqrt(r_ij), delta0 = z(1 - alpha0/2) + z(power)
// (Baarda's 4.13 for 0.001 and 80 %), delta-bar = delta0 sqrt((1 - r_ij) / r_ij), and the shift of
// T0 by an MDB blunder is MDB / 8 (T0 is the mean, uncorrelated with rotation and scale).
TEST(AdjustmentStatisticsReliability, MdbOfACubeMatchesTheTextbookFormula) {
  std::mt19937_64 rng(8101);
  Scene sc;
  sc.truth.scale = 1.3;
  sc.truth.rotation = random_rotation(rng);
  sc.truth.translation = Eigen::Vector3d(500000.0, 5500000.0, 300.0);
  sc.obs.source.resize(3, 8);
  for (int k = 0; k < 8; ++k) {
    sc.obs.source.col(k) = Eigen::Vector3d(k & 1 ? 50 : -50, k & 2 ? 50 : -50, k & 4 ? 50 : -50);
  }
  sc.obs.target = sc.truth.apply(sc.obs.source);
  const double sigma = 0.01;
  sc.obs.weights = Eigen::VectorXd::Constant(8, 1.0 / (sigma * sigma));
  const double z_alpha = 3.290526731491926;  // z(1 - 0.001/2)
  for (const double power : {0.80, 0.90}) {
    const double z_power = power == 0.80 ? 0.8416212335729143 : 1.2815515655446004;
    for (TransformType model : {TransformType::kRigid, TransformType::kSimilarity}) {
      SCOPED_TRACE(std::string(transform_type_name(model)) + " power " + std::to_string(power));
      StatisticsOptions options;
      options.power = power;
      const Eigen::Matrix3d cube_axes = sc.truth.rotation.transpose();
      options.component_axes = [cube_axes](Eigen::Index) { return cube_axes; };
      const AdjustmentStatistics st =
          compute_adjustment_statistics(sc.obs, adjusted(sc.truth, model), options);
      ASSERT_TRUE(st.ok()) << st.reason;
      const double delta0 = z_alpha + z_power;
      EXPECT_NEAR(st.delta0, delta0, 1e-12);
      if (power == 0.80) {
        EXPECT_NEAR(st.delta0, 4.13, 0.005);
      }
      const double r = (24.0 - parameter_count(model)) / 24.0;
      for (const PointStatistics& p : st.points) {
        for (int j = 0; j < 3; ++j) {
          EXPECT_NEAR(p.redundancy_components[j], r, 1e-12);
          EXPECT_NEAR(p.mdb[j], sigma * delta0 / std::sqrt(r), 1e-12);
          EXPECT_NEAR(p.delta_bar[j], delta0 * std::sqrt((1 - r) / r), 1e-10);
          EXPECT_NEAR(p.mdb_translation_m[j], p.mdb[j] / 8.0, 1e-12);
        }
      }
    }
  }
}

// Every figure against the dense oracle (reliability_oracle.hpp) with full correlated target
// covariances and one point with a source covariance: r_ij = (Q_vv P)_jj, w, T_i, MDB, delta-bar,
// the parameter shifts, the gross error and the adjusted point's covariance.
TEST(AdjustmentStatisticsReliability, EveryFigureMatchesTheDenseMatrices) {
  std::mt19937_64 rng(8102);
  const Eigen::Index n = 7;
  Scene sc = make_scene(rng, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    sc.obs.target_covariances.push_back(random_covariance(rng, 0.005, 0.05));
  }
  sc.obs.source_covariances.assign(n, Eigen::Matrix3d::Zero());
  sc.obs.source_covariances[3] = random_covariance(rng, 0.01, 0.02);
  sc.obs.target = add_noise(rng, sc.obs.target, 0.02);
  std::vector<Eigen::Matrix3d> axes;
  for (Eigen::Index i = 0; i < n; ++i) axes.push_back(random_rotation(rng));
  for (const bool with_axes : {false, true}) {
    SCOPED_TRACE(with_axes ? "component axes" : "target axes");
    StatisticsOptions options;
    if (with_axes) {
      options.component_axes = [&axes](Eigen::Index i) {
        return axes[static_cast<std::size_t>(i)];
      };
    }
    const AdjustmentStatistics st = compute_adjustment_statistics(
        sc.obs, adjusted(sc.truth, TransformType::kSimilarity), options);
    ASSERT_TRUE(st.ok());
    const DenseAdjustment d = dense_adjustment(sc.obs, sc.truth, 7, st.source_reference,
                                               with_axes ? axes : std::vector<Eigen::Matrix3d>{});
    const double tol = 1e-6;  // the finite-difference design
    for (Eigen::Index i = 0; i < n; ++i) {
      const PointStatistics& p = st.points[i];
      const Eigen::Matrix3d mi = d.m.block<3, 3>(3 * i, 3 * i);
      const Eigen::Vector3d gi = d.g.segment<3>(3 * i);
      EXPECT_NEAR(p.point_test, gi.dot(mi.inverse() * gi), tol * p.point_test);
      EXPECT_EQ(p.point_test_dof, 3);
      EXPECT_NEAR(p.point_test_p, 1.0 - chi_square_cdf(p.point_test, 3), 1e-12);
      const Eigen::Vector3d nabla = mi.inverse() * gi;
      const Eigen::Matrix3d ai_q_ai =
          d.a.middleRows<3>(3 * i) * d.q * d.a.middleRows<3>(3 * i).transpose();
      for (int j = 0; j < 3; ++j) {
        const Eigen::Index row = 3 * i + j;
        EXPECT_LT(rel_diff(p.redundancy_components[j], d.r(row, row)), tol);
        EXPECT_LT(rel_diff(p.w[j], d.g[row] / std::sqrt(d.m(row, row))), tol);
        const double mdb = st.delta0 / std::sqrt(d.m(row, row));
        EXPECT_LT(rel_diff(p.mdb[j], mdb), tol);
        const Eigen::VectorXd dx = d.q * d.a.transpose() * d.p.col(row) * mdb;
        EXPECT_LT(rel_diff(p.delta_bar[j], std::sqrt(dx.dot(d.q.inverse() * dx))), tol);
        EXPECT_LT(rel_diff(p.mdb_translation_m[j], dx.segment<3>(3).norm()), tol);
        EXPECT_LT(rel_diff(p.mdb_rotation_arcsec[j], dx.head<3>().norm() * 206264.80624709636),
                  tol);
        EXPECT_LT(rel_diff(p.mdb_scale_ppm[j], std::fabs(dx[6]) * 1e6), tol);
        EXPECT_LT(rel_diff(p.gross_error[j], nabla[j]), tol);
        EXPECT_LT(rel_diff(p.gross_error_sd[j], std::sqrt(mi.inverse()(j, j))), tol);
        EXPECT_LT(rel_diff(p.adjusted_sd[j], std::sqrt(st.variance_factor * ai_q_ai(j, j))), tol);
      }
      // The 95 % ellipse: 2.4477 sqrt(eigenvalues) of the horizontal 2x2, major axis direction.
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> he(st.variance_factor *
                                                              ai_q_ai.topLeftCorner<2, 2>());
      EXPECT_NEAR(st.ellipse_factor, 2.4477468306808161, 1e-12);
      EXPECT_LT(rel_diff(p.ellipse_a, 2.4477468306808161 * std::sqrt(he.eigenvalues()[1])), tol);
      EXPECT_LT(rel_diff(p.ellipse_b, 2.4477468306808161 * std::sqrt(he.eigenvalues()[0])), tol);
      const Eigen::Vector2d major = he.eigenvectors().col(1);
      double az = std::atan2(major.x(), major.y()) * 180.0 / M_PI;  // from axis 2 towards 1
      az = std::fmod(az + 360.0, 180.0);
      EXPECT_NEAR(axis_angle_diff(p.ellipse_azimuth_deg, az), 0.0, 1e-5);
      EXPECT_GE(p.ellipse_azimuth_deg, 0.0);
      EXPECT_LT(p.ellipse_azimuth_deg, 180.0);
      EXPECT_LT(rel_diff(p.vertical_95, 1.959963984540054 * p.adjusted_sd[2]), 1e-12);
      const double ri = d.r.block<3, 3>(3 * i, 3 * i).trace();
      EXPECT_LT(rel_diff(p.redundancy_number, ri), tol);
      EXPECT_NEAR(p.redundancy_components.sum(), p.redundancy_number, 1e-12);
    }
  }
}

// Per-component redundancy numbers lie in [0, 1] for uncorrelated components (diagonal
// covariances, different sigma per axis) and sum to r over all components, for each type.
TEST(AdjustmentStatisticsReliability, ComponentRedundancyNumbersLieInZeroOneAndSumToR) {
  std::mt19937_64 rng(8103);
  const Eigen::Index n = 9;
  Scene sc = make_scene(rng, n);
  std::uniform_real_distribution<double> sd(0.003, 0.06);
  for (Eigen::Index i = 0; i < n; ++i) {
    sc.obs.target_covariances.push_back(
        Eigen::Vector3d(sd(rng), sd(rng), sd(rng)).cwiseAbs2().asDiagonal());
  }
  sc.obs.target = add_noise(rng, sc.obs.target, 0.01);
  for (TransformType model :
       {TransformType::kRigid, TransformType::kSimilarity, TransformType::kAffine}) {
    SCOPED_TRACE(transform_type_name(model));
    const AdjustmentStatistics st =
        compute_adjustment_statistics(sc.obs, adjusted(sc.truth, model));
    ASSERT_TRUE(st.ok());
    double sum = 0.0;
    for (const PointStatistics& p : st.points) {
      for (int j = 0; j < 3; ++j) {
        EXPECT_GE(p.redundancy_components[j], -1e-12);
        EXPECT_LE(p.redundancy_components[j], 1.0 + 1e-12);
        // sigma_ij delta0 / sqrt(r_ij), the textbook form for uncorrelated components.
        const double sigma = std::sqrt(sc.obs.target_covariances[&p - &st.points[0]](j, j));
        EXPECT_NEAR(p.mdb[j], sigma * st.delta0 / std::sqrt(p.redundancy_components[j]),
                    1e-9 * p.mdb[j]);
        sum += p.redundancy_components[j];
      }
    }
    EXPECT_NEAR(sum, static_cast<double>(st.redundancy), 1e-9);
  }
}

// Permuting x, y, z of both point sets and of the covariances (and so of the transform) moves
// every per-component figure with its axis and leaves every per-point figure unchanged; for the
// swap of x and y the error ellipse keeps its axes and its azimuth becomes 90 deg - azimuth. The
// 3-D test and r_i are unchanged under any rotation of the target frame as well.
TEST(AdjustmentStatisticsReliability, EveryStatisticIsInvariantUnderAxisPermutations) {
  std::mt19937_64 rng(8104);
  const Eigen::Index n = 8;
  Scene sc = make_scene(rng, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    sc.obs.target_covariances.push_back(random_covariance(rng, 0.005, 0.05));
    sc.obs.source_covariances.push_back(random_covariance(rng, 0.002, 0.01));
  }
  sc.obs.target = add_noise(rng, sc.obs.target, 0.02);
  sc.obs.target(1, 4) += 0.3;  // a blunder: gross-error figures away from noise level
  const AdjustmentStatistics st0 =
      compute_adjustment_statistics(sc.obs, adjusted(sc.truth, TransformType::kSimilarity));
  ASSERT_TRUE(st0.ok());
  const int perms[5][3] = {{1, 0, 2}, {0, 2, 1}, {2, 1, 0}, {1, 2, 0}, {2, 0, 1}};
  double worst_rel = 0.0;
  for (const auto& perm : perms) {
    Eigen::Matrix3d pi = Eigen::Matrix3d::Zero();
    for (int j = 0; j < 3; ++j) pi(j, perm[j]) = 1.0;  // x'_j = x_perm[j]
    SCOPED_TRACE(std::to_string(perm[0]) + std::to_string(perm[1]) + std::to_string(perm[2]));
    Observations obs = sc.obs;
    obs.source = pi * sc.obs.source;
    obs.target = pi * sc.obs.target;
    for (Eigen::Index i = 0; i < n; ++i) {
      obs.target_covariances[i] = pi * sc.obs.target_covariances[i] * pi.transpose();
      obs.source_covariances[i] = pi * sc.obs.source_covariances[i] * pi.transpose();
    }
    SimilarityTransform tr = sc.truth;
    tr.rotation = pi * sc.truth.rotation * pi.transpose();
    tr.translation = pi * sc.truth.translation;
    const AdjustmentStatistics st =
        compute_adjustment_statistics(obs, adjusted(tr, TransformType::kSimilarity));
    ASSERT_TRUE(st.ok());
    EXPECT_EQ(st.worst_point, st0.worst_point);
    auto same = [&](double a, double b, const char* what) {
      const double e = rel_diff(a, b);
      worst_rel = std::max(worst_rel, e);
      EXPECT_LT(e, 1e-11) << what << ": " << a << " vs " << b;
    };
    auto same3 = [&](const Eigen::Vector3d& permuted, const Eigen::Vector3d& original,
                     const char* what) {
      const Eigen::Vector3d expected = pi * original;
      for (int j = 0; j < 3; ++j) same(permuted[j], expected[j], what);
    };
    for (Eigen::Index i = 0; i < n; ++i) {
      const PointStatistics& a = st.points[i];
      const PointStatistics& b = st0.points[i];
      same(a.redundancy_number, b.redundancy_number, "r_i");
      same(a.point_test, b.point_test, "T_i");
      same(a.w_max, b.w_max, "w_max");
      same(a.log_p, b.log_p, "log p");
      EXPECT_EQ(a.rejected, b.rejected);
      same3(a.redundancy_components, b.redundancy_components, "r_ij");
      same3(a.w, b.w, "w");
      same3(a.mdb, b.mdb, "mdb");
      same3(a.delta_bar, b.delta_bar, "delta bar");
      same3(a.mdb_translation_m, b.mdb_translation_m, "mdb T0");
      same3(a.mdb_rotation_arcsec, b.mdb_rotation_arcsec, "mdb rotation");
      same3(a.mdb_scale_ppm, b.mdb_scale_ppm, "mdb scale");
      same3(a.gross_error, b.gross_error, "gross error");
      same3(a.gross_error_sd, b.gross_error_sd, "gross error sd");
      same3(a.adjusted_sd, b.adjusted_sd, "adjusted sd");
      if (perm[2] == 2) {  // x <-> y: the same horizontal plane
        same(a.ellipse_a, b.ellipse_a, "ellipse a");
        same(a.ellipse_b, b.ellipse_b, "ellipse b");
        EXPECT_NEAR(axis_angle_diff(a.ellipse_azimuth_deg, 90.0 - b.ellipse_azimuth_deg), 0.0,
                    1e-7);
        same(a.vertical_95, b.vertical_95, "vertical");
      }
    }
  }
  std::printf("[permutation] largest relative difference %.2e\n", worst_rel);
  // Any rotation of the target frame: the 3-D test and r_i do not change (w does).
  // (Both about the target centroid, q - c exact: rotating UTM-sized numbers, or adding c back,
  // would change the residuals by rounding at 1e-9 m.)
  const Eigen::Matrix3d g = random_rotation(rng);
  const Eigen::Vector3d c = sc.obs.target.rowwise().mean();
  Observations centred = sc.obs;
  centred.target = sc.obs.target.colwise() - c;
  SimilarityTransform tc = sc.truth;
  tc.translation = sc.truth.translation - c;
  const AdjustmentStatistics stc =
      compute_adjustment_statistics(centred, adjusted(tc, TransformType::kSimilarity));
  Observations obs = centred;
  obs.target = g * centred.target;
  for (Eigen::Index i = 0; i < n; ++i) {
    obs.target_covariances[i] = g * sc.obs.target_covariances[i] * g.transpose();
  }
  SimilarityTransform tr = tc;
  tr.rotation = g * tc.rotation;
  tr.translation = g * tc.translation;
  const AdjustmentStatistics st =
      compute_adjustment_statistics(obs, adjusted(tr, TransformType::kSimilarity));
  ASSERT_TRUE(st.ok() && stc.ok());
  for (Eigen::Index i = 0; i < n; ++i) {
    EXPECT_LT(rel_diff(st.points[i].point_test, stc.points[i].point_test), 1e-10);
    EXPECT_LT(rel_diff(st.points[i].redundancy_number, stc.points[i].redundancy_number), 1e-10);
  }
}

// Monte Carlo with full correlated covariances at the least-squares optimum (refine): each
// invariant w_ij is N(0, 1) and each T_i chi^2(3), so each test rejects at its level alpha0 (0.01
// here so that the counts are informative); binomial bound mean +- 5 sd.
TEST(AdjustmentStatisticsReliability, InvariantTestsRejectAtTheirLevelOnCleanData) {
  const std::uint64_t seed = 8105;
  std::mt19937_64 rng(seed);
  const Eigen::Index n = 12;
  Scene sc = make_scene(rng, n);
  std::vector<Eigen::Matrix3d> chol;
  for (Eigen::Index i = 0; i < n; ++i) {
    sc.obs.target_covariances.push_back(random_covariance(rng, 0.005, 0.05));
    chol.emplace_back(sc.obs.target_covariances[i].llt().matrixL());
  }
  std::normal_distribution<double> gauss(0.0, 1.0);
  RefineOptions options;
  options.statistics.blunder_alpha = 0.01;
  RefineOptions options3 = options;
  options3.statistics.blunder_test = BlunderTest::kPerPoint3D;
  const int trials = 250;
  long component = 0;
  long point = 0;
  double w2_sum = 0.0;
  for (int t = 0; t < trials; ++t) {
    Observations obs = sc.obs;
    for (Eigen::Index i = 0; i < n; ++i) {
      obs.target.col(i) += chol[i] * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
    }
    const Estimate est = solve(Method::kArunSvd, obs.source, obs.target, obs.reference_weights());
    const RefineResult res = refine(obs, est, options);
    ASSERT_TRUE(res.ok() && res.statistics->ok());
    const AdjustmentStatistics& st = *res.statistics;
    const AdjustmentStatistics st3 =
        compute_adjustment_statistics(obs, res.transform, options3.statistics);
    for (Eigen::Index i = 0; i < n; ++i) {
      component += (st.points[i].w.cwiseAbs().array() > st.blunder_critical).count();
      w2_sum += st.points[i].w.squaredNorm();
      point += st3.points[i].rejected ? 1 : 0;
    }
  }
  const double tests = 3.0 * n * trials;
  const double expected = 0.01 * tests;
  const double expected_points = 0.01 * n * trials;
  std::printf(
      "[invariant tests] seed %llu: %ld of %.0f component tests reject (expected %.0f), %ld of "
      "%.0f point tests (expected %.0f), mean w^2 %.4f\n",
      static_cast<unsigned long long>(seed), component, tests, expected, point,
      static_cast<double>(n * trials), expected_points, w2_sum / tests);
  EXPECT_NEAR(component, expected, 5.0 * std::sqrt(expected));
  EXPECT_NEAR(point, expected_points, 5.0 * std::sqrt(expected_points));
  // E[w^2] = 1; its mean over 9000 correlated components is 1 within a few percent.
  EXPECT_NEAR(w2_sum / tests, 1.0, 0.05);
}

// The estimated gross error recovers a planted blunder: over many surveys with a 12-sigma blunder
// along a random direction of point 5, (estimate - blunder) / reported sd has mean 0 and standard
// deviation 1 per component (the estimate is unbiased and its sd is right), and the point is the
// worst one.
TEST(AdjustmentStatisticsReliability, GrossErrorEstimateRecoversAPlantedBlunder) {
  std::mt19937_64 rng(8106);
  const Eigen::Index n = 10;
  Scene sc = make_scene(rng, n);
  std::vector<Eigen::Matrix3d> chol;
  for (Eigen::Index i = 0; i < n; ++i) {
    sc.obs.target_covariances.push_back(random_covariance(rng, 0.005, 0.03));
    chol.emplace_back(sc.obs.target_covariances[i].llt().matrixL());
  }
  std::normal_distribution<double> gauss(0.0, 1.0);
  const int trials = 200;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum2 = Eigen::Vector3d::Zero();
  int worst_hits = 0;
  RefineOptions options;
  for (int t = 0; t < trials; ++t) {
    Observations obs = sc.obs;
    for (Eigen::Index i = 0; i < n; ++i) {
      obs.target.col(i) += chol[i] * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
    }
    const Eigen::Vector3d blunder =
        12.0 * chol[5] * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized();
    obs.target.col(5) += blunder;
    const Estimate est = solve(Method::kArunSvd, obs.source, obs.target, obs.reference_weights());
    const RefineResult res = refine(obs, est, options);
    ASSERT_TRUE(res.ok() && res.statistics->ok());
    const PointStatistics& p = res.statistics->points[5];
    const Eigen::Vector3d z = (p.gross_error - blunder).cwiseQuotient(p.gross_error_sd);
    sum += z;
    sum2 += z.cwiseAbs2();
    worst_hits += res.statistics->worst_point == 5 ? 1 : 0;
  }
  const Eigen::Vector3d mean = sum / trials;
  const Eigen::Vector3d sd = (sum2 / trials - mean.cwiseAbs2()).cwiseSqrt();
  std::printf("[gross error] z mean (%.3f %.3f %.3f), sd (%.3f %.3f %.3f), worst %d of %d\n",
              mean.x(), mean.y(), mean.z(), sd.x(), sd.y(), sd.z(), worst_hits, trials);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(mean[j], 0.0, 0.3);  // 200 trials: the sampling sd of the mean is 0.07
    EXPECT_NEAR(sd[j], 1.0, 0.15);
  }
  EXPECT_GE(worst_hits, trials - 2);
}

// A component with (practically) no weight — the way a 2-D point enters — gets no test: NaN
// redundancy, w, MDB and gross error for that component, finite figures for the others, a 3-D
// test with 2 degrees of freedom; nothing divides by zero.
TEST(AdjustmentStatisticsReliability, AComponentWithoutWeightGetsNoTest) {
  std::mt19937_64 rng(8107);
  const Eigen::Index n = 8;
  Scene sc = make_scene(rng, n, 1.0);
  sc.truth.rotation.setIdentity();
  sc.truth.translation =
      Eigen::Vector3d(500000.0, 5500000.0, 300.0) - Eigen::Vector3d(1000, 2000, 100);
  sc.obs.target = sc.truth.apply(sc.obs.source);
  sc.obs.target = add_noise(rng, sc.obs.target, 0.01);
  for (Eigen::Index i = 0; i < n; ++i) {
    sc.obs.target_covariances.push_back(Eigen::Vector3d(1e-4, 1e-4, 1e-4).asDiagonal());
  }
  sc.obs.target_covariances[2](2, 2) = 1e12;  // height unknown: a horizontal-only point
  const AdjustmentStatistics st =
      compute_adjustment_statistics(sc.obs, adjusted(sc.truth, TransformType::kSimilarity));
  ASSERT_TRUE(st.ok());
  const PointStatistics& p = st.points[2];
  EXPECT_TRUE(std::isnan(p.redundancy_components[2]));
  EXPECT_TRUE(std::isnan(p.w[2]));
  EXPECT_TRUE(std::isnan(p.mdb[2]));
  EXPECT_TRUE(std::isnan(p.gross_error[2]));
  EXPECT_EQ(p.point_test_dof, 2);
  EXPECT_TRUE(p.w.head<2>().allFinite());
  EXPECT_TRUE(p.mdb.head<2>().allFinite());
  EXPECT_TRUE(std::isfinite(p.point_test) && std::isfinite(p.log_p));
  for (const PointStatistics& q : st.points) {
    if (&q != &p) {
      EXPECT_TRUE(q.w.allFinite() && q.mdb.allFinite());
    }
  }
  // Caller bugs: component axes that are not orthonormal, a power outside (0, 1).
  StatisticsOptions bad;
  bad.component_axes = [](Eigen::Index) {
    return Eigen::Matrix3d(2.0 * Eigen::Matrix3d::Identity());
  };
  EXPECT_THROW(
      compute_adjustment_statistics(sc.obs, adjusted(sc.truth, TransformType::kSimilarity), bad),
      Error);
  StatisticsOptions no_power;
  no_power.power = 1.0;
  EXPECT_THROW(compute_adjustment_statistics(sc.obs, adjusted(sc.truth, TransformType::kSimilarity),
                                             no_power),
               Error);
}

// Far tails: the log upper tail agrees with the closed forms of the chi-square tail for k = 1, 2,
// 3 (erfc(sqrt(x/2)); exp(-x/2); erfc(sqrt(x/2)) + sqrt(2x/pi) exp(-x/2)) where they are
// representable, and stays finite and decreasing where the probability underflows (|w| = 40+).
TEST(AdjustmentStatisticsDistributions, LogUpperTailIsFiniteWhereThePValueUnderflows) {
  for (double x : {0.01, 0.5, 3.0, 10.0, 40.0, 200.0}) {
    SCOPED_TRACE(x);
    const double y = 0.5 * x;
    const double q1 = std::erfc(std::sqrt(y));
    const double q3 = q1 + 2.0 * std::sqrt(y / M_PI) * std::exp(-y);
    EXPECT_NEAR(chi_square_log_upper_tail(x, 1.0), std::log(q1), 1e-12 * std::fabs(std::log(q1)));
    EXPECT_NEAR(chi_square_log_upper_tail(x, 2.0), -y, 1e-12 * y);
    EXPECT_NEAR(chi_square_log_upper_tail(x, 3.0), std::log(q3), 1e-12 * std::fabs(std::log(q3)));
  }
  for (double k : {1.0, 2.0, 3.0}) {
    double previous = 0.0;
    for (double x : {100.0, 1600.0, 2000.0, 1e5}) {
      const double lp = chi_square_log_upper_tail(x, k);
      EXPECT_TRUE(std::isfinite(lp));
      EXPECT_LT(lp, previous);
      previous = lp;
    }
  }
  // chi^2_1 tail = two-sided normal tail: log(2 Phi(-40)) by the asymptotic series.
  const double z = 40.0;
  const double expected = std::log(2.0) - 0.5 * z * z - std::log(z * std::sqrt(2.0 * M_PI)) +
                          std::log1p(-1.0 / (z * z) + 3.0 / std::pow(z, 4));
  EXPECT_NEAR(chi_square_log_upper_tail(z * z, 1.0), expected, 1e-6);
}

// ---- Partial points (known only horizontally or only in height) -------------------------------

// A scene with 4 points known in 3-D, 3 only horizontally (mask 3) and 3 only in height (mask 4),
// each along its own slightly tilted horizon (the axes of a point's e, n, u), with random
// covariances.
Scene partial_scene(std::mt19937_64& rng) {
  const Eigen::Index n = 10;
  Scene sc = make_scene(rng, n);
  std::uniform_real_distribution<double> tilt(-2e-3, 2e-3);
  for (Eigen::Index i = 0; i < n; ++i) {
    sc.obs.target_covariances.push_back(random_covariance(rng, 0.01, 0.04));
    sc.obs.observed.push_back(i < 4 ? 7 : i < 7 ? 3 : 4);
    sc.obs.observed_axes.emplace_back(
        (Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitX()) *
         Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(tilt(rng) * 100.0, Eigen::Vector3d::UnitZ()))
            .toRotationMatrix());
  }
  return sc;
}

// The noise of a partial point: the full covariance's noise; its unobserved component is then
// moved by any amount (a placeholder), which must change nothing.
Eigen::Matrix3Xd noisy_target(std::mt19937_64& rng, const Observations& obs,
                              double placeholder_sd) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Matrix3Xd t = obs.target;
  for (Eigen::Index i = 0; i < obs.size(); ++i) {
    const Eigen::Matrix3d l = obs.target_covariances[i].llt().matrixL();
    t.col(i) += l * Eigen::Vector3d(g(rng), g(rng), g(rng));
    for (int j = 0; j < 3; ++j) {
      if (((obs.observed[i] >> j) & 1u) == 0) {
        t.col(i) += placeholder_sd * g(rng) * obs.observed_axes[i].row(j).transpose();
      }
    }
  }
  return t;
}

// The start: the closed form of the 3-D points only (the partial ones get weight 0).
Estimate start_from_full_points(const Observations& obs) {
  Eigen::VectorXd w = Eigen::VectorXd::Zero(obs.size());
  for (Eigen::Index i = 0; i < obs.size(); ++i) w[i] = obs.partial(i) ? 0.0 : 1.0;
  return solve(Method::kArunSvd, obs.source, obs.target, w, SolveOptions{ScaleMode::kUmeyama});
}

StatisticsOptions along_observed_axes(const Observations& obs) {
  StatisticsOptions o;
  o.component_axes = [&obs](Eigen::Index i) { return obs.observed_axes[i]; };
  return o;
}

// Known answer: the adjustment with partial points equals a dense Gauss-Markov computation on the
// observed components only (rows of the oracle's full system selected, Gauss-Newton iterated
// from the truth): the transform to 1e-8 m at the points, and sigma0, Q_xx, the redundancy
// numbers, w and MDB of every observed component; the unobserved ones have none.
TEST(AdjustmentStatisticsPartial, MatchesTheDenseGaussMarkovOnTheObservedComponents) {
  std::mt19937_64 rng(8201);
  Scene sc = partial_scene(rng);
  sc.obs.target = noisy_target(rng, sc.obs, 50.0);
  RefineOptions options;
  options.type = TransformType::kSimilarity;
  options.statistics = along_observed_axes(sc.obs);
  const RefineResult res = refine(sc.obs, start_from_full_points(sc.obs), options);
  ASSERT_TRUE(res.ok()) << res.reason;
  ASSERT_TRUE(res.statistics && res.statistics->ok()) << res.statistics->reason;
  const AdjustmentStatistics& st = *res.statistics;
  const Eigen::Index n = sc.obs.size();
  EXPECT_EQ(st.num_observations, 4 * 3 + 3 * 2 + 3 * 1);
  EXPECT_EQ(st.redundancy, 21 - 7);

  // The dense system on the observed rows.
  std::vector<int> rows;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int j = 0; j < 3; ++j) {
      if ((sc.obs.observed[i] >> j) & 1u) rows.push_back(static_cast<int>(3 * i + j));
    }
  }
  const Eigen::Index m = static_cast<Eigen::Index>(rows.size());
  const Eigen::Vector3d p0 = st.source_reference;
  SimilarityTransform x = sc.truth;
  testing::DenseAdjustment d;
  Eigen::MatrixXd a(m, 7), c(m, m), q;
  Eigen::VectorXd v(m);
  for (int iteration = 0; iteration < 6; ++iteration) {
    d = testing::dense_adjustment(sc.obs, x, 7, p0, sc.obs.observed_axes);
    for (Eigen::Index r = 0; r < m; ++r) {
      a.row(r) = d.a.row(rows[r]);
      v[r] = d.v[rows[r]];
      for (Eigen::Index k = 0; k < m; ++k) c(r, k) = d.c(rows[r], rows[k]);
    }
    const Eigen::MatrixXd p = c.inverse();
    q = (a.transpose() * p * a).inverse();
    const Eigen::VectorXd dx = q * a.transpose() * p * v;
    // Apply the increment in the oracle's parameterisation (omega, T0, log s).
    const Eigen::Vector3d w = dx.head<3>();
    const Eigen::Vector3d t0 = x * p0 + Eigen::Vector3d(dx.segment<3>(3));
    if (w.norm() > 0) x.rotation = Eigen::AngleAxisd(w.norm(), w.normalized()) * x.rotation;
    x.scale *= std::exp(dx[6]);
    x.translation = t0 - x.scale * x.rotation * p0;
  }
  const SimilarityTransform& e = res.transform.similarity;
  for (Eigen::Index i = 0; i < n; ++i) {
    EXPECT_LT(
        (e * Eigen::Vector3d(sc.obs.source.col(i)) - x * Eigen::Vector3d(sc.obs.source.col(i)))
            .norm(),
        1e-8)
        << "point " << i;
  }
  const Eigen::MatrixXd p = c.inverse();
  const Eigen::MatrixXd qvv = c - a * q * a.transpose();
  const Eigen::MatrixXd r = qvv * p, mm = p * qvv * p;
  const Eigen::VectorXd g = p * v;
  const double omega = v.dot(g);
  EXPECT_NEAR(st.weighted_square_sum, omega, 1e-8 * omega);
  EXPECT_NEAR(st.sigma0, std::sqrt(omega / static_cast<double>(m - 7)), 1e-8);
  EXPECT_NEAR(r.trace(), 14.0, 1e-9);
  for (int k = 0; k < 7; ++k) {
    EXPECT_NEAR(st.cofactor(k, k), q(k, k), 1e-8 * q(k, k)) << "parameter " << k;
  }
  Eigen::Index row = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const PointStatistics& ps = st.points[i];
    for (int j = 0; j < 3; ++j) {
      if (((sc.obs.observed[i] >> j) & 1u) == 0) {
        EXPECT_TRUE(std::isnan(ps.redundancy_components[j])) << i << " " << j;
        EXPECT_TRUE(std::isnan(ps.w[j]) && std::isnan(ps.mdb[j])) << i << " " << j;
        continue;
      }
      EXPECT_NEAR(ps.redundancy_components[j], r(row, row), 1e-8) << i << " " << j;
      EXPECT_NEAR(ps.w[j], g[row] / std::sqrt(mm(row, row)), 1e-6) << i << " " << j;
      EXPECT_NEAR(ps.mdb[j], st.delta0 / std::sqrt(mm(row, row)), 1e-8) << i << " " << j;
      ++row;
    }
    EXPECT_EQ(ps.point_test_dof, sc.obs.observed_count(i)) << "point " << i;
  }
}

// The unobserved coordinate is a placeholder: moving it by hundreds of metres along the point's
// unobserved axis changes neither the transform nor any statistic beyond rounding.
TEST(AdjustmentStatisticsPartial, TheUnobservedCoordinateChangesNothing) {
  std::mt19937_64 rng(8202);
  Scene sc = partial_scene(rng);
  sc.obs.target = noisy_target(rng, sc.obs, 0.0);
  Observations moved = sc.obs;
  for (Eigen::Index i = 0; i < moved.size(); ++i) {
    for (int j = 0; j < 3; ++j) {
      if (((moved.observed[i] >> j) & 1u) == 0) {
        moved.target.col(i) += 300.0 * (j + 1) * moved.observed_axes[i].row(j).transpose();
      }
    }
  }
  RefineOptions options;
  options.type = TransformType::kSimilarity;
  options.statistics = along_observed_axes(sc.obs);
  const Estimate start = start_from_full_points(sc.obs);  // the 3-D points are the same
  const RefineResult a = refine(sc.obs, start, options);
  const RefineResult b = refine(moved, start, options);
  ASSERT_TRUE(a.ok() && b.ok() && a.statistics->ok() && b.statistics->ok());
  for (Eigen::Index i = 0; i < sc.obs.size(); ++i) {
    const Eigen::Vector3d p = sc.obs.source.col(i);
    EXPECT_LT((a.transform.similarity * p - b.transform.similarity * p).norm(), 1e-8);
  }
  // At the adjustment's convergence, as the transform above (1e-8 m): residuals move by that
  // much, which at sigmas of a centimetre moves sigma0 by ~1e-6 of itself (clang -O1 under the
  // sanitizers differs from the Release build by 1.2e-9 of it).
  EXPECT_NEAR(a.statistics->sigma0, b.statistics->sigma0, 1e-6 * a.statistics->sigma0);
  EXPECT_NEAR(a.statistics->rms_residual, b.statistics->rms_residual, 1e-8);
  for (Eigen::Index i = 0; i < sc.obs.size(); ++i) {
    for (int j = 0; j < 3; ++j) {
      const double wa = a.statistics->points[i].w[j], wb = b.statistics->points[i].w[j];
      if (std::isnan(wa)) {
        EXPECT_TRUE(std::isnan(wb));
      } else {
        EXPECT_NEAR(wa, wb, 1e-6);
      }
    }
  }
}

// Monte Carlo on the mix of 3-D, horizontal-only and height-only points, for the similarity and
// the site calibration with scale (rx, ry held: rz, T0, log s): the reported standard deviations
// match the sample ones within 10 % (1000 trials), and the per-component w-test (alpha0 0.01 here,
// so the count is informative) rejects at its level over the observed components (binomial
// bound, mean +- 5 sd).
void partial_monte_carlo(bool site, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Scene sc = partial_scene(rng);
  RefineOptions options;
  options.type = TransformType::kSimilarity;
  if (site) {
    options.fixed.fix(HelmertParameter::kRx, 0.0);
    options.fixed.fix(HelmertParameter::kRy, 0.0);
    sc.truth.rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    sc.truth.translation = Eigen::Vector3d(500000.0, 5500000.0, 300.0) -
                           sc.truth.scale * sc.truth.rotation * Eigen::Vector3d(1000, 2000, 100);
    sc.obs.target = sc.truth.apply(sc.obs.source);
  }
  options.statistics = along_observed_axes(sc.obs);
  options.statistics.blunder_alpha = 0.01;
  options.statistics.fixed = options.fixed;
  const int u = site ? 5 : 7;
  const int trials = 1000;
  Eigen::MatrixXd samples(u, trials);
  Eigen::VectorXd reported = Eigen::VectorXd::Zero(u);
  int tests = 0, rejections = 0;
  const double critical = normal_quantile(1.0 - 0.5 * 0.01);
  Observations obs = sc.obs;
  for (int trial = 0; trial < trials; ++trial) {
    obs.target = noisy_target(rng, sc.obs, 20.0);
    const RefineResult res = refine(obs, start_from_full_points(obs), options);
    ASSERT_TRUE(res.ok() && res.statistics && res.statistics->ok());
    const AdjustmentStatistics& st = *res.statistics;
    const SimilarityTransform& e = res.transform.similarity;
    const Eigen::Vector3d t0 = e * st.source_reference - sc.truth * st.source_reference;
    if (site) {
      const Eigen::Matrix3d d = e.rotation * sc.truth.rotation.transpose();
      samples(0, trial) = std::atan2(d(1, 0), d(0, 0));
      samples.col(trial).segment<3>(1) = t0;
      samples(4, trial) = std::log(e.scale / sc.truth.scale);
    } else {
      const Eigen::AngleAxisd da(e.rotation * sc.truth.rotation.transpose());
      samples.col(trial).head<3>() = da.angle() * da.axis();
      samples.col(trial).segment<3>(3) = t0;
      samples(6, trial) = std::log(e.scale / sc.truth.scale);
    }
    reported += st.parameter_sd_a_priori;
    for (const PointStatistics& ps : st.points) {
      for (int j = 0; j < 3; ++j) {
        if (std::isnan(ps.w[j])) continue;
        ++tests;
        rejections += std::fabs(ps.w[j]) > critical ? 1 : 0;
      }
    }
  }
  reported /= trials;
  const Eigen::VectorXd mean = samples.rowwise().mean();
  const Eigen::VectorXd sample_sd =
      ((samples.colwise() - mean).rowwise().squaredNorm() / (trials - 1)).cwiseSqrt();
  for (int k = 0; k < u; ++k) {
    std::printf(
        "[partial monte carlo] %s parameter %d: sample sd %.4e, reported %.4e (ratio %.3f)\n",
        site ? "site5" : "similarity", k, sample_sd[k], reported[k], sample_sd[k] / reported[k]);
    EXPECT_NEAR(sample_sd[k] / reported[k], 1.0, 0.10) << "parameter " << k;
  }
  EXPECT_EQ(tests, trials * 21);  // every observed component is tested, no other
  const double expected = 0.01 * tests, sd = std::sqrt(tests * 0.01 * 0.99);
  std::printf("[partial monte carlo] w-test rejections %d of %d (expected %.0f +- %.0f)\n",
              rejections, tests, expected, sd);
  EXPECT_NEAR(rejections, expected, 5.0 * sd);
}

TEST(AdjustmentStatisticsPartial, SimilarityMatchesMonteCarlo) { partial_monte_carlo(false, 8203); }
TEST(AdjustmentStatisticsPartial, SiteCalibrationMatchesMonteCarlo) {
  partial_monte_carlo(true, 8204);
}

// Information only adds: without the height-only points the rotation and scale standard
// deviations are at least as large (T0 is not compared: it sits at the weighted centroid, which
// moves), the tilts (rotation about x and y) and the vertical precision of an adjusted point grow
// clearly; without the horizontal-only points the rotation about the vertical does.
TEST(AdjustmentStatisticsPartial, LeavingOutPartialPointsWidensThePrecision) {
  std::mt19937_64 rng(8205);
  Scene sc = partial_scene(rng);
  sc.truth.rotation.setIdentity();  // omega_x,y are the tilts, omega_z the azimuth
  sc.truth.translation = Eigen::Vector3d(500000.0, 5500000.0, 300.0) -
                         sc.truth.scale * Eigen::Vector3d(1000, 2000, 100);
  sc.obs.target = sc.truth.apply(sc.obs.source);
  sc.obs.target = noisy_target(rng, sc.obs, 0.0);  // sigma0 > 0: the a-posteriori sd below
  const auto stats = [&](unsigned char leave_out) {
    Observations o = sc.obs;
    o.weights = Eigen::VectorXd::Ones(o.size());
    for (Eigen::Index i = 0; i < o.size(); ++i) {
      if (o.observed[i] == leave_out) o.weights[i] = 0.0;
    }
    const AdjustmentStatistics st =
        compute_adjustment_statistics(o, adjusted(sc.truth, TransformType::kSimilarity));
    EXPECT_TRUE(st.ok()) << st.reason;
    return st;
  };
  const AdjustmentStatistics all = stats(0), no_height = stats(4), no_horizontal = stats(3);
  for (int k : {0, 1, 2, 6}) {
    EXPECT_GE(no_height.parameter_sd_a_priori[k], all.parameter_sd_a_priori[k] * (1.0 - 1e-12))
        << "parameter " << k;
    EXPECT_GE(no_horizontal.parameter_sd_a_priori[k], all.parameter_sd_a_priori[k] * (1.0 - 1e-12))
        << "parameter " << k;
  }
  EXPECT_GT(no_height.parameter_sd_a_priori[0], 1.05 * all.parameter_sd_a_priori[0]);  // tilt x
  EXPECT_GT(no_height.parameter_sd_a_priori[1], 1.05 * all.parameter_sd_a_priori[1]);  // tilt y
  // The adjusted height of a 3-D point (a fixed function of the parameters), a priori sigma0 1.
  const auto vertical = [](const AdjustmentStatistics& st) {
    return st.points[0].adjusted_sd[2] / st.sigma0;
  };
  EXPECT_GT(vertical(no_height), 1.02 * vertical(all));
  EXPECT_GT(no_horizontal.parameter_sd_a_priori[2],
            1.05 * all.parameter_sd_a_priori[2]);  // azimuth
}

// A partial point alone does not determine what it does not observe: height-only points and one
// 3-D point leave the rotation about the vertical undetermined, reported as a reason.
TEST(AdjustmentStatisticsPartial, HeightOnlyPointsCannotFixTheAzimuth) {
  std::mt19937_64 rng(8206);
  Scene sc = partial_scene(rng);
  for (Eigen::Index i = 0; i < sc.obs.size(); ++i) {
    sc.obs.observed[i] = i == 0 ? 7 : 4;
    sc.obs.observed_axes[i].setIdentity();
  }
  const AdjustmentStatistics st =
      compute_adjustment_statistics(sc.obs, adjusted(sc.truth, TransformType::kSimilarity));
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.reason.find("singular"), std::string::npos) << st.reason;
  // And a mask that observes nothing is a caller bug.
  sc.obs.observed[1] = 0;
  EXPECT_THROW(sc.obs.validate(), Error);
}

}  // namespace
}  // namespace georient
