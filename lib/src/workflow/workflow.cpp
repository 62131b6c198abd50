#include "georient/workflow.hpp"

#include <fmt/format.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <ctime>

#include "georient/error.hpp"
#include "georient/transform_exchange.hpp"
#include "georient/version.hpp"
#include "solve_pipeline.hpp"
#include "text/text.hpp"

namespace georient {
namespace {

// Model coordinates as the solver sees them: as read, except geodetic ones, which are angles,
// and CRS ones (their axes may be angles, northing first or feet): ECEF of their datum.
Eigen::Vector3d model_cartesian(const Frame& frame, const Eigen::Vector3d& x) {
  return frame.kind == FrameKind::kGeodetic || frame.kind == FrameKind::kCrs ? to_ecef(frame, x)
                                                                             : x;
}

// The PROJ operations of the CRS frames of a job, and the warnings they call for; `sigma` is
// the smallest a-priori sigma of the control (metres), if it has any.
void record_operations(const SolveRequest& req, std::optional<double> sigma, SolveReport& report) {
  if (req.adjustment.apriori_sigma_m) {
    sigma = std::min(sigma.value_or(HUGE_VAL), *req.adjustment.apriori_sigma_m);
  }
  for (const Frame* f : {&req.model_frame, &req.control_frame}) {
    if (f->kind != FrameKind::kCrs) continue;
    CoordinateOperation op;
    try {
      op = crs_operation(*f);
    } catch (const Error& e) {  // say which file's frame
      throw Error((f == &req.control_frame ? req.control_path : req.model_path) + ": " + e.what());
    }
    for (const std::string& note : op.notes) {
      if (note.rfind("grids:", 0) != 0) report.warnings.push_back(op.name + ": " + note);
    }
    if (f == &req.control_frame && op.accuracy_m && *op.accuracy_m > 0.0 && sigma &&
        *op.accuracy_m > *sigma) {
      report.warnings.push_back(fmt::format(
          "the operation '{}' has a stated accuracy of {:g} m, worse than the control's sigmas "
          "(smallest {:g} m): the control's absolute position (or height) is no better than "
          "that; over a small block it is mostly a common offset",
          op.name, *op.accuracy_m, *sigma));
    }
    report.operations.push_back(std::move(op));
  }
}

// The PROJ pipeline model -> control CRS (SolveReport::proj_pipeline), or "".
std::string model_to_crs_pipeline(const SolveReport& r) {
  const SolveRequest& q = r.request;
  if (!r.ok() || q.transform_type == TransformType::kAffine) return "";
  return proj_pipeline_to_crs(r.final_similarity(), q.model_frame, r.fit_frame, q.control_frame);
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

CheckSurveyRmse parse_check_survey_rmse(const std::string& text) {
  const std::size_t comma = text.find(',');
  if (comma == std::string::npos || text.find(',', comma + 1) != std::string::npos) {
    throw Error("'" + text + "': expected H,V (the check survey's RMSE_H and RMSE_V in metres)");
  }
  double v[2] = {0.0, 0.0};
  const std::string part[2] = {text.substr(0, comma), text.substr(comma + 1)};
  for (int k = 0; k < 2; ++k) {
    const text::NumberError e = text::parse_finite(part[k], v[k]);
    if (e != text::NumberError::kNone || v[k] < 0.0) {
      throw Error("'" + text + "': " + (k == 0 ? "H" : "V") + " ('" + part[k] + "'): " +
                  (e != text::NumberError::kNone ? std::string(text::number_error_name(e))
                                                 : std::string("negative")));
    }
  }
  return CheckSurveyRmse{v[0], v[1]};
}

std::string initial_estimate_name(const SolveReport& r) {
  if (r.request.fixed.any()) return r.estimate.summary;  // constrained_estimate's words
  return std::string("closed form ") + method_name(r.method);
}

std::string constraints_description(const SolveRequest& q) {
  if (!q.fixed.any()) return "";
  std::string held;
  for (int k = 0; k < 7; ++k) {
    if (!q.fixed.fixed[k]) continue;
    held += (held.empty() ? "" : ", ") +
            std::string(helmert_parameter_name(static_cast<HelmertParameter>(k))) + "=" +
            fmt::format("{:.10g}", q.fixed.value[k]);
  }
  const ConstrainedModel m = constrained_model_of(q.transform_type, q.fixed);
  const char* what = m == ConstrainedModel::kSite4 ? "rotation about the vertical and 3 shifts"
                     : m == ConstrainedModel::kSite5
                         ? "rotation about the vertical, 3 shifts and the scale"
                     : m == ConstrainedModel::kTranslation ? "3 shifts only"
                                                           : "constrained";
  return fmt::format("{}: {} ({} of {} parameters free); held {}",
                     m == ConstrainedModel::kNone ? transform_type_name(q.transform_type)
                                                  : constrained_model_name(m),
                     what, q.fixed.free_count(q.transform_type), 7, held);
}

const PointStatistics* point_statistics(const SolveReport& report, const PointResidual& p) {
  if (p.statistics_index < 0 || !report.refinement || !report.refinement->statistics ||
      !report.refinement->statistics->ok()) {
    return nullptr;
  }
  const auto& points = report.refinement->statistics->points;
  const auto k = static_cast<std::size_t>(p.statistics_index);
  return k < points.size() && points[k].used ? &points[k] : nullptr;
}

int SolveReport::fitted_count() const {
  return static_cast<int>(std::count_if(points.begin(), points.end(), [](const PointResidual& p) {
    return !p.check && !p.rejected;
  }));
}

int SolveReport::partial_control_count() const {
  return static_cast<int>(std::count_if(points.begin(), points.end(), [](const PointResidual& p) {
    return !p.check && p.known != KnownComponents::kAll;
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
  Eigen::Vector3d per_axis = Eigen::Vector3d::Zero();  // partial points: per axis its own count
  for (const PointResidual& r : residuals) {
    if (r.check != check_points || r.rejected) continue;
    ++s.count;
    for (int k = 0; k < 3; ++k) {
      if (std::isnan(r.residual_enu(k))) continue;  // not observed
      sum_sq(k) += r.residual_enu(k) * r.residual_enu(k);
      per_axis(k) += 1.0;
    }
    const double size = r.observed_norm();
    if (size > s.largest || s.largest_id.empty()) {
      s.largest = size;
      s.largest_id = r.id;
    }
  }
  if (s.count == 0) return s;
  const Eigen::Vector3d mean_sq = sum_sq.cwiseQuotient(per_axis.cwiseMax(1.0));
  s.rms_enu = mean_sq.cwiseSqrt();
  s.rms_horizontal = std::sqrt(mean_sq(0) + mean_sq(1));
  s.rms_vertical = s.rms_enu(2);
  s.rms_3d = std::sqrt(mean_sq.sum());
  return s;
}

namespace {

// Held parameters whose closed form is not the least-squares optimum: the translation held
// (any component), a single held angle or two other than rx, ry, or a free scale with rotations
// about more than the vertical held partly.
bool needs_adjustment(const SolveRequest& req) {
  const ParameterConstraints& c = req.fixed;
  if (!c.any()) return false;
  if (c.is_fixed(HelmertParameter::kTx) || c.is_fixed(HelmertParameter::kTy) ||
      c.is_fixed(HelmertParameter::kTz)) {
    return true;
  }
  const int k = c.fixed_rotations();
  const bool vertical_only =
      k == 2 && c.is_fixed(HelmertParameter::kRx) && c.is_fixed(HelmertParameter::kRy);
  return !(k == 0 || k == 3 || vertical_only);
}

// What partial control points (type horizontal / height) need: the adjustment, which alone uses
// them, and none of the refits that start from the closed form of all points.
void check_partial_request(const SolveRequest& req) {
  const AdjustmentRequest& a = req.adjustment;
  const std::string what = req.control_path +
                           ": control points typed horizontal or height (known only in 2-D or "
                           "only in height) ";
  if (a.snoop || a.ransac_threshold_m || a.leave_one_out) {
    throw RequestError(what +
                       "are not with --snoop, --robust (RANSAC) or --loo, whose refits use the "
                       "closed form of 3-D points");
  }
  if (!a.refine) {
    throw RequestError(what + "are used by the adjustment only: add --refine");
  }
}

// Appended to a closed form's refusal when there are partial points: what it started from.
std::string partial_start_note(const solve_stages::FitProblem& p) {
  int full = 0, horizontal = 0, height = 0;
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    if (p.check[static_cast<std::size_t>(i)]) continue;
    const unsigned m = p.known[static_cast<std::size_t>(i)];
    (m == 7 ? full : m == 3 ? horizontal : height) += 1;
  }
  return fmt::format(
      " (the closed form starts from the control points known in 3-D: {} of them; the {} "
      "horizontal-only and {} height-only points join in the adjustment)",
      full, horizontal, height);
}

// The provisional positions of partial points have settled (fit units): far below any survey
// precision, and the solution's dependence on them is second order.
constexpr double kPartialSettled = 1e-7;

}  // namespace

SolveReport run_solve(const SolveRequest& request) {
  using namespace solve_stages;
  validate_request(request);
  SolveRequest req = request;
  // A constrained model without an exact closed form is solved by the adjustment.
  if (needs_adjustment(req)) req.adjustment.refine = true;
  SolveReport report;
  report.request = req;
  report.method = req.method.value_or(default_method(req.transform_type));
  report.created_utc = utc_now();
  FitProblem problem = [&] {
    PairedPoints paired = read_and_match(req);
    report.control_sigmas = paired.control_sigmas;
    report.model_sigmas = paired.model_sigmas;
    report.only_in_model = std::move(paired.only_in_model);
    report.only_in_control = std::move(paired.only_in_control);
    report.ignored = std::move(paired.ignored);
    record_operations(req, paired.control_smallest_sigma, report);
    return make_fit_problem(req, std::move(paired));
  }();
  report.fit_frame = problem.fit;
  report.unit = problem.unit;
  if (problem.any_partial()) check_partial_request(req);
  closed_form(req, problem, report);
  if (!report.estimate.ok()) {
    if (problem.any_partial()) report.reason += partial_start_note(problem);
    return report;
  }
  std::vector<bool> rejected(static_cast<std::size_t>(problem.size()), false);
  if (problem.any_partial()) {
    // Provisional positions of the partial points from the current transform, then the
    // adjustment, until the provisional positions settle (a height point's horizon and the
    // Jacobian of its covariance depend on them; the solution does not otherwise).
    AffineTransform current = report.estimate.affine;
    for (int pass = 0; pass < 6; ++pass) {
      const double moved = place_partial_points(req, problem, current);
      if (pass > 0 && !(moved > kPartialSettled)) break;
      adjust(req, problem, report, rejected);
      if (!report.refinement) return report;
      const auto& st = report.refinement->statistics;
      if (st && !st->ok() && st->reason.find("singular") != std::string::npos) {
        // The 3-D points determine the model; this is the partial points' own geometry.
        report.reason = "the control points cannot determine the transform: " + st->reason;
        report.refinement.reset();
        return report;
      }
      current = report.refinement->transform.affine;
    }
  } else if (req.adjustment.any()) {
    adjust(req, problem, report, rejected);
  }
  residuals(req, problem, rejected, report);
  report.proj_pipeline = model_to_crs_pipeline(report);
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
  // CRSs as one-line PROJJSON: the file needs no database to be read (to_self_contained_string).
  t.source_frame = to_self_contained_string(report.request.model_frame);
  t.target_frame = to_self_contained_string(report.request.control_frame);
  t.fit_frame = to_self_contained_string(report.fit_frame);
  t.method = std::string(method_name(report.method)) + (report.refinement ? "+refined" : "");
  t.fixed_parameters = report.request.fixed.to_text();
  t.created_by = "georient " GEORIENT_VERSION;
  // The adjustment's parameter covariance, for `apply --sigma` (transform_file.hpp), in the
  // full model's parameters: with held parameters mapped from theirs (the angles of R = Rx Ry
  // Rz), the parameters they fix with zero variance (AdjustmentStatistics::full_covariance).
  if (report.refinement && report.refinement->statistics && report.refinement->statistics->ok()) {
    const AdjustmentStatistics& st = *report.refinement->statistics;
    TransformCovariance c;
    c.parameters = st.full_parameter_names;
    c.source_reference = st.source_reference;
    const AffineTransform map = report.fit_from_source();
    c.reference_image = map.linear * st.source_reference + map.translation;
    c.matrix = st.full_covariance;
    c.variance_factor = st.variance_factor;
    t.covariance = std::move(c);
  }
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
  return convert_columns(fit, output_frame, x);  // a CRS datum change through PROJ, if any
}

std::vector<Eigen::Matrix3d> apply_covariance(const TransformFile& transform,
                                              const Frame& output_frame,
                                              const Eigen::Matrix3Xd& source_points,
                                              const Eigen::Matrix3Xd& output_points) {
  if (!transform.covariance) {
    throw Error(
        "the transform file has no covariance: it was written by a solve without an adjustment "
        "(solve --refine, --snoop or --robust writes one)");
  }
  const Frame source_frame = parse_frame(transform.source_frame);
  const Frame fit = parse_frame(transform.effective_fit_frame());
  const AffineTransform map = transform.fit_from_source();
  std::vector<Eigen::Matrix3d> out(static_cast<std::size_t>(source_points.cols()));
  for (Eigen::Index i = 0; i < source_points.cols(); ++i) {
    const Eigen::Vector3d p = model_cartesian(source_frame, source_points.col(i));
    Eigen::Matrix3d c = fit_covariance_at(transform, p);
    if (!(fit == output_frame)) {
      // Fit-frame increments -> ECEF -> output-frame increments (a datum change between the two
      // is a near-identity Helmert, below 1e-5 relative, and is not differentiated).
      const Eigen::Matrix3d m = ecef_jacobian(output_frame, output_points.col(i)).inverse() *
                                ecef_jacobian(fit, map.linear * p + map.translation);
      c = m * c * m.transpose();
    }
    out[static_cast<std::size_t>(i)] = c;
  }
  return out;
}

}  // namespace georient
