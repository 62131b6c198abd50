// georient batch: run the solve jobs of a manifest in parallel (batch.hpp does the work).
#include <signal.h>  // NOLINT(modernize-deprecated-headers): POSIX sigaction
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <thread>

#include "cli.hpp"
#include "georient/atomic_file.hpp"
#include "georient/batch.hpp"
#include "georient/error.hpp"

namespace georient::cli {
namespace {

struct BatchArgs {
  std::string manifest, shard, summary;
  int jobs = 0;
  bool resume = false, quiet = false;
  std::vector<std::string> grid_dirs;
};

// Every report and summary of the run against every input of it (check_outputs).
void check_batch_outputs(const std::string& manifest_path, const Manifest& manifest,
                         const Shard& shard, const std::string& stem) {
  std::vector<NamedPath> inputs{{"the manifest", manifest_path}}, outputs;
  for (const BatchJob& job : manifest.jobs) {
    if (!in_shard(job.index, shard)) continue;
    inputs.push_back({"the model of job " + job.id, job.request.model_path});
    inputs.push_back({"the control of job " + job.id, job.request.control_path});
    outputs.push_back({"the text report of job " + job.id, job.text_report_path()});
    outputs.push_back({"the JSON report of job " + job.id, job.json_report_path()});
  }
  outputs.push_back({"the summary", stem + ".csv"});
  outputs.push_back({"the summary", stem + ".json"});
  check_outputs(inputs, outputs, false);
}

void add_options(CLI::App& app, BatchArgs& a) {
  CLI::App* s = app.add_subcommand(
      "batch",
      "Run the solve jobs of a manifest (CSV, docs/BATCH.md) in parallel: reports per job, "
      "a summary for all.");
  s->add_option("manifest", a.manifest,
                "Manifest CSV: id,model,control[,model_frame,control_frame,fit_frame,kind,method,"
                "scale,weights,check,output]; paths relative to its folder")
      ->required();
  s->add_option("--jobs,-j", a.jobs, "Parallel jobs (threads); default: all cores")
      ->check(CLI::NonNegativeNumber);
  s->add_flag("--resume", a.resume,
              "Skip jobs whose reports exist (a finished earlier run); their rows are read back");
  s->add_option("--shard", a.shard,
                "K/N: run only the jobs with 0-based index i, i % N == K-1 (cluster arrays)");
  s->add_option("--summary", a.summary,
                "Summary path without extension; writes .csv and .json (default: next to the "
                "manifest, MANIFEST-summary[-shard-K-of-N])");
  s->add_flag("--quiet", a.quiet, "No progress or per-job log lines");
  add_grid_dir_option(*s, a.grid_dirs);
}

std::string default_summary_stem(const std::string& manifest, const Shard& shard) {
  const std::filesystem::path p(manifest);
  std::string stem = (p.parent_path() / p.stem()).string() + "-summary";
  if (shard.count > 1) {
    stem += "-shard-" + std::to_string(shard.index) + "-of-" + std::to_string(shard.count);
  }
  return stem;
}

int run(const BatchArgs& a) {
  use_grid_dirs(a.grid_dirs);
  Shard shard;
  if (!a.shard.empty()) {
    try {
      shard = parse_shard(a.shard);
    } catch (const Error& e) {
      throw UsageError(std::string("--shard: ") + e.what());
    }
  }
  const std::string stem = a.summary.empty() ? default_summary_stem(a.manifest, shard) : a.summary;
  if (a.summary == "-") throw UsageError("--summary: names two files (.csv, .json), not '-'");
  check_outputs({{"the manifest", a.manifest}},
                {{"the summary", stem + ".csv"}, {"the summary", stem + ".json"}}, false);
  const Manifest manifest = read_manifest(a.manifest);  // a manifest error: exit 1, no job run
  check_batch_outputs(a.manifest, manifest, shard, stem);
  // Held to the end of the run: a second run writing the same reports is refused (exit 2).
  std::unique_ptr<BatchOutputLock> lock;
  try {
    lock = lock_batch_outputs(manifest, shard, {stem + ".csv", stem + ".json"});
  } catch (const BatchLockedError& e) {
    throw UsageError(e.what());
  }
  if (a.resume) remove_stale_temporaries(std::filesystem::path(stem).parent_path().string());

  // A closed pipe (`batch ... 2>&1 | head`) must not end the batch before its summaries: SIGPIPE
  // is ignored, and a failed progress write (EPIPE) only stops the progress lines.
  struct sigaction ignore {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  sigaction(SIGPIPE, &ignore, nullptr);
  bool progress_broken = false;
  const bool tty = isatty(fileno(stderr)) != 0;
  const auto start = std::chrono::steady_clock::now();
  auto last_draw = start - std::chrono::seconds(1);
  std::size_t failed = 0;
  BatchOptions options;
  options.threads = a.jobs;
  options.resume = a.resume;
  options.shard = shard;
  if (!a.quiet) {
    // Called under the library's mutex: no locking here.
    options.progress = [&](const JobResult& r, std::size_t done, std::size_t total) {
      if (r.state != JobState::kSolved) ++failed;
      if (progress_broken) return;
      if (std::ferror(stderr)) {
        progress_broken = true;  // the reader went away: stop printing, keep working
        return;
      }
      const auto now = std::chrono::steady_clock::now();
      if (tty) {
        // One redrawn line, at most ten times a second (and at the end), plus failures.
        if (r.state != JobState::kSolved) {
          std::fprintf(stderr, "\r\033[Kgeorient batch: %s: %s: %s\n", r.id.c_str(),
                       r.status.c_str(), r.message.c_str());
        }
        if (done == total || now - last_draw >= std::chrono::milliseconds(100) ||
            r.state != JobState::kSolved) {
          last_draw = now;
          const double s = std::chrono::duration<double>(now - start).count();
          std::fprintf(stderr,
                       "\r\033[Kgeorient batch: %zu/%zu jobs (%.0f%%), %zu failed, %.1f jobs/s",
                       done, total, 100.0 * static_cast<double>(done) / static_cast<double>(total),
                       failed, s > 0 ? static_cast<double>(done) / s : 0.0);
          if (done == total) std::fputc('\n', stderr);
        }
      } else {
        std::fprintf(stderr, "georient batch: [%zu/%zu] %s %s%s%s%s\n", done, total, r.id.c_str(),
                     r.status.c_str(), r.resumed ? " (resumed)" : "", r.message.empty() ? "" : ": ",
                     r.message.c_str());
      }
    };
  }
  // Signals: georient.cpp's handlers remove the temporaries of the reports being written; the
  // finished reports stay, so `--resume` continues where the batch stopped.
  const BatchResult result = run_batch(manifest, options);
  write_files_atomically(
      {{stem + ".csv", format_summary_csv(result)}, {stem + ".json", format_summary_json(result)}});
  const std::size_t errors = result.count(JobState::kError);
  const std::size_t undetermined = result.count(JobState::kUndetermined);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "georient batch: " << result.results.size() << " jobs";
  if (shard.count > 1) {
    std::cout << " (shard " << shard.index << "/" << shard.count << " of " << result.manifest_jobs
              << ")";
  }
  std::cout << ": " << result.count(JobState::kSolved) << " solved, " << undetermined
            << " undetermined, " << errors << " error";
  if (result.resumed() > 0) std::cout << "; " << result.resumed() << " resumed";
  std::printf("; %.1f s\n", seconds);
  std::cout << "georient batch: summary " << stem << ".csv, " << stem << ".json\n";
  if (errors > 0) return kExitBadInput;
  if (undetermined > 0) return kExitUndetermined;
  return kExitOk;
}

}  // namespace

Runner add_batch_command(CLI::App& app) {
  auto args = std::make_shared<BatchArgs>();
  add_options(app, *args);
  return [args] { return run(*args); };
}

}  // namespace georient::cli
