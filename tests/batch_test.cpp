// Tests of batch.hpp: manifests, the thread pool, failures, resume and shards, on small
// generated data sets in a temporary folder.
#include "georient/batch.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>

#include "georient/error.hpp"
#include "georient/transform_file.hpp"
#include "georient/workflow.hpp"
#include "test_util.hpp"

namespace georient {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_file(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// A fresh folder per test, removed afterwards.
class BatchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("georient_batch_test_" + std::to_string(getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Writes data/<name>_model.csv and data/<name>_control.csv: n points in a 100 m cube mapped by
  // control = s R model + t (t at UTM-like magnitude) plus Gaussian noise of `sigma` metres.
  void write_pair(const std::string& name, std::uint64_t seed, int n, double scale, double sigma,
                  bool collinear = false) {
    std::mt19937_64 rng(seed);
    Eigen::Matrix3Xd model = testing::random_points(rng, n, 50.0);
    if (collinear) {
      for (int i = 0; i < n; ++i) model.col(i) = model(0, i) * Eigen::Vector3d(1.0, 2.0, -0.5);
    }
    const SimilarityTransform truth(scale, testing::random_rotation(rng),
                                    Eigen::Vector3d(461000.0, 5216000.0, 430.0));
    const Eigen::Matrix3Xd control = testing::add_noise(rng, truth.apply(model), sigma);
    std::string m = "id,x,y,z\n", c = "id,x,y,z\n";
    char buf[128];
    for (int i = 0; i < n; ++i) {
      std::snprintf(buf, sizeof buf, "P%02d,%.6f,%.6f,%.6f\n", i, model(0, i), model(1, i),
                    model(2, i));
      m += buf;
      std::snprintf(buf, sizeof buf, "P%02d,%.4f,%.4f,%.4f\n", i, control(0, i), control(1, i),
                    control(2, i));
      c += buf;
    }
    write_file(dir_ / "data" / (name + "_model.csv"), m);
    write_file(dir_ / "data" / (name + "_control.csv"), c);
  }

  // A manifest of `good` noisy similarity jobs, with failing jobs mixed in: index 2 has no control
  // file, index 5 a malformed model file (line 4), index 7 collinear points.
  fs::path mixed_manifest(int good) {
    std::string m = "id,model,control,kind,check,output\n";
    for (int i = 0; i < good + 3; ++i) {
      const std::string id = "block" + std::to_string(i);
      if (i == 2) {
        write_pair(id, 100 + i, 8, 1.5, 0.01);
        fs::remove(dir_ / "data" / (id + "_control.csv"));
      } else if (i == 5) {
        write_pair(id, 100 + i, 8, 1.5, 0.01);
        write_file(dir_ / "data" / (id + "_model.csv"),
                   "id,x,y,z\nP00,1,2,3\nP01,4,5,6\nP02,7,8x,9\n");
      } else {
        write_pair(id, 100 + i, 8, 1.5, 0.01, /*collinear=*/i == 7);
      }
      m += id + ",data/" + id + "_model.csv,data/" + id + "_control.csv,similarity," +
           (i % 3 == 0 ? "\"P06,P07\"" : "") + ",out/" + (i % 2 ? "odd" : "even") + "\n";
    }
    write_file(dir_ / "manifest.csv", m);
    return dir_ / "manifest.csv";
  }

  // Every report file under out/, path -> contents.
  std::map<std::string, std::string> reports() const {
    std::map<std::string, std::string> r;
    if (!fs::exists(dir_ / "out")) return r;
    for (const auto& e : fs::recursive_directory_iterator(dir_ / "out")) {
      if (e.is_regular_file()) r[e.path().string()] = read_file(e.path());
    }
    return r;
  }

  fs::path dir_;
};

TEST_F(BatchTest, ManifestPathsAreRelativeToTheManifestFolder) {
  write_file(dir_ / "sub" / "m.csv",
             "\xEF\xBB\xBF# comment line\nid,Model,CONTROL,control_frame,output\r\n"
             "a,data/a.csv,/abs/c.csv,\"enu:47.1,8.5,420\",\r\n"
             "\n"
             "b, ../b.csv , c.csv ,utm:32N,results\n");
  const Manifest m = read_manifest((dir_ / "sub" / "m.csv").string());
  ASSERT_EQ(m.jobs.size(), 2u);
  EXPECT_EQ(m.jobs[0].line, 3);
  EXPECT_EQ(m.jobs[0].id, "a");
  EXPECT_EQ(m.jobs[0].request.model_path, (dir_ / "sub" / "data" / "a.csv").string());
  EXPECT_EQ(m.jobs[0].request.control_path, "/abs/c.csv");
  EXPECT_EQ(m.jobs[0].request.control_frame.kind, FrameKind::kEnu);
  EXPECT_DOUBLE_EQ(m.jobs[0].request.control_frame.origin(1), 8.5);
  EXPECT_EQ(m.jobs[0].output_dir, (dir_ / "sub" / "out" / "a").string());
  EXPECT_EQ(m.jobs[1].index, 1u);
  EXPECT_EQ(m.jobs[1].line, 5);
  EXPECT_EQ(m.jobs[1].request.model_path, (dir_ / "b.csv").string());
  EXPECT_EQ(m.jobs[1].request.control_frame.zone, 32);
  EXPECT_EQ(m.jobs[1].output_dir, (dir_ / "sub" / "results").string());
  EXPECT_EQ(m.jobs[1].json_report_path(), (dir_ / "sub" / "results" / "b.report.json").string());
}

TEST_F(BatchTest, ManifestErrorsNameFileLineAndCause) {
  struct Case {
    std::string text, message;
  };
  const std::vector<Case> cases = {
      {"", "m.csv:0: no header"},
      {"id,model,control\n# only a comment\n", "m.csv:2: no jobs after the header on line 1"},
      {"id,model\na,b\n", "m.csv:1: the header has no 'control' column"},
      {"id,model,control,colour\n", "m.csv:1: column 4 (\"colour\"): unknown column"},
      {"id,model,control,id\n", "m.csv:1: column 4 (\"id\"): duplicate column"},
      {"id,model,control\na,m,c\n\nb,m\n", "m.csv:4: 2 fields, but the header on line 1 has 3"},
      {"id,model,control\na,m,c\nb,m,c\na,m,c\n",
       "m.csv:4: duplicate job id \"a\" (first on line 2)"},
      {"id,model,control\nBlock-1,m,c\nblock-1,m,c\n",
       "m.csv:3: job id \"block-1\" differs from \"Block-1\" (line 2) only in case"},
      {"id,model,control\n../x,m,c\n", "m.csv:2: column 1 (\"../x\"): id: a job id must be"},
      {"id,model,control\na,,c\n", "m.csv:2: column 2: empty model path"},
      {"id,model,control,kind\na,m,c,simlarity\n",
       "m.csv:2: column 4 (\"simlarity\"): kind: unknown kind 'simlarity'"},
      {"id,model,control,method\na,m,c,svd\n", "m.csv:2: column 4 (\"svd\"): method: unknown"},
      {"id,model,control,control_frame\na,m,c,utm:61N\n",
       "m.csv:2: column 4 (\"utm:61N\"): control_frame: "},
      {"id,model,control,weights\na,m,c,sigmas\n", "m.csv:2: column 4 (\"sigmas\"): weights:"},
      {"id,model,control\na,\"m,c\n", "m.csv:2: column 2: unterminated quote"},
  };
  for (const Case& c : cases) {
    std::istringstream in(c.text);
    try {
      parse_manifest(in, "m.csv", "");
      ADD_FAILURE() << "no error for:\n" << c.text;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), StartsWith(c.message)) << c.text;
    }
  }
  EXPECT_THROW(read_manifest((dir_ / "missing.csv").string()), Error);
}

// The manifest reads the enums through their name tables: canonical names and aliases ("horn"
// for horn_symmetric) give the same request; a similarity's scale cannot be "fixed".
TEST(BatchManifest, OptionColumnsUseTheNameTables) {
  std::istringstream in(
      "id,model,control,kind,method,scale,weights,fit_frame,control_frame\n"
      "a,m,c,rigid,horn_quaternion,horn,sigma,ecef,ecef\n"
      "b,m,c,affine,affine,horn_symmetric,unit,control,\n");
  const Manifest m = parse_manifest(in, "m.csv", "");
  ASSERT_EQ(m.jobs.size(), 2u);
  const SolveRequest& a = m.jobs[0].request;
  EXPECT_EQ(a.transform_type, TransformType::kRigid);
  EXPECT_EQ(a.method, Method::kHornQuaternion);
  EXPECT_EQ(a.scale_mode, ScaleMode::kHornSymmetric);
  EXPECT_EQ(a.weighting, Weighting::kSigma);
  EXPECT_EQ(a.fit_frame, FitFrameChoice::kEcef);
  const SolveRequest& b = m.jobs[1].request;
  EXPECT_EQ(b.transform_type, TransformType::kAffine);
  EXPECT_EQ(b.scale_mode, ScaleMode::kHornSymmetric);
  EXPECT_EQ(b.weighting, Weighting::kUnit);
  EXPECT_EQ(b.fit_frame, FitFrameChoice::kControl);
  std::istringstream fixed("id,model,control,scale\na,m,c,fixed\n");
  EXPECT_THROW(parse_manifest(fixed, "m.csv", ""), Error);
}

TEST(BatchShard, ParseAndPartition) {
  EXPECT_EQ(parse_shard("3/8").index, 3);
  EXPECT_EQ(parse_shard("3/8").count, 8);
  for (const char* bad : {"", "3", "0/4", "5/4", "1/0", "a/b", "1/2/3", "-1/2", "2/ 3", "01/4",
                          "1/04", "+1/4", " 1/4", "1/4 ", "/4", "1/", "0x1/4"}) {
    EXPECT_THROW(parse_shard(bad), Error) << bad;
  }
  EXPECT_ERROR_WITH(parse_shard(""), "empty (an unset variable?)");
  EXPECT_ERROR_WITH(parse_shard("0/4"), "--shard-index-base 0");
  // 0-based task ids (--array=0-3) give the same 1-based shards.
  EXPECT_EQ(parse_shard("0/4", 0).index, 1);
  EXPECT_EQ(parse_shard("3/4", 0).index, 4);
  EXPECT_EQ(parse_shard("3/4", 0).count, 4);
  for (const char* bad : {"4/4", "01/4", "-1/4", ""}) {
    EXPECT_THROW(parse_shard(bad, 0), Error) << bad;
  }
  EXPECT_THROW(parse_shard("1/4", 2), Error);
  EXPECT_EQ(shard_summary_stem("s", Shard{2, 4}), "s-shard-2-of-4");
  EXPECT_EQ(shard_summary_stem("s", Shard{1, 1}), "s");
  // Every index belongs to exactly one shard, and shard K holds i % N == K - 1.
  for (int n = 1; n <= 7; ++n) {
    for (std::size_t i = 0; i < 50; ++i) {
      int owners = 0;
      for (int k = 1; k <= n; ++k) {
        if (in_shard(i, Shard{k, n})) {
          ++owners;
          EXPECT_EQ(i % static_cast<std::size_t>(n), static_cast<std::size_t>(k - 1));
        }
      }
      EXPECT_EQ(owners, 1) << "index " << i << " of " << n << " shards";
    }
  }
}

TEST_F(BatchTest, ParallelRunIsByteIdenticalToSerial) {
  const Manifest m = read_manifest(mixed_manifest(9).string());
  ASSERT_EQ(m.jobs.size(), 12u);
  BatchOptions serial;
  serial.threads = 1;
  const BatchResult a = run_batch(m, serial);
  const std::string csv1 = format_summary_csv(a), json1 = format_summary_json(a);
  const auto reports1 = reports();
  // Two reports per job but the missing-file and malformed ones, a transform file per solved job.
  ASSERT_EQ(reports1.size(), 2u * 10u + 9u);

  for (int threads : {4, 3}) {
    fs::remove_all(dir_ / "out");
    BatchOptions parallel;
    parallel.threads = threads;
    std::vector<std::size_t> seen;
    parallel.progress = [&](const JobResult& r, std::size_t done, std::size_t total) {
      seen.push_back(r.index);
      EXPECT_EQ(done, seen.size());
      EXPECT_EQ(total, 12u);
    };
    const BatchResult b = run_batch(m, parallel);
    EXPECT_EQ(format_summary_csv(b), csv1) << threads << " threads";
    EXPECT_EQ(format_summary_json(b), json1) << threads << " threads";
    EXPECT_EQ(reports(), reports1) << threads << " threads";
    std::sort(seen.begin(), seen.end());
    for (std::size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], i);  // each job once
    EXPECT_EQ(seen.size(), 12u);
  }
}

