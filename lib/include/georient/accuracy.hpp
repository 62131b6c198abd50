// georient: positional-accuracy figures of the check points of a solve, as the accuracy standards
// state them (what the text, JSON and HTML reports and the batch summary print).
//
// Input: the check points' discrepancies, taken as error = fitted model - control = -v (the data
// set minus the independent, more accurate check survey: the sign the standards use for the mean
// error), per axis in the residual axes of workflow.hpp's PointResidual::residual_enu: east,
// north, up in the local horizon of each point for Earth-tied fits; grid easting, northing and
// height differences for a grid fit; x, y, z for a local frame, where "horizontal" means x, y.
// Lengths in the fit frame's unit (the report's unit); ASPRS figures are also given in cm when the
// unit is known.
//
// Figures (n check points, e_i the error of point i on one axis):
//   mean (bias)       m = sum e_i / n
//   SD                s = sqrt(sum (e_i - m)^2 / (n - 1))          (n >= 2; ASPRS 2014 / 2023)
//   RMSE              sqrt(sum e_i^2 / n)
//   RMSE_r = RMSE_H   sqrt(RMSE_x^2 + RMSE_y^2)                     (horizontal, radial)
//   RMSE_3D           sqrt(RMSE_x^2 + RMSE_y^2 + RMSE_z^2)
//   CE90              2.1460 * RMSE_r / sqrt(2) = 1.5175 * RMSE_r  (circular error, 90 %)
//   LE90              1.6449 * RMSE_z                               (linear error, 90 %)
//   NSSDA (FGDC-STD-007.3-1998, 95 %):
//     Accuracy_r      1.7308 * RMSE_r  (= 2.4477 RMSE_x, exact when RMSE_x = RMSE_y)
//     Accuracy_r'     2.4477 * 0.5 * (RMSE_x + RMSE_y) = 1.22385 (RMSE_x + RMSE_y): the
//                     standard's approximation when RMSE_x != RMSE_y, for
//                     RMSE_min / RMSE_max in [0.6, 1]
//     Accuracy_z      1.9600 * RMSE_z
// The factors are quantiles of the normal error model: 2.1460 = sqrt(2 ln 10) and
// 2.4477 = sqrt(2 ln 20) times the per-axis sigma of a circular error, 1.6449 and 1.9600 the
// two-sided 90 % and 95 % normal quantiles. CE90 and the NSSDA horizontal figures assume a nearly
// circular error: when RMSE_min / RMSE_max < 0.6 they are not stated (std::nullopt, and a note
// says why: the NSSDA gives no formula for that case).
//
// ASPRS Positional Accuracy Standards for Digital Geospatial Data, Edition 2 (2023): the accuracy
// is stated as RMSE_H (horizontal) and RMSE_V (vertical, = RMSE_z), with no 95 % figure, in the
// standard's words "This data set was tested to meet ASPRS Positional Accuracy Standards for
// Digital Geospatial Data, Edition 2 (2023) for a ___ (cm) RMSE_H horizontal positional accuracy
// class. The tested horizontal positional accuracy was found to be RMSE_H = ___ (cm)." The class
// is the producer's choice; the statement leaves it blank. The edition asks for at least 30 check
// points for a formal statement (NSSDA: 20); fewer give a warning. Edition 2 also folds the check
// survey's own accuracy into the product's:
//     RMSE_H = sqrt(RMSE_H1^2 + RMSE_H2^2),   RMSE_V = sqrt(RMSE_V1^2 + RMSE_V2^2)
// with RMSE_H1, RMSE_V1 from the check-point errors (rmse_h, rmse_v above) and RMSE_H2, RMSE_V2
// the accuracy of the check-point survey itself, given as `solve --check-survey-rmse H,V`
// (metres; SolveRequest::check_survey_rmse). With it the statements state the folded RMSE_H and
// RMSE_V and name both parts; without it (or with a local frame of unknown unit) they state the
// check-point figures alone and a note says that the check survey's accuracy is not included.
// Every other figure (CE90, LE90, NSSDA) is of the check-point errors alone.
//
// Check points rejected by snooping or RANSAC cannot exist (they are control points); every point
// with PointResidual::check counts. Layer: report (target georient_report, sources in
// lib/src/report/; docs/ARCHITECTURE.md).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "georient/coordinate_file.hpp"
#include "georient/workflow.hpp"

