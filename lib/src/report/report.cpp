// Text and JSON renderings of a SolveReport. The JSON schema is documented in
// docs/JSON_REPORT.md; keep the two in step.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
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

// A standard deviation, or "held" for a parameter held fixed (NaN in the statistics).
std::string held_or(double sd) {
  return std::isfinite(sd) ? fmt::format("{:.2f}", sd) : std::string("held");
}

// A paragraph broken at blanks into lines of at most ~96 characters, each starting with indent.
std::string wrap_text(const std::string& text, const std::string& indent) {
  std::string out, line;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find(' ', start);
    if (end == std::string::npos) end = text.size();
    const std::string word = text.substr(start, end - start);
    if (!line.empty() && indent.size() + line.size() + 1 + word.size() > 96) {
      out += indent + line + '\n';
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
    start = end + 1;
  }
  if (!line.empty()) out += indent + line + '\n';
  return out;
}

std::string axis_names(const SolveReport& r) {
  const FrameKind k = r.fit_frame.kind;
  if (k == FrameKind::kLocal) return "dx dy dz";
  if (k == FrameKind::kUtmUps) return "dE dN dH (grid)";
  return "dE dN dU";
}

void summary_lines(std::string& out, const char* label, const ResidualSummary& s) {
  if (s.count == 0) return;
  out += fmt::format("  {:<8} {:>3}  {:>8.4f} {:>8.4f} {:>8.4f}   {:>8.4f} {:>8.4f} {:>8.4f}\n",
                     label, s.count, s.rms_enu(0), s.rms_enu(1), s.rms_enu(2), s.rms_horizontal,
                     s.rms_vertical, s.rms_3d);
}

// The check points' accuracy figures of the standards (accuracy.hpp).
void check_accuracy_text(std::string& out, const SolveReport& r) {
  const CheckPointAccuracy a = check_point_accuracy(r);
  if (a.count == 0) return;
  const char* u = unit_name(r);
  const std::string axes = axis_names(r);
  out += fmt::format("\nCheck-point accuracy ({} points; error = fitted model - control, {}; {})\n",
                     a.count, u, axes);
  out += fmt::format("  {:<6} {:>10} {:>10} {:>10}\n", "", "mean", "SD", "RMSE");
  std::istringstream words(axes);
  for (int k = 0; k < 3; ++k) {
    const AxisAccuracy& x = a.axis[k];
    std::string label;
    words >> label;  // dE dN dU, dx dy dz
    out += fmt::format("  {:<6} {:>10.4f} {:>10} {:>10.4f}\n", label, x.mean,
                       x.sd ? fmt::format("{:.4f}", *x.sd) : std::string("-"), x.rmse);
  }
  out += fmt::format("  RMSE_H (horizontal, radial) {:.4f}, RMSE_V {:.4f}, RMSE_3D {:.4f} {}\n",
                     a.rmse_h, a.rmse_v, a.rmse_3d, u);
  out += fmt::format("  CE90 {} (1.5175 RMSE_H), LE90 {:.4f} {} (1.6449 RMSE_V)\n",
                     a.ce90 ? fmt::format("{:.4f} {}", *a.ce90, u) : std::string("not stated"),
                     a.le90, u);
  out += fmt::format(
      "  NSSDA 95 %: horizontal {}, vertical {:.4f} {} (1.9600 RMSE_z)\n",
      a.nssda_horizontal
          ? fmt::format("{:.4f} {} (1.7308 RMSE_r; {:.4f} by 1.22385 (RMSE_x + RMSE_y); RMSE "
                        "ratio {:.2f})",
                        *a.nssda_horizontal, u, *a.nssda_horizontal_sum, a.rmse_ratio)
          : std::string("not stated"),
      a.nssda_vertical, u);
  if (a.folded_rmse_h) {
    out += fmt::format(
        "  with the check survey (ASPRS 2023, sqrt(RMSE_1^2 + RMSE_2^2)): RMSE_H {:.4f} (RMSE_H2 "
        "{:.4f}), RMSE_V {:.4f} (RMSE_V2 {:.4f}) {}\n",
        *a.folded_rmse_h, *a.survey_rmse_h, *a.folded_rmse_v, *a.survey_rmse_v, u);
  }
  if (!a.asprs_horizontal_statement.empty()) {
    out += "  ASPRS Positional Accuracy Standards, Edition 2 (2023):\n";
    out += wrap_text(a.asprs_horizontal_statement, "    ");
    out += wrap_text(a.asprs_vertical_statement, "    ");
  }
  for (const std::string& n : a.notes) out += wrap_text("NOTE  " + n, "  ");
}