TEST_F(BatchTest, FailingJobsDoNotStopTheOthersAndAreReported) {
  const Manifest m = read_manifest(mixed_manifest(5).string());
  BatchOptions o;
  o.threads = 2;
  const BatchResult r = run_batch(m, o);
  ASSERT_EQ(r.results.size(), 8u);
  EXPECT_EQ(r.count(JobState::kSolved), 5u);
  EXPECT_EQ(r.count(JobState::kError), 2u);
  EXPECT_EQ(r.count(JobState::kUndetermined), 1u);
  for (const JobResult& j : r.results) {
    EXPECT_EQ(j.id, "block" + std::to_string(j.index));
    const BatchJob& job = m.jobs[j.index];
    if (j.index == 2) {
      EXPECT_EQ(j.state, JobState::kError);
      EXPECT_THAT(j.message, HasSubstr("block2_control.csv"));
    } else if (j.index == 5) {
      EXPECT_EQ(j.state, JobState::kError);
      EXPECT_EQ(j.status, "error");
      EXPECT_THAT(j.message, HasSubstr("block5_model.csv:4: column 3 (\"8x\")"));
    } else if (j.index == 7) {
      EXPECT_EQ(j.state, JobState::kUndetermined);
      EXPECT_EQ(j.status, "collinear");
      EXPECT_FALSE(j.message.empty());
    } else {
      EXPECT_EQ(j.state, JobState::kSolved) << j.message;
      EXPECT_EQ(j.status, "ok");
      const int checks = j.index % 3 == 0 ? 2 : 0;
      EXPECT_EQ(j.check_points, checks);
      EXPECT_EQ(j.points, 8 - checks);
      // 1 cm noise per axis: the 3-D RMS of the residuals is a few cm at most, never zero.
      EXPECT_GT(j.rms_3d, 1e-3);
      EXPECT_LT(j.rms_3d, 0.05);
      EXPECT_GE(j.largest, j.rms_3d);
      EXPECT_THAT(j.largest_id, StartsWith("P0"));
      // The check points' accuracy figures: RMSE_H^2 + RMSE_V^2 is the check RMS 3-D of the
      // report's own summary, LE90 and the NSSDA vertical figure are 1.6449 and 1.96 RMSE_V.
      ASSERT_EQ(j.check_accuracy.has_value(), checks > 0) << j.id;
      if (checks > 0) {
        const JobResult::CheckAccuracy& a = *j.check_accuracy;
        EXPECT_NEAR(std::hypot(a.rmse_h, a.rmse_v), j.check_rms_3d, 1e-12);
        EXPECT_NEAR(a.le90, 1.6449 * a.rmse_v, 1e-15);
        EXPECT_NEAR(a.nssda_v, 1.96 * a.rmse_v, 1e-15);
      }
    }
    const bool has_reports = j.state != JobState::kError;
    EXPECT_EQ(fs::exists(job.json_report_path()), has_reports) << j.id;
    EXPECT_EQ(fs::exists(job.text_report_path()), has_reports) << j.id;
  }
  const std::string csv = format_summary_csv(r);
  EXPECT_THAT(csv, HasSubstr("\n5,block5,error,error,0,,,,,,,0,,"));
  EXPECT_THAT(csv, HasSubstr(",check_rmse_h,check_rmse_v,check_ce90,check_le90,check_nssda_h95,"
                             "check_nssda_v95,message\n"));
  EXPECT_THAT(csv, HasSubstr("block5_model.csv:4"));
  EXPECT_THAT(csv, HasSubstr("\n7,block7,undetermined,collinear,"));
  const nlohmann::json j = nlohmann::json::parse(format_summary_json(r));
  EXPECT_EQ(j["counts"]["error"], 2);
  EXPECT_EQ(j["jobs"].size(), 8u);
  EXPECT_EQ(j["jobs"][5]["state"], "error");
}

