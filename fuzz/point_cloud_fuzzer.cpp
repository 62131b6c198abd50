// Fuzz harness: the point-cloud reader and streamer (point_cloud.hpp).
//
// The input is written to a temporary file (the API takes paths), then read with
// read_point_cloud_xyz() and streamed with transform_point_cloud() (identity map, chunks of 3
// points so chunk boundaries are exercised) into a temporary output. Format detection is
// automatic, so PLY (all three encodings), PCD and text inputs are all reached; the seeds are
// mostly PLY. Invariants: the map sees exactly the
// points read_point_cloud_xyz() returned, in order (no point lost or invented), and an output file
// exists exactly when the call succeeded (never a half-written file).
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "fuzz_common.hpp"
#include "georient/error.hpp"
#include "georient/point_cloud.hpp"

namespace {

namespace fs = std::filesystem;

// One directory per process (libFuzzer -jobs/-fork run several processes side by side), removed
// again when the process exits normally.
struct WorkDir {
  fs::path path = fs::temp_directory_path() /
                  ("georient_fuzz_cloud_" + std::to_string(static_cast<long>(getpid())));
  WorkDir() { fs::create_directories(path); }
  ~WorkDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  WorkDir(const WorkDir&) = delete;
  WorkDir& operator=(const WorkDir&) = delete;
};

const fs::path& work_dir() {
  static const WorkDir dir;
  return dir.path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using georient::fuzz::fuzz_invariant;
  const fs::path in_path = work_dir() / "in.ply";
  const fs::path out_path = work_dir() / "out.ply";
  {
    std::ofstream f(in_path, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    fuzz_invariant(static_cast<bool>(f), "cannot write the temporary input");
  }
  std::error_code ec;
  fs::remove(out_path, ec);

  Eigen::Matrix3Xd read;
  bool read_ok = false;
  try {
    read = georient::read_point_cloud_xyz(in_path.string());
    read_ok = true;
  } catch (const georient::Error&) {
  }

  Eigen::Index seen = 0;
  bool order_ok = true;
  georient::PointCloudOptions options;
  options.chunk_size = 3;
  try {
    const georient::PointCloudResult result = georient::transform_point_cloud(
        in_path.string(), out_path.string(),
        [&](georient::PointCloudChunk& chunk) {
          const Eigen::Matrix3Xd& xyz = chunk.xyz;
          if (read_ok) {
            for (Eigen::Index j = 0; j < xyz.cols(); ++j) {
              const Eigen::Index k = seen + j;
              // NaN-safe comparison: both NaN counts as equal here.
              if (k >= read.cols() || !((xyz.col(j).array() == read.col(k).array()) ||
                                        (xyz.col(j).array().isNaN() && read.col(k).array().isNaN()))
                                           .all()) {
                order_ok = false;
              }
            }
          }
          seen += xyz.cols();
        },
        options);
    // PCD "no return" points are written but not mapped (and not returned by the reader).
    fuzz_invariant(result.points - result.no_return == seen,
                   "transform_point_cloud's count differs from the points mapped");
    fuzz_invariant(fs::exists(out_path), "success but no output file");
    if (read_ok) {
      fuzz_invariant(order_ok && seen == read.cols(),
                     "transform_point_cloud and read_point_cloud_xyz disagree on the points");
    }
  } catch (const georient::Error&) {
    fuzz_invariant(!fs::exists(out_path), "an output file was left after an error");
  }
  return 0;
}