// A number in a fixed-width cell, "-" for NaN (a component with no test).
std::string cell(double v, int width, int decimals) {
  return std::isnan(v) ? fmt::format(" {:>{}}", "-", width)
                       : fmt::format(" {:>{}.{}f}", v, width, decimals);
}

// The largest of the (non-NaN) entries, NaN when all are NaN.
double largest(const Eigen::Vector3d& v) {
  double m = std::numeric_limits<double>::quiet_NaN();
  for (int j = 0; j < 3; ++j) {
    if (!std::isnan(v[j]) && !(v[j] <= m)) m = v[j];
  }
  return m;
}

// Issue 19 item 3: per point and component the redundancy numbers, w, MDB and its effect, the
// precision of the adjusted point with its 95 % ellipse and vertical interval, and the estimated
// gross error of every rejected point (flagged by the final w-test or removed by snooping).
void reliability_text(std::string& out, const SolveReport& r) {
  if (!r.refinement || !r.refinement->statistics || !r.refinement->statistics->ok()) return;
  const AdjustmentStatistics& st = *r.refinement->statistics;
  const char* u = unit_name(r);
  const std::string axes = axis_names(r);
  if (r.apriori_sigmas) {
    out += fmt::format(
        "\nReliability (final adjustment; components 1 2 3 = {}; MDB in {}): alpha0 {}, power "
        "{:g} %, delta0 = z(1-alpha0/2) + z(power) = {:.2f}\n",
        axes, u, st.blunder_alpha, 100.0 * st.power, st.delta0);
    out += fmt::format(
        "  {:<12} {:>5} {:>5} {:>5} {:>6} {:>6} {:>6} {:>7} {:>8} {:>8} {:>8} {:>6} "
        "{:>8} {:>7} {:>7}\n",
        "id", "r1", "r2", "r3", "w1", "w2", "w3", "T p", "MDB1", "MDB2", "MDB3", "dbar", "dT0",
        "drot\"", "dsc ppm");
    for (const PointResidual& p : r.points) {
      const PointStatistics* ps_ptr = point_statistics(r, p);
      if (!ps_ptr) continue;
      const PointStatistics& s = *ps_ptr;
      out += fmt::format("  {:<12}", p.id);
      for (int j = 0; j < 3; ++j) out += cell(s.redundancy_components[j], 5, 2);
      for (int j = 0; j < 3; ++j) out += cell(s.w[j], 6, 2);
      out += fmt::format(" {:>7.1e}", s.point_test_p);
      for (int j = 0; j < 3; ++j) out += cell(s.mdb[j], 8, 4);
      out += cell(largest(s.delta_bar), 6, 2);
      out += cell(largest(s.mdb_translation_m), 8, 4);
      out += cell(largest(s.mdb_rotation_arcsec), 7, 2);
      out += cell(largest(s.mdb_scale_ppm), 7, 2);
      out += "\n";
    }
    out += wrap_text(
        "r: redundancy number of each component (0: not checked by the others, 1: fully "
        "checked); w: Baarda's test, |w| > " +
            fmt::format("{:.2f}", st.blunder_critical) +
            " rejects; T p: p-value of the 3-D point test; MDB: smallest blunder in that "
            "component the w-test finds with the stated power; dbar: Baarda's delta-bar, the "
            "largest effect of such a blunder on any function of the transform in its own "
            "sigmas; dT0, drot, dsc: the largest effect of such a blunder on the translation "
            "(at the model centroid), the rotation and the scale.",
        "  ");
  }
  out += fmt::format(
      "\nPrecision of the adjusted points (a posteriori, from the transform's covariance; {}; "
      "{})\n",
      axes, u);
  out += fmt::format("  {:<12} {:>8} {:>8} {:>8} {:>8} {:>8} {:>6} {:>8}\n", "id", "sd1", "sd2",
                     "sd3", "95% a", "95% b", "az deg", "95% v");
  for (const PointResidual& p : r.points) {
    const PointStatistics* ps_ptr = point_statistics(r, p);
    if (!ps_ptr) continue;
    const PointStatistics& s = *ps_ptr;
    // A circle (a = b to 0.1 %) has no direction: its azimuth would be rounding noise.
    const bool circle = s.ellipse_a - s.ellipse_b <= 1e-3 * s.ellipse_a;
    out += fmt::format(
        "  {:<12} {:>8.4f} {:>8.4f} {:>8.4f} {:>8.4f} {:>8.4f}{} {:>8.4f}\n", p.id,
        s.adjusted_sd[0], s.adjusted_sd[1], s.adjusted_sd[2], s.ellipse_a, s.ellipse_b,
        circle ? fmt::format(" {:>6}", "-") : cell(s.ellipse_azimuth_deg, 6, 1), s.vertical_95);
  }
  out += wrap_text(
      fmt::format("95 % a, b: semi-axes of the horizontal 95 % error ellipse ({:.4f} sigma), az: "
                  "azimuth of its major axis from axis 2 (north) towards axis 1 (east), - for a "
                  "circle; 95 % v: "
                  "half-width of the vertical 95 % interval ({:.2f} sigma).",
                  st.ellipse_factor, st.vertical_factor),
      "  ");
  if (!r.apriori_sigmas) return;
  std::string gross;
  for (const PointResidual& p : r.points) {
    const std::optional<report_internal::GrossError> g = report_internal::gross_error_of(r, p);
    if (!g) continue;
    const Eigen::Vector3d* e = g->estimate;
    const Eigen::Vector3d* sd = g->sd;
    gross += fmt::format("  {:<12} {:<8}", p.id, p.removal_order > 0 ? "removed" : "flagged");
    for (int j = 0; j < 3; ++j) {
      gross += std::isnan((*e)[j]) ? fmt::format(" {:>20}", "-")
                                   : fmt::format(" {:>9.4f} +- {:>7.4f}", (*e)[j], (*sd)[j]);
    }
    gross += "\n";
  }
  if (!gross.empty()) {
    out += fmt::format(
        "\nEstimated gross errors of the rejected points (3-D estimate, in the adjustment that "
        "rejected them; {}; {})\n",
        axes, u);
    out += gross;
  }
}