TEST_F(BatchTest, OptionsOfTheRowReachTheSolve) {
  // Noise-free data with scale 2: a similarity fits exactly, a rigid transform cannot.
  write_pair("s", 7, 10, 2.0, 0.0);
  write_file(dir_ / "manifest.csv",
             "id,model,control,kind,method,scale\n"
             "sim,data/s_model.csv,data/s_control.csv,similarity,horn_quaternion,horn\n"
             "rig,data/s_model.csv,data/s_control.csv,rigid,,\n");
  const BatchResult r = run_batch(read_manifest((dir_ / "manifest.csv").string()));
  ASSERT_EQ(r.results.size(), 2u);
  // Control has 0.1 mm resolution: the exact similarity leaves rounding residuals only.
  EXPECT_LT(r.results[0].rms_3d, 1e-4);
  EXPECT_GT(r.results[1].rms_3d, 10.0);  // half the extent of a 100 m block is left over
  const nlohmann::json rep =
      nlohmann::json::parse(read_file(dir_ / "out" / "sim" / "sim.report.json"));
  EXPECT_EQ(rep["method"], "horn_quaternion");
  EXPECT_EQ(rep["scale_mode"], "horn_symmetric");
  EXPECT_NEAR(rep["transform"]["scale"].get<double>(), 2.0, 1e-6);
}

