// The solve and apply jobs on sample_data/: the documented truth is recovered within the noise,
// the planted blunder shows, and the control frames agree with each other.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "georient/adjustment_statistics.hpp"
#include "georient/error.hpp"
#include "georient/geodesy.hpp"
#include "georient/report.hpp"
#include "georient/workflow.hpp"
#include "test_util.hpp"

namespace georient {
namespace {

using testing::max_abs_diff;

const std::string kDir = GEORIENT_SAMPLE_DATA_DIR;
constexpr double kDeg = M_PI / 180.0;

// The truth of sample_data/README.md: enu_T = s R model + t, T at (47.1, 8.5, 430) WGS84.
Eigen::Vector3d truth_ecef(const Eigen::Vector3d& model) {
  static const LocalTangentFrame t(47.1, 8.5, 430.0);
  static const SimilarityTransform truth(
      23.5, rotation_from_omega_phi_kappa({12.5 * kDeg, -4.2 * kDeg, 131.7 * kDeg}),
      Eigen::Vector3d(120.0, -340.0, 25.0));
  return t.ecef_from_enu(truth * model);
}

// The fitted map model -> ECEF.
Eigen::Vector3d fitted_ecef(const SolveReport& r, const Eigen::Vector3d& model) {
  return to_ecef(r.fit_frame, r.fit_from_source() * model);
}

SolveRequest sample_request(const std::string& control, const Frame& frame) {
  SolveRequest q;
  q.model_path = kDir + "/model.csv";
  q.control_path = kDir + "/" + control;
  q.control_frame = frame;
  q.check_ids = {"CP1", "CP2", "CP3"};
  return q;
}

TEST(Workflow, SampleRecoversTruthWithinNoise) {
  SolveRequest q = sample_request("control_geodetic.csv", Frame::geodetic());
  q.check_ids.emplace_back("GCP07");  // the blunder out of the fit: the truth must come back
  const SolveReport r = run_solve(q);
  ASSERT_TRUE(r.ok()) << r.estimate.reason;
  EXPECT_EQ(r.control_summary.count, 11);
  EXPECT_EQ(r.check_summary.count, 4);
  EXPECT_EQ(r.fit_frame.kind, FrameKind::kEnu);
  // 11 points with ~13 mm horizontal / 18 mm vertical noise per point: the fitted map is good to
  // about 1 cm inside the block; 3.5 cm is a > 3-sigma bound for every model point.
  for (const PointResidual& p : r.points) {
    const double err = (fitted_ecef(r, p.model) - truth_ecef(p.model)).norm();
    EXPECT_LT(err, 0.035) << p.id;
  }
  EXPECT_NEAR(r.estimate.similarity.scale, 23.5, 23.5 * 50e-6);  // 50 ppm
  // The planted blunder, seen as a check point: v = control - fitted = (-0.12, 0.25, 0) + noise.
  const auto g7 = std::find_if(r.points.begin(), r.points.end(),
                               [](const PointResidual& p) { return p.id == "GCP07"; });
  ASSERT_NE(g7, r.points.end());
  EXPECT_TRUE(g7->check);
  EXPECT_NEAR(g7->residual_enu(0), -0.12, 0.05);
  EXPECT_NEAR(g7->residual_enu(1), 0.25, 0.05);
  EXPECT_NEAR(g7->residual_enu(2), 0.0, 0.06);
  // Clean control points: RMS consistent with the noise (expected ~1.8 cm 3-D after the fit).
  EXPECT_GT(r.control_summary.rms_3d, 0.008);
  EXPECT_LT(r.control_summary.rms_3d, 0.035);
}

TEST(Workflow, BlunderHasTheLargestResidual) {
  const SolveReport r = run_solve(sample_request("control_geodetic.csv", Frame::geodetic()));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.control_summary.largest_id, "GCP07");
  EXPECT_GT(r.control_summary.largest, 0.15);
  EXPECT_TRUE(r.only_in_model.empty());
  EXPECT_TRUE(r.only_in_control.empty());
}

TEST(Workflow, ControlFramesAgree) {
  // The same survey in geodetic, UTM and ECEF (0.1 mm rounding) gives the same model -> ECEF map.
  const SolveReport geo = run_solve(sample_request("control_geodetic.csv", Frame::geodetic()));
  const SolveReport utm = run_solve(sample_request("control_utm32n.csv", Frame::utm(32, true)));
  const SolveReport ecef = run_solve(sample_request("control_ecef.csv", Frame::ecef()));
  ASSERT_TRUE(geo.ok() && utm.ok() && ecef.ok());
  EXPECT_EQ(utm.fit_frame.kind, FrameKind::kEnu);
  for (const PointResidual& p : geo.points) {
    EXPECT_LT((fitted_ecef(geo, p.model) - fitted_ecef(utm, p.model)).norm(), 5e-4) << p.id;
    EXPECT_LT((fitted_ecef(geo, p.model) - fitted_ecef(ecef, p.model)).norm(), 5e-4) << p.id;
  }
  // Residuals in each point's horizon are the same whichever file the control came from.
  for (std::size_t i = 0; i < geo.points.size(); ++i) {
    EXPECT_LE(max_abs_diff(geo.points[i].residual_enu, ecef.points[i].residual_enu), 5e-4);
  }
}

TEST(Workflow, EcefFitEqualsEnuFitForASimilarity) {
  // A similarity fit commutes with a rigid change of frame: fitting in ECEF or in ENU gives the
  // same map, and the ECEF fit's residuals rotated to ENU equal the ENU fit's.
  SolveRequest q = sample_request("control_ecef.csv", Frame::ecef());
  const SolveReport enu = run_solve(q);
  q.fit_frame = FitFrameChoice::kEcef;
  const SolveReport ecef = run_solve(q);
  ASSERT_TRUE(enu.ok() && ecef.ok());
  EXPECT_EQ(ecef.fit_frame.kind, FrameKind::kEcef);
  EXPECT_NEAR(enu.estimate.similarity.scale, ecef.estimate.similarity.scale, 1e-9);
  for (std::size_t i = 0; i < enu.points.size(); ++i) {
    EXPECT_LE(max_abs_diff(enu.points[i].residual_enu, ecef.points[i].residual_enu), 1e-6);
  }
}

TEST(Workflow, UtmGridFitCarriesTheGridScale) {
  // In the grid itself the fitted scale includes the UTM point scale k (0.9996 near the central
  // meridian of zone 32, 9 degrees E; the site is at 8.5 E) and the reduction of distances at the
  // block's mean height h ~ 435 m to the ellipsoid, on which grid distances are measured:
  // s_grid / s_enu ~ k * R / (R + h), R ~ 6.38e6 m (Gaussian mean radius at 47 degrees).
  SolveRequest q = sample_request("control_utm32n.csv", Frame::utm(32, true));
  const SolveReport enu = run_solve(q);
  q.fit_frame = FitFrameChoice::kControl;
  const SolveReport grid = run_solve(q);
  ASSERT_TRUE(enu.ok() && grid.ok());
  const double k = grid_scale(Frame::utm(32, true), 47.1, 8.5).scale;
  const double height_reduction = 6.38e6 / (6.38e6 + 435.0);
  EXPECT_NEAR(grid.estimate.similarity.scale / enu.estimate.similarity.scale, k * height_reduction,
              5e-6);
  EXPECT_GT(std::abs(k - 1.0), 3e-4);  // the effect tested is real, not rounding
}

TEST(Workflow, WeightsFromSigmasAndAffine) {
  SolveRequest q = sample_request("control_geodetic.csv", Frame::geodetic());
  q.weighting = Weighting::kSigma;
  const SolveReport w = run_solve(q);
  ASSERT_TRUE(w.ok());
  for (const PointResidual& p : w.points) {
    EXPECT_NEAR(p.weight, p.check ? 0.0 : 3.0 / (2 * 0.008 * 0.008 + 0.015 * 0.015), 1e-6);
  }
  q.weighting = Weighting::kUnit;
  q.transform_type = TransformType::kAffine;
  const SolveReport a = run_solve(q);
  ASSERT_TRUE(a.ok()) << a.estimate.reason;
  EXPECT_EQ(a.method, Method::kAffine);
  // 12 parameters on 12 points fit the noise better than 7.
  EXPECT_LT(
      a.control_summary.rms_3d,
      run_solve(sample_request("control_geodetic.csv", Frame::geodetic())).control_summary.rms_3d);
}

TEST(Workflow, BadRequestsAreErrors) {
  SolveRequest q = sample_request("control_geodetic.csv", Frame::geodetic());
  q.check_ids = {"NOPE"};
  try {
    run_solve(q);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("check point 'NOPE'"), std::string::npos) << e.what();
  }
  q = sample_request("control_geodetic.csv", Frame::geodetic());
  q.transform_type = TransformType::kAffine;
  q.method = Method::kArunSvd;
  EXPECT_THROW(run_solve(q), Error);
  q = sample_request("control_ecef.csv", Frame::local());
  q.fit_frame = FitFrameChoice::kEnu;  // a local frame has no horizon
  EXPECT_THROW(run_solve(q), Error);
}

