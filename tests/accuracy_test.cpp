// Tests of georient/accuracy.hpp: the check-point figures of the accuracy standards against a
// hand computation (the sums worked out below, not by the library), the too-few-check-points
// warnings, the non-circular case, units and the sign (error = fitted - control).
#include "georient/accuracy.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "georient/error.hpp"

namespace georient {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

bool any_note(const CheckPointAccuracy& a, const std::string& text) {
  for (const std::string& n : a.notes) {
    if (n.find(text) != std::string::npos) return true;
  }
  return false;
}

// Four check points, errors in metres (columns: E, N, U of one point).
Eigen::Matrix3Xd four_points() {
  Eigen::Matrix3Xd e(3, 4);
  e << 0.01, -0.02, 0.03, 0.00,  // E
      0.02, 0.01, -0.01, -0.02,  // N
      0.05, 0.03, 0.04, 0.00;    // U
  return e;
}

TEST(AccuracyTest, FiguresMatchAHandComputation) {
  const CheckPointAccuracy a = check_point_accuracy(four_points(), LengthUnit::kMetre, false);
  ASSERT_EQ(a.count, 4);
  // E: mean 0.02/4; sum of squares 1e-4 + 4e-4 + 9e-4 = 1.4e-3; deviations from 0.005:
  // 0.005, -0.025, 0.025, -0.005, squares 2.5e-5 + 6.25e-4 + 6.25e-4 + 2.5e-5 = 1.3e-3.
  EXPECT_NEAR(a.axis[0].mean, 0.005, 1e-15);
  EXPECT_NEAR(a.axis[0].rmse, std::sqrt(1.4e-3 / 4), 1e-15);
  ASSERT_TRUE(a.axis[0].sd);
  EXPECT_NEAR(*a.axis[0].sd, std::sqrt(1.3e-3 / 3), 1e-15);
  // N: mean 0; squares 4e-4 + 1e-4 + 1e-4 + 4e-4 = 1e-3.
  EXPECT_NEAR(a.axis[1].mean, 0.0, 1e-15);
  EXPECT_NEAR(a.axis[1].rmse, std::sqrt(1e-3 / 4), 1e-15);
  EXPECT_NEAR(*a.axis[1].sd, std::sqrt(1e-3 / 3), 1e-15);
  // U: mean 0.03; squares 2.5e-3 + 9e-4 + 1.6e-3 = 5e-3; deviations 0.02, 0, 0.01, -0.03:
  // 4e-4 + 1e-4 + 9e-4 = 1.4e-3.
  EXPECT_NEAR(a.axis[2].mean, 0.03, 1e-15);
  EXPECT_NEAR(a.axis[2].rmse, std::sqrt(5e-3 / 4), 1e-15);
  EXPECT_NEAR(*a.axis[2].sd, std::sqrt(1.4e-3 / 3), 1e-15);
  // RMSE_r^2 = (1.4e-3 + 1e-3) / 4 = 6e-4; RMSE_3D^2 = (1.4e-3 + 1e-3 + 5e-3) / 4.
  const double rmse_r = std::sqrt(6e-4), rmse_z = std::sqrt(1.25e-3);
  EXPECT_NEAR(a.rmse_h, rmse_r, 1e-15);
  EXPECT_NEAR(a.rmse_v, rmse_z, 1e-15);
  EXPECT_NEAR(a.rmse_3d, std::sqrt(7.4e-3 / 4), 1e-15);
  // RMSE_N / RMSE_E = sqrt(1e-3 / 1.4e-3) = 0.845 >= 0.6: the circular figures are stated.
  EXPECT_NEAR(a.rmse_ratio, std::sqrt(1.0 / 1.4), 1e-15);
  ASSERT_TRUE(a.ce90 && a.nssda_horizontal && a.nssda_horizontal_sum);
  // CE90 = 2.1460 RMSE_r / sqrt 2 (the published 1.5175), rounded factor: within 1e-4 relative.
  EXPECT_NEAR(*a.ce90, 2.1460 * rmse_r / std::sqrt(2.0), 1e-4 * *a.ce90);
  EXPECT_NEAR(*a.ce90, 0.0371710, 1e-7);                  // 1.5175 * 0.0244949
  EXPECT_NEAR(a.le90, 1.6449 * 0.0353553, 1e-6);          // 0.0581560
  EXPECT_NEAR(*a.nssda_horizontal, 0.0423958, 1e-7);      // 1.7308 * 0.0244949
  EXPECT_NEAR(*a.nssda_horizontal_sum, 0.0422469, 1e-6);  // 1.22385 * (0.0187083 + 0.0158114)
  EXPECT_NEAR(a.nssda_vertical, 0.0692965, 1e-7);         // 1.96 * 0.0353553
  // The statistical factors themselves: sqrt(2 ln 10), sqrt(2 ln 20), normal quantiles.
  EXPECT_NEAR(kCe90Factor * std::sqrt(2.0), std::sqrt(2.0 * std::log(10.0)), 2e-4);
  EXPECT_NEAR(kNssdaHorizontal * std::sqrt(2.0), std::sqrt(2.0 * std::log(20.0)), 1e-4);
  EXPECT_NEAR(2.0 * kNssdaHorizontalSum, std::sqrt(2.0 * std::log(20.0)), 1e-4);
  // The ASPRS statement in cm, two decimals: 2.45 cm, 3.54 cm.
  EXPECT_THAT(a.asprs_horizontal_statement,
              HasSubstr("Edition 2 (2023) for a ___ (cm) RMSE_H horizontal positional accuracy "
                        "class. The tested horizontal positional accuracy was found to be "
                        "RMSE_H = 2.45 cm."));
  EXPECT_THAT(a.asprs_vertical_statement, HasSubstr("RMSE_V = 3.54 cm."));
  EXPECT_TRUE(any_note(a, "check survey's own accuracy"));
}

TEST(AccuracyTest, WarnsWhenThereAreFewerCheckPointsThanTheStandardsAsk) {
  auto with = [](int n) {
    Eigen::Matrix3Xd e(3, n);
    for (int i = 0; i < n; ++i) e.col(i) << (i % 2 ? 0.01 : -0.01), (i % 3 ? 0.01 : -0.012), 0.02;
    return check_point_accuracy(e, LengthUnit::kMetre, false);
  };
  const CheckPointAccuracy four = with(4), twenty_five = with(25), thirty = with(30);
  EXPECT_TRUE(any_note(four, "4 check points: fewer than the 30 ASPRS (2023) asks for"));
  EXPECT_TRUE(any_note(four, "and the 20 of the NSSDA"));
  EXPECT_THAT(four.asprs_horizontal_statement, HasSubstr("not a formal statement: 4 < 30"));
  EXPECT_TRUE(any_note(twenty_five, "25 check points: fewer than the 30"));
  EXPECT_FALSE(any_note(twenty_five, "NSSDA"));
  EXPECT_FALSE(any_note(thirty, "fewer than"));
  EXPECT_THAT(thirty.asprs_horizontal_statement, Not(HasSubstr("not a formal statement")));
}

TEST(AccuracyTest, AFarFromCircularErrorStatesNoCircularFigures) {
  Eigen::Matrix3Xd e(3, 2);
  e << 0.10, -0.10,  // RMSE_E 0.1
      0.05, -0.05,   // RMSE_N 0.05: ratio 0.5 < 0.6
      0.0, 0.0;
  const CheckPointAccuracy a = check_point_accuracy(e, LengthUnit::kMetre, false);
  EXPECT_DOUBLE_EQ(a.rmse_ratio, 0.5);
  EXPECT_FALSE(a.ce90);
  EXPECT_FALSE(a.nssda_horizontal);
  EXPECT_FALSE(a.nssda_horizontal_sum);
  EXPECT_TRUE(any_note(a, "0.50 < 0.6 (east, north)"));
  EXPECT_NEAR(a.rmse_h, std::sqrt(0.01 + 0.0025), 1e-15);  // still stated
}

// ASPRS Edition 2 folds the check survey's own accuracy in: RMSE_H = sqrt(RMSE_H1^2 + RMSE_H2^2).
// four_points(): RMSE_H1^2 = 6e-4, RMSE_V1^2 = 1.25e-3; with RMSE_H2 = 0.01 m, RMSE_V2 = 0.02 m
// RMSE_H = sqrt(7e-4) = 0.0264575 m, RMSE_V = sqrt(1.65e-3) = 0.0406202 m.
TEST(AccuracyTest, TheCheckSurveysOwnAccuracyIsFoldedIntoTheAsprsStatement) {
  const CheckPointAccuracy a =
      check_point_accuracy(four_points(), LengthUnit::kMetre, false, CheckSurveyRmse{0.01, 0.02});
  ASSERT_TRUE(a.folded_rmse_h && a.folded_rmse_v && a.survey_rmse_h && a.survey_rmse_v);
  EXPECT_NEAR(*a.folded_rmse_h, 0.0264575, 1e-7);
  EXPECT_NEAR(*a.folded_rmse_v, 0.0406202, 1e-7);
  EXPECT_DOUBLE_EQ(a.asprs_rmse_h(), *a.folded_rmse_h);
  EXPECT_NEAR(a.rmse_h, std::sqrt(6e-4), 1e-15);  // the check-point figures are unchanged
  EXPECT_NEAR(a.nssda_vertical, 0.0692965, 1e-7);
  EXPECT_THAT(a.asprs_horizontal_statement,
              HasSubstr("was found to be RMSE_H = 2.65 cm (RMSE_H = sqrt(RMSE_H1^2 + "
                        "RMSE_H2^2): RMSE_H1 = 2.45 cm from the check points, RMSE_H2 = 1.00 cm "
                        "of the check survey)."));
  EXPECT_THAT(a.asprs_vertical_statement,
              HasSubstr("RMSE_V = 4.06 cm (RMSE_V = sqrt(RMSE_V1^2 + RMSE_V2^2): RMSE_V1 = 3.54 "
                        "cm from the check points, RMSE_V2 = 2.00 cm of the check survey)."));
  EXPECT_TRUE(any_note(a, "the ASPRS statements include the check survey's own accuracy"));
  EXPECT_FALSE(any_note(a, "none was given"));
  // Without it: the check points' figures, and a note that says so.
  const CheckPointAccuracy plain = check_point_accuracy(four_points(), LengthUnit::kMetre, false);
  EXPECT_FALSE(plain.folded_rmse_h);
  EXPECT_DOUBLE_EQ(plain.asprs_rmse_h(), plain.rmse_h);
  EXPECT_TRUE(any_note(plain, "none was given (--check-survey-rmse H,V)"));
  // The option is in metres: a foot frame converts it (0.3048 m = 1 ft; 0.1 ft from the check
  // points: sqrt(0.01 + 1) = 1.004988 ft = 30.63 cm); an unknown unit cannot, and says so.
  Eigen::Matrix3Xd e(3, 1);
  e << 0.1, 0.0, 0.0;
  const CheckPointAccuracy ft =
      check_point_accuracy(e, LengthUnit::kFoot, true, CheckSurveyRmse{0.3048, 0.0});
  ASSERT_TRUE(ft.folded_rmse_h);
  EXPECT_NEAR(*ft.folded_rmse_h, std::sqrt(1.01), 1e-12);
  EXPECT_THAT(ft.asprs_horizontal_statement, HasSubstr("RMSE_H = 30.63 cm"));
  const CheckPointAccuracy unknown =
      check_point_accuracy(e, LengthUnit::kUnknown, true, CheckSurveyRmse{0.01, 0.01});
  EXPECT_FALSE(unknown.folded_rmse_h);
  EXPECT_TRUE(any_note(unknown, "is not folded in"));
}

TEST(AccuracyTest, ParsesTheCheckSurveyRmse) {
  const CheckSurveyRmse r = parse_check_survey_rmse("0.012,0.02");
  EXPECT_EQ(r.horizontal_m, 0.012);
  EXPECT_EQ(r.vertical_m, 0.02);
  EXPECT_EQ(parse_check_survey_rmse("0,0").vertical_m, 0.0);
  for (const char* bad : {"0.01", "0.01,0.02,0.03", "-0.01,0.02", "0.01,x", "0.01,nan", ",0.02"}) {
    EXPECT_THROW(parse_check_survey_rmse(bad), Error) << bad;
  }
}

TEST(AccuracyTest, UnitsSingleCheckPointAndLocalFrames) {
  Eigen::Matrix3Xd e(3, 1);
  e << 0.1, 0.0, 0.2;  // feet
  const CheckPointAccuracy ft = check_point_accuracy(e, LengthUnit::kFoot, true);
  ASSERT_TRUE(ft.cm_per_unit);
  EXPECT_DOUBLE_EQ(*ft.cm_per_unit, 30.48);
  EXPECT_THAT(ft.asprs_horizontal_statement, HasSubstr("RMSE_H = 3.05 cm"));  // 0.1 ft
  EXPECT_FALSE(ft.axis[0].sd);  // one point: no sample SD
  EXPECT_TRUE(any_note(ft, "horizontal means its x, y axes"));
  const CheckPointAccuracy unknown = check_point_accuracy(e, LengthUnit::kUnknown, true);
  EXPECT_FALSE(unknown.cm_per_unit);
  EXPECT_TRUE(unknown.asprs_horizontal_statement.empty());
  EXPECT_TRUE(any_note(unknown, "give --units"));
  EXPECT_EQ(check_point_accuracy(Eigen::Matrix3Xd(3, 0), LengthUnit::kMetre, false).count, 0);
}

TEST(AccuracyTest, ASolveReportsErrorsAreFittedMinusControlOfItsCheckPoints) {
  SolveReport r;
  r.unit = LengthUnit::kMetre;
  r.fit_frame = Frame::enu(47.0, 8.0, 400.0);
  PointResidual control, check1, check2;
  control.residual_enu = Eigen::Vector3d(5, 5, 5);  // a control point: not counted
  check1.check = check2.check = true;
  check1.residual_enu = Eigen::Vector3d(0.01, 0.02, -0.03);  // v = control - fitted
  check2.residual_enu = Eigen::Vector3d(0.03, 0.00, -0.01);
  r.points = {control, check1, check2};
  const CheckPointAccuracy a = check_point_accuracy(r);
  EXPECT_EQ(a.count, 2);
  EXPECT_FALSE(a.local_frame);
  EXPECT_NEAR(a.axis[0].mean, -0.02, 1e-15);  // the model lies 2 cm west of the check survey
  EXPECT_NEAR(a.axis[2].mean, 0.02, 1e-15);
  EXPECT_NEAR(a.axis[0].rmse, std::sqrt((1e-4 + 9e-4) / 2), 1e-15);
}

}  // namespace
}  // namespace georient