const char* use_name(const PointResidual& p) {
  if (p.check) return "check";
  if (p.rejected) return "rejected";
  // A partial control point says which coordinates it has (its other residuals are "—").
  return p.known == KnownComponents::kHorizontal ? "ctrl-2D"
         : p.known == KnownComponents::kHeight   ? "ctrl-1D"
                                                 : "control";
}

// A residual column of width 9: "—" for a component that is not observed (NaN).
std::string residual_cell(double v) {
  return std::isnan(v) ? fmt::format(" {:>9}", "\u2014") : fmt::format(" {:>9.4f}", v);
}

void certificate_text(std::string& out, const char* title, const OptimalityCertificate& c) {
  out += fmt::format(
      "  {}\n    cost {:.6g} -> {:.6g} (relative decrease {:.3g}), gradient max-norm {:.3g} -> "
      "{:.3g}\n    relative gradient {:.3g} -> {:.3g}; {} iterations, {}\n",
      title, c.initial_cost, c.final_cost, c.relative_cost_decrease, c.initial_gradient_max_norm,
      c.final_gradient_max_norm, c.initial_relative_gradient, c.final_relative_gradient,
      c.iterations, c.termination);
}

// What happened before the final adjustment (snooping's removals, RANSAC's outliers), then the
// final adjustment itself: every line of this block describes that final fit.
void adjustment_text(std::string& out, const SolveReport& r) {
  const char* u = unit_name(r);
  if (r.certificate) {
    out += "\nOptimality of the closed form (Ceres from it, same points and weights)\n";
    certificate_text(out, "certificate", *r.certificate);
  }
  if (!r.certificate_skipped.empty()) {
    out += fmt::format("\nOptimality of the closed form: {}\n", r.certificate_skipped);
  }
  if (!r.refinement) return;
  const RefineResult& f = *r.refinement;
  const AdjustmentRequest& a = r.request.adjustment;
  if (r.snooping) {
    out += fmt::format("\nData snooping (before the final adjustment): {} point(s) removed\n",
                       r.snooping->removals.size());
    for (const PointResidual& p : r.points) {
      if (p.removal_order == 0) continue;
      out += fmt::format("  removal {}: {} (test statistic {:.2f} > {:.2f})\n", p.removal_order,
                         p.id, p.removal_statistic, p.removal_critical);
    }
  }
  if (r.ransac) {
    out += fmt::format(
        "\nRANSAC (before the final adjustment): {} inliers, {} outside the threshold {:g} {}; "
        "{} samples (bound {}), seed {}\n",
        r.ransac->num_inliers, r.rejected_ids().size(), a.ransac_threshold_m.value_or(0.0), u,
        r.ransac->iterations, r.ransac->required_iterations, r.ransac->seed);
    for (const PointResidual& p : r.points) {
      if (p.rejected) out += fmt::format("  rejected: {} (outside the RANSAC threshold)\n", p.id);
    }
  }
  out += fmt::format(
      "\nFinal adjustment ({} model, {} loss{}, {} points, {})\n",
      transform_type_name(f.transform.type), loss_type_name(a.loss.type),
      a.loss.type == LossType::kSquared ? std::string()
                                        : fmt::format(" {:.3g} {}", a.loss.scale_m, u),
      r.fitted_count(),
      r.apriori_sigmas ? "with a-priori sigmas" : "without a-priori sigmas (closed-form weights)");
  certificate_text(out, "refinement from the closed form", f.certificate);
  if (f.statistics && f.statistics->ok()) {
    const AdjustmentStatistics& st = *f.statistics;
    if (a.loss.type != LossType::kSquared) {
      out +=
          "  (the statistics below weight every point fully, as least squares would, at the "
          "robust optimum)\n";
    }
    out += fmt::format(
        "  n {} points, u {} parameters, redundancy {}; sigma0 {:.4f} (sigma0^2 {:.4f})\n",
        st.num_points, st.num_parameters, st.redundancy, st.sigma0, st.variance_factor);
    if (f.transform.type != TransformType::kAffine) {
      out += fmt::format(
          "  precision (a posteriori): translation at the model centroid {:.4f} {:.4f} {:.4f} {};\n"
          "    rotation about x y z {} {} {} arc-seconds",
          st.translation_sd_m(0), st.translation_sd_m(1), st.translation_sd_m(2), u,
          held_or(st.rotation_sd_arcsec(0)), held_or(st.rotation_sd_arcsec(1)),
          held_or(st.rotation_sd_arcsec(2)));
      out += f.transform.type == TransformType::kSimilarity
                 ? fmt::format("; scale {} ppm\n", held_or(st.scale_sd_ppm))
                 : std::string("\n");
    }
    if (r.apriori_sigmas) {
      out += fmt::format(
          "  global test: vTPv = {:.3f} in [{:.3f}, {:.3f}] (chi-square, {} dof, alpha {}): {}\n",
          st.weighted_square_sum, st.chi2_lower, st.chi2_upper, st.redundancy, st.global_alpha,
          st.global_test_passed ? "passed" : "FAILED");
      if (const std::string advice = global_test_advice(st); !advice.empty()) {
        out += wrap_text(advice, "    ");
      }
      std::vector<std::string> flagged;
      for (const PointResidual& p : r.points) {
        if (p.w_rejected) flagged.push_back(p.id);
      }
      const std::vector<std::string> removed = r.rejected_ids();
      out += fmt::format(
          "  w-test on the {} points of the final fit: alpha0 {}, critical {:.2f}: {}{}\n",
          st.num_points, st.blunder_alpha, st.blunder_critical,
          flagged.empty() ? std::string("no point rejected")
                          : fmt::format("rejects {} (still in the fit; --snoop removes them)",
                                        fmt::join(flagged, " ")),
          removed.empty() ? std::string()
                          : fmt::format(" (after removing {})", fmt::join(removed, " ")));
    } else {
      out +=
          "  (no a-priori sigmas: the global test and the w-test are not meaningful; give sigma "
          "columns or --sigma)\n";
    }
  }
}

}  // namespace

