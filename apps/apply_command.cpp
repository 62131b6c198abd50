// georient apply: map a coordinate file or a point cloud with a transform file.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "cli.hpp"
#include "georient/apply_coordinates.hpp"
#include "georient/atomic_file.hpp"
#include "georient/cloud_map.hpp"
#include "georient/error.hpp"
#include "georient/point_cloud.hpp"
#include "georient/pose_map.hpp"
#include "georient/transform_exchange.hpp"
#include "georient/transform_file.hpp"
#include "georient/workflow.hpp"

namespace georient::cli {
namespace {

struct ApplyArgs {
  std::string transform, input, output, to, input_type = "auto", output_type;
  ReadArgs read;  // coordinate files only (cli.hpp)
  int decimals = -1;
  bool sigma = false;
  std::vector<std::string> grid_dirs;
};

void add_options(CLI::App& app, ApplyArgs& a) {
  CLI::App* s = app.add_subcommand(
      "apply", "Apply a transform file to a coordinate file or a point cloud (streaming).");
  s->add_option("transform", a.transform,
                "Transform file written by `solve --transform-out`, or a 4x4 matrix text file "
                "(CloudCompare, PDAL, COLMAP; see `georient transform`)")
      ->required();
  s->add_option("input", a.input,
                "Coordinate file (id x y z ...) or point cloud (PLY, PCD, LAS, text .xyz/.pts)")
      ->required();
  s->add_option("output", a.output, "Output file (written atomically)")->required();
  s->add_option("--to", a.to,
                "Output frame (default: the transform's target frame), e.g. geodetic, utm:32N, "
                "or any CRS (EPSG:2056+5728, PROJ string, WKT, PROJJSON, @FILE): a datum change "
                "goes through PROJ, never a ballpark");
  add_grid_dir_option(*s, a.grid_dirs);
  s->add_option("--input-type", a.input_type,
                "auto (camera models: a COLMAP folder, bundle.out, an exterior-orientation table "
                "by its header; clouds: PLY, PCD and LAS by their first bytes, and .ply .pcd .las "
                ".xyz .pts files; else coordinates; LAZ is refused), coordinates, cloud, model, "
                "colmap-text, colmap-bin, bundler, pix4d, metashape, eo-csv");
  s->add_option("--output-type", a.output_type,
                "Point-cloud output format (default: from the output's extension: .ply keeps a PLY "
                "input's encoding, else binary little endian; .pcd keeps a PCD input's, else "
                "binary; .las LAS; .xyz .txt .pts text; .csv comma-separated text): las, ply, pcd, "
                "xyz, text, csv, ply_ascii, ply_binary_little_endian, ply_binary_big_endian, "
                "pcd_ascii, pcd_binary (ply and pcd keep a PLY / PCD input's encoding). Camera "
                "models (default: a folder is COLMAP in the input's encoding, .out Bundler, .txt "
                "and .csv the input's table or pix4d / eo-csv): colmap-text, colmap-bin, bundler, "
                "pix4d, metashape, eo-csv");
  add_read_options(*s, a.read, "--columns");
  s->add_option("--decimals", a.decimals,
                "Coordinate outputs: fixed decimals for lengths (lat/lon get N+5); default: the "
                "shortest decimals that read back exactly")
      ->check(CLI::Range(0, kMaxOutputDecimals));
  s->add_flag("--sigma", a.sigma,
              "Coordinate files: add each point's standard deviations and correlations "
              "(sigma_*, r_*_* columns, output-frame axes) propagated from the adjustment's "
              "parameter covariance in the transform file (solve --refine writes it)");
}

// The cloud writer asked for: a format, or PLY / PCD keeping a PLY / PCD input's encoding.
struct CloudOutput {
  PointCloudFormat format = PointCloudFormat::kAuto;
  enum class Keep { kNone, kPly, kPcd } keep = Keep::kNone;
};

CloudOutput cloud_output(const ApplyArgs& a, const std::string& extension) {
  using Keep = CloudOutput::Keep;
  if (!a.output_type.empty()) {
    if (a.output_type == "laz") {
      throw UsageError(
          "--output-type laz: LAZ is not supported (Debian 12 packages no LASzip); "
          "use las");
    }
    if (a.output_type == "ply") return {PointCloudFormat::kAuto, Keep::kPly};
    if (a.output_type == "pcd") return {PointCloudFormat::kAuto, Keep::kPcd};
    if (a.output_type == "xyz") return {PointCloudFormat::kText, Keep::kNone};
    if (a.output_type == "pcd_binary_compressed") {
      throw UsageError(
          "--output-type pcd_binary_compressed: PCD binary_compressed is not supported (use "
          "pcd_binary or pcd_ascii)");
    }
    const auto f = point_cloud_format_from_name(a.output_type);
    if (!f) {
      throw UsageError("--output-type: unknown value '" + a.output_type +
                       "' (las, ply, pcd, xyz, text, csv, ply_ascii, "
                       "ply_binary_little_endian, ply_binary_big_endian, pcd_ascii, pcd_binary)");
    }
    return {*f, Keep::kNone};
  }
  if (extension == "ply") return {PointCloudFormat::kAuto, Keep::kPly};
  if (extension == "pcd") return {PointCloudFormat::kAuto, Keep::kPcd};
  if (extension == "xyz" || extension == "txt" || extension == "pts") {
    return {PointCloudFormat::kText, Keep::kNone};
  }
  if (extension == "csv") return {PointCloudFormat::kCsv, Keep::kNone};
  if (extension == "las") return {PointCloudFormat::kLas, Keep::kNone};
  if (extension == "laz") {
    throw UsageError(a.output +
                     ": LAZ is not supported (Debian 12 packages no LASzip): write .las");
  }
  throw UsageError(a.output + ": cannot tell the point-cloud format from the extension " +
                   (extension.empty() ? std::string("(none)") : "'." + extension + "'") +
                   ": use .las, .ply, .pcd, .xyz, .txt, .pts or .csv, or --output-type");
}

PointCloudFormat resolve_cloud_output(const CloudOutput& o, const std::string& input) {
  if (o.keep == CloudOutput::Keep::kNone) return o.format;
  const PointCloudFormat in = detect_point_cloud_format(input);
  if (o.keep == CloudOutput::Keep::kPly) {
    return in == PointCloudFormat::kPlyAscii || in == PointCloudFormat::kPlyBinaryBigEndian
               ? in
               : PointCloudFormat::kPlyBinaryLittleEndian;
  }
  return in == PointCloudFormat::kPcdAscii ? in : PointCloudFormat::kPcdBinary;
}

// LAS output: the output frame's CRS as a WKT VLR, and 0.1 mm (1e-9 degree) resolution.
void las_options(const Frame& out_frame, PointCloudOptions& options) {
  options.las_crs_wkt = frame_wkt(out_frame);
  const FrameDescription d = describe_frame(out_frame);
  for (std::size_t k = 0; k < 3 && k < d.axes.size(); ++k) {
    if (d.axes[k].unit.find("degree") != std::string::npos) options.las_resolution[k] = 1e-9;
  }
  if (options.las_crs_wkt.empty()) {
    std::cerr << "georient apply: note: the output frame " << frame_label(out_frame)
              << " has no CRS a LAS file can record: the output has no CRS record\n";
  }
}

// LAS stores geographic coordinates as X = longitude, Y = latitude (the LAS specification and
// every LAS tool), whatever axis order the CRS declares. A frame whose first axis is not a
// longitude but which has angular axes (georient's geodetic frame: latitude first; EPSG:4979)
// would put latitudes in X, which other tools read as longitudes: refused, not guessed.
void refuse_las_latitude_first(const Frame& frame, const std::string& path, const char* what) {
  const FrameDescription d = describe_frame(frame);
  bool angular = false;
  for (const AxisDescription& axis : d.axes) {
    angular = angular || axis.unit.find("degree") != std::string::npos;
  }
  if (!angular || d.axes.empty()) return;
  std::string first = d.axes[0].name;
  std::transform(first.begin(), first.end(), first.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (first.find("longitude") != std::string::npos) return;
  throw UsageError(path + ": a LAS " + what + " in " + frame_label(frame) + " (first axis '" +
                   d.axes[0].name +
                   "'): LAS holds geographic coordinates as X = longitude, Y = latitude, and "
                   "georient does not reorder axes; use a projected CRS (e.g. utm:32N, "
                   "EPSG:25832) or ecef, or a longitude-first CRS (OGC:CRS84h)");
}

// The input's magic bytes, or kNone when it cannot be opened (its reader then says why).
FileMagic input_magic(const std::string& path) {
  try {
    return sniff_file_magic(path);
  } catch (const Error&) {
    return FileMagic::kNone;
  }
}

std::string lower_extension(const std::string& path) {
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || path.find('/', dot) != std::string::npos) return {};
  std::string e = path.substr(dot + 1);
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

// A frame named inside the transform file: a bad one is bad input (exit 1), naming file and key.
Frame file_frame(const std::string& spec, const std::string& path, const char* key) {
  try {
    return parse_frame(spec);
  } catch (const Error& e) {
    throw Error(path + ": key \"" + key + "\": " + e.what());
  }
}

// A camera model (pose_map.hpp) by --input-type or, for auto, by what the input is; nullopt for
// coordinates and clouds. Coordinate-reader options ask for a coordinate file.
std::optional<std::optional<CameraModelFormat>> camera_model_input(const ApplyArgs& a) {
  if (a.input_type == "model") return std::optional<CameraModelFormat>();
  if (const auto f = camera_model_format_from_name(a.input_type)) return f;
  if (a.input_type != "auto" || !a.read.columns.empty() || !a.read.ignore_columns.empty()) {
    return std::nullopt;
  }
  if (const auto f = detect_camera_model(a.input)) return f;
  return std::nullopt;
}

int run_camera_model(const ApplyArgs& a, std::optional<CameraModelFormat> format) {
  std::optional<CameraModelFormat> out_format;
  if (!a.output_type.empty()) {
    out_format = camera_model_format_from_name(a.output_type);
    if (!out_format) {
      throw UsageError("--output-type " + a.output_type +
                       ": not a camera-model format (colmap-text, colmap-bin, bundler, pix4d, "
                       "metashape, eo-csv)");
    }
  }
  if (a.sigma) {
    throw UsageError(a.input +
                     " is a camera model: --sigma applies to coordinate files (the propagated "
                     "precision of camera poses is not computed)");
  }
  if (a.decimals >= 0 || a.read.decimal_comma || !a.read.columns.empty()) {
    throw UsageError(a.input +
                     " is a camera model: --decimals, --decimal-comma and --columns "
                     "apply to coordinate files");
  }
  use_grid_dirs(a.grid_dirs);
  const TransformFile tf = read_transform_input(a.transform);
  const Frame out_frame = a.to.empty() ? file_frame(tf.target_frame, a.transform, "target_frame")
                                       : frame_option(a.to, "--to");
  const CameraModelApplyResult r =
      apply_to_camera_model(tf, a.transform, out_frame, a.input, a.output, format, out_format);
  std::cout << "georient apply: " << r.summary.images << " cameras, " << r.summary.points
            << " points -> " << a.output << " (" << frame_label(out_frame) << ", "
            << camera_model_format_name(r.output_format) << ")";
  if (r.summary.unposed > 0) std::cout << "; " << r.summary.unposed << " unposed cameras copied";
  if (r.summary.grid) std::cout << "; orientations relative to grid north";
  std::cout << "\n";
  return kExitOk;
}

// The PROJ operations an apply used and the output's height system, on stdout: a CRS
// conversion or datum change is never silent.
void print_operations(const TransformFile& tf, const Frame& out, std::int64_t points) {
  if (out.kind == FrameKind::kLocal) return;
  std::cout << "georient apply: output heights: " << describe_frame(out).height_system << "\n";
  const Frame fit = parse_frame(tf.effective_fit_frame());
  if (points == 0 || fit.kind == FrameKind::kLocal) return;
  auto print = [](const CoordinateOperation& op) {
    std::ostringstream accuracy;
    // Worded as the solve report words it (report.cpp accuracy_text).
    if (op.accuracy_m && (*op.accuracy_m > 0.0 || op.datum_change)) {
      accuracy << *op.accuracy_m << " m";
    } else {
      accuracy << (op.datum_change ? "unknown (PROJ states none)" : "exact (conversions only)");
    }
    std::cout << "georient apply: PROJ op " << op.source << " -> " << op.target << ": " << op.name
              << "; accuracy " << accuracy.str() << "\n  " << op.pipeline << "\n";
    for (const std::string& n : op.notes) std::cout << "georient apply: note: " << n << "\n";
  };
  // Cached by the run: the operation the points went through.
  if (needs_datum_change(fit, out)) {
    print(datum_operation(fit, out, to_ecef(fit, Eigen::Vector3d::Zero())));
  }
  if (out.kind == FrameKind::kCrs) print(crs_operation(out));
}

int run(const ApplyArgs& a) {
  check_outputs({{"the transform", a.transform}, {"the input", a.input}},
                {{"the output", a.output}}, false);
  // Camera models first: one branch into the library (pose_map.hpp).
  if (const auto model = camera_model_input(a)) return run_camera_model(a, *model);
  // Usage errors first, before anything is read: an output type no writer exists for.
  const std::string out_extension = lower_extension(a.output);
  if (a.input_type != "auto" && a.input_type != "cloud" && a.input_type != "coordinates") {
    throw UsageError("--input-type: unknown value '" + a.input_type + "'");
  }
  // Binary formats are recognised by their first bytes, whatever the name or --input-type.
  const FileMagic magic = input_magic(a.input);
  std::string type = a.input_type;
  if (type == "auto") {
    const std::string e = lower_extension(a.input);
    type = (magic != FileMagic::kNone || e == "ply" || e == "pcd" || e == "las" || e == "xyz" ||
            e == "pts")
               ? "cloud"
               : "coordinates";
  } else if (type == "coordinates" && magic != FileMagic::kNone) {
    throw Error(a.input + ": is a " +
                (magic == FileMagic::kPly   ? "PLY"
                 : magic == FileMagic::kPcd ? "PCD"
                                            : "LAS") +
                " point cloud (by its first bytes), not a coordinate file (--input-type "
                "coordinates)");
  }
  std::optional<CloudOutput> cloud_out;
  if (type == "cloud") {
    cloud_out = cloud_output(a, out_extension);
    // Options of the coordinate reader and writer would be ignored for a cloud: say so.
    for (const auto& [given, name] :
         {std::pair{!a.read.columns.empty(), "--columns"},
          std::pair{!a.read.ignore_columns.empty(), "--ignore-columns"},
          std::pair{a.read.decimal_comma, "--decimal-comma"},
          std::pair{a.decimals >= 0, "--decimals"}, std::pair{a.sigma, "--sigma"}}) {
      if (given) {
        throw UsageError(std::string(name) + " applies to coordinate files; " + a.input +
                         " is read as a point cloud");
      }
    }
  } else if (!a.output_type.empty()) {
    throw UsageError("--output-type applies to point clouds only");
  }

  use_grid_dirs(a.grid_dirs);
  const TransformFile tf = read_transform_input(a.transform);
  const Frame source_frame = file_frame(tf.source_frame, a.transform, "source_frame");
  // The fit frame is parsed again in apply_transform; checked here so that a bad one names the
  // file.
  file_frame(tf.effective_fit_frame(), a.transform,
             tf.fit_frame.empty() ? "target_frame" : "fit_frame");
  const Frame out_frame = a.to.empty() ? file_frame(tf.target_frame, a.transform, "target_frame")
                                       : frame_option(a.to, "--to");
  if (a.sigma && !tf.covariance) {
    throw Error(a.transform +
                ": --sigma: no \"covariance\" in this transform file (it comes from a solve "
                "with an adjustment: solve --refine, --snoop or --robust with --transform-out)");
  }
  if (cloud_out) {
    const CloudMap map(tf, out_frame);
    PointCloudOptions options;
    options.output_format = resolve_cloud_output(*cloud_out, a.input);
    if (input_magic(a.input) == FileMagic::kLas) {
      refuse_las_latitude_first(source_frame, a.input, "input");
    }
    if (options.output_format == PointCloudFormat::kLas) {
      refuse_las_latitude_first(out_frame, a.output, "output");
      las_options(out_frame, options);
    }
    const PointCloudResult r = transform_point_cloud(
        a.input, a.output, [&](PointCloudChunk& chunk) { map(chunk); }, options);
    std::cout << "georient apply: " << r.points << " points -> " << a.output << " ("
              << frame_label(out_frame) << ", " << point_cloud_format_name(r.output_format) << ")";
    if (!r.normals.empty()) std::cout << "; normals " << r.normals << " mapped";
    if (r.no_return > 0) {
      std::cout << "; " << r.no_return << " NaN \"no return\" points kept as NaN";
    }
    std::cout << "\n";
    print_operations(tf, out_frame, r.points);
    for (const std::string& n : r.notes) std::cerr << "georient apply: note: " << n << "\n";
    if (r.unnamed_columns >= 3) {
      std::cerr << "georient apply: note: " << a.input << " has " << 3 + r.unnamed_columns
                << " columns and no header line: the columns after x y z were copied unchanged "
                   "(a header line such as \"x y z nx ny nz\" names normals, which are then "
                   "rotated)\n";
    }
    return kExitOk;
  }
  // Streamed: a chunk of records is read, mapped and written at a time (apply_coordinates.hpp).
  CoordinateApplyOptions o;
  o.read = read_options(a.read, source_frame, a.read.columns);
  if (a.decimals >= 0) o.decimals = a.decimals;
  o.sigma = a.sigma;
  o.comment = "georient apply " + a.transform + " -> " + frame_label(out_frame);
  AtomicOutputFile out(a.output);
  const CoordinateApplyResult r = apply_to_coordinate_file(tf, out_frame, a.input, out.stream(), o);
  out.commit();
  for (const std::string& w : r.warnings) std::cerr << "georient apply: warning: " << w << '\n';
  std::cout << "georient apply: " << r.points << " points -> " << a.output << " ("
            << frame_label(out_frame) << ")\n";
  print_operations(tf, out_frame, r.points);
  return kExitOk;
}

}  // namespace

Runner add_apply_command(CLI::App& app) {
  auto args = std::make_shared<ApplyArgs>();
  add_options(app, *args);
  return [args] { return run(*args); };
}

}  // namespace georient::cli
