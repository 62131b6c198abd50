// Check-point accuracy figures of the standards; see accuracy.hpp for every formula.
#include "georient/accuracy.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace georient {

CheckPointAccuracy check_point_accuracy(const Eigen::Matrix3Xd& errors, LengthUnit unit,
                                        bool local_frame,
                                        const std::optional<CheckSurveyRmse>& survey) {
  CheckPointAccuracy a;
  a.count = static_cast<int>(errors.cols());
  a.local_frame = local_frame;
  if (unit != LengthUnit::kUnknown) a.cm_per_unit = 100.0 * metres_per(unit);
  if (a.count == 0) return a;
  const double n = a.count;
  for (int k = 0; k < 3; ++k) {
    const Eigen::ArrayXd e = errors.row(k).transpose().array();
    AxisAccuracy& x = a.axis[k];
    x.mean = e.sum() / n;
    x.rmse = std::sqrt(e.square().sum() / n);
    if (a.count >= 2) x.sd = std::sqrt((e - x.mean).square().sum() / (n - 1.0));
  }
  const double rx = a.axis[0].rmse, ry = a.axis[1].rmse, rz = a.axis[2].rmse;
  a.rmse_h = std::hypot(rx, ry);
  a.rmse_v = rz;
  a.rmse_3d = std::sqrt(rx * rx + ry * ry + rz * rz);
  const double hi = std::max(rx, ry);
  a.rmse_ratio = hi > 0.0 ? std::min(rx, ry) / hi : 1.0;
  a.le90 = kLe90Factor * rz;
  a.nssda_vertical = kNssdaVertical * rz;
  const char* h = local_frame ? "x, y" : "east, north";
  if (a.rmse_ratio >= kNssdaMinRmseRatio) {
    a.ce90 = kCe90Factor * a.rmse_h;
    a.nssda_horizontal = kNssdaHorizontal * a.rmse_h;
    a.nssda_horizontal_sum = kNssdaHorizontalSum * (rx + ry);
  } else {
    a.notes.push_back(fmt::format(
        "RMSE_min / RMSE_max = {:.2f} < 0.6 ({}): the horizontal error is far from circular, and "
        "neither CE90 nor the NSSDA horizontal accuracy has a formula for that case; they are not "
        "stated",
        a.rmse_ratio, h));
  }
  if (a.count < kAsprsMinCheckPoints) {
    a.notes.push_back(fmt::format(
        "{} check point{}: fewer than the {} ASPRS (2023) asks for a formal accuracy statement{}",
        a.count, a.count == 1 ? "" : "s", kAsprsMinCheckPoints,
        a.count < kNssdaMinCheckPoints
            ? fmt::format(" and the {} of the NSSDA; the figures are indicative only",
                          kNssdaMinCheckPoints)
            : std::string()));
  }
  if (local_frame) {
    a.notes.push_back("a local frame: horizontal means its x, y axes and vertical its z axis");
  }
  if (survey && unit != LengthUnit::kUnknown) {  // ASPRS Edition 2: fold RMSE_H2, RMSE_V2 in
    const double per_unit = metres_per(unit);
    a.survey_rmse_h = survey->horizontal_m / per_unit;
    a.survey_rmse_v = survey->vertical_m / per_unit;
    a.folded_rmse_h = std::hypot(a.rmse_h, *a.survey_rmse_h);
    a.folded_rmse_v = std::hypot(a.rmse_v, *a.survey_rmse_v);
  }
  if (a.cm_per_unit) {
    const double cm = *a.cm_per_unit;
    auto parts = [&](const char* hv, double product, const std::optional<double>& own) {
      return own ? fmt::format(
                       " (RMSE_{0} = sqrt(RMSE_{0}1^2 + RMSE_{0}2^2): RMSE_{0}1 = {1:.2f} "
                       "cm from the check points, RMSE_{0}2 = {2:.2f} cm of the check "
                       "survey)",
                       hv, product * cm, *own * cm)
                 : std::string();
    };
    const std::string formal = a.count < kAsprsMinCheckPoints
                                   ? fmt::format(" (not a formal statement: {} < {} check points)",
                                                 a.count, kAsprsMinCheckPoints)
                                   : std::string();
    a.asprs_horizontal_statement = fmt::format(
        "This data set was tested to meet ASPRS Positional Accuracy Standards for Digital "
        "Geospatial Data, Edition 2 (2023) for a ___ (cm) RMSE_H horizontal positional accuracy "
        "class. The tested horizontal positional accuracy was found to be RMSE_H = {:.2f} cm{}.{}",
        a.asprs_rmse_h() * cm, parts("H", a.rmse_h, a.survey_rmse_h), formal);
    a.asprs_vertical_statement = fmt::format(
        "This data set was tested to meet ASPRS Positional Accuracy Standards for Digital "
        "Geospatial Data, Edition 2 (2023) for a ___ (cm) RMSE_V vertical positional accuracy "
        "class. The tested vertical positional accuracy was found to be RMSE_V = {:.2f} cm{}.{}",
        a.asprs_rmse_v() * cm, parts("V", a.rmse_v, a.survey_rmse_v), formal);
    a.notes.push_back(
        a.survey_rmse_h
            ? std::string("the ASPRS statements include the check survey's own accuracy "
                          "(--check-survey-rmse); RMSE_H, RMSE_V, CE90, LE90 and NSSDA above are "
                          "of the comparison with the check points alone")
            : std::string("ASPRS Edition 2 also includes the check survey's own accuracy in the "
                          "product's RMSE (RMSE_H = sqrt(RMSE_H1^2 + RMSE_H2^2)); none was given "
                          "(--check-survey-rmse H,V): the statements' RMSE_H and RMSE_V are those "
                          "of the comparison with the check points alone"));
  } else {
    a.notes.push_back(
        std::string("the unit of the local frame is unknown (give --units): no ASPRS statement "
                    "in cm") +
        (survey ? ", and the check survey's accuracy (metres, --check-survey-rmse) is not folded in"
                : ""));
  }
  return a;
}

CheckPointAccuracy check_point_accuracy(const SolveReport& report) {
  Eigen::Index n = 0;
  for (const PointResidual& p : report.points) n += p.check ? 1 : 0;
  Eigen::Matrix3Xd errors(3, n);
  Eigen::Index k = 0;
  for (const PointResidual& p : report.points) {
    if (p.check) errors.col(k++) = -p.residual_enu;  // fitted - control
  }
  return check_point_accuracy(errors, report.unit, report.fit_frame.kind == FrameKind::kLocal,
                              report.request.check_survey_rmse);
}

}  // namespace georient
