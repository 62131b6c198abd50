// georient apply: map a coordinate file or a point cloud with a transform file.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <iostream>
#include <memory>

#include "cli.hpp"
#include "georient/apply_coordinates.hpp"
#include "georient/atomic_file.hpp"
#include "georient/error.hpp"
#include "georient/point_cloud.hpp"
#include "georient/transform_file.hpp"
#include "georient/workflow.hpp"

namespace georient::cli {
namespace {

struct ApplyArgs {
  std::string transform, input, output, to, input_type = "auto";
  ReadArgs read;  // coordinate files only (cli.hpp)
  int decimals = -1;
};

void add_options(CLI::App& app, ApplyArgs& a) {
  CLI::App* s = app.add_subcommand(
      "apply", "Apply a transform file to a coordinate file or a point cloud (streaming).");
  s->add_option("transform", a.transform, "Transform file written by `solve --transform-out`")
      ->required();
  s->add_option("input", a.input, "Coordinate file (id x y z ...) or point cloud (PLY, xyz, PCD)")
      ->required();
  s->add_option("output", a.output, "Output file (written atomically)")->required();
  s->add_option("--to", a.to,
                "Output frame (default: the transform's target frame), e.g. geodetic, utm:32N");
  s->add_option("--input-type", a.input_type,
                "auto (.ply, .pcd, .xyz, .pts are clouds, else coordinates), coordinates, cloud");
  add_read_options(*s, a.read, "--columns");
  s->add_option("--decimals", a.decimals,
                "Coordinate outputs: fixed decimals for lengths (lat/lon get N+5); default: the "
                "shortest decimals that read back exactly")
      ->check(CLI::Range(0, kMaxOutputDecimals));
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

int run(const ApplyArgs& a) {
  const TransformFile tf = read_transform_file(a.transform);
  const Frame source_frame = file_frame(tf.source_frame, a.transform, "source_frame");
  // The fit frame is parsed again in apply_transform; checked here so that a bad one names the
  // file.
  file_frame(tf.effective_fit_frame(), a.transform,
             tf.fit_frame.empty() ? "target_frame" : "fit_frame");
  const Frame out_frame = a.to.empty() ? file_frame(tf.target_frame, a.transform, "target_frame")
                                       : frame_option(a.to, "--to");
  std::string type = a.input_type;
  if (type == "auto") {
    const std::string e = lower_extension(a.input);
    type = (e == "ply" || e == "pcd" || e == "xyz" || e == "pts") ? "cloud" : "coordinates";
  }
  if (type == "cloud") {
    const std::int64_t n = transform_point_cloud(a.input, a.output, [&](Eigen::Matrix3Xd& xyz) {
      xyz = apply_transform(tf, out_frame, xyz);
    });
    std::cout << "georient apply: " << n << " points -> " << a.output << " ("
              << to_string(out_frame) << ")\n";
    return kExitOk;
  }
  if (type != "coordinates") throw UsageError("--input-type: unknown value '" + a.input_type + "'");
  // Streamed: a chunk of records is read, mapped and written at a time (apply_coordinates.hpp).
  CoordinateApplyOptions o;
  o.read = read_options(a.read, source_frame, a.read.columns);
  if (a.decimals >= 0) o.decimals = a.decimals;
  o.comment = "georient apply " + a.transform + " -> " + to_string(out_frame);
  AtomicOutputFile out(a.output);
  const CoordinateApplyResult r = apply_to_coordinate_file(tf, out_frame, a.input, out.stream(), o);
  out.commit();
  for (const std::string& w : r.warnings) std::cerr << "georient apply: warning: " << w << '\n';
  std::cout << "georient apply: " << r.points << " points -> " << a.output << " ("
            << to_string(out_frame) << ")\n";
  return kExitOk;
}

}  // namespace

Runner add_apply_command(CLI::App& app) {
  auto args = std::make_shared<ApplyArgs>();
  add_options(app, *args);
  return [args] { return run(*args); };
}

}  // namespace georient::cli
