// Ceres refinement: the optimality certificate of every closed form, covariance weighting,
// errors in variables, robust loss, large coordinates and failure modes.
#include "georient/refine.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cstdio>
#include <random>

#include "georient/closed_form.hpp"
#include "georient/error.hpp"
#include "test_util.hpp"

namespace georient {
namespace {

using testing::add_noise;
using testing::random_points;
using testing::random_rotation;

using Scene = testing::SurveyScene;
Scene make_scene(std::mt19937_64& rng, Eigen::Index n, double scale = 1.25,
                 const Eigen::Matrix3d& flip = Eigen::Matrix3d::Identity()) {
  return testing::make_survey_scene(rng, n, scale, flip);
}

bool is_affine_projection(Method m) {
  return m == Method::kAffineProjectedO3 || m == Method::kAffineProjectedO3Svd ||
         m == Method::kAffineProjectedSO3;
}

std::vector<ScaleMode> scale_modes(Method m) {
  if (method_group(m) == Group::kGL3) return {ScaleMode::kFixed};
  return {ScaleMode::kFixed, ScaleMode::kUmeyama, ScaleMode::kHornSymmetric};
}

// Property: with isotropic (scalar) weights every closed form that claims the least-squares optimum
// of its group is already the optimum — Ceres started there cannot lower the cost beyond rounding
// and the gradient there is at rounding level. The others (affine projections, Horn's symmetric
// scale, which is not the least-squares scale) are measured: Ceres lowers their cost by a stated
// relative amount.
TEST(RefineCertificate, EveryClosedFormWithIsotropicWeights) {
  const std::uint64_t seed = 7001;
  std::mt19937_64 rng(seed);
  const Scene sc = make_scene(rng, 30);
  Observations obs;
  obs.source = sc.source;
  obs.target = add_noise(rng, sc.clean_target, 0.05);
  std::uniform_real_distribution<double> uw(0.5, 2.0);
  obs.weights.resize(obs.size());
  for (Eigen::Index i = 0; i < obs.size(); ++i) obs.weights[i] = uw(rng);

  for (Method method : all_methods()) {
    for (ScaleMode scale : scale_modes(method)) {
      SCOPED_TRACE(std::string(method_name(method)) + " / " + scale_mode_name(scale) + ", seed " +
                   std::to_string(seed));
      const Estimate est = solve(method, obs.source, obs.target, obs.weights, SolveOptions{scale});
      ASSERT_TRUE(est.ok()) << est.reason;
      RefineOptions options;
      options.type = transform_type(method, scale);
      options.compute_statistics = false;
      const RefineResult res = refine(obs, est, options);
      ASSERT_TRUE(res.ok()) << res.reason;
      const OptimalityCertificate& c = res.certificate;
      const bool optimal = !is_affine_projection(method) && scale != ScaleMode::kHornSymmetric &&
                           est.status != Status::kReflection;
      std::printf(
          "[certificate] %-24s %-15s cost %.10e -> %.10e  rel. decrease %.3e  "
          "rel. gradient %.2e -> %.2e  iterations %d  %s\n",
          method_name(method), scale_mode_name(scale), c.initial_cost, c.final_cost,
          c.relative_cost_decrease, c.initial_relative_gradient, c.final_relative_gradient,
          c.iterations, c.termination.c_str());
      // Rounding level of the relative gradient: the start's translation is held in UTM
      // coordinates, whose ulp (9e-10 m at a 5.5e6 m northing) moves the fit by ~1e-9 m against
      // residuals of norm ~0.6 (unit-free ratio ~2e-9, measured 2.2e-9). After refinement the
      // floor is ~sqrt(eps) = 1.5e-8: Ceres accepts steps by comparing rounded costs, and a step
      // that would remove a relative gradient g changes the cost by only ~g^2. 1e-7 allows for
      // both; a start off the optimum shows >= 1e-4 here.
      constexpr double kRoundingGradient = 1e-7;
      EXPECT_LE(c.final_cost, c.initial_cost * (1.0 + 1e-14));
      EXPECT_LT(c.final_relative_gradient, kRoundingGradient);
      if (optimal) {
        EXPECT_LT(std::fabs(c.relative_cost_decrease), 1e-12);
        EXPECT_LT(c.initial_relative_gradient, kRoundingGradient);
        // And the refined transform is the closed form, to rounding (mm-level would be 1e-6).
        EXPECT_LT((res.transform.affine.linear - est.affine.linear).cwiseAbs().maxCoeff(), 1e-10);
        EXPECT_LT((res.transform.affine.translation - est.affine.translation).norm(), 1e-6);
      } else {
        EXPECT_GT(c.relative_cost_decrease, 1e-9);
        EXPECT_GT(c.initial_relative_gradient, 100 * kRoundingGradient);
      }
    }
  }
}

// O(3) methods on data whose best orthogonal fit is a reflection (target = s R D source + t with
// D = diag(1, 1, -1)). A reflection is not a rigid transform, so it is not the optimum of the rigid
// problem: its cost is LOWER than the best rotation's (the rigid optimum cannot reach it). Refined
// within the reflections it is the O(3) optimum (relative decrease at rounding).
TEST(RefineCertificate, ReflectionsAreTheO3OptimumNotARigidOne) {
  const std::uint64_t seed = 7002;
  std::mt19937_64 rng(seed);
  const Eigen::Matrix3d flip = Eigen::Vector3d(1, 1, -1).asDiagonal();
  const Scene sc = make_scene(rng, 25, 1.0, flip);
  Observations obs;
  obs.source = sc.source;
  obs.target = add_noise(rng, sc.clean_target, 0.05);
  RefineOptions options;
  options.type = TransformType::kRigid;
  options.compute_statistics = false;
  const Estimate rigid_start = solve(Method::kArunSvd, obs.source, obs.target);
  ASSERT_TRUE(rigid_start.ok());
  const RefineResult rigid = refine(obs, rigid_start, options);
  ASSERT_TRUE(rigid.ok());
  int reflections = 0;
  for (Method method : all_methods()) {
    if (method_group(method) != Group::kO3) continue;
    SCOPED_TRACE(method_name(method));
    const Estimate est = solve(method, obs.source, obs.target);
    ASSERT_TRUE(est.ok()) << est.reason;
    if (est.status != Status::kReflection) continue;  // an O(3) projection may stay proper
    ++reflections;
    const RefineResult res = refine(obs, est, options);
    ASSERT_TRUE(res.ok()) << res.reason;
    EXPECT_TRUE(res.reflection);
    EXPECT_LT(res.transform.similarity.rotation.determinant(), 0.0);
    const double below_rigid = (rigid.certificate.final_cost - res.certificate.initial_cost) /
                               rigid.certificate.final_cost;
    std::printf(
        "[reflection] %-24s cost %.6e, rigid optimum %.6e (reflection lower by %.4f), "
        "decrease within O(3) %.3e\n",
        method_name(method), res.certificate.initial_cost, rigid.certificate.final_cost,
        below_rigid, res.certificate.relative_cost_decrease);
    EXPECT_GT(below_rigid, 0.5);  // a mirrored block: no rotation comes close
    if (!is_affine_projection(method)) {
      EXPECT_LT(std::fabs(res.certificate.relative_cost_decrease), 1e-12);
    } else {
      EXPECT_GT(res.certificate.relative_cost_decrease, 0.0);
    }
  }
  EXPECT_GE(reflections, 2);  // at least kArunSvdO3 and kExactO3Svd
}

// Noise-free control at ECEF magnitude in both frames: refinement keeps sub-micrometre residuals,
// i.e. the shift by the centroids loses nothing.
TEST(Refine, LargeCoordinatesLoseNothing) {
  std::mt19937_64 rng(7003);
  Observations obs;
  obs.source = random_points(rng, 12, 200.0, Eigen::Vector3d(4.1e6, 0.9e6, 4.8e6));
  SimilarityTransform truth(1.00002, random_rotation(rng), Eigen::Vector3d(120.0, -80.0, 35.0));
  obs.target = truth.apply(obs.source);
  // Start from a perturbed transform so that Ceres has to move.
  SimilarityTransform start = truth;
  start.rotation =
      Eigen::AngleAxisd(1e-3, Eigen::Vector3d(0.3, 0.5, 0.8).normalized()) * truth.rotation;
  start.scale *= 1.0001;
  RefineOptions options;
  options.type = TransformType::kSimilarity;
  const RefineResult res = refine(obs, start, options);
  ASSERT_TRUE(res.ok()) << res.reason;
  EXPECT_LT(res.residuals.cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_NEAR(res.transform.similarity.scale, truth.scale, 1e-12);
  EXPECT_LT(rotation_angle_between(res.transform.similarity.rotation, truth.rotation), 1e-12);
}

// Property: for the plain (fixed-weight) cost, a full covariance C and the same problem
// pre-whitened by hand give the same optimum; here checked against the isotropic closed form when
// every C is c * I (a scalar weight 1/c): full-covariance code path == scalar path == closed form.
TEST(Refine, IsotropicCovarianceEqualsScalarWeights) {
  std::mt19937_64 rng(7004);
  const Scene sc = make_scene(rng, 15);
  Observations obs;
  obs.source = sc.source;
  obs.target = add_noise(rng, sc.clean_target, 0.02);
  Eigen::VectorXd w(obs.size());
  for (Eigen::Index i = 0; i < obs.size(); ++i) {
    const double var = 1e-4 * (1.0 + (i % 4));
    obs.target_covariances.emplace_back(var * Eigen::Matrix3d::Identity());
    w[i] = 1.0 / var;
  }
  const Estimate est =
      solve(Method::kHornQuaternion, obs.source, obs.target, w, SolveOptions{ScaleMode::kUmeyama});
  const RefineResult res = refine(obs, est);
  ASSERT_TRUE(res.ok());
  EXPECT_LT(std::fabs(res.certificate.relative_cost_decrease), 1e-12);
  EXPECT_LT((res.transform.affine.translation - est.affine.translation).norm(), 1e-6);
}

// Errors in variables with all model covariances zero is the plain adjustment (the EIV cost is a
// different code path: the Cholesky factor is formed from the parameters).
TEST(RefineErrorsInVariables, ZeroModelCovarianceIsThePlainAdjustment) {
  std::mt19937_64 rng(7005);
  const Scene sc = make_scene(rng, 20);
  Observations plain;
  plain.source = sc.source;
  plain.target = add_noise(rng, sc.clean_target, 0.02);
  for (Eigen::Index i = 0; i < plain.size(); ++i) {
    Eigen::Matrix3d c = Eigen::Vector3d(1e-4, 1e-4, 1e-2).asDiagonal();
    c(0, 1) = c(1, 0) = 3e-5;
    plain.target_covariances.push_back(c);
  }
  Observations eiv = plain;
  eiv.source_covariances.assign(eiv.size(), Eigen::Matrix3d::Zero());
  const Estimate est = solve(Method::kArunSvd, plain.source, plain.target,
                             plain.reference_weights(), SolveOptions{ScaleMode::kUmeyama});
  for (TransformType model : {TransformType::kSimilarity, TransformType::kAffine}) {
    SCOPED_TRACE(transform_type_name(model));
    RefineOptions options;
    options.type = model;
    const RefineResult a = refine(plain, est, options);
    const RefineResult b = refine(eiv, est, options);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_LT((a.transform.affine.linear - b.transform.affine.linear).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((a.transform.affine.translation - b.transform.affine.translation).norm(), 1e-7);
    EXPECT_NEAR(a.certificate.final_cost, b.certificate.final_cost,
                1e-10 * a.certificate.final_cost);
    ASSERT_TRUE(a.statistics && b.statistics && a.statistics->ok());
    EXPECT_NEAR(a.statistics->variance_factor, b.statistics->variance_factor,
                1e-9 * a.statistics->variance_factor);
  }
}

// Property of the exact errors-in-variables cost: with equal isotropic errors in both sets it is
// symmetric — the inverse problem (source on target) gives the inverse transform. The plain
// (target-on-source) least-squares scale is not symmetric: its s_forward * s_inverse < 1.
TEST(RefineErrorsInVariables, EqualErrorsInBothSetsGiveASymmetricEstimate) {
  std::mt19937_64 rng(7006);
  const Scene sc = make_scene(rng, 20, 1.0);
  const double sigma = 3.0;  // large on purpose so that the plain scale's bias is visible
  Observations fwd;
  fwd.source = add_noise(rng, sc.source, sigma);
  fwd.target = add_noise(rng, sc.clean_target, sigma);
  fwd.target_covariances.assign(fwd.size(), sigma * sigma * Eigen::Matrix3d::Identity());
  Observations inv;
  inv.source = fwd.target;
  inv.target = fwd.source;
  inv.target_covariances = fwd.target_covariances;
  RefineOptions options;
  options.type = TransformType::kSimilarity;
  options.compute_statistics = false;
  auto run = [&](Observations o, bool eiv) {
    if (eiv) o.source_covariances = o.target_covariances;
    const Estimate est =
        solve(Method::kArunSvd, o.source, o.target, SolveOptions{ScaleMode::kUmeyama});
    return refine(o, est, options);
  };
  const RefineResult f = run(fwd, true);
  const RefineResult b = run(inv, true);
  ASSERT_TRUE(f.ok() && b.ok());
  const SimilarityTransform round_trip = b.transform.similarity * f.transform.similarity;
  // Tolerances: the scale's standard deviation is ~5e-3 here; a minimiser that compares rounded
  // costs resolves parameters to ~sqrt(eps) of that, so 1e-8 is 2e-6 sigma — while the plain
  // estimate below is off by ~0.7 sigma.
  EXPECT_NEAR(round_trip.scale, 1.0, 1e-8);
  EXPECT_LT(rotation_angle_between(round_trip.rotation, Eigen::Matrix3d::Identity()), 1e-8);
  EXPECT_LT((round_trip.apply(fwd.source) - fwd.source).cwiseAbs().maxCoeff(), 1e-5);

  const RefineResult pf = run(fwd, false);
  const RefineResult pb = run(inv, false);
  const double plain_product = pf.transform.similarity.scale * pb.transform.similarity.scale;
  std::printf("[eiv] s_fwd * s_inv: errors-in-variables %.12f, plain %.12f\n", round_trip.scale,
              plain_product);
  EXPECT_LT(plain_product, 1.0 - 1e-5);
}

// Robust loss: one control point displaced by 2 m. Plain least squares spreads the blunder over
// the fit; Huber and Cauchy with a 5 cm scale keep the others within a few sigma of the truth.
TEST(Refine, RobustLossesResistABlunder) {
  std::mt19937_64 rng(7007);
  const Scene sc = make_scene(rng, 15);
  Observations obs;
  obs.source = sc.source;
  obs.target = add_noise(rng, sc.clean_target, 0.01);
  obs.target.col(4) += Eigen::Vector3d(1.2, -1.0, 1.2);
  const Estimate est =
      solve(Method::kArunSvd, obs.source, obs.target, SolveOptions{ScaleMode::kUmeyama});
  auto error_at_points = [&](const RefineResult& r) {
    return (r.transform.similarity.apply(sc.source) - sc.clean_target).cwiseAbs().maxCoeff();
  };
  RefineOptions options;
  const RefineResult plain = refine(obs, est, options);
  for (LossType loss : {LossType::kHuber, LossType::kCauchy}) {
    options.loss = {loss, 0.05};
    const RefineResult robust = refine(obs, est, options);
    ASSERT_TRUE(robust.ok());
    std::printf("[robust] loss %d: max error %.4f m, plain %.4f m\n", static_cast<int>(loss),
                error_at_points(robust), error_at_points(plain));
    EXPECT_LT(error_at_points(robust), 0.04);
    EXPECT_GT(error_at_points(plain), 0.1);
  }
}

// Errors in the anisotropic case: control with sigma_up = 10 sigma_horizontal. The covariance-
// weighted adjustment must beat the isotropic closed form (unit weights) in the mean position error
// of the transformed model points over many trials, by at least 20 % in 3-D and horizontally
// (measured: 31 % and 34 %; the trial-to-trial spread makes the mean ratio uncertain by ~2 %).
TEST(Refine, CovarianceWeightingBeatsIsotropicWhenSigmaUpIsTenTimesHorizontal) {
  const std::uint64_t seed = 7008;
  std::mt19937_64 rng(seed);
  const double sigma_h = 0.01;
  const double sigma_up = 0.10;
  const int trials = 300;
  double weighted_sum = 0.0;
  double isotropic_sum = 0.0;
  double weighted_horizontal = 0.0;
  double isotropic_horizontal = 0.0;
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < trials; ++trial) {
    Scene sc = make_scene(rng, 10, 1.0);
    sc.truth.rotation = Eigen::Matrix3d::Identity();  // target axes: x east, y north, z up
    sc.truth.translation = Eigen::Vector3d(499000.0, 5498000.0, 200.0);
    sc.clean_target = sc.truth.apply(sc.source);
    Observations obs;
    obs.source = sc.source;
    obs.target = sc.clean_target;
    for (Eigen::Index i = 0; i < obs.size(); ++i) {
      obs.target.col(i) += Eigen::Vector3d(sigma_h * g(rng), sigma_h * g(rng), sigma_up * g(rng));
    }
    obs.target_covariances.assign(
        obs.size(),
        Eigen::Vector3d(sigma_h * sigma_h, sigma_h * sigma_h, sigma_up * sigma_up).asDiagonal());
    const Estimate iso =
        solve(Method::kArunSvd, obs.source, obs.target, SolveOptions{ScaleMode::kUmeyama});
    RefineOptions options;
    options.compute_statistics = false;
    const RefineResult weighted = refine(obs, iso, options);
    ASSERT_TRUE(weighted.ok());
    auto rms_error = [&](const Eigen::Matrix3Xd& est_points, int rows) {
      return std::sqrt((est_points - sc.clean_target).topRows(rows).colwise().squaredNorm().mean());
    };
    const Eigen::Matrix3Xd iso_points = iso.similarity.apply(sc.source);
    const Eigen::Matrix3Xd weighted_points = weighted.transform.similarity.apply(sc.source);
    isotropic_sum += rms_error(iso_points, 3);
    weighted_sum += rms_error(weighted_points, 3);
    isotropic_horizontal += rms_error(iso_points, 2);
    weighted_horizontal += rms_error(weighted_points, 2);
  }
  std::printf(
      "[anisotropic] seed %llu, %d trials: mean RMS 3-D error weighted %.5f m, isotropic "
      "%.5f m (ratio %.3f); horizontal %.5f m vs %.5f m (ratio %.3f)\n",
      static_cast<unsigned long long>(seed), trials, weighted_sum / trials, isotropic_sum / trials,
      weighted_sum / isotropic_sum, weighted_horizontal / trials, isotropic_horizontal / trials,
      weighted_horizontal / isotropic_horizontal);
  EXPECT_LT(weighted_sum, 0.8 * isotropic_sum);
  EXPECT_LT(weighted_horizontal, 0.8 * isotropic_horizontal);
}

TEST(Refine, FailureModes) {
  std::mt19937_64 rng(7009);
  const Scene sc = make_scene(rng, 6);
  Observations obs;
  obs.source = sc.source;
  obs.target = sc.clean_target;
  const Estimate est = solve(Method::kArunSvd, obs.source, obs.target);
  // Too few points: a normal result with a reason.
  Observations few = obs;
  few.weights = Eigen::VectorXd::Zero(6);
  few.weights.head(2).setOnes();
  const RefineResult r = refine(few, est);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.reason.find("too few"), std::string::npos);
  // The result idiom: reason empty exactly when ok; a default result is not ok.
  EXPECT_FALSE(RefineResult().ok());
  EXPECT_EQ(RefineResult().reason, "not computed");
  const RefineResult good = refine(obs, est);
  ASSERT_TRUE(good.ok()) << good.reason;
  EXPECT_TRUE(good.reason.empty());
  EXPECT_NE(good.summary.find("refined (similarity"), std::string::npos) << good.summary;
  ASSERT_TRUE(good.statistics.has_value());
  EXPECT_TRUE(good.statistics->ok() && good.statistics->reason.empty());
  EXPECT_FALSE(AdjustmentStatistics().ok());
  // Non-finite coordinate of a used point.
  Observations nan = obs;
  nan.target(1, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(refine(nan, est).ok());
  // Caller bugs throw.
  Observations mismatched = obs;
  mismatched.target.conservativeResize(3, 5);
  EXPECT_THROW(refine(mismatched, est), Error);
  Estimate bad = est;
  bad.status = Status::kCollinear;
  EXPECT_THROW(refine(obs, bad), Error);
  RefineOptions rigid;
  rigid.type = TransformType::kRigid;
  EXPECT_THROW(refine(obs, est.affine, rigid), Error);
  Observations negative = obs;
  negative.weights = -Eigen::VectorXd::Ones(6);
  EXPECT_THROW(refine(negative, est), Error);
}

}  // namespace
}  // namespace georient
