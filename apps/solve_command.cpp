// georient solve: georeference a model on surveyed control (workflow.hpp does the work).
#include <iostream>
#include <memory>

#include "cli.hpp"
#include "georient/apply_coordinates.hpp"
#include "georient/atomic_file.hpp"
#include "georient/closed_form.hpp"
#include "georient/error.hpp"
#include "georient/pose_map.hpp"
#include "georient/qa_report.hpp"
#include "georient/report.hpp"
#include "georient/workflow.hpp"

namespace georient::cli {
namespace {

// RANSAC's default inlier threshold for camera centres against camera GNSS (metres): a few
// sigma of a drone's stand-alone GNSS; RTK blocks want --robust 0.1.
constexpr double kCameraRansacThresholdM = 5.0;

struct SolveArgs {
  std::string model, control, model_frame = "local", control_frame = "local";
  std::string fit_frame = "auto", kind = "similarity", method, scale = "umeyama", weights = "unit";
  std::vector<std::string> check;
  std::string fix;
  std::string json_out, transform_out, html_out, svg_out, geojson_out;
  bool quiet = false;
  bool refine = false, snoop = false, loo = false, no_robust = false;
  double robust = 0.0, sigma = 0.0, alpha = 0.001;
  double power = 0.80;
  std::string loss = "squared";
  std::string units;
  std::string check_survey_rmse;
  ReadArgs read;  // cli.hpp
  std::string model_columns, control_columns;
  std::vector<std::string> grid_dirs;
  CLI::Option* robust_option = nullptr;
};

void add_options(CLI::App& app, SolveArgs& a) {
  CLI::App* s = app.add_subcommand(
      "solve", "Georeference a model on surveyed control: transform, residuals, diagnostics.");
  s->add_option("model", a.model,
                "Model (source): a coordinate file (id and three coordinates), or a camera model "
                "(COLMAP folder, exterior-orientation table) whose camera centres are matched to "
                "the control by image name")
      ->required();
  s->add_option("control", a.control, "Control (target) coordinate file, surveyed")->required();
  s->add_option("--model-frame", a.model_frame, "Frame of the model file (default local)");
  s->add_option("--control-frame", a.control_frame,
                "Frame of the control file: local, ecef, geodetic, utm:32N, ups:N, "
                "enu:LAT,LON,H (optionally :grs80), or a CRS: EPSG:2056, EPSG:32632+5773 "
                "(compound: heights above the geoid), a PROJ string, WKT, PROJJSON or @FILE");
  s->add_option("--fit-frame", a.fit_frame,
                "auto (ENU at the control centroid for geodetic/UTM/ECEF/CRS control), enu, ecef, "
                "or control (the control frame itself, e.g. the UTM grid; not for a CRS)");
  add_grid_dir_option(*s, a.grid_dirs);
  s->add_option("--kind", a.kind,
                "rigid, similarity (7-parameter Helmert), affine; or a constrained model: site4 "
                "(rotation about the vertical + 3 shifts), site5 (site4 + scale: the GNSS site "
                "calibration), translation (3 shifts)");
  s->add_option("--fix", a.fix,
                "Hold parameters of a rigid/similarity fit: comma-separated rx, ry, rz (held at "
                "0), tx=M, ty=M, tz=M, scale=S (e.g. --fix scale=1.0000123 or --fix rx,ry); "
                "rotations are about the fit frame's axes (z up)");
  s->add_option("--method", a.method,
                "Closed form: " + method_list() + " (default arun_svd; affine for --kind affine)");
  s->add_option(
      "--scale", a.scale,
      "Similarity scale: umeyama (least squares) or horn_symmetric (symmetric; alias horn)");
  s->add_option("--weights", a.weights, "unit, or sigma (1/mean variance of the control sigmas)");
  s->add_option("--check", a.check,
                "Check point ids (comma separated): left out of the fit, "
                "reported separately")
      ->delimiter(',');
  s->add_option("--json", a.json_out,
                "Write the JSON report to this file (docs/JSON_REPORT.md); for every output "
                "option '-' is standard output (then no text report is printed)");
  s->add_option("--transform-out", a.transform_out, "Write the transform file that `apply` reads");
  s->add_option("--report", a.html_out,
                "Write a self-contained HTML QA report (residual map, charts, table)");
  s->add_option("--plot", a.svg_out, "Write the horizontal residual vector map as SVG");
  s->add_option("--geojson", a.geojson_out,
                "Write control and check points with residuals as GeoJSON (WGS84, RFC 7946)");
  s->add_flag("--quiet", a.quiet, "Do not print the text report");
  s->add_flag("--refine", a.refine,
              "Ceres adjustment from the closed form with the files' sigmas as full covariances: "
              "precision, chi-square test, w-tests");
  s->add_flag("--snoop", a.snoop,
              "Data snooping: remove the worst point and refit while Baarda's w-test rejects");
  s->add_flag("--loo", a.loo, "Leave-one-out residual of every control point");
  a.robust_option = s->add_option(
      "--robust", a.robust,
      "RANSAC with this inlier threshold in metres (> 0), then an adjustment on the inliers");
  s->add_flag("--no-robust", a.no_robust,
              "A camera model as the model: no RANSAC (by default it runs with a 5 m threshold, "
              "for camera GNSS with outliers)");
  s->add_option("--loss", a.loss,
                "Robust loss of the adjustment: squared, huber:SCALE_M or cauchy:SCALE_M");
  s->add_option("--alpha", a.alpha, "Significance of each w-test (default 0.001: |w| > 3.29)");
  s->add_option("--power", a.power,
                "Power of the w-test at the minimal detectable bias (default 0.80: delta0 4.13)");
  s->add_option("--sigma", a.sigma,
                "A-priori sigma (m) of control points whose file has no sigma columns");
  s->add_option("--check-survey-rmse", a.check_survey_rmse,
                "H,V: the check survey's own RMSE_H and RMSE_V in metres, folded into the ASPRS "
                "2023 statement of the check points (sqrt(RMSE_1^2 + RMSE_2^2))");
  s->add_option("--units", a.units,
                "Unit of a local control frame: m, ft or usft (reports say \"units\" without it; "
                "Earth-tied frames are in metres)");
  s->add_option("--model-columns", a.model_columns,
                "Columns of a model file without a header: PNEZD-style letters or names "
                "(id,x,y,z,skip)");
  s->add_option("--control-columns", a.control_columns,
                "Columns of a control file without a header: PNEZD-style letters (P id, N, E, "
                "Z, D description) or names (id,n,e,h,skip)");
  add_read_options(*s, a.read, "", true);
}

// Hints where users go wrong, on stderr: they do not change the result or the exit code.
std::vector<std::string> hints(const SolveReport& r) {
  std::vector<std::string> out;
  const auto pairs = case_insensitive_pairs(r.only_in_model, r.only_in_control);
  if (!pairs.empty()) {
    out.push_back(std::to_string(r.points.size()) + " common point" +
                  (r.points.size() == 1 ? "" : "s") + "; " + std::to_string(pairs.size()) +
                  (r.points.empty() ? "" : " more") + " id" +
                  (pairs.size() == 1 ? " matches" : "s match") + " if case is ignored (model '" +
                  pairs[0].first + "', control '" + pairs[0].second +
                  "'): ids are compared exactly, fix the spelling in one file");
  }
  Eigen::Matrix3Xd control(3, static_cast<Eigen::Index>(r.points.size()));
  Eigen::Matrix3Xd model(3, control.cols());
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    control.col(static_cast<Eigen::Index>(i)) = r.points[i].control;
    model.col(static_cast<Eigen::Index>(i)) = r.points[i].model;
  }
  const SolveRequest& q = r.request;
  if (q.control_frame.kind == FrameKind::kLocal && looks_geodetic(control)) {
    out.push_back(q.control_path +
                  " looks like geodetic (latitude and longitude in degrees) but was read as "
                  "local: use --control-frame geodetic");
  }
  if (q.model_frame.kind == FrameKind::kLocal && looks_geodetic(model)) {
    out.push_back(q.model_path +
                  " looks like geodetic (latitude and longitude in degrees) but was read as "
                  "local: use --model-frame geodetic");
  }
  if (q.control_frame.kind == FrameKind::kUtmUps) {
    // The control points are in the fit frame here: back through ECEF to latitude, longitude.
    UtmZoneCheck zone(q.control_frame);
    for (const PointResidual& p : r.points) {
      try {
        const Eigen::Vector3d g =
            from_ecef(Frame::geodetic(q.control_frame.ellipsoid), to_ecef(r.fit_frame, p.control));
        zone.add(p.id, g(0), g(1));
      } catch (const std::exception&) {  // a hint never stops the run
      }
    }
    if (const auto w = zone.warning(q.control_path)) out.push_back(*w);
  }
  return out;
}

int run(const SolveArgs& a) {
  check_outputs({{"the model input", a.model}, {"the control input", a.control}},
                {{"--report", a.html_out},
                 {"--plot", a.svg_out},
                 {"--geojson", a.geojson_out},
                 {"--json", a.json_out},
                 {"--transform-out", a.transform_out}});
  use_grid_dirs(a.grid_dirs);
  SolveRequest q;
  q.model_path = a.model;
  q.control_path = a.control;
  q.model_frame = frame_option(a.model_frame, "--model-frame");
  q.control_frame = frame_option(a.control_frame, "--control-frame");
  q.model_read = read_options(a.read, q.model_frame, a.model_columns, "--model-columns");
  q.control_read = read_options(a.read, q.control_frame, a.control_columns, "--control-columns");
  if (!a.read.sigma_unit.empty()) {
    q.control_read.sigma_unit = length_unit_from_name(a.read.sigma_unit);
    if (!q.control_read.sigma_unit) {
      throw UsageError("--sigma-unit: unknown unit '" + a.read.sigma_unit +
                       "' (mm, cm, m, ft, usft)");
    }
  }
  const auto fit = fit_frame_choice_from_name(a.fit_frame);
  if (!fit) throw UsageError("--fit-frame: unknown value '" + a.fit_frame + "'");
  q.fit_frame = *fit;
  const auto type = transform_type_from_name(a.kind);
  const auto constrained = constrained_model_from_name(a.kind);
  if (!type && (!constrained || *constrained == ConstrainedModel::kNone)) {
    throw UsageError("--kind: unknown value '" + a.kind + "' (" + transform_type_names().list() +
                     ", site4, site5, translation)");
  }
  q.transform_type = type ? *type : constrained_model_type(*constrained);
  if (!type) q.fixed = constrained_model_constraints(*constrained);
  if (!a.fix.empty()) {
    ParameterConstraints extra;
    try {
      extra = parse_parameter_constraints(a.fix);
    } catch (const Error& e) {
      throw UsageError(e.what());
    }
    for (int k = 0; k < 7; ++k) {
      if (!extra.fixed[k]) continue;
      if (q.fixed.fixed[k]) {
        throw UsageError(std::string("--fix ") + helmert_parameter_name(HelmertParameter(k)) +
                         ": --kind " + a.kind + " holds it already");
      }
      q.fixed.fix(HelmertParameter(k), extra.value[k]);
    }
  }
  if (!a.method.empty()) {
    q.method = method_from_name(a.method);
    if (!q.method)
      throw UsageError("--method: unknown method '" + a.method + "' (" + method_list() + ")");
  }
  // A similarity's scale estimator: "fixed" is not one (a fixed scale is --kind rigid).
  const auto scale = scale_mode_from_name(a.scale);
  if (!scale || *scale == ScaleMode::kFixed) {
    throw UsageError("--scale: unknown value '" + a.scale + "' (umeyama, horn_symmetric or horn)");
  }
  q.scale_mode = *scale;
  const auto weighting = weighting_from_name(a.weights);
  if (!weighting) {
    throw UsageError("--weights: unknown value '" + a.weights + "' (" + weighting_names().list() +
                     ")");
  }
  q.weighting = *weighting;
  q.check_ids = split_ids(a.check);
  q.command_line = quoted_command_line();
  if (!a.units.empty()) {
    const auto unit = length_unit_from_name(a.units);
    if (!unit) throw UsageError("--units: unknown unit '" + a.units + "' (m, ft, usft, mm, cm)");
    if (*unit != LengthUnit::kMetre && q.control_frame.kind != FrameKind::kLocal) {
      throw UsageError("--units " + a.units + ": the control frame '" + a.control_frame +
                       "' is Earth-tied, in metres (a CRS: in its own units, e.g. US survey feet "
                       "for EPSG:2263); --units is for a local control frame");
    }
    q.local_unit = *unit;
  }
  if (!a.check_survey_rmse.empty()) {
    try {
      q.check_survey_rmse = parse_check_survey_rmse(a.check_survey_rmse);
    } catch (const Error& e) {
      throw UsageError(std::string("--check-survey-rmse: ") + e.what());
    }
  }
  AdjustmentRequest& adj = q.adjustment;
  adj.refine = a.refine;
  adj.snoop = a.snoop;
  adj.leave_one_out = a.loo;
  const bool robust = a.robust_option != nullptr && a.robust_option->count() > 0;
  if (robust && !(a.robust > 0.0)) {  // 0 does not mean "off": leave --robust out for that
    throw UsageError("--robust: the inlier threshold must be positive (metres), got " +
                     a.robust_option->as<std::string>() + "; leave --robust out for no RANSAC");
  }
  if (robust && a.snoop) throw UsageError("--robust and --snoop are alternatives");
  if (robust) adj.ransac_threshold_m = a.robust;
  if (robust && a.no_robust) throw UsageError("--robust and --no-robust are alternatives");
  if (a.sigma < 0.0) throw UsageError("--sigma: must be positive");
  if (a.sigma > 0.0) adj.apriori_sigma_m = a.sigma;
  if (!(a.alpha > 0.0 && a.alpha < 0.5)) throw UsageError("--alpha: must be in (0, 0.5)");
  adj.blunder_alpha = a.alpha;
  if (!(a.power > 0.0 && a.power < 1.0)) throw UsageError("--power: must be in (0, 1)");
  adj.power = a.power;
  if (a.loss != "squared") {
    const auto colon = a.loss.find(':');
    const auto loss = loss_type_from_name(a.loss.substr(0, colon));
    if (!loss || *loss == LossType::kSquared) {  // "squared:M" has no scale to give
      throw UsageError("--loss: unknown loss '" + a.loss + "' (squared, huber:M, cauchy:M)");
    }
    adj.loss.type = *loss;
    try {
      adj.loss.scale_m =
          std::stod(a.loss.substr(colon == std::string::npos ? a.loss.size() : colon + 1));
    } catch (const std::exception&) {
      throw UsageError("--loss: '" + a.loss + "' needs a scale in metres, e.g. huber:0.05");
    }
    if (!(adj.loss.scale_m > 0.0)) throw UsageError("--loss: the scale must be positive");
    if (a.snoop) throw UsageError("--snoop tests a least-squares adjustment: no --loss with it");
    adj.refine = true;
  }
  // Option combinations that cannot work are usage errors (exit 2), found before any file is read.
  if (q.transform_type == TransformType::kAffine && q.method && *q.method != Method::kAffine) {
    throw UsageError(std::string("--kind affine needs --method affine, not ") +
                     method_name(*q.method));
  }
  if (q.transform_type != TransformType::kAffine && q.method && *q.method == Method::kAffine) {
    throw UsageError("--method affine gives an affine transform: use --kind affine");
  }
  if ((q.fit_frame == FitFrameChoice::kEnu || q.fit_frame == FitFrameChoice::kEcef) &&
      q.control_frame.kind == FrameKind::kLocal) {
    throw UsageError("--fit-frame " + a.fit_frame +
                     " needs Earth-tied control (--control-frame geodetic, utm:..., ecef, enu:...),"
                     " but the control frame is 'local'");
  }

  if (q.fixed.any()) {  // held parameters: the same checks as validate_request, as usage errors
    if (q.transform_type == TransformType::kAffine) {
      throw UsageError("--fix: an affine transform has none of rx ry rz tx ty tz scale to hold");
    }
    if (q.transform_type == TransformType::kRigid && q.fixed.is_fixed(HelmertParameter::kScale)) {
      throw UsageError("--fix scale: --kind " + a.kind +
                       " holds the scale at 1 already; for another known scale use --kind "
                       "similarity --fix scale=VALUE");
    }
    if (a.snoop || robust || a.loo) {
      throw UsageError("held parameters (--kind " + a.kind +
                       (a.fix.empty() ? "" : " --fix " + a.fix) +
                       ") are not available with --snoop, --robust or --loo");
    }
  }

  // Last, after every usage check: a camera model as the source: its centres, matched by image
  // name; RANSAC by default.
  if (a.model_columns.empty() && a.read.ignore_columns.empty()) {
    // A plain CSV with omega, phi, kappa stays a coordinate file here (its reader asks for
    // --ignore-columns): only unambiguous camera models switch solve to cameras.
    const auto format = detect_camera_model(a.model);
    if (format && *format != CameraModelFormat::kEoCsv) {
      if (*format == CameraModelFormat::kBundler) {
        throw UsageError(a.model +
                         ": a bundle.out has no image names to match the control by "
                         "(they are in list.txt); convert it to COLMAP first");
      }
      q.model_points = camera_centres(read_camera_model(a.model, *format), q.model_frame);
      if (!robust && !a.snoop && !a.no_robust && q.fixed.any()) {
        throw UsageError(a.model +
                         ": a camera model runs RANSAC by default, which does not hold parameters: "
                         "add --no-robust to fit the held model to every camera");
      }
      if (!robust && !a.snoop && !a.no_robust)
        q.adjustment.ransac_threshold_m = kCameraRansacThresholdM;
    }
  }
  const SolveReport report = run_solve(q);
  std::string transform_json;
  if (report.ok() && !a.transform_out.empty()) {
    transform_json = transform_file_to_json(make_transform_file(report));
  }
  // Every output goes to its temporary first (the JSON report streamed record by record: a
  // million points need no string of it); commit_all then renames them as one step, all or none
  // (atomic_file.hpp). A failure before that leaves every old file.
  std::vector<std::unique_ptr<AtomicOutputFile>> files;
  auto output = [&files](const std::string& path) -> std::ostream& {
    files.push_back(std::make_unique<AtomicOutputFile>(path));
    return files.back()->stream();
  };
  if (!a.html_out.empty()) output(a.html_out) << html_report(report);
  if (!a.svg_out.empty()) output(a.svg_out) << residual_map_svg(report);
  if (!a.geojson_out.empty()) output(a.geojson_out) << geojson(report);
  if (!a.json_out.empty()) write_json_report(output(a.json_out), report);
  if (!transform_json.empty()) output(a.transform_out) << transform_json;
  std::vector<AtomicOutputFile*> set;
  for (auto& f : files) set.push_back(f.get());
  commit_all(set);  // all or none
  // An output on standard output ('-') is alone there: no text report mixed into it.
  const bool stdout_taken = a.html_out == "-" || a.svg_out == "-" || a.geojson_out == "-" ||
                            a.json_out == "-" || a.transform_out == "-";
  if (!a.quiet && !stdout_taken) write_text_report(std::cout, report);  // streamed
  for (const std::string& w : report.warnings)
    std::cerr << "georient solve: WARNING: " << w << '\n';
  for (const std::string& w : hints(report)) {
    std::cerr << "georient solve: warning: " << w << '\n';
  }
  if (!report.ok()) {
    std::cerr << "georient solve: ERROR: the data cannot determine the transform: " << report.reason
              << (a.transform_out.empty() ? "" : "; no transform file written") << '\n';
    return kExitUndetermined;
  }
  return kExitOk;
}

}  // namespace

Runner add_solve_command(CLI::App& app) {
  auto args = std::make_shared<SolveArgs>();
  add_options(app, *args);
  return [args] { return run(*args); };
}

}  // namespace georient::cli
