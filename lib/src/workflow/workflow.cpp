#include "georient/workflow.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <ctime>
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

// Now, UTC, ISO 8601 to the second.
std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

Method default_method(TransformType kind) {
  return kind == TransformType::kAffine ? Method::kAffine : Method::kArunSvd;
}

}  // namespace

int SolveReport::fitted_count() const {
  return static_cast<int>(std::count_if(points.begin(), points.end(), [](const PointResidual& p) {
    return !p.check && !p.rejected;
  }));
}

std::vector<std::string> SolveReport::rejected_ids() const {
  std::vector<std::string> ids;
  for (const PointResidual& p : points) {
    if (p.rejected) ids.push_back(p.id);
  }
  return ids;
}

const char* weighting_name(const SolveReport& r) {
  // An adjustment with a-priori sigmas weights by full covariances, whatever --weights said.
  if (r.refinement && r.apriori_sigmas) return "covariance";
  return r.request.weighting == Weighting::kSigma ? "sigma" : "unit";
}

std::string weights_description(const SolveReport& r) {
  if (r.refinement && r.apriori_sigmas) {
    std::string s =
        r.control_sigmas
            ? "a-priori covariances from the control file's sigmas"
            : fmt::format("a-priori sigma {:g} {} (--sigma) for every control point",
                          r.request.adjustment.apriori_sigma_m.value_or(0.0), unit_name(r));
    if (r.model_sigmas) s += " and the model file's (errors in both sets)";
    return s;
  }
  return r.request.weighting == Weighting::kSigma
             ? "1/sigma^2 (mean variance of the control sigmas)"
             : "unit";
}

