// Google Benchmark of every closed form against Eigen::umeyama and a plain streaming read.
//
// For N in {4, 10, 100, 1e3, 1e4, 1e6}: noise-free corresponding points (source uniform in the
// 2x2x2 cube, target = R source + t with a random rotation and t in [-10, 10]^3), then
//   stream/N        sum of every coordinate of source and target (the memory-bandwidth floor),
//   moments/N       georient::compute_moments (the one pass shared by every method),
//   umeyama/N       Eigen::umeyama(source, target, false) (rigid, like the georient methods),
//   solve/METHOD/N  georient::solve(METHOD, source, target): a full solve from the points,
//                   with every number of Diagnostics,
//   status_only/METHOD/N  the same with SolveOptions::diagnostics = false (status, reason and
//                   transform, as inside RANSAC or ICP loops),
//   moments_kernel/KERNEL/N  compute_moments through each loop available here (portable,
//                   avx2_fma, avx512; detail::MomentsKernel), N in {4, 8, .., 1e3, 1e6}.
// Every benchmark reports items_per_second (solves per second) and, for the solvers, the
// rotation error (rad) and translation error of that very problem against the truth, so the
// accuracy is checked inside the same run (rot_err, t_err counters; a solver whose error exceeds
// 1e-9 is marked as an error). After the run a table of CPU-time ratios is printed:
//   fit/stream (target at N = 1e6: <= 1.5), umeyama/fit (targets: >= 10 at 1e6, >= 4 at N = 4).
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "experiment_common.hpp"
#include "georient/closed_form.hpp"
#include "georient/moments.hpp"

using namespace georient;