TEST(Workflow, TransformFileAndApplyRoundTrip) {
  const SolveReport r = run_solve(sample_request("control_geodetic.csv", Frame::geodetic()));
  ASSERT_TRUE(r.ok());
  const TransformFile tf = make_transform_file(r);
  EXPECT_EQ(tf.source_frame, "local");
  EXPECT_EQ(parse_frame(tf.target_frame), Frame::geodetic());
  Eigen::Matrix3Xd model(3, r.points.size());
  for (std::size_t i = 0; i < r.points.size(); ++i) model.col(i) = r.points[i].model;
  // Into the control frame (geodetic): matches the fitted points converted from the fit frame.
  const Eigen::Matrix3Xd llh = apply_transform(tf, Frame::geodetic(), model);
  const Eigen::Matrix3Xd utm = apply_transform(tf, Frame::utm(32, true), model);
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    const Eigen::Vector3d e = fitted_ecef(r, r.points[i].model);
    EXPECT_LT((to_ecef(Frame::geodetic(), Eigen::Vector3d(llh.col(i))) - e).norm(), 1e-6);
    EXPECT_LT((to_ecef(Frame::utm(32, true), Eigen::Vector3d(utm.col(i))) - e).norm(), 1e-6);
  }
  // A local output frame cannot be reached from an ENU fit.
  EXPECT_THROW(apply_transform(tf, Frame::local(), model), Error);
}