ResidualSummary summarize(const std::vector<PointResidual>& residuals, bool check_points) {
  ResidualSummary s;
  Eigen::Vector3d sum_sq = Eigen::Vector3d::Zero();
  for (const PointResidual& r : residuals) {
    if (r.check != check_points || r.rejected) continue;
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

namespace {

bool all_present(const std::vector<std::optional<Eigen::Matrix3d>>& covariances) {
  return !covariances.empty() && std::all_of(covariances.begin(), covariances.end(),
                                             [](const auto& c) { return c.has_value(); });
}

// Beyond the closed form: the observations with their covariances in the fit frame, then RANSAC,
// snooping or a plain refinement, and leave-one-out. Fills report.refinement & co and marks the
// control points that RANSAC or snooping rejected.
void adjust(const SolveRequest& req, const Matched& matched, const Frame& fit,
            const Eigen::Matrix3Xd& source, const Eigen::Matrix3Xd& target,
            const Eigen::VectorXd& weights, const SolveOptions& options, SolveReport& report,
            std::vector<bool>& rejected) {
  const AdjustmentRequest& a = req.adjustment;
  const Eigen::Index n = source.cols();
  Observations obs;
  obs.source = source;
  obs.target = target;
  const bool control_sigmas = report.control_sigmas;
  report.apriori_sigmas = control_sigmas || a.apriori_sigma_m.has_value();
  if (a.snoop && !report.apriori_sigmas) {
    throw Error(req.control_path +
                ": --snoop tests residuals against a-priori sigmas, but the file has no sigma "
                "columns (add them, or give --sigma METRES)");
  }
  if (report.apriori_sigmas) {
    // Control covariances into the fit frame: C_fit = G J C J^T G^T, J = d(ecef)/d(coords) of the
    // control frame, G the ECEF -> fit rotation (identity for ECEF; none when fitting in the
    // control frame itself).
    std::optional<LocalTangentFrame> fit_enu;
    if (fit.kind == FrameKind::kEnu && fit != req.control_frame) fit_enu.emplace(fit);
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto& file_cov = matched.target_covariance[static_cast<std::size_t>(i)];
      Eigen::Matrix3d c =
          file_cov ? *file_cov
                   : Eigen::Matrix3d(a.apriori_sigma_m.value_or(1.0) *
                                     a.apriori_sigma_m.value_or(1.0) * Eigen::Matrix3d::Identity());
      if (fit != req.control_frame) {
        const Eigen::Matrix3d j = ecef_jacobian(req.control_frame, matched.target.col(i));
        c = j * c * j.transpose();
        if (fit_enu) c = fit_enu->rotation() * c * fit_enu->rotation().transpose();
      }
      obs.target_covariances.emplace_back(0.5 * (c + c.transpose()));
    }
    obs.weights = (weights.array() > 0.0).cast<double>().matrix();  // C_i = Sigma_i / w_i
  } else {
    obs.weights = weights;
  }
  if (report.model_sigmas) {  // errors in both sets: model sigmas, model units
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::Matrix3d c = *matched.source_covariance[static_cast<std::size_t>(i)];
      if (req.model_frame.kind == FrameKind::kGeodetic) {
        const Eigen::Matrix3d j = ecef_jacobian(req.model_frame, matched.source.col(i));
        c = j * c * j.transpose();
      }
      obs.source_covariances.push_back(c);
    }
  }

  RefineOptions refine_options;
  refine_options.type = req.transform_type;
  refine_options.loss = a.loss;
  refine_options.statistics.blunder_alpha = a.blunder_alpha;
  auto mark_rejected = [&](const std::vector<bool>& kept) {
    for (Eigen::Index i = 0; i < n; ++i) {
      if (weights(i) > 0.0 && !kept[static_cast<std::size_t>(i)]) {
        rejected[static_cast<std::size_t>(i)] = true;
        obs.weights(i) = 0.0;
      }
    }
  };
  if (a.ransac_threshold_m) {
    RansacOptions ro;
    ro.method = report.method;
    ro.solve = options;
    ro.threshold_m = *a.ransac_threshold_m;
    ro.seed = a.ransac_seed;
    ro.refine = refine_options;
    report.ransac = ransac(obs, ro);
    if (!report.ransac->ok()) {
      report.reason = "RANSAC: " + report.ransac->reason;
      return;
    }
    mark_rejected(report.ransac->inliers);
    report.refinement = report.ransac->refined;
  } else if (a.snoop) {
    SnoopOptions so;
    so.method = report.method;
    so.solve = options;
    so.refine = refine_options;
    report.snooping = snoop(obs, so);
    if (!report.snooping->ok()) {
      // The library counts columns; the user knows ids.
      std::string ids;
      for (const SnoopRemoval& r : report.snooping->removals) {
        ids += (ids.empty() ? "" : ", ") + matched.ids[static_cast<std::size_t>(r.index)];
      }
      const Eigen::Index k = report.snooping->still_rejected;
      report.reason =
          "data snooping: " + report.snooping->reason +
          (k >= 0 ? " [point " + std::to_string(k) + " is '" +
                        matched.ids[static_cast<std::size_t>(k)] +
                        "'; removed before it: " + (ids.empty() ? std::string("none") : ids) + "]"
                  : std::string());
      return;
    }
    mark_rejected(report.snooping->kept);
    report.refinement = report.snooping->final_adjustment;
  } else if (a.refine) {
    report.refinement = refine(obs, report.estimate, refine_options);
  }
  if (report.refinement && !report.refinement->ok()) {
    report.reason = "refinement: " + report.refinement->reason;
    report.refinement.reset();
    return;
  }
  if (a.leave_one_out) report.leave_one_out = leave_one_out(obs, report.method, options);
}

}  // namespace

