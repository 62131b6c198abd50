#include "georient/workflow.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "georient/error.hpp"
#include "georient/version.hpp"

namespace georient {
namespace {

// Control on the Earth but not already in a tangent frame: geodetic, UTM/UPS or ECEF.
bool needs_tangent_frame(const Frame& f) {
  return f.kind != FrameKind::kLocal && f.kind != FrameKind::kEnu;
}

Frame choose_fit_frame(const SolveRequest& req, const Eigen::Matrix3Xd& control_ecef) {
  const Frame& c = req.control_frame;
  FitFrameChoice choice = req.fit_frame;
  if (choice == FitFrameChoice::kAuto) {
    choice = needs_tangent_frame(c) ? FitFrameChoice::kEnu : FitFrameChoice::kControl;
  }
  switch (choice) {
    case FitFrameChoice::kControl:
      return c;
    case FitFrameChoice::kEcef:
    case FitFrameChoice::kEnu: {
      if (c.kind == FrameKind::kLocal) {
        throw Error(req.control_path + ": --fit-frame " + fit_frame_choice_name(choice) +
                    " needs Earth-tied control, but the control frame is 'local'");
      }
      if (choice == FitFrameChoice::kEcef) return Frame::ecef(c.ellipsoid);
      const Eigen::Vector3d origin = geodetic_centroid(control_ecef, c.ellipsoid);
      return Frame::enu(origin(0), origin(1), origin(2), c.ellipsoid);
    }
    case FitFrameChoice::kAuto:
      break;
  }
  return c;
}

// Model coordinates as the solver sees them: as read, except geodetic ones, which are angles.
Eigen::Vector3d model_cartesian(const Frame& frame, const Eigen::Vector3d& x) {
  return frame.kind == FrameKind::kGeodetic ? to_ecef(frame, x) : x;
}

Method default_method(TransformKind kind) {
  return kind == TransformKind::kAffine ? Method::kAffine : Method::kArunSvd;
}

}  // namespace

const char* fit_frame_choice_name(FitFrameChoice choice) {
  switch (choice) {
    case FitFrameChoice::kAuto:
      return "auto";
    case FitFrameChoice::kEnu:
      return "enu";
    case FitFrameChoice::kEcef:
      return "ecef";
    case FitFrameChoice::kControl:
      return "control";
  }
  return "auto";
}

std::optional<FitFrameChoice> fit_frame_choice_from_name(std::string_view name) {
  for (FitFrameChoice c : {FitFrameChoice::kAuto, FitFrameChoice::kEnu, FitFrameChoice::kEcef,
                           FitFrameChoice::kControl}) {
    if (name == fit_frame_choice_name(c)) return c;
  }
  return std::nullopt;
}

ResidualSummary summarize(const std::vector<PointResidual>& residuals, bool check_points) {
  ResidualSummary s;
  Eigen::Vector3d sum_sq = Eigen::Vector3d::Zero();
  for (const PointResidual& r : residuals) {
    if (r.check != check_points) continue;
    ++s.count;
    sum_sq += r.residual_enu.cwiseAbs2();
    if (r.norm() > s.largest || s.largest_id.empty()) {
      s.largest = r.norm();
      s.largest_id = r.id;
    }
  }
  if (s.count == 0) return s;
  const Eigen::Vector3d mean_sq = sum_sq / s.count;
  s.rms_enu = mean_sq.cwiseSqrt();
  s.rms_horizontal = std::sqrt(mean_sq(0) + mean_sq(1));
  s.rms_vertical = s.rms_enu(2);
  s.rms_3d = std::sqrt(mean_sq.sum());
  return s;
}

SolveReport run_solve(const SolveRequest& req) {
  if (req.kind == TransformKind::kAffine && req.method && *req.method != Method::kAffine) {
    throw Error(std::string("--kind affine needs --method affine, not ") +
                method_name(*req.method));
  }
  if (req.kind != TransformKind::kAffine && req.method && *req.method == Method::kAffine) {
    throw Error(std::string("--method affine gives an affine transform: use --kind affine"));
  }
  const CoordinateFile model = read_coordinate_file(req.model_path, req.model_frame);
  const CoordinateFile control = read_coordinate_file(req.control_path, req.control_frame);
  const Matched matched = match_by_id(model, control);
  const Eigen::Index n = static_cast<Eigen::Index>(matched.ids.size());

  SolveReport report;
  report.request = req;
  report.method = req.method.value_or(default_method(req.kind));
  report.only_in_model = matched.only_in_source;
  report.only_in_control = matched.only_in_target;

  // Check points: each must be a common id.
  std::set<std::string> checks;
  for (const std::string& id : req.check_ids) {
    if (std::find(matched.ids.begin(), matched.ids.end(), id) == matched.ids.end()) {
      const bool in_model = model.find(id) != nullptr, in_control = control.find(id) != nullptr;
      throw Error("check point '" + id + "' is not in both files (" + req.model_path + ": " +
                  (in_model ? "present" : "missing") + ", " + req.control_path + ": " +
                  (in_control ? "present" : "missing") + ")");
    }
    checks.insert(id);
  }

  // Control in ECEF where the frame is Earth-tied (for the ENU origin and per-point horizons).
  const bool tied = is_geographic(req.control_frame);
  Eigen::Matrix3Xd control_ecef(3, n);
  if (tied) {
    for (Eigen::Index i = 0; i < n; ++i) {
      control_ecef.col(i) = to_ecef(req.control_frame, matched.target.col(i));
    }
  }
  Eigen::Matrix3Xd fit_ecef(3, 0);
  if (tied) {  // the ENU origin: centroid of the control points that take part in the fit
    std::vector<Eigen::Index> cols;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!checks.count(matched.ids[i])) cols.push_back(i);
    }
    fit_ecef.resize(3, static_cast<Eigen::Index>(cols.size()));
    for (std::size_t k = 0; k < cols.size(); ++k) fit_ecef.col(k) = control_ecef.col(cols[k]);
    if (fit_ecef.cols() == 0) fit_ecef = control_ecef;
  }
  // With no common point there is nothing to centre a tangent frame on; solve() then reports it.
  report.fit_frame =
      tied && fit_ecef.cols() == 0 ? req.control_frame : choose_fit_frame(req, fit_ecef);
  const Frame& fit = report.fit_frame;
  std::optional<LocalTangentFrame> fit_enu;
  if (fit.kind == FrameKind::kEnu) fit_enu.emplace(fit);

  Eigen::Matrix3Xd source(3, n), target(3, n);
  Eigen::VectorXd weights(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    source.col(i) = model_cartesian(req.model_frame, matched.source.col(i));
    if (fit == req.control_frame) {
      target.col(i) = matched.target.col(i);
    } else if (fit.kind == FrameKind::kEcef) {
      target.col(i) = control_ecef.col(i);
    } else {
      target.col(i) = fit_enu->enu_from_ecef(Eigen::Vector3d(control_ecef.col(i)));
    }
    double w = 1.0;
    if (req.weighting == Weighting::kSigma) {
      const auto& cov = matched.target_covariance[static_cast<std::size_t>(i)];
      if (!cov) {
        throw Error(req.control_path + ":" +
                    std::to_string(matched.target_line[static_cast<std::size_t>(i)]) + ": point '" +
                    matched.ids[i] +
                    "' has no standard deviations, but --weights sigma needs them");
      }
      w = 3.0 / cov->trace();  // the inverse of the mean variance (trace is frame-invariant)
    }
    weights(i) = checks.count(matched.ids[i]) ? 0.0 : w;
  }

  SolveOptions options = req.solve_options;
  options.scale = req.kind == TransformKind::kSimilarity ? req.scale_mode : ScaleMode::kFixed;
  report.estimate = solve(report.method, source, target, weights, options);
  if (!report.estimate.ok()) return report;

  const AffineTransform f = report.estimate.affine;
  for (Eigen::Index i = 0; i < n; ++i) {
    PointResidual r;
    const std::size_t k = static_cast<std::size_t>(i);
    r.id = matched.ids[k];
    r.check = checks.count(r.id) > 0;
    r.weight = weights(i);
    r.model_line = matched.source_line[k];
    r.control_line = matched.target_line[k];
    r.model = matched.source.col(i);
    r.control = target.col(i);
    r.fitted = f * Eigen::Vector3d(source.col(i));
    r.residual_fit = r.control - r.fitted;
    if (fit_enu || fit.kind == FrameKind::kEcef) {
      // Into the horizon of the point itself: back to an ECEF vector, then its own ENU axes.
      const Eigen::Vector3d v_ecef =
          fit_enu ? Eigen::Vector3d(fit_enu->rotation().transpose() * r.residual_fit)
                  : r.residual_fit;
      const Eigen::Vector3d llh = from_ecef(Frame::geodetic(req.control_frame.ellipsoid),
                                            Eigen::Vector3d(control_ecef.col(i)));
      r.residual_enu = enu_from_ecef_rotation(llh(0), llh(1)) * v_ecef;
    } else {
      r.residual_enu = r.residual_fit;  // local or grid axes: (x, y) horizontal, z vertical
    }
    report.points.push_back(std::move(r));
  }
  std::stable_partition(report.points.begin(), report.points.end(),
                        [](const PointResidual& r) { return !r.check; });
  report.control_summary = summarize(report.points, false);
  report.check_summary = summarize(report.points, true);
  return report;
}