// `solve --refine` puts the adjustment's parameter covariance into the transform file, and
// apply_covariance carries it to each mapped point and into other output frames.
TEST(Workflow, TransformFileCarriesTheAdjustmentsCovariance) {
  SolveRequest q = sample_request("control_geodetic.csv", Frame::geodetic());
  q.adjustment.refine = true;
  const SolveReport r = run_solve(q);
  ASSERT_TRUE(r.ok()) << r.reason;
  ASSERT_TRUE(r.refinement && r.refinement->statistics && r.refinement->statistics->ok());
  const AdjustmentStatistics& st = *r.refinement->statistics;
  const TransformFile tf =
      parse_transform_file(transform_file_to_json(make_transform_file(r)), "t.json");
  ASSERT_TRUE(tf.covariance);
  EXPECT_EQ(tf.covariance->parameters, st.parameter_names);
  EXPECT_TRUE(tf.covariance->matrix == st.covariance);  // the full model's own: unchanged
  // At the reference point p0 the propagated SD is the adjustment's translation SD, exactly.
  const Eigen::Vector3d at_p0 = fit_covariance_at(tf, st.source_reference).diagonal().cwiseSqrt();
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(at_p0(a), st.translation_sd_m(a), 1e-12 * st.translation_sd_m(a)) << a;
  }
  // Into ECEF: Sigma_ecef = R^T Sigma_enu R, R the ENU rotation at the fit frame's origin.
  ASSERT_EQ(r.fit_frame.kind, FrameKind::kEnu);
  const Eigen::Matrix3d rot = enu_from_ecef_rotation(r.fit_frame.origin(0), r.fit_frame.origin(1));
  Eigen::Matrix3Xd model(3, 2);
  model.col(0) = r.points.front().model;
  model.col(1) = r.points.back().model;
  const Eigen::Matrix3Xd ecef = apply_transform(tf, Frame::ecef(), model);
  const std::vector<Eigen::Matrix3d> c_ecef = apply_covariance(tf, Frame::ecef(), model, ecef);
  const Frame fit = parse_frame(tf.effective_fit_frame());
  const std::vector<Eigen::Matrix3d> c_fit =
      apply_covariance(tf, fit, model, apply_transform(tf, fit, model));
  ASSERT_EQ(c_ecef.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    const Eigen::Matrix3d want = rot.transpose() * c_fit[i] * rot;
    EXPECT_LT((c_ecef[i] - want).cwiseAbs().maxCoeff(), 1e-9 * want.trace()) << i;
    EXPECT_NEAR(c_fit[i].trace(), fit_covariance_at(tf, model.col(i)).trace(), 1e-18);
  }
  // Into UTM (grid units, scale ~0.9996) and geodetic (metres north, east, up): the vertical
  // variance is the ENU up variance; the horizontal one changes by the grid scale only.
  const std::vector<Eigen::Matrix3d> c_utm = apply_covariance(
      tf, Frame::utm(32, true), model, apply_transform(tf, Frame::utm(32, true), model));
  const std::vector<Eigen::Matrix3d> c_llh =
      apply_covariance(tf, Frame::geodetic(), model, apply_transform(tf, Frame::geodetic(), model));
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(c_utm[i](2, 2), c_fit[i](2, 2), 1e-3 * c_fit[i](2, 2));
    const double h_utm = c_utm[i].block<2, 2>(0, 0).trace();
    const double h_fit = c_fit[i].block<2, 2>(0, 0).trace();
    EXPECT_NEAR(h_utm, h_fit, 2e-3 * h_fit);
    // geodetic: (north, east, up) is (e, n, u) permuted
    EXPECT_NEAR(c_llh[i](0, 0), c_fit[i](1, 1), 1e-3 * c_fit[i](1, 1));
    EXPECT_NEAR(c_llh[i](1, 1), c_fit[i](0, 0), 1e-3 * c_fit[i](0, 0));
  }
  // Without an adjustment there is no covariance, and nothing to propagate.
  const TransformFile plain =
      make_transform_file(run_solve(sample_request("control_geodetic.csv", Frame::geodetic())));
  EXPECT_FALSE(plain.covariance);
  EXPECT_THROW(apply_covariance(plain, Frame::geodetic(), model, model), Error);
}

