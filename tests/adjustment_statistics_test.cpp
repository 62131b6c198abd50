// Adjustment statistics: distribution functions against table values, precision against known
// answers, a finite-difference Jacobian and Monte Carlo, redundancy numbers, the w-test.
#include "georient/adjustment_statistics.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cstdio>
#include <random>

#include "georient/closed_form.hpp"
#include "georient/error.hpp"
#include "georient/refine.hpp"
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

}  // namespace
}  // namespace georient