namespace georient {

/// Minimum number of check points for a formal statement.
inline constexpr int kAsprsMinCheckPoints = 30;  ///< ASPRS Edition 2 (2023)
inline constexpr int kNssdaMinCheckPoints = 20;  ///< NSSDA (FGDC-STD-007.3-1998)

/// The factors of the file comment.
inline constexpr double kCe90Factor = 1.5175;           ///< CE90 / RMSE_r (= 2.1460 / sqrt 2)
inline constexpr double kLe90Factor = 1.6449;           ///< LE90 / RMSE_z
inline constexpr double kNssdaHorizontal = 1.7308;      ///< Accuracy_r / RMSE_r
inline constexpr double kNssdaHorizontalSum = 1.22385;  ///< Accuracy_r / (RMSE_x + RMSE_y)
inline constexpr double kNssdaVertical = 1.9600;        ///< Accuracy_z / RMSE_z
inline constexpr double kNssdaMinRmseRatio = 0.6;       ///< RMSE_min / RMSE_max for the above

/// One axis's figures.
struct AxisAccuracy {
  double mean = 0.0;  ///< bias: mean error (fitted - control)
  /// Sample standard deviation (n - 1); std::nullopt for a single point.
  std::optional<double> sd;
  double rmse = 0.0;
};

/// The figures of the file comment for one group of points.
struct CheckPointAccuracy {
  int count = 0;             ///< check points used; 0: nothing below is meaningful
  bool local_frame = false;  ///< horizontal means x, y of a local frame (not east, north)
  AxisAccuracy axis[3];      ///< x|E, y|N, z|U
  double rmse_h = 0.0;       ///< RMSE_r = RMSE_H
  double rmse_v = 0.0;       ///< RMSE_z = RMSE_V
  double rmse_3d = 0.0;
  double rmse_ratio = 0.0;     ///< min(RMSE_x, RMSE_y) / max(...); 1 when both are 0
  std::optional<double> ce90;  ///< stated when rmse_ratio >= 0.6
  double le90 = 0.0;
  std::optional<double> nssda_horizontal;      ///< 1.7308 RMSE_r, when rmse_ratio >= 0.6
  std::optional<double> nssda_horizontal_sum;  ///< 1.22385 (RMSE_x + RMSE_y), same condition
  double nssda_vertical = 0.0;                 ///< 1.9600 RMSE_z
  /// Centimetres per unit of the lengths above: 100 for metres, 30.48 for feet, ...; std::nullopt
  /// when the unit is unknown (a local frame without --units): then no ASPRS statement in cm.
  std::optional<double> cm_per_unit;
  /// The check survey's own RMSE_H2 and RMSE_V2 (report unit) when known, and the folded
  /// RMSE_H = sqrt(rmse_h^2 + RMSE_H2^2), RMSE_V likewise: what the ASPRS statements state.
  std::optional<double> survey_rmse_h, survey_rmse_v;
  std::optional<double> folded_rmse_h, folded_rmse_v;
  /// The RMSE_H and RMSE_V of the ASPRS statements: the folded ones when known, else rmse_h/v.
  double asprs_rmse_h() const { return folded_rmse_h.value_or(rmse_h); }
  double asprs_rmse_v() const { return folded_rmse_v.value_or(rmse_v); }
  /// The ASPRS Edition 2 statement, horizontal and vertical (empty without cm_per_unit).
  std::string asprs_horizontal_statement;
  std::string asprs_vertical_statement;
  /// Too few check points for the standards, a non-circular horizontal error, the unknown unit
  /// and the check survey's accuracy not being included: one sentence each.
  std::vector<std::string> notes;
};

/// The figures for `errors` (3 x n: each column one check point's fitted - control, in the axes
/// and unit of the file comment). `unit` gives cm_per_unit (LengthUnit::kUnknown: none);
/// `survey`, metres, the check survey's own accuracy to fold into the ASPRS figures (not used
/// when the unit is unknown: a note says so).
CheckPointAccuracy check_point_accuracy(const Eigen::Matrix3Xd& errors, LengthUnit unit,
                                        bool local_frame,
                                        const std::optional<CheckSurveyRmse>& survey = {});

/// The figures for the check points of a solve (its PointResidual::check points, error =
/// -residual_enu, the report's unit and frame, the request's check_survey_rmse); count == 0 when
/// it has none.
CheckPointAccuracy check_point_accuracy(const SolveReport& report);

}  // namespace georient
