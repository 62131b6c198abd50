// Text and JSON renderings of a SolveReport. The JSON schema is documented in
// docs/JSON_REPORT.md; keep the two in step.
#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "georient/helmert.hpp"
#include "georient/workflow.hpp"

namespace georient {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

const char* scale_mode_name(ScaleMode mode) {
  switch (mode) {
    case ScaleMode::kFixed:
      return "fixed";
    case ScaleMode::kUmeyama:
      return "umeyama";
    case ScaleMode::kHornSymmetric:
      return "horn_symmetric";
  }
  return "fixed";
}

bool orthogonal_kind(const SolveReport& r) { return r.request.kind != TransformKind::kAffine; }

// The PROJ step, when the fit is in ECEF and the rotation proper (PROJ has no reflections).
std::optional<std::string> proj_step(const SolveReport& r, HelmertConvention convention) {
  if (r.fit_frame.kind != FrameKind::kEcef || !orthogonal_kind(r) || !r.ok() ||
      r.estimate.similarity.rotation.determinant() < 0.0) {
    return std::nullopt;
  }
  return proj_helmert_string(helmert_from_transform(r.estimate.similarity, convention));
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

}  // namespace

std::string format_text_report(const SolveReport& r) {
  const SolveRequest& q = r.request;
  std::string out;
  out += fmt::format("georient solve\n  model    {} ({})\n  control  {} ({})\n", q.model_path,
                     to_string(q.model_frame), q.control_path, to_string(q.control_frame));
  out += fmt::format("  fit in   {}\n", to_string(r.fit_frame));
  out += fmt::format("  method   {} ({} transform{})\n", method_name(r.method),
                     transform_kind_name(q.kind),
                     q.kind == TransformKind::kSimilarity
                         ? std::string(", ") + scale_mode_name(q.scale_mode) + " scale"
                         : std::string());
  const Diagnostics& d = r.estimate.diagnostics;
  out +=
      fmt::format("  points   {} control, {} check; weights {}\n",
                  r.control_summary.count ? r.control_summary.count : d.num_points,
                  r.check_summary.count, q.weighting == Weighting::kSigma ? "1/sigma^2" : "unit");
  out += fmt::format("  status   {}: {}\n", status_name(r.estimate.status), r.estimate.reason);
  if (!r.only_in_model.empty()) {
    out += fmt::format("  not in control ({}, unused): {}\n", r.only_in_model.size(),
                       fmt::join(r.only_in_model, " "));
  }
  if (!r.only_in_control.empty()) {
    out += fmt::format("  not in model ({}, unused): {}\n", r.only_in_control.size(),
                       fmt::join(r.only_in_control, " "));
  }

  if (r.ok()) {
    if (orthogonal_kind(r)) {
      const SimilarityTransform& t = r.estimate.similarity;
      out += "\nTransform  fit = s * R * model + t\n";
      // ppm is the unit of a Helmert scale near 1; for a model's arbitrary scale it means nothing.
      out += std::abs(t.scale - 1.0) < 0.01
                 ? fmt::format("  scale        {:.12f}   (s - 1 = {:.3f} ppm)\n", t.scale,
                               (t.scale - 1.0) * 1e6)
                 : fmt::format("  scale        {:.12f}\n", t.scale);
      for (int i = 0; i < 3; ++i) {
        out +=
            fmt::format("  {:<12} {:>16.12f} {:>16.12f} {:>16.12f}\n", i == 0 ? "rotation R" : "",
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
      out += fmt::format("  translation  {:.4f} {:.4f} {:.4f}\n", t.translation(0),
                         t.translation(1), t.translation(2));
    } else {
      const AffineTransform& a = r.estimate.affine;
      out += "\nTransform  fit = A * model + t\n";
      for (int i = 0; i < 3; ++i) {
        out += fmt::format("  {:<12} {:>16.12f} {:>16.12f} {:>16.12f}\n", i == 0 ? "A" : "",
                           a.linear(i, 0), a.linear(i, 1), a.linear(i, 2));
      }
      out += fmt::format("  translation  {:.4f} {:.4f} {:.4f}\n", a.translation(0),
                         a.translation(1), a.translation(2));
    }
    for (HelmertConvention c :
         {HelmertConvention::kPositionVector, HelmertConvention::kCoordinateFrame}) {
      if (auto step = proj_step(r, c)) out += fmt::format("  PROJ         {}\n", *step);
    }

    out += fmt::format("\nResiduals  v = control - fitted model, m ({})\n", axis_names(r));
    out += fmt::format("  {:<12} {:<7} {:>9} {:>9} {:>9} {:>9} {:>9}\n", "id", "use", "v1", "v2",
                       "v3", "horiz", "3-D");
    for (const PointResidual& p : r.points) {
      out += fmt::format("  {:<12} {:<7} {:>9.4f} {:>9.4f} {:>9.4f} {:>9.4f} {:>9.4f}\n", p.id,
                         p.check ? "check" : "control", p.residual_enu(0), p.residual_enu(1),
                         p.residual_enu(2), p.horizontal(), p.norm());
    }
    out += fmt::format("\nRMS (m)       n  {:>8} {:>8} {:>8}   {:>8} {:>8} {:>8}\n", "v1", "v2",
                       "v3", "horiz", "vert", "3-D");
    summary_lines(out, "control", r.control_summary);
    summary_lines(out, "check", r.check_summary);
    out += fmt::format("  largest residual: {} {:.4f} m (control)\n", r.control_summary.largest_id,
                       r.control_summary.largest);
    if (r.check_summary.count > 0) {
      out += fmt::format("  largest residual: {} {:.4f} m (check)\n", r.check_summary.largest_id,
                         r.check_summary.largest);
    }
  }

  out += "\nDiagnostics\n";
  out += fmt::format("  model extent (RMS, principal axes)   {:.4g} {:.4g} {:.4g}\n",
                     d.source_extent(0), d.source_extent(1), d.source_extent(2));
  out += fmt::format("  control extent (RMS, principal axes) {:.4g} {:.4g} {:.4g}\n",
                     d.target_extent(0), d.target_extent(1), d.target_extent(2));
  out += fmt::format("  singular values of M / W             {:.4g} {:.4g} {:.4g}\n",
                     d.cross_singular_values(0), d.cross_singular_values(1),
                     d.cross_singular_values(2));
  out += fmt::format("  sign det M {}, uniqueness gap {:.3g}, model condition {:.3g}\n",
                     d.cross_det_sign, d.uniqueness_gap, d.source_condition);
  return out;
}

std::string format_json_report(const SolveReport& r) {
  using nlohmann::json;
  const SolveRequest& q = r.request;
  const Diagnostics& d = r.estimate.diagnostics;
  json j;
  j["georient_report"] = 1;
  j["model"] = {{"path", q.model_path}, {"frame", to_string(q.model_frame)}};
  j["control"] = {{"path", q.control_path}, {"frame", to_string(q.control_frame)}};
  j["fit_frame"] = to_string(r.fit_frame);
  j["kind"] = transform_kind_name(q.kind);
  j["method"] = method_name(r.method);
  j["scale_mode"] = q.kind == TransformKind::kSimilarity ? scale_mode_name(q.scale_mode) : "fixed";
  j["weighting"] = q.weighting == Weighting::kSigma ? "sigma" : "unit";
  j["status"] = status_name(r.estimate.status);
  j["usable"] = r.ok();
  j["reason"] = r.estimate.reason;
  j["only_in_model"] = r.only_in_model;
  j["only_in_control"] = r.only_in_control;
  j["check_ids"] = q.check_ids;
  j["diagnostics"] = {
      {"num_points", d.num_points},
      {"weight_sum", d.weight_sum},
      {"source_extent", to_json(d.source_extent)},
      {"target_extent", to_json(d.target_extent)},
      {"cross_singular_values", to_json(d.cross_singular_values)},
      {"cross_det_sign", d.cross_det_sign},
      {"uniqueness_gap", d.uniqueness_gap},
      {"source_condition",
       std::isfinite(d.source_condition) ? json(d.source_condition) : json(nullptr)}};
  if (r.ok()) {
    json t;
    t["convention"] = orthogonal_kind(r) ? "fit = s*R*model + t" : "fit = A*model + t";
    if (orthogonal_kind(r)) {
      const SimilarityTransform& s = r.estimate.similarity;
      t["scale"] = s.scale;
      t["scale_ppm"] = (s.scale - 1.0) * 1e6;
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
      t["linear"] = to_json(r.estimate.affine.linear);
      t["translation"] = to_json(r.estimate.affine.translation);
    }
    for (HelmertConvention c :
         {HelmertConvention::kPositionVector, HelmertConvention::kCoordinateFrame}) {
      if (auto step = proj_step(r, c)) t["proj_helmert"][helmert_convention_name(c)] = *step;
    }
    j["transform"] = t;
    json pts = json::array();
    for (const PointResidual& p : r.points) {
      pts.push_back({{"id", p.id},
                     {"use", p.check ? "check" : "control"},
                     {"weight", p.weight},
                     {"model_line", p.model_line},
                     {"control_line", p.control_line},
                     {"model", to_json(p.model)},
                     {"control_fit_frame", to_json(p.control)},
                     {"fitted_fit_frame", to_json(p.fitted)},
                     {"residual_fit_frame", to_json(p.residual_fit)},
                     {"residual_enu", to_json(p.residual_enu)},
                     {"horizontal", p.horizontal()},
                     {"norm_3d", p.norm()}});
    }
    j["points"] = pts;
    j["summary"] = {{"control", to_json(r.control_summary)}, {"check", to_json(r.check_summary)}};
  }
  return j.dump(2) + "\n";
}

}  // namespace georient