TEST_F(BatchTest, ResumeSkipsFinishedJobsAndGivesTheSameSummary) {
  const Manifest m = read_manifest(mixed_manifest(5).string());
  const BatchResult first = run_batch(m);
  const std::string csv = format_summary_csv(first), json = format_summary_json(first);

  // Break block0's input: resuming must not run it again (it would fail now).
  write_file(dir_ / "data" / "block0_model.csv", "garbage\n");
  // Remove block1's JSON report: an unfinished job, which must run again.
  fs::remove(m.jobs[1].json_report_path());
  BatchOptions o;
  o.resume = true;
  o.threads = 3;
  const BatchResult again = run_batch(m, o);
  EXPECT_EQ(format_summary_csv(again), csv);
  EXPECT_EQ(format_summary_json(again), json);
  for (const JobResult& j : again.results) {
    // Finished jobs (solved or undetermined) are skipped; failed ones and block1 are retried.
    const bool expect_resumed = j.index != 1 && j.state != JobState::kError;
    EXPECT_EQ(j.resumed, expect_resumed) << j.id;
  }
  EXPECT_TRUE(fs::exists(m.jobs[1].json_report_path()));

  // Without --resume the broken job runs, fails, and its stale reports are removed.
  const BatchResult fresh = run_batch(m);
  EXPECT_EQ(fresh.results[0].state, JobState::kError);
  EXPECT_FALSE(fs::exists(m.jobs[0].json_report_path()));
  EXPECT_FALSE(fs::exists(m.jobs[0].text_report_path()));
}