namespace {

// The parameters of one transform (the final one, or the closed form as its initial estimate).
void transform_text(std::string& out, const SolveReport& r, const SimilarityTransform& t,
                    const AffineTransform& a, bool proj) {
  if (orthogonal_kind(r)) {
    // ppm is the unit of a Helmert scale near 1; for a model's arbitrary scale it means nothing.
    out += std::abs(t.scale - 1.0) < 0.01
               ? fmt::format("  scale        {:.12f}   (s - 1 = {:.3f} ppm)\n", t.scale,
                             (t.scale - 1.0) * 1e6)
               : fmt::format("  scale        {:.12f}\n", t.scale);
    for (int i = 0; i < 3; ++i) {
      out += fmt::format("  {:<12} {:>16.12f} {:>16.12f} {:>16.12f}\n", i == 0 ? "rotation R" : "",
                         t.rotation(i, 0), t.rotation(i, 1), t.rotation(i, 2));
    }
    if (t.rotation.determinant() > 0.0) {
      const Eigen::Quaterniond qu = quaternion_from_rotation(t.rotation);
      const OmegaPhiKappa opk = omega_phi_kappa_from_rotation(t.rotation);
      out += fmt::format("  quaternion   w {:.12f}  x {:.12f}  y {:.12f}  z {:.12f}\n", qu.w(),
                         qu.x(), qu.y(), qu.z());
      out += fmt::format(
          "  omega phi kappa  {:.8f} {:.8f} {:.8f} deg   (R = Rx(omega) Ry(phi) Rz(kappa))\n",
          opk.omega * kRadToDeg, opk.phi * kRadToDeg, opk.kappa * kRadToDeg);
    } else {
      out += "  det R = -1: a reflection, no quaternion or omega-phi-kappa\n";
    }
    out += fmt::format("  translation  {:.4f} {:.4f} {:.4f} {}\n", t.translation(0),
                       t.translation(1), t.translation(2), unit_name(r));
  } else {
    for (int i = 0; i < 3; ++i) {
      out += fmt::format("  {:<12} {:>16.12f} {:>16.12f} {:>16.12f}\n", i == 0 ? "A" : "",
                         a.linear(i, 0), a.linear(i, 1), a.linear(i, 2));
    }
    out += fmt::format("  translation  {:.4f} {:.4f} {:.4f} {}\n", a.translation(0),
                       a.translation(1), a.translation(2), unit_name(r));
  }
  if (!proj) return;
  for (HelmertConvention c :
       {HelmertConvention::kPositionVector, HelmertConvention::kCoordinateFrame}) {
    if (auto step = proj_step(r, t, c)) out += fmt::format("  PROJ         {}\n", *step);
  }
}

// What the final transform is, in words: "the closed form" or "a least-squares adjustment ...".
std::string final_origin(const SolveReport& r) {
  if (!r.refinement) return fmt::format("closed form {}", method_name(r.method));
  std::string how =
      r.snooping ? "data snooping, then a least-squares adjustment"
      : r.ransac ? "RANSAC, then a least-squares adjustment"
      : r.request.adjustment.loss.type != LossType::kSquared
          ? fmt::format("robust ({}) adjustment", loss_type_name(r.request.adjustment.loss.type))
          : "least-squares adjustment";
  return fmt::format("{} on {} points", how, r.fitted_count());
}

// Partial control points (horizontal / height) are not in the closed form: it takes the points
// known in 3-D only.
std::string initial_point_set(const SolveReport& r) {
  const std::vector<std::string> later = r.rejected_ids();
  const int partial = r.partial_control_count();
  return fmt::format(
      "{} {} control points{}{}", partial > 0 ? "the" : "all", r.estimate.diagnostics.num_points,
      partial > 0 ? fmt::format(" known in 3-D ({} partial points not)", partial) : std::string(),
      later.empty() ? std::string()
                    : fmt::format(", {} included (rejected later)", fmt::join(later, " ")));
}

std::string axes_words(const FrameDescription& d) {
  std::string s;
  for (const AxisDescription& a : d.axes) {
    s += (s.empty() ? "" : ", ") + a.name + " (" + a.abbreviation + ", " + a.unit + ")";
  }
  return s;
}

std::string accuracy_text(const CoordinateOperation& op) {
  if (op.accuracy_m) {
    return *op.accuracy_m == 0.0 && !op.datum_change ? std::string("exact (conversions only)")
                                                     : fmt::format("{:g} m", *op.accuracy_m);
  }
  return op.datum_change ? "unknown (PROJ states none)" : "exact (conversions only)";
}

// The frames' axes and height systems, the PROJ operations and the model -> CRS pipeline.
std::string text_frames(const SolveReport& r) {
  const SolveRequest& q = r.request;
  std::string out;
  const FrameDescription m = describe_frame(q.model_frame), c = describe_frame(q.control_frame);
  if (q.model_frame.kind == FrameKind::kCrs) out += "  axes     model: " + axes_words(m) + "\n";
  if (q.control_frame.kind == FrameKind::kCrs) {
    out += "  axes     control: " + axes_words(c) + "\n";
  }
  out += "  heights  control: " + c.height_system + "\n";
  if (q.model_frame.kind == FrameKind::kCrs) out += "  heights  model: " + m.height_system + "\n";
  for (const CoordinateOperation& op : r.operations) {
    out += fmt::format("  PROJ op  {} -> {}: {}; accuracy {}\n           {}\n", op.source,
                       op.target, op.name, accuracy_text(op), op.pipeline);
  }
  if (!r.proj_pipeline.empty()) {
    out += "  pipeline model -> " + frame_label(q.control_frame) + " (cct):\n           " +
           r.proj_pipeline + "\n";
  }
  return out;
}

std::string text_head(const SolveReport& r) {
  const SolveRequest& q = r.request;
  std::string out;
  out += fmt::format("georient solve\n  model    {} ({})\n  control  {} ({})\n", q.model_path,
                     frame_label(q.model_frame), q.control_path, frame_label(q.control_frame));
  out += fmt::format("  fit in   {}\n", frame_label(r.fit_frame));
  out += text_frames(r);
  out += r.unit == LengthUnit::kUnknown
             ? std::string(
                   "  units    unknown (a local control frame: say --units m, ft or "
                   "usft); lengths below are in control-file units\n")
             : fmt::format("  units    {}\n", unit_name(r));
  out += fmt::format("  method   {} ({} transform{}){}\n", method_name(r.method),
                     transform_type_name(q.transform_type),
                     q.transform_type == TransformType::kSimilarity
                         ? std::string(", ") + scale_mode_name(q.scale_mode) + " scale"
                         : std::string(),
                     r.refinement ? "; final transform: " + final_origin(r) : std::string());
  if (const std::string c = constraints_description(q); !c.empty()) {
    out += "  model    " + c + "\n";
  }
  const Diagnostics& d = r.estimate.diagnostics;
  const std::vector<std::string> rejected = r.rejected_ids();
  if (r.points.empty()) {
    out += fmt::format("  points   {} control, {} check\n", d.num_points, q.check_ids.size());
  } else if (rejected.empty()) {
    out +=
        fmt::format("  points   {} control, {} check\n", r.fitted_count(), r.check_summary.count);
  } else {
    out += fmt::format("  points   {} control ({} in the final fit; rejected: {}), {} check\n",
                       r.fitted_count() + static_cast<int>(rejected.size()), r.fitted_count(),
                       fmt::join(rejected, " "), r.check_summary.count);
  }
  out += fmt::format("  weights  {}{}\n", weights_description(r),
                     r.refinement && r.apriori_sigmas
                         ? std::string("; the closed form: ") +
                               (q.weighting == Weighting::kSigma ? "1/sigma^2" : "unit")
                         : std::string());
  out += fmt::format("  status   {}: {}\n", status_name(r.estimate.status), r.estimate.message());
  if (!r.adjustment_error().empty()) out += fmt::format("  ERROR    {}\n", r.adjustment_error());
  for (const std::string& w : r.warnings) out += fmt::format("  WARNING  {}\n", w);
  if (!r.only_in_model.empty()) {
    out += fmt::format("  not in control ({}, unused): {}\n", r.only_in_model.size(),
                       fmt::join(r.only_in_model, " "));
  }
  if (!r.ignored.empty()) {
    out += fmt::format("  ignored  ({}, type column 'ignore', unused): {}\n", r.ignored.size(),
                       fmt::join(r.ignored, " "));
  }
  if (!r.only_in_control.empty()) {
    out += fmt::format("  not in model ({}, unused): {}\n", r.only_in_control.size(),
                       fmt::join(r.only_in_control, " "));
  }
  return out;
}

}  // namespace