// With held parameters the transform file carries the covariance in the full model's
// parameters (AdjustmentStatistics::full_covariance): what the held ones fix has zero variance,
// at p0 the propagated SD is the adjustment's translation SD, and a translation-only solve
// gives every mapped point that same SD.
TEST(Workflow, TransformFileOfHeldParametersCarriesTheirCovariance) {
  struct Case {
    ConstrainedModel model;
    std::vector<int> zero;  // rows of the file's matrix that must be exactly zero
  };
  for (const Case& c :
       {Case{ConstrainedModel::kSite4, {0, 1}}, Case{ConstrainedModel::kSite5, {0, 1}},
        Case{ConstrainedModel::kTranslation, {0, 1, 2}}}) {
    SolveRequest q = sample_request("control_utm32n.csv", Frame::utm(32, true));
    q.check_ids.emplace_back("GCP07");
    q.transform_type = constrained_model_type(c.model);
    q.fixed = constrained_model_constraints(c.model);
    q.adjustment.refine = true;
    const SolveReport r = run_solve(q);
    ASSERT_TRUE(r.ok()) << r.reason;
    ASSERT_TRUE(r.refinement && r.refinement->statistics && r.refinement->statistics->ok());
    const AdjustmentStatistics& st = *r.refinement->statistics;
    const TransformFile tf =
        parse_transform_file(transform_file_to_json(make_transform_file(r)), "t.json");
    ASSERT_TRUE(tf.covariance) << constrained_model_name(c.model);
    EXPECT_EQ(tf.covariance->parameters, st.full_parameter_names);
    EXPECT_EQ(tf.covariance->parameters.size(),
              q.transform_type == TransformType::kSimilarity ? 7u : 6u);
    EXPECT_TRUE(tf.covariance->matrix == st.full_covariance);
    for (int k : c.zero) {
      EXPECT_TRUE((tf.covariance->matrix.row(k).array() == 0.0).all()) << k;
      EXPECT_TRUE((tf.covariance->matrix.col(k).array() == 0.0).all()) << k;
    }
    EXPECT_GT(tf.covariance->matrix.diagonal().segment<3>(3).minCoeff(), 0.0);  // T0
    if (c.model != ConstrainedModel::kTranslation) {
      EXPECT_GT(tf.covariance->matrix(2, 2), 0.0);  // omega_z: the rotation about the vertical
    }
    if (c.model == ConstrainedModel::kSite5) {
      EXPECT_GT(tf.covariance->matrix(6, 6), 0.0);
    }
    const Eigen::Vector3d at_p0 = fit_covariance_at(tf, st.source_reference).diagonal().cwiseSqrt();
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(at_p0(a), st.translation_sd_m(a), 1e-12 * st.translation_sd_m(a)) << a;
    }
    // Every control point: the file's propagation is the adjustment's own precision of the
    // adjusted point (a different formula, on the free parameters; per-point ENU axes, which
    // differ from the fit frame's by ~0.005 deg: 1e-3).
    int compared = 0;
    for (const PointResidual& p : r.points) {
      if (p.statistics_index < 0) continue;
      const Eigen::Vector3d want =
          st.points[static_cast<std::size_t>(p.statistics_index)].adjusted_sd;
      const Eigen::Vector3d got = fit_covariance_at(tf, p.model).diagonal().cwiseSqrt();
      EXPECT_LT((got - want).cwiseAbs().maxCoeff(), 1e-3 * want.maxCoeff()) << p.id;
      ++compared;
    }
    EXPECT_EQ(compared, 11);
    Eigen::Matrix3Xd model(3, 2);
    model.col(0) = r.points.front().model;
    model.col(1) = r.points.back().model;
    const Frame fit = parse_frame(tf.effective_fit_frame());
    const std::vector<Eigen::Matrix3d> cov =
        apply_covariance(tf, fit, model, apply_transform(tf, fit, model));
    if (c.model == ConstrainedModel::kTranslation) {
      EXPECT_TRUE(cov[0] == cov[1]);  // the same SD everywhere: the translation's
      EXPECT_LT((cov[0].diagonal().cwiseSqrt() - st.translation_sd_m).norm(),
                1e-12 * st.translation_sd_m.norm());
    } else {
      EXPECT_FALSE(cov[0] == cov[1]);  // the rotation's share grows with the distance from p0
    }
  }
}