TEST_F(BatchTest, ShardsPartitionTheManifestAndMergeToTheFullRun) {
  const Manifest m = read_manifest(mixed_manifest(8).string());
  const std::size_t n = m.jobs.size();
  const BatchResult full = run_batch(m);
  const std::string full_csv = format_summary_csv(full);
  std::vector<std::string> full_rows;
  {
    std::istringstream in(full_csv);
    for (std::string l; std::getline(in, l);) full_rows.push_back(l);
  }
  for (int count : {1, 2, 3, 4, 11, 20}) {
    std::vector<int> times(n, 0);
    std::vector<std::string> rows(n + 1);
    for (int k = 1; k <= count; ++k) {
      BatchOptions o;
      o.shard = Shard{k, count};
      o.resume = true;
      const BatchResult part = run_batch(m, o);
      EXPECT_EQ(part.manifest_jobs, n);
      std::istringstream in(format_summary_csv(part));
      std::string l;
      std::getline(in, rows[0]);  // the header
      for (const JobResult& j : part.results) {
        ++times[j.index];
        EXPECT_EQ(j.index % static_cast<std::size_t>(count), static_cast<std::size_t>(k - 1));
        std::getline(in, rows[j.index + 1]);
      }
    }
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(times[i], 1) << "job " << i << ", " << count;
    EXPECT_EQ(rows, full_rows) << count << " shards";  // merged by index = the full summary
  }
}

// fcntl locks belong to a process: the first run is a child that holds its lock until told.
TEST_F(BatchTest, LockRefusesASecondRunOfTheSameJobsButNotAnotherShard) {
  const Manifest m = read_manifest(mixed_manifest(6).string());  // jobs share out/odd, out/even
  const Shard first{1, 2}, second{2, 2};
  int ready[2], release[2];
  ASSERT_EQ(pipe(ready), 0);
  ASSERT_EQ(pipe(release), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto lock = lock_batch_outputs(m, first, {(dir_ / "summary.csv").string()});
    char c = 1;
    (void)!write(ready[1], &c, 1);
    (void)!read(release[0], &c, 1);
    _exit(0);
  }
  char c = 0;
  ASSERT_EQ(read(ready[0], &c, 1), 1);
  std::string message;
  try {
    lock_batch_outputs(m, first, {});
  } catch (const BatchLockedError& e) {
    message = e.what();
  }
  EXPECT_THAT(message, ::testing::HasSubstr("job \"block0\": its outputs in "));
  EXPECT_THAT(message, ::testing::HasSubstr("(PID " + std::to_string(child) + ")"));
  EXPECT_THAT(message, ::testing::HasSubstr(".georient-batch.lock"));
  EXPECT_THROW(lock_batch_outputs(m, second, {(dir_ / "summary.csv").string()}), BatchLockedError);
  EXPECT_NO_THROW(lock_batch_outputs(m, second, {(dir_ / "summary-2.csv").string()}));
  (void)!write(release[1], &c, 1);
  waitpid(child, nullptr, 0);
  EXPECT_NO_THROW(lock_batch_outputs(m, first, {}));  // released with the process
  for (int fd : {ready[0], ready[1], release[0], release[1]}) close(fd);
}

