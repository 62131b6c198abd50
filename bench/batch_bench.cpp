// Batch throughput: generates a manifest of many small solve jobs (default 10,000 jobs of 20
// points, UTM-sized control with 1 cm noise) in a temporary folder, runs run_batch() on it with
// each requested thread count, and prints jobs/s and the scaling relative to the first count.
// Results are recorded in docs/BATCH.md.
//
//   batch_bench [--jobs-count 10000] [--points 20] [--threads 1,2] [--dir DIR] [--keep]
//
// Every job does what `georient solve` does: read two CSV files, solve, write the text and JSON
// reports atomically (fsync included), so the figure includes the file system.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "georient/batch.hpp"

namespace fs = std::filesystem;

namespace {

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "unknown CPU";
}

// One job's model and control files: control = s R model + t + noise.
void write_job(const fs::path& dir, int job, int points, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-50.0, 50.0), angle(-M_PI, M_PI);
  std::normal_distribution<double> noise(0.0, 0.01);
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(0.1 * angle(rng), Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  // Blocks on a 100 x 100 grid of 200 m cells in UTM 32N, all inside the zone.
  const int column = job % 100, row = job / 100;  // integer division: the grid row
  const Eigen::Vector3d t(451000.0 + 200.0 * column, 5206000.0 + 200.0 * row, 430.0);
  std::string m = "id,x,y,z\n", c = "id,e,n,h\n";
  char buf[128];
  for (int i = 0; i < points; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), 0.2 * u(rng));
    const Eigen::Vector3d q = 20.0 * (r * p) + t;
    std::snprintf(buf, sizeof buf, "P%d,%.6f,%.6f,%.6f\n", i, p(0), p(1), p(2));
    m += buf;
    std::snprintf(buf, sizeof buf, "P%d,%.4f,%.4f,%.4f\n", i, q(0) + noise(rng), q(1) + noise(rng),
                  q(2) + noise(rng));
    c += buf;
  }
  std::ofstream(dir / ("m" + std::to_string(job) + ".csv")) << m;
  std::ofstream(dir / ("c" + std::to_string(job) + ".csv")) << c;
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // each result line survives an interrupted run
  int jobs = 10000, points = 20;
  std::vector<int> thread_counts = {1, 2};
  fs::path dir;
  bool keep = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "batch_bench: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--jobs-count") {
      jobs = std::stoi(next());
    } else if (a == "--points") {
      points = std::stoi(next());
    } else if (a == "--threads") {
      thread_counts.clear();
      std::stringstream ss(next());
      for (std::string t; std::getline(ss, t, ',');) thread_counts.push_back(std::stoi(t));
    } else if (a == "--dir") {
      dir = next();
    } else if (a == "--keep") {
      keep = true;
    } else {
      std::fprintf(stderr,
                   "usage: batch_bench [--jobs-count N] [--points N] [--threads 1,2] [--dir DIR] "
                   "[--keep]\n");
      return 2;
    }
  }
  if (dir.empty()) {
    dir = fs::temp_directory_path() / ("georient_batch_bench_" + std::to_string(getpid()));
  }
  fs::create_directories(dir / "data");

  const auto g0 = std::chrono::steady_clock::now();
  std::mt19937_64 rng(20261212);
  std::string manifest = "id,model,control,control_frame,output\n";
  for (int j = 0; j < jobs; ++j) {
    write_job(dir / "data", j, points, rng);
    // 100 output folders of 100 jobs: a realistic layout, and no huge directory.
    manifest += "job" + std::to_string(j) + ",data/m" + std::to_string(j) + ".csv,data/c" +
                std::to_string(j) + ".csv,utm:32N,out/" + std::to_string(j / 100) + "\n";
  }
  std::ofstream(dir / "manifest.csv") << manifest;
  const double gen_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - g0).count();

  const georient::Manifest m = georient::read_manifest((dir / "manifest.csv").string());
  std::printf("machine: %s, %u hardware threads\n", cpu_model().c_str(),
              std::thread::hardware_concurrency());
  std::printf("%d jobs of %d points in %s (generated in %.1f s)\n", jobs, points, dir.c_str(),
              gen_s);
  std::printf("%8s %10s %10s %8s %s\n", "threads", "seconds", "jobs/s", "scaling", "solved");
  double base = 0.0;
  for (int threads : thread_counts) {
    fs::remove_all(dir / "out");
    georient::BatchOptions o;
    o.threads = threads;
    const auto t0 = std::chrono::steady_clock::now();
    const georient::BatchResult r = georient::run_batch(m, o);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double rate = static_cast<double>(jobs) / s;
    if (base == 0.0) base = rate;
    std::printf("%8d %10.2f %10.1f %8.2f %zu/%zu\n", threads, s, rate, rate / base,
                r.count(georient::JobState::kSolved), r.results.size());
    for (const georient::JobResult& j : r.results) {
      if (j.state != georient::JobState::kSolved) {
        std::printf("  first failure: %s: %s\n", j.id.c_str(), j.message.c_str());
        break;
      }
    }
  }
  if (!keep) fs::remove_all(dir);
  return 0;
}