TEST(Workflow, LargeJobsAreNotCertifiedAndSayWhy) {
  // The certificate's Ceres problem costs ~1 kB per point: above the limit it is skipped, with
  // the reason in the report; the transform is the same.
  SolveRequest q = sample_request("control_geodetic.csv", Frame::geodetic());
  const SolveReport full = run_solve(q);
  ASSERT_TRUE(full.certificate.has_value());
  EXPECT_TRUE(full.certificate_skipped.empty());
  q.certify_max_points = 11;  // the sample fits 12 points
  const SolveReport big = run_solve(q);
  ASSERT_TRUE(big.ok());
  EXPECT_FALSE(big.certificate.has_value());
  EXPECT_NE(big.certificate_skipped.find("12 points in the fit"), std::string::npos);
  EXPECT_EQ(big.estimate.similarity.scale, full.estimate.similarity.scale);
  EXPECT_NE(format_text_report(big).find("Optimality of the closed form: not certified"),
            std::string::npos);
  q.certify_max_points = 12;
  EXPECT_TRUE(run_solve(q).certificate.has_value());
}

// The result idiom on the job: reason empty exactly when ok; a closed form that cannot determine
// the transform gives "<status>: <reason>", and no adjustment error.
TEST(Workflow, ReportReasonIsEmptyExactlyWhenOk) {
  SolveRequest q = sample_request("control_geodetic.csv", Frame::geodetic());
  const SolveReport good = run_solve(q);
  ASSERT_TRUE(good.ok()) << good.reason;
  EXPECT_TRUE(good.reason.empty());
  EXPECT_EQ(good.estimate.message(), "unique solution");
  q.check_ids = {"GCP03", "GCP04", "GCP05", "GCP06", "GCP07", "GCP08", "GCP09",
                 "GCP10", "GCP11", "GCP12", "CP1",   "CP2",   "CP3"};  // 2 control points left
  const SolveReport two = run_solve(q);
  EXPECT_FALSE(two.ok());
  EXPECT_EQ(two.estimate.status, Status::kTooFewPoints);
  EXPECT_EQ(two.reason, "too_few_points: " + two.estimate.reason);
  EXPECT_FALSE(two.estimate.reason.empty());
  EXPECT_EQ(two.adjustment_error(), "");
}