namespace {

struct Problem {
  Eigen::Matrix3Xd source, target;
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;
};

const Problem& problem(Eigen::Index n) {
  static std::map<Eigen::Index, std::unique_ptr<Problem>> cache;
  auto& slot = cache[n];
  if (!slot) {
    std::mt19937_64 rng(42 + static_cast<std::uint64_t>(n));
    slot = std::make_unique<Problem>();
    slot->source = bench::cube_points(n, Eigen::Vector3d::Ones(), rng);
    slot->rotation = bench::random_quaternion(rng).toRotationMatrix();
    std::uniform_real_distribution<double> ut(-10.0, 10.0);
    slot->translation << ut(rng), ut(rng), ut(rng);
    slot->target = (slot->rotation * slot->source).colwise() + slot->translation;
  }
  return *slot;
}

void report_error(benchmark::State& state, const Problem& p, const Eigen::Matrix3d& r,
                  const Eigen::Vector3d& t) {
  const double rot_err = rotation_angle_between(r, p.rotation);
  const double t_err = (t - p.translation).norm();
  state.counters["rot_err"] = rot_err;
  state.counters["t_err"] = t_err;
  if (!(rot_err < 1e-9 && t_err < 1e-9)) state.SkipWithError("inaccurate result");
}

void bm_stream(benchmark::State& state, Eigen::Index n) {
  const Problem& p = problem(n);
  for ([[maybe_unused]] auto _ : state) {
    double sum = p.source.sum() + p.target.sum();
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations());
  state.SetBytesProcessed(state.iterations() * 48 * n);
}

void bm_moments(benchmark::State& state, Eigen::Index n) {
  const Problem& p = problem(n);
  for ([[maybe_unused]] auto _ : state) {
    PointMoments m = compute_moments(p.source, p.target);
    benchmark::DoNotOptimize(m);
  }
  state.SetItemsProcessed(state.iterations());
  state.SetBytesProcessed(state.iterations() * 48 * n);
}

// compute_moments through one given loop (detail::MomentsKernel), to compare them in one run.
void bm_moments_kernel(benchmark::State& state, detail::MomentsKernel kernel, Eigen::Index n) {
  const Problem& p = problem(n);
  for ([[maybe_unused]] auto _ : state) {
    PointMoments m = detail::compute_moments(p.source, p.target, kernel);
    benchmark::DoNotOptimize(m);
  }
  state.SetItemsProcessed(state.iterations());
  state.SetBytesProcessed(state.iterations() * 48 * n);
}

void bm_umeyama(benchmark::State& state, Eigen::Index n) {
  const Problem& p = problem(n);
  Eigen::Matrix4d m;
  for ([[maybe_unused]] auto _ : state) {
    m = Eigen::umeyama(p.source, p.target, false);
    benchmark::DoNotOptimize(m);
  }
  state.SetItemsProcessed(state.iterations());
  report_error(state, p, m.topLeftCorner<3, 3>(), m.topRightCorner<3, 1>());
}

void bm_solve(benchmark::State& state, Method method, Eigen::Index n, bool diagnostics) {
  const Problem& p = problem(n);
  SolveOptions options;
  options.diagnostics = diagnostics;
  Estimate e;
  for ([[maybe_unused]] auto _ : state) {
    e = solve(method, p.source, p.target, options);
    benchmark::DoNotOptimize(e);
  }
  state.SetItemsProcessed(state.iterations());
  if (!e.ok()) {
    state.SkipWithError(("status " + std::string(status_name(e.status))).c_str());
    return;
  }
  report_error(state, p, e.affine.linear, e.affine.translation);
}

// Console output as usual, plus the ratio table at the end.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.error_occurred) continue;
      std::string name = run.benchmark_name();
      const bool median = run.run_type == Run::RT_Aggregate && run.aggregate_name == "median";
      if (median) {
        name = name.substr(0, name.size() - std::string("_median").size());
      } else if (run.run_type != Run::RT_Iteration || medians_.count(name) != 0) {
        continue;  // with --benchmark_repetitions the median wins over the single runs
      }
      if (median) medians_.insert(name);
      // CPU time: on a shared machine wall time includes the other processes' share.
      times_[name] = run.GetAdjustedCPUTime();
      const auto it = run.counters.find("rot_err");
      if (it != run.counters.end()) rot_err_[name] = it->second.value;
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    const detail::MomentsCalibration& c = detail::moments_calibration();
    std::printf(
        "\nmoments kernel for N >= 2^18: %s (calibration over %lld points: avx2_fma %.3g ms, "
        "avx512 %.3g ms)\n",
        detail::moments_kernel_name(c.large), static_cast<long long>(c.points), c.avx2_ns * 1e-6,
        c.avx512_ns * 1e-6);
    std::printf(
        "\nRatios of CPU times (same run). time/stream: this benchmark over the streaming "
        "read; umeyama/this: Eigen::umeyama over this benchmark.\n");
    std::printf("%-30s %10s %14s %14s %14s %12s\n", "benchmark", "N", "time/stream", "umeyama/this",
                "solves/s", "rot_err");
    for (Eigen::Index n : sizes()) {
      const std::string suffix = "/" + std::to_string(n);
      const double stream = lookup("stream" + suffix);
      const double umeyama = lookup("umeyama" + suffix);
      std::vector<std::string> names = {"moments", "umeyama"};
      for (const char* kind : {"solve/", "status_only/"}) {
        for (Method m : all_methods()) names.push_back(kind + std::string(method_name(m)));
      }
      for (const std::string& name : names) {
        const double t = lookup(name + suffix);
        if (t <= 0) continue;
        const auto err = rot_err_.find(name + suffix);
        std::printf("%-30s %10lld %14.3f %14.2f %14.4g %12.3g\n", name.c_str(),
                    static_cast<long long>(n), stream > 0 ? t / stream : 0.0,
                    umeyama > 0 ? umeyama / t : 0.0, 1e9 / t,
                    err == rot_err_.end() ? 0.0 : err->second);
      }
    }
  }
  static const std::vector<Eigen::Index>& sizes() {
    static const std::vector<Eigen::Index> s = {4, 10, 100, 1000, 10000, 1000000};
    return s;
  }

 private:
  double lookup(const std::string& name) const {
    const auto it = times_.find(name);
    return it == times_.end() ? -1.0 : it->second;
  }
  std::map<std::string, double> times_;
  std::map<std::string, double> rot_err_;
  std::set<std::string> medians_;
};

}  // namespace

int main(int argc, char** argv) {
  for (Eigen::Index n : RatioReporter::sizes()) {
    const std::string suffix = "/" + std::to_string(n);
    benchmark::RegisterBenchmark(("stream" + suffix).c_str(), bm_stream, n);
    benchmark::RegisterBenchmark(("moments" + suffix).c_str(), bm_moments, n);
    benchmark::RegisterBenchmark(("umeyama" + suffix).c_str(), bm_umeyama, n);
    for (Method m : all_methods()) {
      benchmark::RegisterBenchmark((std::string("solve/") + method_name(m) + suffix).c_str(),
                                   bm_solve, m, n, true);
    }
    for (Method m : all_methods()) {
      benchmark::RegisterBenchmark((std::string("status_only/") + method_name(m) + suffix).c_str(),
                                   bm_solve, m, n, false);
    }
  }
  for (detail::MomentsKernel kernel :
       {detail::MomentsKernel::kPortable, detail::MomentsKernel::kAvx2Fma,
        detail::MomentsKernel::kAvx512}) {
    if (!detail::moments_kernel_available(kernel)) continue;
    for (Eigen::Index n : {4, 8, 16, 32, 64, 100, 1000, 10000, 100000, 1000000}) {
      benchmark::RegisterBenchmark((std::string("moments_kernel/") +
                                    detail::moments_kernel_name(kernel) + "/" + std::to_string(n))
                                       .c_str(),
                                   bm_moments_kernel, kernel, static_cast<Eigen::Index>(n));
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
