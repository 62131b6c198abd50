// Constrained models (parameter_constraints.hpp): the text form, the closed forms against an
// independent least squares written out in the test, the refinement with held parameters and its
// statistics (known answer, Monte Carlo), and the refusals of undeterminable point sets.
#include "georient/parameter_constraints.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <random>

#include "georient/adjustment_statistics.hpp"
#include "georient/error.hpp"
#include "georient/refine.hpp"
#include "georient/transform_file.hpp"
#include "test_util.hpp"

namespace georient {
namespace {

using testing::random_points;

constexpr double kArcsec = 180.0 / M_PI * 3600.0;

Eigen::Matrix3d rot_z(double k) { return Eigen::AngleAxisd(k, Eigen::Vector3d::UnitZ()).matrix(); }

TEST(ParameterConstraintsText, ParsesAndWritesTheCanonicalForm) {
  const ParameterConstraints c = parse_parameter_constraints("scale=1.0000123,rx,ry,tz=-2.5");
  EXPECT_TRUE(c.is_fixed(HelmertParameter::kRx));
  EXPECT_TRUE(c.is_fixed(HelmertParameter::kRy));
  EXPECT_FALSE(c.is_fixed(HelmertParameter::kRz));
  EXPECT_DOUBLE_EQ(c.value_of(HelmertParameter::kScale), 1.0000123);
  EXPECT_DOUBLE_EQ(c.value_of(HelmertParameter::kTz), -2.5);
  EXPECT_EQ(c.to_text(), "rx=0,ry=0,tz=-2.5,scale=1.0000123");
  EXPECT_EQ(parse_parameter_constraints(c.to_text()).to_text(), c.to_text());
  EXPECT_EQ(c.free_count(TransformType::kSimilarity), 3);  // rz, tx, ty
  EXPECT_DOUBLE_EQ(parse_parameter_constraints("scale").value_of(HelmertParameter::kScale), 1.0);
  EXPECT_EQ(constrained_model_of(TransformType::kSimilarity,
                                 constrained_model_constraints(ConstrainedModel::kSite5)),
            ConstrainedModel::kSite5);
  EXPECT_EQ(constrained_model_of(TransformType::kRigid, parse_parameter_constraints("rx,ry,rz")),
            ConstrainedModel::kTranslation);
}

TEST(ParameterConstraintsText, RefusesWhatIsNotAConstraint) {
  EXPECT_ERROR_WITH(parse_parameter_constraints("rx,rq"), "item 2 (\"rq\"): unknown parameter");
  EXPECT_ERROR_WITH(parse_parameter_constraints("rx,rx"), "given twice");
  EXPECT_ERROR_WITH(parse_parameter_constraints("rz=0.1"), "only be held at 0");
  EXPECT_ERROR_WITH(parse_parameter_constraints("scale=0"), "must be positive");
  EXPECT_ERROR_WITH(parse_parameter_constraints("tx=1m"), "not a number");
  EXPECT_ERROR_WITH(parse_parameter_constraints("tx="), "the value: empty field");
  EXPECT_ERROR_WITH(parse_parameter_constraints(""), "unknown parameter");
}

// An independent least squares for q = s Rz(k) p + t, unit weights: Gauss-Newton on the normal
// equations J^T J dx = J^T v written out here, parameters (k, tx, ty, tz[, s]).
struct SiteFit {
  double kappa = 0.0, scale = 1.0;
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::MatrixXd covariance;  // sigma0^2 (J^T J)^-1
  double sigma0_sq = 0.0;
};
SiteFit site_fit_by_hand(const Eigen::Matrix3Xd& p, const Eigen::Matrix3Xd& q, bool with_scale) {
  const int u = with_scale ? 5 : 4;
  SiteFit f;
  f.t = (q - p).rowwise().mean();
  Eigen::MatrixXd n(u, u);
  for (int iteration = 0; iteration < 50; ++iteration) {
    n.setZero();
    Eigen::VectorXd g = Eigen::VectorXd::Zero(u);
    double vv = 0.0;
    for (Eigen::Index i = 0; i < p.cols(); ++i) {
      const Eigen::Vector3d rp = rot_z(f.kappa) * p.col(i);
      const Eigen::Vector3d v = q.col(i) - (f.scale * rp + f.t);
      Eigen::MatrixXd j(3, u);
      j.col(0) = f.scale * Eigen::Vector3d(-rp.y(), rp.x(), 0.0);  // d/dk of s Rz(k) p
      j.block<3, 3>(0, 1).setIdentity();
      if (with_scale) j.col(4) = rp;
      n += j.transpose() * j;
      g += j.transpose() * v;
      vv += v.squaredNorm();
    }
    const Eigen::VectorXd dx = n.ldlt().solve(g);
    f.kappa += dx[0];
    f.t += dx.segment<3>(1);
    if (with_scale) f.scale += dx[4];
    f.sigma0_sq = vv / static_cast<double>(3 * p.cols() - u);
    if (dx.norm() < 1e-15) break;
  }
  f.covariance = f.sigma0_sq * n.inverse();
  return f;
}

void site_known_answer(bool with_scale) {
  std::mt19937_64 rng(with_scale ? 1905 : 1904);
  const Eigen::Index n = 8;
  Eigen::Matrix3Xd p = random_points(rng, n, 200.0, Eigen::Vector3d(100, 200, 50));
  const double kappa = 0.7, s = with_scale ? 1.000042 : 1.0;
  const Eigen::Vector3d t(2600000.0, 1200000.0, 430.0);
  Eigen::Matrix3Xd q = ((s * rot_z(kappa)) * p).colwise() + t;
  q = testing::add_noise(rng, q, 0.02);
  // The hand fit on block-sized numbers (q less a round offset), so that its own rounding stays
  // far below the tolerances; the offset is added back to its translation.
  const Eigen::Vector3d offset(2600000.0, 1200000.0, 0.0);
  SiteFit ref = site_fit_by_hand(p, q.colwise() - offset, with_scale);
  ref.t += offset;
  const TransformType type = with_scale ? TransformType::kSimilarity : TransformType::kRigid;
  const ParameterConstraints c = constrained_model_constraints(
      with_scale ? ConstrainedModel::kSite5 : ConstrainedModel::kSite4);
  // The closed form is the least-squares optimum itself for unit weights.
  const ConstrainedStart cf = constrained_closed_form(p, q, Eigen::VectorXd::Ones(n), type, c);
  ASSERT_TRUE(cf.ok()) << cf.reason;
  EXPECT_TRUE(cf.exact);
  const OmegaPhiKappa opk = omega_phi_kappa_from_rotation(cf.similarity.rotation);
  EXPECT_EQ(opk.omega, 0.0);
  EXPECT_EQ(opk.phi, 0.0);
  EXPECT_NEAR(opk.kappa, ref.kappa, 1e-12);
  EXPECT_NEAR(cf.similarity.scale, ref.scale, 1e-12);
  EXPECT_LT((cf.similarity.translation - ref.t).cwiseAbs().maxCoeff(), 1e-6);
  // The adjustment with the parameters held: same optimum, precision from the reduced normals.
  Observations obs;
  obs.source = p;
  obs.target = q;
  obs.target_covariances.assign(n, 0.02 * 0.02 * Eigen::Matrix3d::Identity());
  RefineOptions o;
  o.type = type;
  o.fixed = c;
  const RefineResult r = refine(obs, cf.similarity, o);
  ASSERT_TRUE(r.ok()) << r.reason;
  const SimilarityTransform& e = r.transform.similarity;
  EXPECT_NEAR(omega_phi_kappa_from_rotation(e.rotation).kappa, ref.kappa, 1e-10);
  EXPECT_NEAR(std::abs(omega_phi_kappa_from_rotation(e.rotation).omega), 0.0, 1e-15);
  EXPECT_NEAR(e.scale, ref.scale, 1e-10);
  EXPECT_LT((e.translation - ref.t).cwiseAbs().maxCoeff(), 1e-6);
  ASSERT_TRUE(r.statistics && r.statistics->ok()) << r.statistics->reason;
  const AdjustmentStatistics& st = *r.statistics;
  EXPECT_EQ(st.num_parameters, with_scale ? 5 : 4);
  EXPECT_EQ(st.redundancy, 3 * n - (with_scale ? 5 : 4));
  EXPECT_NEAR(st.variance_factor * 0.02 * 0.02, ref.sigma0_sq, 1e-9 * ref.sigma0_sq);
  EXPECT_NEAR(st.rotation_sd_arcsec(2), std::sqrt(ref.covariance(0, 0)) * kArcsec,
              1e-6 * st.rotation_sd_arcsec(2));
  EXPECT_TRUE(std::isnan(st.rotation_sd_arcsec(0)) && std::isnan(st.rotation_sd_arcsec(1)));
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(st.origin_translation_sd_m(k), std::sqrt(ref.covariance(1 + k, 1 + k)),
                1e-6 * st.origin_translation_sd_m(k));
  }
  if (with_scale) {
    EXPECT_NEAR(st.scale_sd_ppm, std::sqrt(ref.covariance(4, 4)) / ref.scale * 1e6,
                1e-6 * st.scale_sd_ppm);
  } else {
    EXPECT_TRUE(std::isnan(st.scale_sd_ppm));
  }
}

TEST(ParameterConstraintsSiteCalibration, FourParametersKnownAnswer) { site_known_answer(false); }
TEST(ParameterConstraintsSiteCalibration, FiveParametersKnownAnswer) { site_known_answer(true); }

TEST(ParameterConstraintsClosedForm, TranslationAndKnownScaleAreWeightedMeans) {
  std::mt19937_64 rng(77);
  const Eigen::Matrix3Xd p = random_points(rng, 6, 50.0, Eigen::Vector3d::Zero());
  const Eigen::Vector3d t(10.0, -4.0, 2.0);
  const Eigen::Matrix3Xd q = testing::add_noise(rng, (1.5 * p).colwise() + t, 0.01);
  Eigen::VectorXd w(6);
  w << 1, 2, 3, 1, 2, 3;
  ParameterConstraints c = parse_parameter_constraints("rx,ry,rz,scale=1.5");
  const ConstrainedStart cf = constrained_closed_form(p, q, w, TransformType::kSimilarity, c);
  ASSERT_TRUE(cf.ok()) << cf.reason;
  const Eigen::Vector3d expected = ((q - 1.5 * p) * w) / w.sum();
  EXPECT_LT((cf.similarity.translation - expected).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_TRUE(cf.similarity.rotation.isIdentity(0.0));
  // A single point determines a pure translation.
  const ConstrainedStart one = constrained_closed_form(
      p.leftCols(1), q.leftCols(1), Eigen::VectorXd::Ones(1), TransformType::kRigid,
      constrained_model_constraints(ConstrainedModel::kTranslation));
  ASSERT_TRUE(one.ok()) << one.reason;
  EXPECT_LT((one.similarity.translation - (q.col(0) - p.col(0))).norm(), 1e-12);
}

// The reports name the start by these words (SolveReport::estimate): one per branch.
TEST(ParameterConstraintsClosedForm, DescribesTheStartItComputed) {
  std::mt19937_64 rng(17);
  const Eigen::Matrix3Xd p = random_points(rng, 5, 50.0);
  const Eigen::Matrix3Xd q = ((1.0002 * rot_z(0.3)) * p).colwise() + Eigen::Vector3d(1, 2, 3);
  const Eigen::VectorXd w = Eigen::VectorXd::Ones(5);
  auto words = [&](TransformType type, const char* fix) {
    const ConstrainedStart c =
        constrained_closed_form(p, q, w, type, parse_parameter_constraints(fix));
    EXPECT_TRUE(c.ok()) << c.reason;
    return c.description;
  };
  EXPECT_EQ(words(TransformType::kRigid, "rx,ry,rz"),
            "translation only (R = I), the shifts from the weighted centroids");
  EXPECT_EQ(words(TransformType::kSimilarity, "rx,ry,rz"),
            "translation only (R = I), the scale from the centred moments, the shifts from the "
            "weighted centroids");
  EXPECT_EQ(words(TransformType::kSimilarity, "rx,ry"),
            "rotation about the vertical by a 2-D Procrustes in the horizontal plane, the scale "
            "from all three axes at it, the shifts from the weighted centroids");
  EXPECT_EQ(words(TransformType::kRigid, "rx,tz=3"),
            "the SVD (Kabsch) rotation of the centred moments with the held angles set to 0, the "
            "free shifts from the weighted centroids");
  EXPECT_EQ(words(TransformType::kSimilarity, "scale=1.0002"),
            "the SVD (Kabsch) rotation of the centred moments, the shifts from the weighted "
            "centroids");
}

TEST(ParameterConstraintsClosedForm, RefusesPointSetsThatCannotDetermineTheModel) {
  const ParameterConstraints site = constrained_model_constraints(ConstrainedModel::kSite4);
  Eigen::Matrix3Xd p(3, 2), q(3, 2);
  p << 0, 0, 0, 0, 0, 5;  // two points on one vertical: no horizontal direction
  q << 1, 1, 1, 1, 0, 5;
  ConstrainedStart r =
      constrained_closed_form(p, q, Eigen::VectorXd::Ones(2), TransformType::kRigid, site);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.reason.find("distinct horizontal positions"), std::string::npos) << r.reason;
  r = constrained_closed_form(p.leftCols(1), q.leftCols(1), Eigen::VectorXd::Ones(1),
                              TransformType::kRigid, site);
  EXPECT_FALSE(r.ok());
  // A scale needs two distinct points even without rotation.
  r = constrained_closed_form(p.leftCols(1), q.leftCols(1), Eigen::VectorXd::Ones(1),
                              TransformType::kSimilarity,
                              constrained_model_constraints(ConstrainedModel::kTranslation));
  EXPECT_FALSE(r.ok());
  // Zero weights leave nothing in the fit.
  r = constrained_closed_form(p, q, Eigen::VectorXd::Zero(2), TransformType::kRigid, site);
  EXPECT_FALSE(r.ok());
  EXPECT_FALSE(
      constrained_closed_form(p, q, Eigen::VectorXd::Ones(2), TransformType::kAffine, site).ok());
}

// A held translation component and a single held angle have no exact closed form: the
// refinement from the start finds the truth on noise-free data, with u = 5.
TEST(ParameterConstraintsRefine, HeldTranslationAndAngleReachTheOptimum) {
  std::mt19937_64 rng(31);
  const Eigen::Index n = 7;
  const Eigen::Matrix3Xd p = random_points(rng, n, 100.0, Eigen::Vector3d(0, 0, 0));
  const Eigen::Matrix3d r =
      rotation_from_omega_phi_kappa({0.01, 0.0, 0.3});  // phi = 0: ry held at its true value
  const Eigen::Vector3d t(5.0, 6.0, 7.0);
  const Eigen::Matrix3Xd q = ((1.0003 * r) * p).colwise() + t;
  ParameterConstraints c = parse_parameter_constraints("ry,tz=7");
  const ConstrainedStart cf =
      constrained_closed_form(p, q, Eigen::VectorXd::Ones(n), TransformType::kSimilarity, c);
  ASSERT_TRUE(cf.ok()) << cf.reason;
  EXPECT_FALSE(cf.exact);
  Observations obs;
  obs.source = p;
  obs.target = q;
  RefineOptions o;
  o.fixed = c;
  const RefineResult res = refine(obs, cf.similarity, o);
  ASSERT_TRUE(res.ok()) << res.reason;
  EXPECT_LT(rotation_angle_between(res.transform.similarity.rotation, r), 1e-10);
  EXPECT_NEAR(res.transform.similarity.scale, 1.0003, 1e-10);
  EXPECT_EQ(res.transform.similarity.translation.z(), 7.0);  // exactly the held value
  EXPECT_LT((res.transform.similarity.translation - t).norm(), 1e-8);
  ASSERT_TRUE(res.statistics);
  EXPECT_EQ(res.statistics->num_parameters, 5);
  EXPECT_EQ(res.statistics->parameter_names,
            (std::vector<std::string>{"rx", "rz", "T0_x", "T0_y", "log_scale"}));
}

// Eight points with a random full covariance each (SDs 1-4 cm in random directions): the
// correlated noise of the Monte Carlo tests below.
struct NoisyBlock {
  Eigen::Matrix3Xd source, clean_target;
  std::vector<Eigen::Matrix3d> cov, chol;
};

NoisyBlock noisy_block(std::mt19937_64& rng, const SimilarityTransform& truth,
                       const Eigen::Matrix3Xd& p) {
  NoisyBlock b;
  b.source = p;
  b.clean_target = ((truth.scale * truth.rotation) * p).colwise() + truth.translation;
  std::uniform_real_distribution<double> un(0.01, 0.04);
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    const Eigen::Matrix3d g = testing::random_rotation(rng);
    const Eigen::Vector3d sd(un(rng), un(rng), un(rng));
    b.cov.push_back(g * sd.cwiseAbs2().asDiagonal() * g.transpose());
    b.chol.emplace_back(b.cov.back().llt().matrixL());
  }
  return b;
}