void write_text_report(std::ostream& os, const SolveReport& r) {
  const char* u = unit_name(r);
  os << text_head(r);
  if (r.ok()) {
    std::string out;
    out += fmt::format(
        "\nTransform  {}   (final: {}; used for the residuals and the transform "
        "file)\n",
        orthogonal_kind(r) ? "fit = s * R * model + t" : "fit = A * model + t", final_origin(r));
    transform_text(out, r, r.final_similarity(), r.fit_from_source(), true);
    if (r.refinement) {
      out += fmt::format("\nInitial estimate  {} on {}, {} weights\n", initial_estimate_name(r),
                         initial_point_set(r),
                         r.request.weighting == Weighting::kSigma ? "1/sigma^2" : "unit");
      transform_text(out, r, r.estimate.similarity, r.estimate.affine, false);
    }
    adjustment_text(out, r);
    out += fmt::format("\nResiduals  v = control - fitted model (final transform), {} ({})\n", u,
                       axis_names(r));
    const bool tests = std::any_of(r.points.begin(), r.points.end(),
                                   [](const PointResidual& p) { return p.w_max.has_value(); });
    const bool loo = !r.leave_one_out.empty();
    out += fmt::format("  {:<12} {:<8} {:>9} {:>9} {:>9} {:>9} {:>9}", "id", "use", "v1", "v2",
                       "v3", "horiz", "3-D");
    if (tests) out += fmt::format(" {:>7} {:>6}", "|w|max", "r_i");
    if (loo) out += fmt::format(" {:>9}", "LOO 3-D");
    out += "\n";
    os << out;
    out.clear();
    for (const PointResidual& p : r.points) {
      out += fmt::format("  {:<12} {:<8}", p.id, use_name(p)) + residual_cell(p.residual_enu(0)) +
             residual_cell(p.residual_enu(1)) + residual_cell(p.residual_enu(2)) +
             residual_cell(p.horizontal()) + residual_cell(p.norm());
      if (tests) {
        out += p.w_max ? fmt::format(" {:>7.2f} {:>6.2f}", *p.w_max, p.redundancy.value_or(0.0))
                       : fmt::format(" {:>7} {:>6}", "-", "-");
      }
      if (loo) {
        out += p.loo_residual_enu ? fmt::format(" {:>9.4f}", p.loo_residual_enu->norm())
                                  : fmt::format(" {:>9}", "-");
      }
      out += "\n";
      if (out.size() > 65536) {  // stream: a million points need no million-line string
        os << out;
        out.clear();
      }
    }
    out += fmt::format("\nRMS ({})       n  {:>8} {:>8} {:>8}   {:>8} {:>8} {:>8}\n", u, "v1", "v2",
                       "v3", "horiz", "vert", "3-D");
    summary_lines(out, "control", r.control_summary);
    summary_lines(out, "check", r.check_summary);
    out += fmt::format("  largest residual: {} {:.4f} {} (control)\n", r.control_summary.largest_id,
                       r.control_summary.largest, u);
    if (r.check_summary.count > 0) {
      out += fmt::format("  largest residual: {} {:.4f} {} (check)\n", r.check_summary.largest_id,
                         r.check_summary.largest, u);
    }
    check_accuracy_text(out, r);
    reliability_text(out, r);
    os << out;
  }

  const Diagnostics& d = r.diagnostics();
  std::string out;
  out += r.final_diagnostics
             ? fmt::format("\nDiagnostics (the {} points of the final fit)\n", d.num_points)
             : fmt::format("\nDiagnostics ({} points)\n", d.num_points);
  out += fmt::format("  model extent (RMS, principal axes)   {:.4g} {:.4g} {:.4g}\n",
                     d.source_extent(0), d.source_extent(1), d.source_extent(2));
  out += fmt::format("  control extent (RMS, principal axes) {:.4g} {:.4g} {:.4g} {}\n",
                     d.target_extent(0), d.target_extent(1), d.target_extent(2), u);
  out += fmt::format("  singular values of M / W             {:.4g} {:.4g} {:.4g}\n",
                     d.cross_singular_values(0), d.cross_singular_values(1),
                     d.cross_singular_values(2));
  out += fmt::format("  sign det M {}, uniqueness gap {:.3g}, model condition {:.3g}\n",
                     d.cross_det_sign, d.uniqueness_gap, d.source_condition);
  os << out;
}

std::string format_text_report(const SolveReport& r) {
  std::ostringstream os;
  write_text_report(os, r);
  return os.str();
}

}  // namespace georient