// Every solve option column sets its field of the request; flags and numbers are checked.
TEST(BatchManifest, AdjustmentAndReadingColumnsReachTheRequest) {
  std::istringstream in(
      "id,model,control,refine,snoop,loo,robust,loss,alpha,sigma,units,model_columns,"
      "control_columns,ignore_columns,decimal_comma,sigma_unit\n"
      "a,m,c,yes,no,TRUE,0.25,,0.01,0.004,ft,\"id,x,y,z\",PENZ,colour;note,1,mm\n"
      "b,m,c,,yes,,,,,,,,,,,\n"
      "c,m,c,no,,,,cauchy:0.1,,,,,,,,\n");
  const Manifest m = parse_manifest(in, "m.csv", "");
  ASSERT_EQ(m.jobs.size(), 3u);
  const SolveRequest& a = m.jobs[0].request;
  EXPECT_TRUE(a.adjustment.refine);
  EXPECT_FALSE(a.adjustment.snoop);
  EXPECT_TRUE(a.adjustment.leave_one_out);
  EXPECT_EQ(a.adjustment.ransac_threshold_m, 0.25);
  EXPECT_EQ(a.adjustment.blunder_alpha, 0.01);
  EXPECT_EQ(a.adjustment.apriori_sigma_m, 0.004);
  EXPECT_EQ(a.local_unit, LengthUnit::kFoot);
  EXPECT_EQ(a.model_read.columns, "id,x,y,z");
  EXPECT_EQ(a.control_read.columns, "PENZ");
  EXPECT_EQ(a.control_read.ignore_columns, (std::vector<std::string>{"colour", "note"}));
  EXPECT_EQ(a.model_read.ignore_columns, a.control_read.ignore_columns);
  EXPECT_TRUE(a.model_read.decimal_comma);
  EXPECT_TRUE(a.control_read.decimal_comma);
  EXPECT_EQ(a.control_read.sigma_unit, LengthUnit::kMillimetre);
  // Empty fields are the solve defaults.
  const SolveRequest& b = m.jobs[1].request;
  EXPECT_TRUE(b.adjustment.snoop);
  EXPECT_FALSE(b.adjustment.refine);
  EXPECT_FALSE(b.adjustment.ransac_threshold_m);
  EXPECT_EQ(b.adjustment.blunder_alpha, 0.001);
  EXPECT_FALSE(b.adjustment.apriori_sigma_m);
  EXPECT_EQ(b.local_unit, LengthUnit::kUnknown);
  EXPECT_EQ(b.adjustment.loss.type, LossType::kSquared);
  // A robust loss is a refinement's (as `solve --loss`), whatever the refine column says.
  const SolveRequest& c = m.jobs[2].request;
  EXPECT_EQ(c.adjustment.loss.type, LossType::kCauchy);
  EXPECT_EQ(c.adjustment.loss.scale_m, 0.1);
  EXPECT_TRUE(c.adjustment.refine);
  // Every optional column is documented by name in the list the messages give.
  std::istringstream bad("id,model,control,nope\n");
  try {
    parse_manifest(bad, "m.csv", "");
    ADD_FAILURE() << "no error for an unknown column";
  } catch (const Error& e) {
    for (const std::string& col : manifest_column_names()) {
      EXPECT_THAT(e.what(), HasSubstr(", " + col)) << col;
    }
  }
}