// One trial: the clean targets plus noise drawn from each covariance, solved by the constrained
// closed form and then the adjustment with the held parameters.
RefineResult noisy_constrained_solve(const NoisyBlock& b, std::mt19937_64& rng,
                                     std::normal_distribution<double>& g, const RefineOptions& o) {
  Observations obs;
  obs.source = b.source;
  obs.target = b.clean_target;
  for (Eigen::Index i = 0; i < b.source.cols(); ++i) {
    obs.target.col(i) +=
        b.chol[static_cast<std::size_t>(i)] * Eigen::Vector3d(g(rng), g(rng), g(rng));
  }
  obs.target_covariances = b.cov;
  const ConstrainedStart cf =
      constrained_closed_form(obs.source, obs.target, obs.reference_weights(), o.type, o.fixed);
  if (!cf.ok()) {
    RefineResult failed;
    failed.reason = "constrained closed form: " + cf.reason;
    return failed;
  }
  return refine(obs, cf.similarity, o);
}

// Monte Carlo of a constrained adjustment with full correlated covariances: the reported standard
// deviations of the free parameters match the sample standard deviations within 10 % (600
// trials: the sampling error of an SD is ~2.9 %), and the global test rejects at its level.
void constrained_monte_carlo(ConstrainedModel model, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const Eigen::Index n = 8;
  const Eigen::Matrix3Xd p = random_points(rng, n, 150.0, Eigen::Vector3d(1000, 2000, 100));
  const double kappa = -1.1, s = model == ConstrainedModel::kSite5 ? 0.99995 : 1.0;
  const Eigen::Matrix3d r =
      model == ConstrainedModel::kTranslation ? Eigen::Matrix3d::Identity() : rot_z(kappa);
  const Eigen::Vector3d t(500000.0, 5500000.0, 300.0);
  const SimilarityTransform truth(s, r, t);
  const NoisyBlock block = noisy_block(rng, truth, p);
  const TransformType type = constrained_model_type(model);
  const ParameterConstraints c = constrained_model_constraints(model);
  const int u = c.free_count(type);
  const int trials = 600;
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd samples(u, trials);
  Eigen::VectorXd reported = Eigen::VectorXd::Zero(u);
  int rejections = 0;
  RefineOptions o;
  o.type = type;
  o.fixed = c;
  for (int trial = 0; trial < trials; ++trial) {
    const RefineResult res = noisy_constrained_solve(block, rng, g, o);
    ASSERT_TRUE(res.ok() && res.statistics && res.statistics->ok()) << res.reason;
    const AdjustmentStatistics& st = *res.statistics;
    ASSERT_EQ(st.num_parameters, u);
    const SimilarityTransform& e = res.transform.similarity;
    int k = 0;
    if (model != ConstrainedModel::kTranslation) {
      samples(k++, trial) = omega_phi_kappa_from_rotation(e.rotation).kappa - kappa;
    }
    samples.col(trial).segment<3>(k) = e * st.source_reference - truth * st.source_reference;
    k += 3;
    if (model == ConstrainedModel::kSite5) samples(k++, trial) = std::log(e.scale / s);
    reported += st.parameter_sd_a_priori;
    rejections += st.global_test_passed ? 0 : 1;
  }
  reported /= trials;
  const Eigen::VectorXd mean = samples.rowwise().mean();
  const Eigen::VectorXd sample_sd =
      ((samples.colwise() - mean).rowwise().squaredNorm() / (trials - 1)).cwiseSqrt();
  for (int k = 0; k < u; ++k) {
    std::printf("[monte carlo %s] parameter %d: sample sd %.4e, reported %.4e (ratio %.3f)\n",
                constrained_model_name(model), k, sample_sd[k], reported[k],
                sample_sd[k] / reported[k]);
    EXPECT_NEAR(sample_sd[k] / reported[k], 1.0, 0.10) << "parameter " << k;
  }
  // Binomial(600, 0.05): mean 30, sd 5.3; 4.5 sd either side.
  std::printf("[monte carlo %s] global test rejections %d of %d (alpha 0.05)\n",
              constrained_model_name(model), rejections, trials);
  EXPECT_GE(rejections, 6);
  EXPECT_LE(rejections, 54);
}

