#include "georient/workflow.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <ctime>

#include "georient/error.hpp"
#include "georient/version.hpp"
#include "solve_pipeline.hpp"

namespace georient {
namespace {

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

SolveReport run_solve(const SolveRequest& req) {
  using namespace solve_stages;
  validate_request(req);
  SolveReport report;
  report.request = req;
  report.method = req.method.value_or(default_method(req.kind));
  report.created_utc = utc_now();
  FitProblem problem = [&] {
    PairedPoints paired = read_and_match(req);
    report.control_sigmas = paired.control_sigmas;
    report.model_sigmas = paired.model_sigmas;
    report.only_in_model = std::move(paired.only_in_model);
    report.only_in_control = std::move(paired.only_in_control);
    return make_fit_problem(req, std::move(paired));
  }();
  report.fit_frame = problem.fit;
  report.unit = problem.unit;
  closed_form(req, problem, report);
  if (!report.estimate.ok()) return report;
  std::vector<bool> rejected(static_cast<std::size_t>(problem.size()), false);
  if (req.adjustment.any()) adjust(req, problem, report, rejected);
  residuals(req, problem, rejected, report);
  return report;
}

TransformFile make_transform_file(const SolveReport& report) {
  if (!report.ok()) throw Error("no transform to write: the solve did not succeed");
  TransformFile t;
  t.kind = report.request.kind;
  if (t.kind == TransformKind::kAffine) {
    t.affine = report.fit_from_model();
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