TEST(BatchManifest, BadOptionValuesAndCombinationsNameLineAndColumn) {
  struct Case {
    std::string row, message;
  };
  const std::string header = "id,model,control,refine,snoop,robust,loss,alpha,sigma,units\n";
  const std::vector<Case> cases = {
      {"a,m,c,maybe,,,,,,", "m.csv:2: column 4 (\"maybe\"): refine: expected yes or no"},
      {"a,m,c,,,-1,,,,", "m.csv:2: column 6 (\"-1\"): robust: must be positive"},
      {"a,m,c,,,x,,,,", "m.csv:2: column 6 (\"x\"): robust: 'x': not a number"},
      {"a,m,c,,,,huber,,,", "m.csv:2: column 7 (\"huber\"): loss: unknown loss 'huber'"},
      {"a,m,c,,,,huber:0,,,", "m.csv:2: column 7 (\"huber:0\"): loss: must be positive"},
      {"a,m,c,,,,squared:1,,,", "m.csv:2: column 7 (\"squared:1\"): loss: unknown loss"},
      {"a,m,c,,,,,0.5,,", "m.csv:2: column 8 (\"0.5\"): alpha: must be in (0, 0.5)"},
      {"a,m,c,,,,,,0,", "m.csv:2: column 9 (\"0\"): sigma: must be positive"},
      {"a,m,c,,,,,,nan,", "m.csv:2: column 9 (\"nan\"): sigma: 'nan': not a finite number"},
      {"a,m,c,,,,,,,yard", "m.csv:2: column 10 (\"yard\"): units: unknown unit 'yard'"},
      {"a,m,c,,yes,0.1,,,,", "m.csv:2: --snoop and --robust are alternatives"},
      {"a,m,c,,yes,,huber:0.1,,,", "m.csv:2: snoop tests a least-squares adjustment"},
  };
  for (const Case& c : cases) {
    std::istringstream in(header + c.row + "\n");
    try {
      parse_manifest(in, "m.csv", "");
      ADD_FAILURE() << "no error for: " << c.row;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), StartsWith(c.message)) << c.row;
    }
  }
  std::istringstream affine("id,model,control,kind,method\na,m,c,affine,arun_svd\n");
  std::istringstream enu("id,model,control,fit_frame\na,m,c,enu\n");
  EXPECT_ERROR_WITH(parse_manifest(enu, "m.csv", ""),
                    "m.csv:2: c: --fit-frame enu needs Earth-tied control");
  EXPECT_ERROR_WITH(parse_manifest(affine, "m.csv", ""),
                    "m.csv:2: --kind affine needs --method affine");
}

TEST_F(BatchTest, SolvedJobsWriteTheirTransformFileAndPerAxisRms) {
  const Manifest m = read_manifest(mixed_manifest(5).string());
  const BatchResult r = run_batch(m);
  for (const JobResult& j : r.results) {
    const BatchJob& job = m.jobs[j.index];
    EXPECT_EQ(fs::exists(job.transform_path()), j.state == JobState::kSolved) << j.id;
    if (j.state != JobState::kSolved) continue;
    // The transform file is what `solve --transform-out` writes for the same request.
    const SolveReport report = run_solve(job.request);
    EXPECT_EQ(read_file(job.transform_path()), transform_file_to_json(make_transform_file(report)))
        << j.id;
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(j.rms_enu[static_cast<std::size_t>(a)], report.control_summary.rms_enu(a));
    }
    // RMS_3d^2 = RMS_e^2 + RMS_n^2 + RMS_u^2.
    EXPECT_NEAR(
        j.rms_3d * j.rms_3d,
        j.rms_enu[0] * j.rms_enu[0] + j.rms_enu[1] * j.rms_enu[1] + j.rms_enu[2] * j.rms_enu[2],
        1e-12);
  }
  // Resume: a solved job without its transform file is not finished.
  fs::remove(m.jobs[0].transform_path());
  BatchOptions o;
  o.resume = true;
  const BatchResult again = run_batch(m, o);
  EXPECT_FALSE(again.results[0].resumed);
  EXPECT_TRUE(again.results[1].resumed);
  EXPECT_TRUE(fs::exists(m.jobs[0].transform_path()));
  EXPECT_EQ(format_summary_json(again), format_summary_json(r));
  // An undetermined job loses the transform file of an earlier run.
  write_file(m.jobs[7].transform_path(), "stale\n");
  run_batch(m);
  EXPECT_FALSE(fs::exists(m.jobs[7].transform_path()));
  EXPECT_TRUE(fs::exists(m.jobs[7].json_report_path()));
}