TEST(ParameterConstraintsMonteCarlo, Site4) {
  constrained_monte_carlo(ConstrainedModel::kSite4, 41);
}
TEST(ParameterConstraintsMonteCarlo, Site5) {
  constrained_monte_carlo(ConstrainedModel::kSite5, 51);
}
TEST(ParameterConstraintsMonteCarlo, TranslationOnly) {
  constrained_monte_carlo(ConstrainedModel::kTranslation, 61);
}

// The covariance a held-parameter solve writes into the transform file (the full model's
// parameters, AdjustmentStatistics::full_covariance): the standard deviations it propagates to
// transformed points (fit_covariance_at, as `apply --sigma` does) match the sample standard
// deviations of the points mapped by the re-solved transforms within 10 % (1000 trials: the
// sampling error of an SD is ~2.2 %), at the block's centre, a corner and a point far outside;
// the full parameters the held ones fix have exactly zero variance and covariance.
void held_propagation_monte_carlo(TransformType type, const ParameterConstraints& c,
                                  const Eigen::Matrix3d& r, double s,
                                  const std::vector<int>& zero_rows, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const Eigen::Index n = 8;
  const Eigen::Matrix3Xd p = random_points(rng, n, 150.0, Eigen::Vector3d(1000, 2000, 100));
  Eigen::Vector3d t(500000.0, 5500000.0, 300.0);
  for (int k = 0; k < 3; ++k) {
    if (c.fixed[3 + k]) t[k] = c.value[3 + k];
  }
  const SimilarityTransform truth(s, r, t);
  const NoisyBlock block = noisy_block(rng, truth, p);
  Eigen::Matrix3Xd query(3, 3);
  query.col(0) = Eigen::Vector3d(1000, 2000, 100);
  query.col(1) = Eigen::Vector3d(1150, 2150, 250);
  query.col(2) = Eigen::Vector3d(1600, 1400, -300);  // far outside the block
  const int trials = 1000;
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Eigen::Matrix3Xd> mapped(3, Eigen::Matrix3Xd(3, trials));
  Eigen::Matrix3Xd propagated = Eigen::Matrix3Xd::Zero(3, 3);  // mean a-priori variances
  RefineOptions o;
  o.type = type;
  o.fixed = c;
  const std::size_t full = type == TransformType::kSimilarity ? 7 : 6;
  for (int trial = 0; trial < trials; ++trial) {
    const RefineResult res = noisy_constrained_solve(block, rng, g, o);
    ASSERT_TRUE(res.ok() && res.statistics && res.statistics->ok()) << res.reason;
    const AdjustmentStatistics& st = *res.statistics;
    ASSERT_EQ(st.full_parameter_names.size(), full);
    ASSERT_EQ(st.full_covariance.rows(), static_cast<Eigen::Index>(full));
    for (int k : zero_rows) {  // exactly zero, through the file's text too
      ASSERT_TRUE((st.full_covariance.row(k).array() == 0.0).all()) << k;
      ASSERT_TRUE((st.full_covariance.col(k).array() == 0.0).all()) << k;
    }
    TransformFile tf;
    tf.type = type;
    tf.similarity = res.transform.similarity;
    TransformCovariance tc;
    tc.parameters = st.full_parameter_names;
    tc.source_reference = st.source_reference;
    tc.reference_image = tf.similarity * st.source_reference;
    tc.matrix = st.full_covariance / st.variance_factor;  // a priori: sigma0 = 1
    tf.covariance = tc;
    if (trial == 0) {  // the file reads back with the same matrix, zeros included
      const TransformFile back = parse_transform_file(transform_file_to_json(tf), "t.json");
      ASSERT_TRUE(back.covariance);
      EXPECT_EQ(back.covariance->parameters, tc.parameters);
      EXPECT_TRUE(back.covariance->matrix == tc.matrix);
    }
    for (int q = 0; q < 3; ++q) {
      mapped[q].col(trial) = res.transform.similarity * Eigen::Vector3d(query.col(q));
      propagated.col(q) += fit_covariance_at(tf, query.col(q)).diagonal();
    }
  }
  for (int q = 0; q < 3; ++q) {
    const Eigen::Vector3d mean = mapped[q].rowwise().mean();
    const Eigen::Vector3d sample_sd =
        ((mapped[q].colwise() - mean).rowwise().squaredNorm() / (trials - 1)).cwiseSqrt();
    const Eigen::Vector3d reported = (propagated.col(q) / trials).cwiseSqrt();
    for (int a = 0; a < 3; ++a) {
      std::printf(
          "[held propagation %s] point %d axis %d: sample sd %.4e, propagated %.4e "
          "(ratio %.3f)\n",
          c.to_text().c_str(), q, a, sample_sd[a], reported[a], sample_sd[a] / reported[a]);
      EXPECT_NEAR(sample_sd[a] / reported[a], 1.0, 0.10) << "point " << q << " axis " << a;
    }
  }
}