SolveReport run_solve(const SolveRequest& req) {
  if (req.control_frame.kind != FrameKind::kLocal && req.local_unit != LengthUnit::kUnknown &&
      req.local_unit != LengthUnit::kMetre) {
    throw Error(std::string("--units ") + length_unit_name(req.local_unit) +
                ": the control frame '" + to_string(req.control_frame) +
                "' is Earth-tied, in metres");
  }
  if (req.transform_type == TransformType::kAffine && req.method &&
      *req.method != Method::kAffine) {
    throw Error(std::string("--kind affine needs --method affine, not ") +
                method_name(*req.method));
  }
  if (req.transform_type != TransformType::kAffine && req.method &&
      *req.method == Method::kAffine) {
    throw Error(std::string("--method affine gives an affine transform: use --kind affine"));
  }
  // The files are read, paired and their check ids validated here; their records are freed
  // before the fit, so a million-point job does not hold every point twice (issue 13 item 7).
  std::set<std::string> checks;
  Matched matched = [&] {
    const CoordinateFile model =
        read_coordinate_file(req.model_path, req.model_frame, req.model_read);
    const CoordinateFile control =
        read_coordinate_file(req.control_path, req.control_frame, req.control_read);
    Matched m = match_by_id(model, control);
    // Check points: each must be a common id.
    for (const std::string& id : req.check_ids) {
      if (std::find(m.ids.begin(), m.ids.end(), id) == m.ids.end()) {
        const bool in_model = model.find(id) != nullptr, in_control = control.find(id) != nullptr;
        throw RequestError("check point '" + id + "' is not in both files (" + req.model_path +
                           ": " + (in_model ? "present" : "missing") + ", " + req.control_path +
                           ": " + (in_control ? "present" : "missing") + ")");
      }
      checks.insert(id);
    }
    return m;
  }();
  const Eigen::Index n = static_cast<Eigen::Index>(matched.ids.size());

  SolveReport report;
  report.request = req;
  report.method = req.method.value_or(default_method(req.transform_type));
  report.created_utc = utc_now();
  report.control_sigmas = all_present(matched.target_covariance);
  report.model_sigmas = all_present(matched.source_covariance);
  report.only_in_model = matched.only_in_source;
  report.only_in_control = matched.only_in_target;

  // Control in ECEF where the frame is Earth-tied (for the ENU origin and per-point horizons).
  const bool tied = is_geographic(req.control_frame);
  Eigen::Matrix3Xd control_ecef(3, n);
  if (tied) {
    for (Eigen::Index i = 0; i < n; ++i) {
      try {
        control_ecef.col(i) = to_ecef(req.control_frame, matched.target.col(i));
      } catch (const Error& e) {  // say where: the frame conversion knows no file
        throw Error(req.control_path + ":" +
                    std::to_string(matched.target_line[static_cast<std::size_t>(i)]) + ": point '" +
                    matched.ids[static_cast<std::size_t>(i)] + "': " + e.what());
      }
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
  report.unit = fit.kind == FrameKind::kLocal ? req.local_unit : LengthUnit::kMetre;
  std::optional<LocalTangentFrame> fit_enu;
  if (fit.kind == FrameKind::kEnu) fit_enu.emplace(fit);

  Eigen::Matrix3Xd source(3, n), target(3, n);
  Eigen::VectorXd weights(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    try {
      source.col(i) = model_cartesian(req.model_frame, matched.source.col(i));
    } catch (const Error& e) {
      throw Error(req.model_path + ":" +
                  std::to_string(matched.source_line[static_cast<std::size_t>(i)]) + ": point '" +
                  matched.ids[static_cast<std::size_t>(i)] + "': " + e.what());
    }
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
  options.scale =
      req.transform_type == TransformType::kSimilarity ? req.scale_mode : ScaleMode::kFixed;
  report.estimate = solve(report.method, source, target, weights, options);
  if (!report.estimate.ok()) {
    report.reason =
        std::string(status_name(report.estimate.status)) + ": " + report.estimate.reason;
    return report;
  }
  if (req.adjustment.snoop && req.adjustment.ransac_threshold_m) {
    throw Error("--snoop and --robust are alternatives: RANSAC already rejects the outliers");
  }

  const Eigen::Index fitted = static_cast<Eigen::Index>((weights.array() > 0.0).count());
  if (req.certify && fitted > req.certify_max_points) {
    // Ceres holds a residual block and a Jacobian row triple per point (~1 kB): not for millions.
    report.certificate_skipped = fmt::format(
        "not certified: {} points in the fit, the Ceres certificate runs on up to {} (it needs "
        "about 1 kB per point)",
        fitted, req.certify_max_points);
  } else if (req.certify) {
    Observations plain;  // the closed form's own problem: same points, same scalar weights
    plain.source = source;
    plain.target = target;
    plain.weights = weights;
    RefineOptions certify_options;
    certify_options.type = req.transform_type;
    certify_options.compute_statistics = false;
    const RefineResult c = refine(plain, report.estimate, certify_options);
    if (c.ok()) report.certificate = c.certificate;
  }
  std::vector<bool> rejected(static_cast<std::size_t>(n), false);
  if (req.adjustment.any()) {
    adjust(req, matched, fit, source, target, weights, options, report, rejected);
  }
  // The covariances served the adjustment; the residuals below do not need them.
  matched.source_covariance = {};
  matched.target_covariance = {};

  const AffineTransform f = report.fit_from_source();
  const AdjustmentStatistics* stats =
      report.refinement && report.refinement->statistics && report.refinement->statistics->ok()
          ? &*report.refinement->statistics
          : nullptr;
  if (std::find(rejected.begin(), rejected.end(), true) != rejected.end()) {
    // The geometry of the final point set: the closed form's diagnostics on the kept points.
    Eigen::VectorXd kept = weights;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (rejected[static_cast<std::size_t>(i)]) kept(i) = 0.0;
    }
    report.final_diagnostics = solve(report.method, source, target, kept, options).diagnostics;
  }
  if (stats && report.apriori_sigmas && (stats->sigma0 < 0.05 || stats->sigma0 > 20.0)) {
    // sigma0 = RMS of the whitened residuals: 1000 times off is mm given as m or vice versa.
    report.warnings.push_back(fmt::format(
        "sigma0 = {:.3g}: the residuals are about {:.3g} times {} than the a-priori sigmas say; "
        "the sigmas may be in the wrong unit (mm vs m?)",
        stats->sigma0, stats->sigma0 < 1.0 ? 1.0 / stats->sigma0 : stats->sigma0,
        stats->sigma0 < 1.0 ? "smaller" : "larger"));
  }
  // A residual vector in the fit frame, into the horizon of point i itself: back to an ECEF
  // vector, then its own ENU axes (local and grid fits keep their axes: x, y horizontal).
  auto to_enu = [&](Eigen::Index i, const Eigen::Vector3d& v) -> Eigen::Vector3d {
    if (!fit_enu && fit.kind != FrameKind::kEcef) return v;
    const Eigen::Vector3d v_ecef =
        fit_enu ? Eigen::Vector3d(fit_enu->rotation().transpose() * v) : v;
    const Eigen::Vector3d llh = from_ecef(Frame::geodetic(req.control_frame.ellipsoid),
                                          Eigen::Vector3d(control_ecef.col(i)));
    return enu_from_ecef_rotation(llh(0), llh(1)) * v_ecef;
  };
  for (Eigen::Index i = 0; i < n; ++i) {
    PointResidual r;
    const std::size_t k = static_cast<std::size_t>(i);
    r.id = matched.ids[k];
    r.check = checks.count(r.id) > 0;
    r.rejected = rejected[k];
    r.weight = r.rejected ? 0.0 : weights(i);
    r.model_line = matched.source_line[k];
    r.control_line = matched.target_line[k];
    r.model = matched.source.col(i);
    r.control = target.col(i);
    r.fitted = f * Eigen::Vector3d(source.col(i));
    r.residual_fit = r.control - r.fitted;
    r.residual_enu = to_enu(i, r.residual_fit);
    if (stats && stats->points[k].used) {
      r.w_max = stats->points[k].w_max;
      r.redundancy = stats->points[k].redundancy_number;
      r.w_rejected = stats->points[k].rejected;
    }
    if (report.snooping) {
      const auto& removals = report.snooping->removals;
      for (std::size_t j = 0; j < removals.size(); ++j) {
        if (removals[j].index != i) continue;
        r.removal_order = static_cast<int>(j + 1);
        r.removal_statistic = removals[j].w;
        r.removal_critical = removals[j].critical;
      }
    }
    if (k < report.leave_one_out.size() && report.leave_one_out[k].ok()) {
      r.loo_residual_enu = to_enu(i, report.leave_one_out[k].residual);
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
  t.type = report.request.transform_type;
  if (t.type == TransformType::kAffine) {
    t.affine = report.fit_from_source();
  } else {
    t.similarity = report.final_similarity();
    t.reflection = t.similarity.rotation.determinant() < 0.0;
  }
  t.source_frame = to_string(report.request.model_frame);
  t.target_frame = to_string(report.request.control_frame);
  t.fit_frame = to_string(report.fit_frame);
  t.method = std::string(method_name(report.method)) + (report.refinement ? "+refined" : "");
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
  if (!x.allFinite()) {  // a finite map can still overflow on a far point: never write inf
    throw Error("the transform maps a point outside the range of a double");
  }
  if (fit == output_frame) return x;
  if (fit.kind == FrameKind::kLocal || output_frame.kind == FrameKind::kLocal) {
    throw Error("cannot convert from the fit frame '" + to_string(fit) + "' to '" +
                to_string(output_frame) + "': a local frame has no geodetic meaning");
  }
  return from_ecef_columns(output_frame, to_ecef_columns(fit, x));
}

}  // namespace georient