TEST_F(BatchTest, MergedShardSummariesAreByteIdenticalToASingleRun) {
  const Manifest m = read_manifest(mixed_manifest(9).string());
  const BatchResult full = run_batch(m);
  for (int count : {1, 2, 3, 5, 12}) {
    std::vector<ShardSummaryText> shards;
    for (int k = 1; k <= count; ++k) {
      BatchOptions o;
      o.shard = Shard{k, count};
      o.resume = true;
      shards.push_back({"s" + std::to_string(k) + ".json", format_summary_json(run_batch(m, o))});
    }
    const BatchResult merged = merge_shard_summaries(m, shards);
    EXPECT_EQ(format_summary_csv(merged), format_summary_csv(full)) << count;
    EXPECT_EQ(format_summary_json(merged), format_summary_json(full)) << count;
    EXPECT_EQ(summary_from_json(shards[0].json, "s1.json").shard.count, count);
  }
  // What the merge refuses, naming the file.
  std::vector<ShardSummaryText> shards;
  for (int k = 1; k <= 3; ++k) {
    BatchOptions o;
    o.shard = Shard{k, 3};
    o.resume = true;
    shards.push_back({"s" + std::to_string(k) + ".json", format_summary_json(run_batch(m, o))});
  }
  auto edited = [&](std::size_t k, const std::function<void(nlohmann::json&)>& edit) {
    std::vector<ShardSummaryText> copy = shards;
    nlohmann::json j = nlohmann::json::parse(copy[k].json);
    edit(j);
    copy[k].json = j.dump(2);
    return copy;
  };
  EXPECT_ERROR_WITH(merge_shard_summaries(m, {shards[0], shards[1]}),
                    "s1.json: the summary of shard 1/3, expected shard 1/2");
  EXPECT_ERROR_WITH(merge_shard_summaries(m, {shards[0], shards[0], shards[2]}),
                    "s1.json: the summary of shard 1/3, expected shard 2/3");
  // A row lost (counts adjusted, so only the completeness check can see it).
  const auto lost = edited(1, [](nlohmann::json& j) {
    j["jobs"].erase(j["jobs"].begin());
    j["counts"]["jobs"] = j["counts"]["jobs"].get<int>() - 1;
    j["counts"]["solved"] = j["counts"]["solved"].get<int>() - 1;
  });
  EXPECT_ERROR_WITH(merge_shard_summaries(m, lost),
                    "manifest.csv: 1 of 12 jobs are missing from the shard summaries: "
                    "block1 (s2.json)");
  const auto counts = edited(1, [](nlohmann::json& j) { j["jobs"].erase(j["jobs"].begin()); });
  EXPECT_ERROR_WITH(merge_shard_summaries(m, counts),
                    "s2.json: its \"counts\" do not match its jobs");
  const auto twice = edited(1, [](nlohmann::json& j) {
    j["jobs"].push_back(j["jobs"][0]);
    j["counts"]["jobs"] = j["counts"]["jobs"].get<int>() + 1;
    j["counts"]["solved"] = j["counts"]["solved"].get<int>() + 1;
  });
  EXPECT_ERROR_WITH(merge_shard_summaries(m, twice), "appears twice");
  const auto other = edited(2, [](nlohmann::json& j) { j["manifest_hash"] = "fnv1a64:0"; });
  EXPECT_ERROR_WITH(merge_shard_summaries(m, other), "s3.json: not a summary of");
  const auto moved = edited(0, [](nlohmann::json& j) { j["jobs"][0]["id"] = "block1"; });
  EXPECT_ERROR_WITH(merge_shard_summaries(m, moved),
                    "s1.json: job \"block1\" (index 0) is not at that index");
  const auto version = edited(0, [](nlohmann::json& j) { j["georient_version"] = "0.0.1"; });
  EXPECT_ERROR_WITH(merge_shard_summaries(m, version), "written by georient 0.0.1");
  EXPECT_ERROR_WITH(merge_shard_summaries(m, {{"x.json", "{\"a\": 1}"}, shards[1], shards[2]}),
                    "x.json: not a georient batch summary");
  EXPECT_ERROR_WITH(
      merge_shard_summaries(m, {{"t.json", "{\"georient_batch"}, shards[1], shards[2]}),
      "t.json: not a complete georient batch summary");
  // The hash is of the bytes: one changed byte, another hash.
  EXPECT_NE(manifest_hash("id,model,control\na,m,c\n"), manifest_hash("id,model,control\na,m,d\n"));
  EXPECT_EQ(manifest_hash(""), "fnv1a64:cbf29ce484222325");  // the FNV-1a 64 offset basis
}

TEST(BatchJsonReport, NotAReportIsAnErrorNamingTheFile) {
  EXPECT_THROW(job_result_from_json_report("{\"georient_report\": 1}", "x.json"), Error);
  EXPECT_THROW(job_result_from_json_report("{", "x.json"), Error);
  try {
    job_result_from_json_report("[]", "x.json");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), StartsWith("x.json: "));
  }
}

}  // namespace
}  // namespace georient