TEST(ParameterConstraintsCovariance, Site4PropagatesLikeTheResolvedTransforms) {
  held_propagation_monte_carlo(TransformType::kRigid,
                               constrained_model_constraints(ConstrainedModel::kSite4), rot_z(-1.1),
                               1.0, {0, 1}, 71);
}
TEST(ParameterConstraintsCovariance, Site5PropagatesLikeTheResolvedTransforms) {
  held_propagation_monte_carlo(TransformType::kSimilarity,
                               constrained_model_constraints(ConstrainedModel::kSite5), rot_z(0.4),
                               0.99995, {0, 1}, 72);
}
TEST(ParameterConstraintsCovariance, TranslationOnlyPropagatesLikeTheResolvedTransforms) {
  held_propagation_monte_carlo(TransformType::kRigid,
                               constrained_model_constraints(ConstrainedModel::kTranslation),
                               Eigen::Matrix3d::Identity(), 1.0, {0, 1, 2}, 73);
}
TEST(ParameterConstraintsCovariance, KnownScalePropagatesLikeTheResolvedTransforms) {
  std::mt19937_64 rng(74);
  held_propagation_monte_carlo(TransformType::kSimilarity,
                               parse_parameter_constraints("scale=1.0000123"),
                               testing::random_rotation(rng), 1.0000123, {6}, 75);
}
// A held shift and a held single angle: T0_z moves with the rotation (no zero row), omega_x
// with ry and rz (the Euler rates), yet the propagation still matches.
TEST(ParameterConstraintsCovariance, HeldShiftAndAnglePropagateLikeTheResolvedTransforms) {
  held_propagation_monte_carlo(TransformType::kSimilarity, parse_parameter_constraints("ry,tz=7"),
                               rotation_from_omega_phi_kappa({0.01, 0.0, 0.3}), 1.0003, {}, 76);
}

}  // namespace
}  // namespace georient
