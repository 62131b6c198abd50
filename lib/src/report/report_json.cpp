// The JSON rendering of a SolveReport. The schema is documented in docs/JSON_REPORT.md; keep
// the two in step.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "georient/accuracy.hpp"
#include "georient/helmert.hpp"
#include "georient/report.hpp"
#include "georient/workflow.hpp"

#include "report_internal.hpp"

namespace georient {

using namespace report_internal;

namespace {

nlohmann::json to_json(const Eigen::Vector3d& v) { return {v(0), v(1), v(2)}; }
nlohmann::json to_json(const Eigen::Matrix3d& m) {
  return {to_json(Eigen::Vector3d(m.row(0))), to_json(Eigen::Vector3d(m.row(1))),
          to_json(Eigen::Vector3d(m.row(2)))};
}
nlohmann::json to_json(const ResidualSummary& s) {
  return {{"count", s.count},
          {"rms_enu", to_json(s.rms_enu)},
          {"rms_horizontal", s.rms_horizontal},
          {"rms_vertical", s.rms_vertical},
          {"rms_3d", s.rms_3d},
          {"largest_id", s.largest_id},
          {"largest", s.largest}};
}

nlohmann::json to_json(const OptimalityCertificate& c) {
  return {{"initial_cost", c.initial_cost},
          {"final_cost", c.final_cost},
          {"relative_cost_decrease", c.relative_cost_decrease},
          {"initial_gradient_max_norm", c.initial_gradient_max_norm},
          {"final_gradient_max_norm", c.final_gradient_max_norm},
          {"initial_relative_gradient", c.initial_relative_gradient},
          {"final_relative_gradient", c.final_relative_gradient},
          {"iterations", c.iterations},
          {"termination", c.termination}};
}

// NaN (a parameter the model does not have) is written as null.
nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }
// A vector whose components may be "not observed" (NaN: null).
nlohmann::json nullable(const Eigen::Vector3d& v) {
  return {number(v(0)), number(v(1)), number(v(2))};
}
nlohmann::json numbers(const Eigen::Vector3d& v) {
  return {number(v(0)), number(v(1)), number(v(2))};
}

nlohmann::json adjustment_json(const SolveReport& r) {
  using nlohmann::json;
  const RefineResult& f = *r.refinement;
  const AdjustmentRequest& a = r.request.adjustment;
  json j;
  j["model"] = transform_type_name(f.transform.type);
  j["loss"] = {{"type", loss_type_name(a.loss.type)}, {"scale_m", a.loss.scale_m}};
  j["apriori_sigmas"] = r.apriori_sigmas;
  j["num_points"] = r.fitted_count();
  j["certificate"] = to_json(f.certificate);
  if (f.transform.type == TransformType::kAffine) {
    j["linear"] = to_json(f.transform.affine.linear);
    j["translation"] = to_json(f.transform.affine.translation);
  } else {
    j["scale"] = f.transform.similarity.scale;
    j["rotation"] = to_json(f.transform.similarity.rotation);
    j["translation"] = to_json(f.transform.similarity.translation);
  }
  if (f.statistics && f.statistics->ok()) {
    const AdjustmentStatistics& st = *f.statistics;
    json s;
    s["num_points"] = st.num_points;
    s["num_parameters"] = st.num_parameters;
    s["redundancy"] = st.redundancy;
    s["weighted_square_sum"] = st.weighted_square_sum;
    s["variance_factor"] = st.variance_factor;
    s["sigma0"] = st.sigma0;
    s["translation_sd_m"] = numbers(st.translation_sd_m);
    s["origin_translation_sd_m"] = numbers(st.origin_translation_sd_m);
    s["rotation_sd_arcsec"] = numbers(st.rotation_sd_arcsec);
    s["scale_sd_ppm"] = number(st.scale_sd_ppm);
    s["parameter_names"] = st.parameter_names;
    json corr = json::array();
    for (Eigen::Index i = 0; i < st.correlation.rows(); ++i) {
      json row = json::array();
      for (Eigen::Index k = 0; k < st.correlation.cols(); ++k)
        row.push_back(number(st.correlation(i, k)));
      corr.push_back(row);
    }
    s["correlation"] = corr;
    s["ellipse_factor"] = st.ellipse_factor;
    s["vertical_factor"] = st.vertical_factor;
    if (r.apriori_sigmas) {
      s["global_test"] = {{"alpha", st.global_alpha},
                          {"chi2_lower", st.chi2_lower},
                          {"chi2_upper", st.chi2_upper},
                          {"passed", st.global_test_passed}};
      s["w_test"] = {{"alpha0", st.blunder_alpha},
                     {"critical", st.blunder_critical},
                     {"any_rejected", st.any_rejected}};
      s["reliability"] = {{"power", st.power}, {"delta0", st.delta0}};
    }
    j["statistics"] = s;
  }
  if (r.snooping) {
    std::vector<std::string> removed(r.snooping->removals.size());
    for (const PointResidual& p : r.points) {
      if (p.removal_order > 0) removed[static_cast<std::size_t>(p.removal_order - 1)] = p.id;
    }
    j["snooping"] = {{"removals", r.snooping->removals.size()}, {"removed_ids", removed}};
  }
  if (r.ransac) {
    j["ransac"] = {{"inliers", r.ransac->num_inliers},
                   {"iterations", r.ransac->iterations},
                   {"required_iterations", r.ransac->required_iterations},
                   {"seed", r.ransac->seed},
                   {"threshold_m", a.ransac_threshold_m.value_or(0.0)}};
  }
  return j;
}

nlohmann::json diagnostics_json(const Diagnostics& d) {
  using nlohmann::json;
  return {{"num_points", d.num_points},
          {"weight_sum", d.weight_sum},
          {"source_extent", to_json(d.source_extent)},
          {"target_extent", to_json(d.target_extent)},
          {"cross_singular_values", to_json(d.cross_singular_values)},
          {"cross_det_sign", d.cross_det_sign},
          {"uniqueness_gap", d.uniqueness_gap},
          {"source_condition",
           std::isfinite(d.source_condition) ? json(d.source_condition) : json(nullptr)}};
}

nlohmann::json transform_json(const SolveReport& r, const SimilarityTransform& s,
                              const AffineTransform& a) {
  using nlohmann::json;
  json t;
  t["convention"] = orthogonal_kind(r) ? "fit = s*R*model + t" : "fit = A*model + t";
  if (orthogonal_kind(r)) {
    t["scale"] = s.scale;
    if (std::abs(s.scale - 1.0) < 0.01) t["scale_ppm"] = (s.scale - 1.0) * 1e6;  // Helmert scales
    t["rotation"] = to_json(s.rotation);
    if (s.rotation.determinant() > 0.0) {
      const Eigen::Quaterniond qu = quaternion_from_rotation(s.rotation);
      const OmegaPhiKappa opk = omega_phi_kappa_from_rotation(s.rotation);
      t["quaternion_wxyz"] = {qu.w(), qu.x(), qu.y(), qu.z()};
      t["omega_phi_kappa_deg"] = {opk.omega * kRadToDeg, opk.phi * kRadToDeg,
                                  opk.kappa * kRadToDeg};
    }
    t["translation"] = to_json(s.translation);
  } else {
    t["linear"] = to_json(a.linear);
    t["translation"] = to_json(a.translation);
  }
  for (HelmertConvention c :
       {HelmertConvention::kPositionVector, HelmertConvention::kCoordinateFrame}) {
    if (auto step = proj_step(r, s, c)) t["proj_helmert"][helmert_convention_name(c)] = *step;
  }
  return t;
}

nlohmann::json point_json(const SolveReport& r, const PointResidual& p) {
  nlohmann::json pj = {{"id", p.id},
                       {"use", p.check ? "check" : "control"},
                       {"weight", p.weight},
                       {"model_line", p.model_line},
                       {"control_line", p.control_line},
                       {"model", to_json(p.model)},
                       {"control_fit_frame", nullable(p.control)},
                       {"fitted_fit_frame", to_json(p.fitted)},
                       {"residual_fit_frame", to_json(p.residual_fit)},
                       {"residual_enu", nullable(p.residual_enu)},
                       {"horizontal", number(p.horizontal())},
                       {"norm_3d", number(p.norm())},
                       {"known", known_components_name(p.known)},
                       {"rejected", p.rejected}};
  if (p.w_max) pj["w_max"] = *p.w_max;
  if (p.w_max) pj["w_rejected"] = p.w_rejected;
  if (p.redundancy) pj["redundancy_number"] = *p.redundancy;
  if (p.loo_residual_enu) pj["loo_residual_enu"] = to_json(*p.loo_residual_enu);
  if (p.removal_order > 0) {
    pj["removal"] = {{"order", p.removal_order},
                     {"statistic", p.removal_statistic},
                     {"critical", p.removal_critical}};
    if (r.snooping && static_cast<std::size_t>(p.removal_order) <= r.snooping->removals.size()) {
      const SnoopRemoval& rm = r.snooping->removals[static_cast<std::size_t>(p.removal_order - 1)];
      pj["removal"]["gross_error"] = numbers(rm.gross_error);
      pj["removal"]["gross_error_sd"] = numbers(rm.gross_error_sd);
    }
  }
  if (const PointStatistics* ps = point_statistics(r, p)) {  // issue 19 item 3, (E, N, U)
    const PointStatistics& s = *ps;
    pj["reliability"] = {{"redundancy", numbers(s.redundancy_components)},
                         {"w", numbers(s.w)},
                         {"point_test", number(s.point_test)},
                         {"point_test_dof", s.point_test_dof},
                         {"point_test_p", number(s.point_test_p)},
                         {"mdb", numbers(s.mdb)},
                         {"delta_bar", numbers(s.delta_bar)},
                         {"mdb_translation", numbers(s.mdb_translation_m)},
                         {"mdb_rotation_arcsec", numbers(s.mdb_rotation_arcsec)},
                         {"mdb_scale_ppm", numbers(s.mdb_scale_ppm)},
                         {"gross_error", numbers(s.gross_error)},
                         {"gross_error_sd", numbers(s.gross_error_sd)}};
    pj["precision"] = {{"sd", numbers(s.adjusted_sd)},
                       {"ellipse_95",
                        {{"a", number(s.ellipse_a)},
                         {"b", number(s.ellipse_b)},
                         {"azimuth_deg", number(s.ellipse_azimuth_deg)}}},
                       {"vertical_95", number(s.vertical_95)}};
  }
  return pj;
}

// The check points' accuracy figures (accuracy.hpp); null where a figure is not stated.
nlohmann::json accuracy_json(const CheckPointAccuracy& a) {
  using nlohmann::json;
  auto opt = [](const std::optional<double>& v) { return v ? json(*v) : json(); };
  json axes = json::array();
  for (const AxisAccuracy& x : a.axis) {
    axes.push_back({{"mean", x.mean}, {"sd", opt(x.sd)}, {"rmse", x.rmse}});
  }
  json j = {{"count", a.count},
            {"horizontal_axes", a.local_frame ? "x,y" : "e,n"},
            {"axes", axes},
            {"rmse_h", a.rmse_h},
            {"rmse_v", a.rmse_v},
            {"rmse_3d", a.rmse_3d},
            {"rmse_ratio", a.rmse_ratio},
            {"ce90", opt(a.ce90)},
            {"le90", a.le90},
            {"nssda_horizontal_95", opt(a.nssda_horizontal)},
            {"nssda_horizontal_95_sum_formula", opt(a.nssda_horizontal_sum)},
            {"nssda_vertical_95", a.nssda_vertical},
            {"formal_asprs", a.count >= kAsprsMinCheckPoints},
            {"formal_nssda", a.count >= kNssdaMinCheckPoints},
            {"check_survey_rmse_h", opt(a.survey_rmse_h)},
            {"check_survey_rmse_v", opt(a.survey_rmse_v)},
            {"rmse_h_with_check_survey", opt(a.folded_rmse_h)},
            {"rmse_v_with_check_survey", opt(a.folded_rmse_v)},
            {"notes", a.notes}};
  if (a.cm_per_unit) {
    j["asprs_2023"] = {{"rmse_h_cm", a.asprs_rmse_h() * *a.cm_per_unit},
                       {"rmse_v_cm", a.asprs_rmse_v() * *a.cm_per_unit},
                       {"includes_check_survey", a.folded_rmse_h.has_value()},
                       {"horizontal_statement", a.asprs_horizontal_statement},
                       {"vertical_statement", a.asprs_vertical_statement}};
  }
  return j;
}

// The report without its `points` (streamed separately, see write_json_report).
nlohmann::json report_json_without_points(const SolveReport& r) {
  using nlohmann::json;
  const SolveRequest& q = r.request;
  json j;
  j["georient_report"] = 2;
  j["model"] = {{"path", q.model_path}, {"frame", to_string(q.model_frame)}};
  j["control"] = {{"path", q.control_path}, {"frame", to_string(q.control_frame)}};
  j["fit_frame"] = to_string(r.fit_frame);
  for (const auto& [key, frame] : {std::pair<const char*, const Frame*>{"model", &q.model_frame},
                                   {"control", &q.control_frame}}) {
    const FrameDescription d = describe_frame(*frame);
    json axes = json::array();
    for (const AxisDescription& a : d.axes) {
      axes.push_back({{"name", a.name}, {"abbreviation", a.abbreviation}, {"unit", a.unit}});
    }
    j[key]["label"] = d.name;
    j[key]["axes"] = axes;
    j[key]["height_system"] = d.height_system;
    j[key]["ellipsoidal_height_assumed"] = d.ellipsoidal_height_assumed;
    if (!d.datum.empty()) j[key]["datum"] = d.datum;
  }
  j["operations"] = json::array();
  for (const CoordinateOperation& op : r.operations) {
    j["operations"].push_back({{"source", op.source},
                               {"target", op.target},
                               {"name", op.name},
                               {"pipeline", op.pipeline},
                               {"accuracy_m", op.accuracy_m ? json(*op.accuracy_m) : json()},
                               {"datum_change", op.datum_change},
                               {"area", op.area},
                               {"notes", op.notes}});
  }
  if (!r.proj_pipeline.empty()) j["proj_pipeline"] = r.proj_pipeline;
  j["unit"] = unit_name(r);
  j["kind"] = transform_type_name(q.transform_type);
  if (q.fixed.any()) {  // a constrained model: its name and the held parameters
    j["constrained_model"] =
        constrained_model_name(constrained_model_of(q.transform_type, q.fixed));
    nlohmann::json held = nlohmann::json::object();
    for (int k = 0; k < 7; ++k) {
      if (q.fixed.fixed[k]) {
        held[helmert_parameter_name(static_cast<HelmertParameter>(k))] = q.fixed.value[k];
      }
    }
    j["fixed_parameters"] = held;
  }
  j["method"] = method_name(r.method);
  j["scale_mode"] =
      q.transform_type == TransformType::kSimilarity ? scale_mode_name(q.scale_mode) : "fixed";
  j["weighting"] = weighting_name(r);
  j["status"] = status_name(r.estimate.status);
  j["usable"] = r.ok();
  j["reason"] = r.estimate.reason;
  if (!r.adjustment_error().empty()) j["adjustment_error"] = r.adjustment_error();
  j["warnings"] = r.warnings;
  j["only_in_model"] = r.only_in_model;
  j["only_in_control"] = r.only_in_control;
  j["ignored"] = r.ignored;
  j["check_ids"] = q.check_ids;
  j["diagnostics"] = diagnostics_json(r.diagnostics());
  if (r.ok()) {
    json t = transform_json(r, r.final_similarity(), r.fit_from_source());
    t["estimated_by"] = r.refinement ? "adjustment" : "closed_form";
    j["transform"] = t;
    if (r.refinement) {
      j["initial_estimate"] = {
          {"method", q.fixed.any() ? "constrained" : method_name(r.method)},
          {"description", initial_estimate_name(r)},
          {"num_points", r.estimate.diagnostics.num_points},
          {"rejected_later", r.rejected_ids()},
          {"weighting", q.weighting == Weighting::kSigma ? "sigma" : "unit"},
          {"diagnostics", diagnostics_json(r.estimate.diagnostics)},
          {"transform", transform_json(r, r.estimate.similarity, r.estimate.affine)}};
    }
    if (r.certificate) j["certificate"] = to_json(*r.certificate);
    if (!r.certificate_skipped.empty()) j["certificate_skipped"] = r.certificate_skipped;
    if (r.refinement) j["adjustment"] = adjustment_json(r);
    j["summary"] = {{"control", to_json(r.control_summary)}, {"check", to_json(r.check_summary)}};
    if (const CheckPointAccuracy a = check_point_accuracy(r); a.count > 0) {
      j["check_accuracy"] = accuracy_json(a);
    }
  }
  return j;
}

// nlohmann's dump(2) of a value nested `depth` spaces deep: the value's own dump with every line
// after the first indented by `depth` (strings never hold a raw newline: it is escaped).
void write_nested(std::ostream& out, const nlohmann::json& v, int depth) {
  const std::string s = v.dump(2);
  const std::string pad(static_cast<std::size_t>(depth), ' ');
  std::size_t from = 0;
  for (std::size_t nl = s.find('\n'); nl != std::string::npos; nl = s.find('\n', from)) {
    out.write(s.data() + from, static_cast<std::streamsize>(nl + 1 - from));
    out << pad;
    from = nl + 1;
  }
  out.write(s.data() + from, static_cast<std::streamsize>(s.size() - from));
}

}  // namespace

void write_json_report(std::ostream& out, const SolveReport& r) {
  const nlohmann::json j = report_json_without_points(r);
  const bool with_points = r.ok();
  bool first = true, points_done = !with_points;
  auto key = [&](const std::string& k) {
    out << (first ? "{\n  " : ",\n  ") << nlohmann::json(k).dump() << ": ";
    first = false;
  };
  auto points = [&] {  // one small tree per point: the array is never held whole
    key("points");
    if (r.points.empty()) {
      out << "[]";
    } else {
      out << "[\n    ";
      for (std::size_t i = 0; i < r.points.size(); ++i) {
        if (i > 0) out << ",\n    ";
        write_nested(out, point_json(r, r.points[i]), 4);
      }
      out << "\n  ]";
    }
    points_done = true;
  };
  for (auto it = j.begin(); it != j.end(); ++it) {  // keys in nlohmann's (sorted) order
    if (!points_done && it.key() > "points") points();
    key(it.key());
    write_nested(out, it.value(), 2);
  }
  if (!points_done) points();
  out << "\n}\n";
}

std::string format_json_report(const SolveReport& r) {
  std::ostringstream os;
  write_json_report(os, r);
  return os.str();
}

}  // namespace georient
