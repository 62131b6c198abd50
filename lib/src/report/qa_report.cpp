// Survey QA renderings of a SolveReport: HTML page, residual vector map (SVG), GeoJSON.
// Geometry and conventions are documented in qa_report.hpp.
#include "georient/qa_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>
#include <vector>

#include "georient/accuracy.hpp"
#include "georient/error.hpp"
#include "georient/geodesy.hpp"
#include "georient/helmert.hpp"
#include "georient/version.hpp"
#include "qa_report_internal.hpp"
#include "report_internal.hpp"

namespace georient {

using namespace qa_report_internal;

namespace {

// ------------------------------------------------------------------------------------------
// The HTML page

constexpr const char* kCss = R"(
body { font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; color: #1a1a1a; margin: 0;
       background: #eef0ea; }
main { max-width: 1120px; margin: 0 auto; padding: 24px 32px 48px; background: #ffffff; }
h1 { font-size: 22px; margin: 0 0 4px; }
h3 { font-size: 14px; margin: 18px 0 6px; }
h2 { font-size: 16px; margin: 28px 0 8px; padding-bottom: 3px; border-bottom: 2px solid #1f5fa8; }
p.sub { color: #555555; margin: 0 0 12px; }
table { border-collapse: collapse; font-size: 13px; margin: 6px 0; }
th, td { padding: 3px 10px; border-bottom: 1px solid #dddddd; text-align: left; }
th { background: #f0f2ec; }
td.n { text-align: right; font-family: "DejaVu Sans Mono", monospace; white-space: nowrap; }
tr.check td { background: #fff6ec; }
tr.flag td { color: #8a1c1c; font-weight: bold; }
.status-ok { color: #1b6e20; font-weight: bold; }
.status-bad { color: #8a1c1c; font-weight: bold; }
.note { color: #555555; font-size: 12px; }
figure { margin: 8px 0; overflow-x: auto; }
code { font-family: "DejaVu Sans Mono", monospace; font-size: 12px; }
)";

std::string row(std::initializer_list<std::string> cells, const char* cls = nullptr) {
  std::string s = cls ? fmt::format("<tr class=\"{}\">", cls) : std::string("<tr>");
  bool first = true;
  for (const std::string& c : cells) {
    s += first ? "<th>" + c + "</th>" : "<td>" + c + "</td>";
    first = false;
  }
  return s + "</tr>\n";
}

std::string num_cell(double v, const char* f = "{:.4f}") {
  if (std::isnan(v)) return "<td class=\"n\">\u2014</td>";  // not observed (partial point)
  return "<td class=\"n\">" + fmt::format(fmt::runtime(f), v) + "</td>";
}

/// A standard deviation cell; "held" for a parameter held fixed (NaN in the statistics).
std::string sd_cell(double v) {
  return std::isfinite(v) ? num_cell(v, "{:.3f}") : std::string("<td class=\"n\">held</td>");
}

/// The refinement's precision report, when one was computed and is usable.
const AdjustmentStatistics* statistics(const SolveReport& r) {
  if (!r.refinement || !r.refinement->ok() || !r.refinement->statistics) return nullptr;
  return r.refinement->statistics->ok() ? &*r.refinement->statistics : nullptr;
}

/// The ids, comma separated and escaped.
std::string id_list(const std::vector<std::string>& ids) {
  std::string out;
  for (const std::string& id : ids) out += (out.empty() ? "" : ", ") + esc(id);
  return out;
}

/// How the final transform came about, in words.
std::string final_origin(const SolveReport& r) {
  if (!r.refinement) return fmt::format("the closed form {}", method_name(r.method));
  const char* how = r.snooping ? "data snooping, then a least-squares adjustment"
                    : r.ransac ? "RANSAC, then a least-squares adjustment"
                    : r.request.adjustment.loss.type != LossType::kSquared
                        ? "a robust adjustment"
                        : "a least-squares adjustment";
  return fmt::format("{} on {} points", how, r.fitted_count());
}

std::string job_section(const SolveReport& r) {
  const SolveRequest& q = r.request;
  std::string s = "<h2>Job</h2>\n<table>\n";
  s += row(
      {"model", "<code>" + esc(q.model_path) + "</code> (" + esc(to_string(q.model_frame)) + ")"});
  s += row({"control", "<code>" + esc(q.control_path) + "</code> (" +
                           esc(to_string(q.control_frame)) +
                           "): " + esc(frame_words(q.control_frame, q.local_unit))});
  s += row({"fit frame", "<code>" + esc(to_string(r.fit_frame)) +
                             "</code>: " + esc(frame_words(r.fit_frame, r.unit))});
  s += row({"units", r.unit == LengthUnit::kUnknown
                         ? std::string("unknown: a local control frame whose unit was not "
                                       "stated (<code>--units m|ft|usft</code>); lengths are "
                                       "in the control file's units")
                         : std::string(unit_name(r))});
  std::string method =
      fmt::format("{} ({} transform", method_name(r.method), transform_type_name(q.transform_type));
  if (q.transform_type == TransformType::kSimilarity)
    method += fmt::format(", {} scale", scale_mode_name(q.scale_mode));
  method += ")";
  if (r.refinement) method += "; final transform: " + final_origin(r);
  s += row({"method", esc(method)});
  if (const std::string c = constraints_description(q); !c.empty()) {
    s += row({"held parameters", esc(c)});
  }
  s += row({"weights of the final fit", esc(weights_description(r))});
  const std::vector<std::string> rejected = r.rejected_ids();
  s +=
      row({"points",
           rejected.empty()
               ? fmt::format("{} control, {} check", r.fitted_count(), r.check_summary.count)
               : fmt::format("{} control, of them {} in the final fit and {} rejected "
                             "({}); {} check",
                             r.fitted_count() + static_cast<int>(rejected.size()), r.fitted_count(),
                             rejected.size(), id_list(rejected), r.check_summary.count)});
  if (!q.check_ids.empty()) s += row({"check ids", id_list(q.check_ids)});
  s += row({"status",
            fmt::format("<span class=\"{}\">{}</span>: {}", r.ok() ? "status-ok" : "status-bad",
                        status_name(r.estimate.status), esc(r.estimate.message()))});
  if (!r.adjustment_error().empty()) {
    s += row(
        {"adjustment", "<span class=\"status-bad\">failed</span>: " + esc(r.adjustment_error())});
  }
  if (r.snooping) {
    std::string removed;
    for (const PointResidual& p : r.points) {
      if (p.removal_order == 0) continue;
      removed +=
          fmt::format("{}{}. {} (test statistic {:.2f} &gt; {:.2f})", removed.empty() ? ": " : "; ",
                      p.removal_order, esc(p.id), p.removal_statistic, p.removal_critical);
    }
    s +=
        row({"data snooping", fmt::format("before the final adjustment, {} point(s) removed{}{}",
                                          r.snooping->removals.size(), removed,
                                          r.snooping->ok() ? "" : "; " + esc(r.snooping->reason))});
  }
  if (r.ransac) {
    s += row({"RANSAC", fmt::format("before the final adjustment: {} inliers after {} samples, {} "
                                    "rejected{}{}",
                                    r.ransac->num_inliers, r.ransac->iterations, rejected.size(),
                                    rejected.empty() ? "" : " (" + id_list(rejected) + ")",
                                    r.ransac->ok() ? "" : "; " + esc(r.ransac->reason))});
  }
  for (const std::string& w : r.warnings) {
    s += row({"warning", "<span class=\"status-bad\">" + esc(w) + "</span>"});
  }
  if (!r.only_in_model.empty()) {
    s += row({"only in model (unused)", id_list(r.only_in_model)});
  }
  if (!r.ignored.empty()) s += row({"ignored (type column, unused)", id_list(r.ignored)});
  if (!r.only_in_control.empty()) {
    s += row({"only in control (unused)", id_list(r.only_in_control)});
  }
  return s + "</table>\n";
}

/// The parameter table of one transform; `st` adds the precision of the final adjustment.
std::string transform_table(const SolveReport& r, const SimilarityTransform& t,
                            const AffineTransform& a, const AdjustmentStatistics* st) {
  const char* u = unit_name(r);
  std::string s = "<table>\n";
  if (!orthogonal_kind(r)) {
    for (int i = 0; i < 3; ++i) {
      s += "<tr><th>" + std::string(i == 0 ? "A" : "") + "</th>" +
           num_cell(a.linear(i, 0), "{:.12f}") + num_cell(a.linear(i, 1), "{:.12f}") +
           num_cell(a.linear(i, 2), "{:.12f}") + "</tr>\n";
    }
    s += fmt::format("<tr><th>translation t ({})</th>", u) + num_cell(a.translation(0)) +
         num_cell(a.translation(1)) + num_cell(a.translation(2)) + "</tr>\n</table>\n";
    return s;
  }
  // ppm is the unit of a Helmert scale near 1; for a model's arbitrary scale it means nothing.
  s += "<tr><th>scale s</th>" + num_cell(t.scale, "{:.12f}") +
       (std::abs(t.scale - 1.0) < 0.01
            ? "<td class=\"n\" colspan=\"2\">" +
                  fmt::format("s &#8722; 1 = {:.3f} ppm", (t.scale - 1.0) * 1e6) + "</td>"
            : std::string()) +
       (st && r.request.transform_type == TransformType::kSimilarity
            ? (std::isfinite(st->scale_sd_ppm)
                   ? fmt::format("<td class=\"n\">&#177; {:.3f} ppm</td>", st->scale_sd_ppm)
                   : std::string("<td class=\"n\">held</td>"))
            : std::string()) +
       "</tr>\n";
  for (int i = 0; i < 3; ++i) {
    s += "<tr><th>" + std::string(i == 0 ? "rotation R" : "") + "</th>" +
         num_cell(t.rotation(i, 0), "{:.12f}") + num_cell(t.rotation(i, 1), "{:.12f}") +
         num_cell(t.rotation(i, 2), "{:.12f}") + "</tr>\n";
  }
  if (t.rotation.determinant() > 0.0) {
    const Eigen::Quaterniond qu = quaternion_from_rotation(t.rotation);
    const OmegaPhiKappa opk = omega_phi_kappa_from_rotation(t.rotation);
    s += "<tr><th>quaternion (w, x, y, z)</th>" + num_cell(qu.w(), "{:.12f}") +
         num_cell(qu.x(), "{:.12f}") + num_cell(qu.y(), "{:.12f}") + num_cell(qu.z(), "{:.12f}") +
         "</tr>\n";
    s += "<tr><th>&#969;, &#966;, &#954; (deg)</th>" + num_cell(opk.omega * kRadToDeg, "{:.8f}") +
         num_cell(opk.phi * kRadToDeg, "{:.8f}") + num_cell(opk.kappa * kRadToDeg, "{:.8f}") +
         "</tr>\n";
    if (st) {
      s += "<tr><th>rotation &#177; (arc-seconds, about the fit frame's x, y, z)</th>" +
           sd_cell(st->rotation_sd_arcsec(0)) + sd_cell(st->rotation_sd_arcsec(1)) +
           sd_cell(st->rotation_sd_arcsec(2)) + "</tr>\n";
    }
  } else {
    s += "<tr><th>det R = &#8722;1</th><td colspan=\"3\">a reflection: no quaternion or "
         "&#969;-&#966;-&#954;</td></tr>\n";
  }
  s += fmt::format("<tr><th>translation t ({})</th>", u) + num_cell(t.translation(0)) +
       num_cell(t.translation(1)) + num_cell(t.translation(2)) + "</tr>\n";
  if (st) {
    s += fmt::format("<tr><th>translation &#177; ({}, of t)</th>", u) +
         num_cell(st->origin_translation_sd_m(0)) + num_cell(st->origin_translation_sd_m(1)) +
         num_cell(st->origin_translation_sd_m(2)) + "</tr>\n";
    s += fmt::format("<tr><th>shift &#177; at the model centroid ({})</th>", u) +
         num_cell(st->translation_sd_m(0)) + num_cell(st->translation_sd_m(1)) +
         num_cell(st->translation_sd_m(2)) + "</tr>\n";
  }
  return s + "</table>\n";
}

std::string parameters_section(const SolveReport& r) {
  std::string s = "<h2>Transform parameters</h2>\n";
  if (!r.ok()) {
    return s + "<p class=\"status-bad\">No transform: the data cannot determine it (" +
           std::string(status_name(r.estimate.status)) + ").</p>\n";
  }
  const AdjustmentStatistics* st = statistics(r);
  s += std::string(
           "<p class=\"final-transform\">The final transform, used for every residual "
           "below and for the transform file: ") +
       (orthogonal_kind(r) ? "fit = s &#183; R &#183; model + t" : "fit = A &#183; model + t") +
       " in the fit frame <code>" + esc(to_string(r.fit_frame)) + "</code>, from " +
       esc(final_origin(r)) + ".</p>\n";
  s += transform_table(r, r.final_similarity(), r.fit_from_source(), st);
  if (st) {
    s += "<p class=\"note\">&#177;: a-posteriori standard deviations (1 &#963;) of the "
         "least-squares adjustment" +
         std::string(r.apriori_sigmas ? ""
                                      : "; no a-priori sigmas were given, so they rest on "
                                        "the residuals alone") +
         ".</p>\n";
  }
  if (orthogonal_kind(r)) {
    s += "<p class=\"note\">R = Rx(&#969;) Ry(&#966;) Rz(&#954;), active rotations of column "
         "vectors; quaternion Hamilton, w &#8805; 0.</p>\n";
  }
  const SimilarityTransform t = r.final_similarity();
  if (orthogonal_kind(r) && r.fit_frame.kind == FrameKind::kEcef &&
      t.rotation.determinant() > 0.0) {
    s += "<table>\n";
    for (HelmertConvention c :
         {HelmertConvention::kPositionVector, HelmertConvention::kCoordinateFrame}) {
      s += row({std::string("PROJ (") + helmert_convention_name(c) + ")",
                "<code>" + esc(proj_helmert_string(helmert_from_transform(t, c))) + "</code>"});
    }
    s += "</table>\n";
  }
  if (r.refinement) {
    const std::vector<std::string> later = r.rejected_ids();
    const int partial = r.partial_control_count();
    s += "<h3>Initial estimate</h3>\n";
    s += fmt::format(
        "<p class=\"initial-estimate\">The {} on {} {} control points{}{}, {} "
        "weights: where the adjustment started. Not used for the residuals.</p>\n",
        esc(initial_estimate_name(r)), partial > 0 ? "the" : "all",
        r.estimate.diagnostics.num_points,
        partial > 0 ? fmt::format(" known in 3-D ({} partial points not)", partial) : std::string(),
        later.empty() ? std::string() : " (" + id_list(later) + " included, rejected later)",
        r.request.weighting == Weighting::kSigma ? "1/&#963;&#178;" : "unit");
    s += transform_table(r, r.estimate.similarity, r.estimate.affine, nullptr);
  }
  return s;
}

std::string residual_table(const SolveReport& r) {
  const AxisNames names = axis_names(r.fit_frame);
  const char* u = unit_name(r);
  std::string s = "<h2>Residuals</h2>\n";
  if (r.points.empty()) return s + "<p>No residuals.</p>\n";
  s += fmt::format(
      "<p class=\"sub\">v = control &#8722; fitted model (the final transform), {}; {}, {} "
      "horizontal, {} vertical</p>\n",
      r.unit == LengthUnit::kMetre ? "metres" : u, names.residual[0], names.residual[1],
      names.residual[2]);
  auto any = [&](auto pred) { return std::any_of(r.points.begin(), r.points.end(), pred); };
  const bool has_w = any([](const PointResidual& p) { return p.w_max.has_value(); });
  const bool has_r = any([](const PointResidual& p) { return p.redundancy.has_value(); });
  const bool has_loo = any([](const PointResidual& p) { return p.loo_residual_enu.has_value(); });
  const AdjustmentStatistics* st = statistics(r);
  s += "<table>\n<tr><th>id</th><th>use</th><th>weight</th>";
  for (const char* c : names.residual) s += fmt::format("<th>{} ({})</th>", c, u);
  s += fmt::format("<th>horizontal ({0})</th><th>3-D ({0})</th>", u);
  if (has_w) s += "<th>|w| max</th>";
  if (has_r) s += "<th>r<sub>i</sub></th>";
  if (has_loo) s += fmt::format("<th>left out: horizontal, vertical ({})</th>", u);
  s += "</tr>\n";
  for (const PointResidual& p : r.points) {
    const bool largest = (!p.check && p.id == r.control_summary.largest_id) ||
                         (p.check && p.id == r.check_summary.largest_id);
    // Flagged: the w-test rejects the point, or snooping/RANSAC removed it.
    const bool flag = p.rejected || p.w_rejected;
    s += fmt::format("<tr class=\"{}{}{}{}\"><td>{}</td><td>{}</td>", p.check ? "check" : "control",
                     p.rejected ? " rejected" : "", largest ? " largest" : "", flag ? " flag" : "",
                     esc(p.id),
                     p.check                                   ? "check"
                     : p.rejected                              ? "rejected"
                     : p.known == KnownComponents::kHorizontal ? "control (horizontal only)"
                     : p.known == KnownComponents::kHeight     ? "control (height only)"
                                                               : "control");
    s += num_cell(p.weight, "{:.4g}") + num_cell(p.residual_enu(0)) + num_cell(p.residual_enu(1)) +
         num_cell(p.residual_enu(2)) + num_cell(p.horizontal()) + num_cell(p.norm());
    if (has_w) s += p.w_max ? num_cell(*p.w_max, "{:.2f}") : std::string("<td></td>");
    if (has_r) s += p.redundancy ? num_cell(*p.redundancy, "{:.2f}") : std::string("<td></td>");
    if (has_loo) {
      s += p.loo_residual_enu
               ? fmt::format("<td class=\"n\">{:.4f}, {:.4f}</td>",
                             p.loo_residual_enu->head<2>().norm(), (*p.loo_residual_enu)(2))
               : std::string("<td></td>");
    }
    s += "</tr>\n";
  }
  s += "</table>\n";
  if (has_w && st && st->blunder_test == BlunderTest::kPerComponent) {
    s += fmt::format(
        "<p class=\"note\">|w| max: Baarda's normalised residual in the final adjustment; the "
        "test at &#945;<sub>0</sub> = {:g} rejects |w| &gt; {:.2f} (flagged red, as are the "
        "points rejected before it, which have no |w|).{}</p>\n",
        st->blunder_alpha, st->blunder_critical,
        r.apriori_sigmas ? ""
                         : " No a-priori sigmas were given: the test is "
                           "not meaningful.");
  }
  s += "<h2>RMS</h2>\n<table>\n<tr><th>group</th><th>n</th>";
  for (const char* c : names.residual) s += fmt::format("<th>{} ({})</th>", c, u);
  s += fmt::format(
      "<th>horizontal ({0})</th><th>vertical ({0})</th><th>3-D ({0})</th><th>largest</th></tr>\n",
      u);
  for (const auto& [label, sum] :
       {std::pair<const char*, const ResidualSummary*>{"control", &r.control_summary},
        {"check", &r.check_summary}}) {
    if (sum->count == 0) continue;
    s += fmt::format("<tr><td>{}</td><td class=\"n\">{}</td>", label, sum->count) +
         num_cell(sum->rms_enu(0)) + num_cell(sum->rms_enu(1)) + num_cell(sum->rms_enu(2)) +
         num_cell(sum->rms_horizontal) + num_cell(sum->rms_vertical) + num_cell(sum->rms_3d) +
         fmt::format("<td>{} ({:.4f} {})</td></tr>\n", esc(sum->largest_id), sum->largest, u);
  }
  return s + "</table>\n";
}

// The check points' accuracy figures of the standards (accuracy.hpp).
std::string accuracy_section(const SolveReport& r) {
  const CheckPointAccuracy a = check_point_accuracy(r);
  if (a.count == 0) return {};
  const AxisNames names = axis_names(r.fit_frame);
  const char* u = unit_name(r);
  std::string s = "<h2>Check-point accuracy</h2>\n";
  s += fmt::format(
      "<p class=\"sub\">{} check points; error = fitted model &#8722; control, {}.</p>\n"
      "<table class=\"accuracy\">\n<tr><th></th><th>mean (bias)</th><th>SD</th><th>RMSE</th>"
      "</tr>\n",
      a.count, u);
  for (int k = 0; k < 3; ++k) {
    const AxisAccuracy& x = a.axis[k];
    s += fmt::format("<tr><th>{}</th>", names.residual[static_cast<std::size_t>(k)]) +
         num_cell(x.mean) + (x.sd ? num_cell(*x.sd) : std::string("<td class=\"n\">&#8211;</td>")) +
         num_cell(x.rmse) + "</tr>\n";
  }
  s += "</table>\n<table class=\"standards\">\n";
  auto figure = [&](const std::optional<double>& v) {
    return v ? fmt::format("{:.4f} {}", *v, u) : std::string("not stated");
  };
  s += row({"RMSE<sub>H</sub> (horizontal, radial)", figure(a.rmse_h)});
  s += row({"RMSE<sub>V</sub> (vertical)", figure(a.rmse_v)});
  s += row({"RMSE 3-D", figure(a.rmse_3d)});
  s += row({"CE90 = 1.5175 RMSE<sub>H</sub>", figure(a.ce90)});
  s += row({"LE90 = 1.6449 RMSE<sub>V</sub>", figure(a.le90)});
  s += row({"NSSDA horizontal 95 % = 1.7308 RMSE<sub>r</sub>", figure(a.nssda_horizontal)});
  s += row({"NSSDA horizontal 95 % &#8776; 1.22385 (RMSE<sub>x</sub> + RMSE<sub>y</sub>)",
            figure(a.nssda_horizontal_sum)});
  s += row({"NSSDA vertical 95 % = 1.9600 RMSE<sub>z</sub>", figure(a.nssda_vertical)});
  s += row({"RMSE<sub>min</sub> / RMSE<sub>max</sub>", fmt::format("{:.2f}", a.rmse_ratio)});
  if (a.folded_rmse_h) {  // ASPRS 2023: the check survey's own accuracy folded in
    s += row({"check survey RMSE<sub>H2</sub>, RMSE<sub>V2</sub>",
              fmt::format("{:.4f}, {:.4f} {}", *a.survey_rmse_h, *a.survey_rmse_v, u)});
    s +=
        row({"RMSE<sub>H</sub> with the check survey = &#8730;(RMSE<sub>H1</sub>&#178; + "
             "RMSE<sub>H2</sub>&#178;)",
             figure(a.folded_rmse_h)});
    s +=
        row({"RMSE<sub>V</sub> with the check survey = &#8730;(RMSE<sub>V1</sub>&#178; + "
             "RMSE<sub>V2</sub>&#178;)",
             figure(a.folded_rmse_v)});
  }
  s += "</table>\n";
  if (!a.asprs_horizontal_statement.empty()) {
    s += "<p class=\"asprs\">" + esc(a.asprs_horizontal_statement) + "</p>\n";
    s += "<p class=\"asprs\">" + esc(a.asprs_vertical_statement) + "</p>\n";
  }
  for (const std::string& n : a.notes) s += "<p class=\"note\">" + esc(n) + "</p>\n";
  return s;
}

// A number cell, an empty cell for NaN (a component with no test).
std::string opt_cell(double v, const char* f = "{:.4f}") {
  return std::isnan(v) ? std::string("<td class=\"n\">&#8211;</td>") : num_cell(v, f);
}

double largest_of(const Eigen::Vector3d& v) {
  double m = std::numeric_limits<double>::quiet_NaN();
  for (int j = 0; j < 3; ++j) {
    if (!std::isnan(v[j]) && !(v[j] <= m)) m = v[j];
  }
  return m;
}

// Issue 19 item 3: reliability per component, precision with the 95 % figures, gross errors.
std::string reliability_section(const SolveReport& r) {
  const AdjustmentStatistics* st = statistics(r);
  if (!st) return {};
  const AxisNames names = axis_names(r.fit_frame);
  const char* u = unit_name(r);
  std::string s;
  if (r.apriori_sigmas) {
    s += "<h2>Reliability</h2>\n";
    s += fmt::format(
        "<p class=\"sub\">Per point and component ({}, {}, {}) in the final adjustment. MDB: the "
        "smallest blunder the w-test (&#945;<sub>0</sub> = {:g}) finds with a power of {:g} %: "
        "&#8711;<sub>0</sub> = &#963; &#948;<sub>0</sub> / &#8730;r with &#948;<sub>0</sub> = "
        "z(1&#8722;&#945;<sub>0</sub>/2) + z(power) = {:.2f}. r: redundancy number (0: the "
        "component is not checked by the other points, 1: fully checked). &#948;&#772;: the "
        "largest effect of an MDB-sized blunder on any function of the transform, in its own "
        "standard deviations; &#916;T0, &#916;rot, &#916;scale: its largest effect on the "
        "translation (at the model centroid), rotation and scale.</p>\n",
        names.residual[0], names.residual[1], names.residual[2], st->blunder_alpha,
        100.0 * st->power, st->delta0);
    s += "<table class=\"reliability\">\n<tr><th>id</th>";
    for (const char* c : names.residual) s += fmt::format("<th>r {}</th>", c);
    for (const char* c : names.residual) s += fmt::format("<th>w {}</th>", c);
    s += "<th>3-D test p</th>";
    for (const char* c : names.residual) s += fmt::format("<th>MDB {} ({})</th>", c, u);
    s += fmt::format(
        "<th>&#948;&#772; max</th><th>&#916;T0 ({})</th><th>&#916;rot (&#8243;)</th>"
        "<th>&#916;scale (ppm)</th></tr>\n",
        u);
    for (const PointResidual& p : r.points) {
      const PointStatistics* ps_ptr = point_statistics(r, p);
      if (!ps_ptr) continue;
      const PointStatistics& ps = *ps_ptr;
      s += fmt::format("<tr class=\"control{}\"><td>{}</td>", p.w_rejected ? " flag" : "",
                       esc(p.id));
      for (int j = 0; j < 3; ++j) s += opt_cell(ps.redundancy_components[j], "{:.2f}");
      for (int j = 0; j < 3; ++j) s += opt_cell(ps.w[j], "{:.2f}");
      s += num_cell(ps.point_test_p, "{:.2g}");
      for (int j = 0; j < 3; ++j) s += opt_cell(ps.mdb[j]);
      s += opt_cell(largest_of(ps.delta_bar), "{:.2f}") +
           opt_cell(largest_of(ps.mdb_translation_m)) +
           opt_cell(largest_of(ps.mdb_rotation_arcsec), "{:.2f}") +
           opt_cell(largest_of(ps.mdb_scale_ppm), "{:.2f}");
      s += "</tr>\n";
    }
    s += "</table>\n";
  }
  s += "<h2>Precision of the adjusted points</h2>\n";
  s += fmt::format(
      "<p class=\"sub\">A-posteriori standard deviations of each fitted model point as the "
      "transform determines it (&#963;<sub>0</sub>&#178; A Q<sub>xx</sub> A<sup>T</sup>; the model "
      "point's own error is not included), its horizontal 95 % error ellipse (semi-axes {:.4f} "
      "&#963;, azimuth of the major axis from {} towards {}; none for a circle) and the half-width "
      "of its vertical "
      "95 % interval ({:.2f} &#963;).</p>\n",
      st->ellipse_factor, names.north, names.east, st->vertical_factor);
  s += "<table class=\"precision\">\n<tr><th>id</th>";
  for (const char* c : names.residual) s += fmt::format("<th>&#963; {} ({})</th>", c, u);
  s += fmt::format(
      "<th>95 % a ({0})</th><th>95 % b ({0})</th><th>azimuth (&#176;)</th><th>95 % vertical "
      "({0})</th></tr>\n",
      u);
  for (const PointResidual& p : r.points) {
    const PointStatistics* ps_ptr = point_statistics(r, p);
    if (!ps_ptr) continue;
    const PointStatistics& ps = *ps_ptr;
    s += fmt::format("<tr><td>{}</td>", esc(p.id)) + num_cell(ps.adjusted_sd[0]) +
         num_cell(ps.adjusted_sd[1]) + num_cell(ps.adjusted_sd[2]) + num_cell(ps.ellipse_a) +
         num_cell(ps.ellipse_b) +
         (ps.ellipse_a - ps.ellipse_b <= 1e-3 * ps.ellipse_a
              ? std::string("<td class=\"n\">&#8211;</td>")
              : num_cell(ps.ellipse_azimuth_deg, "{:.1f}")) +
         num_cell(ps.vertical_95) + "</tr>\n";
  }
  s += "</table>\n";
  if (!r.apriori_sigmas) return s;
  std::string rows;
  for (const PointResidual& p : r.points) {
    const std::optional<report_internal::GrossError> g = report_internal::gross_error_of(r, p);
    if (!g) continue;
    const Eigen::Vector3d* e = g->estimate;
    const Eigen::Vector3d* sd = g->sd;
    rows += fmt::format("<tr class=\"flag\"><td>{}</td><td>{}</td>", esc(p.id),
                        p.removal_order > 0 ? "removed by snooping" : "rejected, still in the fit");
    for (int j = 0; j < 3; ++j) {
      rows += std::isnan((*e)[j])
                  ? std::string("<td class=\"n\">&#8211;</td>")
                  : fmt::format("<td class=\"n\">{:.4f} &#177; {:.4f}</td>", (*e)[j], (*sd)[j]);
    }
    rows += "</tr>\n";
  }
  if (!rows.empty()) {
    s += "<h2>Estimated gross errors</h2>\n";
    s += "<p class=\"sub\">The blunder the adjustment that rejected the point attributes to it "
         "(3-D estimate, &#177; one standard deviation): subtract it from the control "
         "coordinates to see what the point should be, or re-survey it.</p>\n";
    s += "<table class=\"gross-errors\">\n<tr><th>id</th><th>status</th>";
    for (const char* c : names.residual) s += fmt::format("<th>{} ({})</th>", c, u);
    s += "</tr>\n" + rows + "</table>\n";
  }
  return s;
}

std::string diagnostics_section(const SolveReport& r) {
  const Diagnostics& d = r.diagnostics();
  std::string s = "<h2>Diagnostics</h2>\n";
  s += fmt::format("<p class=\"sub\">Geometry of the {} points of the {}.</p>\n<table>\n",
                   d.num_points, r.final_diagnostics ? "final fit" : "fit");
  auto vec = [](const Eigen::Vector3d& v) {
    return fmt::format(
        "<td class=\"n\">{:.4g}</td><td class=\"n\">{:.4g}</td>"
        "<td class=\"n\">{:.4g}</td>",
        v(0), v(1), v(2));
  };
  s += "<tr><th>model extent (RMS, principal axes)</th>" + vec(d.source_extent) + "</tr>\n";
  s += fmt::format("<tr><th>control extent (RMS, principal axes, {})</th>", unit_name(r)) +
       vec(d.target_extent) + "</tr>\n";
  s += "<tr><th>singular values of M / W</th>" + vec(d.cross_singular_values) + "</tr>\n";
  s += fmt::format("<tr><th>sign det M</th><td class=\"n\">{}</td></tr>\n", d.cross_det_sign);
  s += fmt::format("<tr><th>uniqueness gap</th><td class=\"n\">{:.3g}</td></tr>\n",
                   d.uniqueness_gap);
  s += fmt::format("<tr><th>model condition</th><td class=\"n\">{:.3g}</td></tr>\n",
                   d.source_condition);
  s += fmt::format(
      "<tr><th>points in the fit, weight sum</th><td class=\"n\">{}</td>"
      "<td class=\"n\">{:.4g}</td></tr>\n",
      d.num_points, d.weight_sum);
  return s + "</table>\n";
}

std::string adjustment_section(const SolveReport& r) {
  const AdjustmentStatistics* st = statistics(r);
  if (!st) return {};
  std::string s = "<h2>Final least-squares adjustment</h2>\n";
  const std::vector<std::string> removed = r.rejected_ids();
  if (!removed.empty()) {
    s += fmt::format(
        "<p class=\"sub\">On the {} points left after {} removed {}; every line below describes "
        "this final adjustment.</p>\n",
        st->num_points, r.snooping ? "data snooping" : "RANSAC", id_list(removed));
  }
  s += "<table>\n";
  s += fmt::format(
      "<tr><th>points, observations, parameters, redundancy</th><td class=\"n\">{}, "
      "{}, {}, {}</td></tr>\n",
      st->num_points, st->num_observations, st->num_parameters, st->redundancy);
  s += row({"weights", esc(weights_description(r))});
  if (r.request.adjustment.loss.type != LossType::kSquared) {
    s += row({"loss", fmt::format("robust, scale {:g} {}; the statistics weight every point "
                                  "fully at the robust optimum",
                                  r.request.adjustment.loss.scale_m, unit_name(r))});
  }
  s += fmt::format(
      "<tr><th>&#963;<sub>0</sub> (a posteriori)</th><td class=\"n\">{:.4f}</td>"
      "</tr>\n",
      st->sigma0);
  s += fmt::format(
      "<tr><th>global test (&#945; = {:g})</th><td class=\"n\">&#937; = {:.3f} in "
      "[{:.3f}, {:.3f}]: <span class=\"{}\">{}</span></td></tr>\n",
      st->global_alpha, st->weighted_square_sum, st->chi2_lower, st->chi2_upper,
      st->global_test_passed ? "status-ok" : "status-bad",
      st->global_test_passed ? "passed" : "failed");
  if (const std::string advice = global_test_advice(*st); !advice.empty()) {
    s += "<tr><th>if the global test fails</th><td>" + esc(advice) + "</td></tr>\n";
  }
  std::vector<std::string> flagged;
  for (const PointResidual& p : r.points) {
    if (p.w_rejected) flagged.push_back(p.id);
  }
  s += fmt::format(
      "<tr><th>blunder test</th><td class=\"blunder-test\">on the {} points of the final fit: "
      "{}{}; {}</td></tr>\n",
      st->num_points,
      flagged.empty() ? std::string("rejects no point")
                      : "rejects " + id_list(flagged) + " (still in the fit; --snoop removes them)",
      removed.empty() ? std::string() : " (after removing " + id_list(removed) + ")",
      r.apriori_sigmas ? "a-priori sigmas from the files"
                       : "no a-priori sigmas: tests not meaningful");
  return s + "</table>\n";
}

std::string certificate_section(const SolveReport& r) {
  const OptimalityCertificate* c = r.certificate  ? &*r.certificate
                                   : r.refinement ? &r.refinement->certificate
                                                  : nullptr;
  if (!c && !r.certificate_skipped.empty()) {
    return "<h2>Optimality certificate of the closed form</h2>\n<p class=\"sub\">" +
           esc(r.certificate_skipped) + ".</p>\n";
  }
  if (!c) return {};
  std::string s = "<h2>Optimality certificate of the closed form</h2>\n";
  s += "<p class=\"sub\">Ceres started from the closed form on the same problem: a relative cost "
       "decrease and a relative gradient at rounding level (~1e-15) certify that the closed form "
       "is the least-squares optimum.</p>\n<table>\n";
  s += "<tr><th></th><th>start</th><th>end</th></tr>\n";
  s += "<tr><th>cost F</th>" + num_cell(c->initial_cost, "{:.6e}") +
       num_cell(c->final_cost, "{:.6e}") + "</tr>\n";
  s += "<tr><th>gradient max-norm</th>" + num_cell(c->initial_gradient_max_norm, "{:.3e}") +
       num_cell(c->final_gradient_max_norm, "{:.3e}") + "</tr>\n";
  s += "<tr><th>relative gradient</th>" + num_cell(c->initial_relative_gradient, "{:.3e}") +
       num_cell(c->final_relative_gradient, "{:.3e}") + "</tr>\n";
  s += "<tr><th>relative cost decrease</th>" + num_cell(c->relative_cost_decrease, "{:.3e}") +
       "<td></td></tr>\n";
  s += fmt::format("<tr><th>iterations, termination</th><td colspan=\"2\">{}, {}</td></tr>\n",
                   c->iterations, esc(c->termination));
  return s + "</table>\n";
}

}  // namespace

std::string residual_map_svg(const SolveReport& report) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"no\"?>\n" + map_svg_element(report);
}

std::string html_report(const SolveReport& r) {
  std::string s;
  s += "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n"
       "<meta charset=\"utf-8\"/>\n";
  s += "<title>georient solve: " + esc(r.request.control_path) + "</title>\n";
  s += "<style>" + std::string(kCss) + "</style>\n</head>\n<body>\n<main>\n";
  s += "<h1>Georeferencing QA report</h1>\n";
  s += "<p class=\"sub\">georient solve &#8212; model <code>" + esc(r.request.model_path) +
       "</code> on control <code>" + esc(r.request.control_path) + "</code></p>\n";
  // Who made this page, when and how: a signed QA report must say.
  s += "<table class=\"provenance\">\n";
  s += row({"created (UTC)", "<time class=\"created\" datetime=\"" + esc(r.created_utc) + "\">" +
                                 esc(r.created_utc) + "</time>"});
  s += row({"software", "georient " GEORIENT_VERSION});
  if (!r.request.command_line.empty()) {
    s += row({"command line",
              "<code class=\"command-line\">" + esc(r.request.command_line) + "</code>"});
  }
  s += row({"control frame", "<span class=\"frame-words\">" +
                                 esc(frame_words(r.request.control_frame, r.request.local_unit)) +
                                 "</span>"});
  s += "</table>\n";
  s += job_section(r);
  s += parameters_section(r);
  s += "<h2>Horizontal residual map</h2>\n";
  s += "<p class=\"sub\">Each arrow starts at the surveyed point and shows its horizontal "
       "residual v = control &#8722; fitted model, exaggerated by the factor on the map. Arrows "
       "that point the same way reveal a systematic error (a shift or rotation left in the "
       "data); one long arrow among short ones is a blunder; long arrows at check points only "
       "mean the control does not represent the block.</p>\n";
  s += "<figure>\n" + map_svg_element(r) + "</figure>\n";
  s += "<h2>Vertical residuals</h2>\n";
  if (r.points.empty()) {
    s += "<p>No residuals.</p>\n";
  } else {
    s += "<figure>\n" + vertical_chart_svg(r) + "</figure>\n";
  }
  s += residual_table(r);
  s += accuracy_section(r);
  s += adjustment_section(r);
  s += reliability_section(r);
  s += diagnostics_section(r);
  s += certificate_section(r);
  s += "<p class=\"note\">Conventions: fit = s R model + t; residual v = control &#8722; fitted "
       "model in the local horizon of each point (grid axes for a grid fit, x y z for a local "
       "fit).</p>\n";
  s += "</main>\n</body>\n</html>\n";
  return s;
}

std::string geojson(const SolveReport& r) {
  using nlohmann::json;
  if (!is_geographic(r.fit_frame)) {
    throw Error("GeoJSON needs WGS84 coordinates, but the fit frame is local (control frame '" +
                to_string(r.request.control_frame) +
                "'): give an Earth-tied control frame (geodetic, utm:..., ecef, enu:...)");
  }
  // Rounding: 1e-9 degree is 0.1 mm on the ground, the resolution of the best survey files.
  // Multiplying and dividing by an exact power of ten gives the double nearest the rounded
  // decimal, so the JSON shows it in its short form (8.493912116, not 8.4939121160000006).
  auto round_to = [](double v, double digits) {
    const double p = std::pow(10.0, digits);
    return std::round(v * p) / p;
  };
  // WGS 84 (RFC 7946): a fit on a CRS's datum gets there by a PROJ datum transformation.
  const Frame wgs84 =
      r.fit_frame.crs.empty() ? Frame::geodetic(Ellipsoid::kWgs84) : parse_frame("EPSG:4979");
  json features = json::array();
  for (const PointResidual& p : r.points) {
    const Eigen::Vector3d llh = convert(r.fit_frame, wgs84, p.control);
    json props = {{"id", p.id},
                  {"use", p.check ? "check" : "control"},
                  {"dE", round_to(p.residual_enu(0), 5)},
                  {"dN", round_to(p.residual_enu(1), 5)},
                  {"dU", round_to(p.residual_enu(2), 5)},
                  {"horizontal", round_to(p.horizontal(), 5)},
                  {"residual_3d", round_to(p.norm(), 5)},
                  {"weight", p.weight}};
    if (p.rejected) props["rejected"] = true;
    if (p.w_max) props["w_max"] = round_to(*p.w_max, 3);
    if (p.redundancy) props["redundancy"] = round_to(*p.redundancy, 3);
    if (p.loo_residual_enu) {
      props["loo_dE"] = round_to((*p.loo_residual_enu)(0), 5);
      props["loo_dN"] = round_to((*p.loo_residual_enu)(1), 5);
      props["loo_dU"] = round_to((*p.loo_residual_enu)(2), 5);
    }
    features.push_back(
        {{"type", "Feature"},
         {"geometry",
          {{"type", "Point"},
           {"coordinates", {round_to(llh(1), 9), round_to(llh(0), 9), round_to(llh(2), 4)}}}},
         {"properties", props}});
  }
  json j = {{"type", "FeatureCollection"}, {"features", features}};
  // Foreign members (RFC 7946 §6.1): what the residuals belong to.
  j["georient"] = {
      {"control", r.request.control_path},
      {"control_frame", to_string(r.request.control_frame)},
      {"fit_frame", to_string(r.fit_frame)},
      {"method", std::string(method_name(r.method)) + (r.refinement ? "+refined" : "")},
      {"transform",
       r.refinement ? "final: " + final_origin(r) : std::string("final: the closed form")},
      {"unit", unit_name(r)},
      {"rejected", r.rejected_ids()},
      {"status", status_name(r.estimate.status)},
      {"reason", r.estimate.message()},
      {"residual",
       "control - fitted model (the final transform), metres, local "
       "horizon of each point"}};
  return j.dump(1) + "\n";
}

}  // namespace georient
