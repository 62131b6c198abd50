// Stages 4-6 of run_solve (solve_pipeline.hpp): closed form, adjustment, residuals.
#include "solve_pipeline.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <limits>

#include "georient/error.hpp"

namespace georient::solve_stages {
namespace {

SolveOptions solve_options(const SolveRequest& req) {
  SolveOptions options = req.solve_options;
  options.scale =
      req.transform_type == TransformType::kSimilarity ? req.scale_mode : ScaleMode::kFixed;
  return options;
}

RefineOptions refine_options(const SolveRequest& req) {
  RefineOptions o;
  o.type = req.transform_type;
  o.fixed = req.fixed;
  o.loss = req.adjustment.loss;
  o.statistics.blunder_alpha = req.adjustment.blunder_alpha;
  o.statistics.power = req.adjustment.power;
  return o;
}

// Why data snooping stopped, with the ids the user knows (the library counts columns).
std::string snooping_error(const SnoopResult& s, const IdList& ids) {
  std::string removed;
  for (const SnoopRemoval& r : s.removals) {
    removed += (removed.empty() ? "" : ", ") + std::string(ids[static_cast<std::size_t>(r.index)]);
  }
  const Eigen::Index k = s.still_rejected;
  return "data snooping: " + s.reason +
         (k >= 0 ? " [point " + std::to_string(k) + " is '" +
                       std::string(ids[static_cast<std::size_t>(k)]) + "'; removed before it: " +
                       (removed.empty() ? std::string("none") : removed) + "]"
                 : std::string());
}

}  // namespace

// The closed form of a constrained model (parameter_constraints.hpp) in place of the full one:
// rotation about the vertical and translation only need fewer points than the full model.
void constrained_estimate(const SolveRequest& req, const FitProblem& problem, Estimate& e) {
  const int rotations = req.fixed.fixed_rotations();
  if (problem.fit.kind == FrameKind::kEcef && rotations > 0 && rotations < 3) {
    throw RequestError(
        "--fix " + req.fixed.to_text() +
        ": rotations are about the fit frame's axes, and an ECEF fit frame has no vertical axis: "
        "fit in --fit-frame enu (the default) or control, or hold all three rotations");
  }
  const bool vertical_only = rotations == 2 && req.fixed.is_fixed(HelmertParameter::kRx) &&
                             req.fixed.is_fixed(HelmertParameter::kRy);
  // Other rotation subsets keep the full closed form's verdict on the geometry (collinear, ...).
  if (rotations < 3 && !vertical_only && !e.ok()) return;
  const ConstrainedStart c = constrained_closed_form(
      problem.source, problem.target, problem.weights, req.transform_type, req.fixed);
  if (!c.ok()) {
    if (e.ok()) e.status = Status::kCollinear;
    e.reason = c.reason + " (held: " + req.fixed.to_text() + ")";
    return;
  }
  e.status = Status::kOk;
  e.reason.clear();
  e.similarity = c.similarity;
  e.affine = AffineTransform(c.similarity);
  // What the reports name as the initial estimate (SolveReport::estimate): this start, not the
  // full closed form of `method`.
  e.summary = std::string(c.exact ? "constrained closed form" : "constrained start") + " (held " +
              req.fixed.to_text() + "): " + c.description +
              (c.exact ? "" : "; refined by the adjustment");
}

void closed_form(const SolveRequest& req, const FitProblem& problem, SolveReport& report) {
  const SolveOptions options = solve_options(req);
  report.estimate = solve(report.method, problem.source, problem.target, problem.weights, options);
  if (req.fixed.any()) constrained_estimate(req, problem, report.estimate);
  if (!report.estimate.ok()) {  // SolveReport::reason: the job is not ok, and why
    report.reason =
        std::string(status_name(report.estimate.status)) + ": " + report.estimate.reason;
    return;
  }
  if (!req.certify) return;
  const Eigen::Index fitted = static_cast<Eigen::Index>((problem.weights.array() > 0.0).count());
  if (fitted > req.certify_max_points) {
    // Ceres holds a residual block and a Jacobian row triple per point (~1 kB): not for millions.
    report.certificate_skipped = fmt::format(
        "not certified: {} points in the fit, the Ceres certificate runs on up to {} (it needs "
        "about 1 kB per point)",
        fitted, req.certify_max_points);
    return;
  }
  Observations plain;  // the closed form's own problem: same points, same scalar weights
  plain.source = problem.source;
  plain.target = problem.target;
  plain.weights = problem.weights;
  RefineOptions certify_options;
  certify_options.type = req.transform_type;
  certify_options.fixed = req.fixed;
  certify_options.compute_statistics = false;
  const RefineResult c = refine(plain, report.estimate, certify_options);
  if (c.ok()) report.certificate = c.certificate;
}

void adjust(const SolveRequest& req, FitProblem& problem, SolveReport& report,
            std::vector<bool>& rejected) {
  const AdjustmentRequest& a = req.adjustment;
  const Eigen::Index n = problem.size();
  report.apriori_sigmas = report.control_sigmas || a.apriori_sigma_m.has_value();
  if (a.snoop && !report.apriori_sigmas) {
    throw Error(req.control_path +
                ": --snoop tests residuals against a-priori sigmas, but the file has no sigma "
                "columns (add them, or give --sigma METRES)");
  }
  Observations obs;
  obs.source = problem.source;
  obs.target = problem.target;
  // With covariances C_i = Sigma_i / w_i: weight 1 keeps them, 0 leaves the point out.
  obs.weights = report.apriori_sigmas
                    ? Eigen::VectorXd((problem.weights.array() > 0.0).cast<double>())
                    : problem.weights;
  if (problem.any_partial()) {
    // Partial points: weight 1 in the adjustment (not in the closed form), their known
    // components along their own (e, n, u); the covariances are kept for the next placement.
    obs.observed = problem.known;
    obs.observed_axes.resize(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) {
      obs.observed_axes[static_cast<std::size_t>(i)] = problem.point_axes(i);
      if (problem.partial(i)) obs.weights(i) = 1.0;
    }
    obs.target_covariances = problem.target_covariances;
    obs.source_covariances = problem.source_covariances;
  } else {
    obs.target_covariances = std::move(problem.target_covariances);
    obs.source_covariances = std::move(problem.source_covariances);  // errors in both sets
  }

  const SolveOptions options = solve_options(req);
  RefineOptions refine_opts = refine_options(req);
  if (problem.horizon.cols() > 0) {
    // Per-component reliability along each point's own east, north, up (as its residuals).
    refine_opts.statistics.component_axes = [&problem](Eigen::Index i) {
      Eigen::Matrix3d g;
      for (int k = 0; k < 3; ++k) g.col(k) = problem.to_point_enu(i, Eigen::Vector3d::Unit(k));
      return g;
    };
  }
  auto mark_rejected = [&](const std::vector<bool>& kept) {
    for (Eigen::Index i = 0; i < n; ++i) {
      if (problem.weights(i) > 0.0 && !kept[static_cast<std::size_t>(i)]) {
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
    ro.refine = refine_opts;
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
    so.refine = refine_opts;
    report.snooping = snoop(obs, so);
    if (!report.snooping->ok()) {
      report.reason = snooping_error(*report.snooping, problem.ids);
      return;
    }
    mark_rejected(report.snooping->kept);
    report.refinement = report.snooping->final_adjustment;
  } else if (a.refine) {
    report.refinement = refine(obs, report.estimate, refine_opts);
  }
  if (report.refinement && !report.refinement->ok()) {
    report.reason = "refinement: " + report.refinement->reason;
    report.refinement.reset();
    return;
  }
  if (a.leave_one_out) report.leave_one_out = leave_one_out(obs, report.method, options);
}

namespace {

// Point i's residual and what the adjustment said about it.
PointResidual point_residual(const FitProblem& p, Eigen::Index i, bool rejected,
                             const AffineTransform& f, const AdjustmentStatistics* stats,
                             const SolveReport& report) {
  PointResidual r;
  const std::size_t k = static_cast<std::size_t>(i);
  r.id = std::string(p.ids[k]);
  r.check = p.check[k];
  r.rejected = rejected;
  // A partial point is not in the closed form (weight 0 there) but in the adjustment (weight 1).
  r.weight = r.rejected ? 0.0 : p.partial(i) ? 1.0 : p.weights(i);
  r.model_line = p.model_line[k];
  r.control_line = p.control_line[k];
  r.model = p.model().col(i);
  r.control = p.target.col(i);
  r.fitted = f * Eigen::Vector3d(p.source.col(i));
  r.residual_fit = r.control - r.fitted;
  r.residual_enu = p.to_point_enu(i, r.residual_fit);
  // An unknown coordinate has no residual: NaN, "not observed" in the reports (`control` keeps
  // the provisional position, from the model under the transform).
  if (p.partial(i)) {
    r.known = p.known[k] == 3 ? KnownComponents::kHorizontal : KnownComponents::kHeight;
    for (int j = 0; j < 3; ++j) {
      if (((p.known[k] >> j) & 1u) == 0) {
        r.residual_enu[j] = std::numeric_limits<double>::quiet_NaN();
      }
    }
  }
  if (stats && stats->points[k].used) {
    r.w_max = stats->points[k].w_max;
    r.redundancy = stats->points[k].redundancy_number;
    r.w_rejected = stats->points[k].rejected;
    r.statistics_index = i;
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
    r.loo_residual_enu = p.to_point_enu(i, report.leave_one_out[k].residual);
  }
  return r;
}

}  // namespace

void residuals(const SolveRequest& req, const FitProblem& problem,
               const std::vector<bool>& rejected, SolveReport& report) {
  const Eigen::Index n = problem.size();
  const AdjustmentStatistics* stats =
      report.refinement && report.refinement->statistics && report.refinement->statistics->ok()
          ? &*report.refinement->statistics
          : nullptr;
  if (std::find(rejected.begin(), rejected.end(), true) != rejected.end()) {
    // The geometry of the final point set: the closed form's diagnostics on the kept points.
    Eigen::VectorXd kept = problem.weights;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (rejected[static_cast<std::size_t>(i)]) kept(i) = 0.0;
    }
    report.final_diagnostics =
        solve(report.method, problem.source, problem.target, kept, solve_options(req)).diagnostics;
  }
  if (stats && report.apriori_sigmas && (stats->sigma0 < 0.05 || stats->sigma0 > 20.0)) {
    // sigma0 = RMS of the whitened residuals: 1000 times off is mm given as m or vice versa.
    report.warnings.push_back(fmt::format(
        "sigma0 = {:.3g}: the residuals are about {:.3g} times {} than the a-priori sigmas say; "
        "the sigmas may be in the wrong unit (mm vs m?)",
        stats->sigma0, stats->sigma0 < 1.0 ? 1.0 / stats->sigma0 : stats->sigma0,
        stats->sigma0 < 1.0 ? "smaller" : "larger"));
  }
  const AffineTransform f = report.fit_from_source();
  report.points.reserve(static_cast<std::size_t>(n));
  for (const bool checks : {false, true}) {  // control points first, then check points
    for (Eigen::Index i = 0; i < n; ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      if (problem.check[k] != checks) continue;
      report.points.push_back(point_residual(problem, i, rejected[k], f, stats, report));
    }
  }
  report.control_summary = summarize(report.points, false);
  report.check_summary = summarize(report.points, true);
}

}  // namespace georient::solve_stages