TransformFile make_transform_file(const SolveReport& report) {
  if (!report.ok()) throw Error("no transform to write: the solve did not succeed");
  TransformFile t;
  t.kind = report.request.kind;
  if (t.kind == TransformKind::kAffine) {
    t.affine = report.estimate.affine;
  } else {
    t.similarity = report.estimate.similarity;
    t.reflection = report.estimate.similarity.rotation.determinant() < 0.0;
  }
  t.source_frame = to_string(report.request.model_frame);
  t.target_frame = to_string(report.request.control_frame);
  t.fit_frame = to_string(report.fit_frame);
  t.method = method_name(report.method);
  t.created_by = "georient " GEORIENT_VERSION;
  return t;
}

Eigen::Matrix3Xd apply_transform(const TransformFile& transform, const Frame& output_frame,
                                 const Eigen::Matrix3Xd& source_points) {
  const Frame source_frame = parse_frame(transform.source_frame);
  const Frame fit = parse_frame(transform.effective_fit_frame());
  Eigen::Matrix3Xd x(3, source_points.cols());
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    x.col(i) = model_cartesian(source_frame, source_points.col(i));
  }
  x = transform.fit_from_source().apply(x);
  if (fit == output_frame) return x;
  if (fit.kind == FrameKind::kLocal || output_frame.kind == FrameKind::kLocal) {
    throw Error("cannot convert from the fit frame '" + to_string(fit) + "' to '" +
                to_string(output_frame) + "': a local frame has no geodetic meaning");
  }
  return from_ecef_columns(output_frame, to_ecef_columns(fit, x));
}

}  // namespace georient