TEST(Workflow, TheFinalFitIsWhatTheReportAndTheTransformFileDescribe) {
  SolveRequest q = sample_request("control_geodetic.csv", Frame::geodetic());
  q.adjustment.snoop = true;
  const SolveReport r = run_solve(q);
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_TRUE(r.reason.empty() && r.adjustment_error().empty());
  EXPECT_EQ(r.fitted_count(), 11);
  EXPECT_EQ(r.rejected_ids(), std::vector<std::string>{"GCP07"});
  // Diagnostics: of the 11 kept points; the closed form's own (12 points) stay in `estimate`.
  ASSERT_TRUE(r.final_diagnostics.has_value());
  EXPECT_EQ(r.diagnostics().num_points, 11);
  EXPECT_EQ(r.estimate.diagnostics.num_points, 12);
  EXPECT_EQ(r.control_summary.count, 11);
  // Every residual is control - final(model), and the transform file holds that same map.
  const TransformFile t = make_transform_file(r);
  EXPECT_EQ(t.method, "arun_svd+refined");
  for (const PointResidual& p : r.points) {
    const Eigen::Vector3d fitted = t.fit_from_source() * p.model;
    EXPECT_LT((p.control - fitted - p.residual_fit).norm(), 1e-9) << p.id;
  }
  EXPECT_EQ(std::string(weighting_name(r)), "covariance");
  EXPECT_EQ(r.unit, LengthUnit::kMetre);
  // Without an adjustment the closed form is final and the weights are what --weights says.
  const SolveReport plain = run_solve(sample_request("control_geodetic.csv", Frame::geodetic()));
  EXPECT_FALSE(plain.final_diagnostics.has_value());
  EXPECT_EQ(std::string(weighting_name(plain)), "unit");
  EXPECT_EQ(weights_description(plain), "unit");
}

TEST(Workflow, UnitsAreNamedAndParsed) {
  EXPECT_EQ(length_unit_from_name("usft"), LengthUnit::kUsSurveyFoot);
  EXPECT_EQ(length_unit_from_name("ft"), LengthUnit::kFoot);
  EXPECT_EQ(length_unit_from_name("m"), LengthUnit::kMetre);
  EXPECT_FALSE(length_unit_from_name("units").has_value());   // "unknown" is not a choice
  EXPECT_EQ(length_unit_from_name("M"), LengthUnit::kMetre);  // case-insensitive, as in headers
  EXPECT_FALSE(length_unit_from_name("yd").has_value());
  EXPECT_STREQ(length_unit_name(LengthUnit::kUnknown), "units");
  EXPECT_THROW(metres_per(LengthUnit::kUnknown), Error);  // never a conversion factor
  for (LengthUnit u : {LengthUnit::kMillimetre, LengthUnit::kCentimetre, LengthUnit::kMetre,
                       LengthUnit::kFoot, LengthUnit::kUsSurveyFoot}) {
    EXPECT_EQ(length_unit_from_name(length_unit_name(u)), u);
  }
}

}  // namespace
}  // namespace georient
