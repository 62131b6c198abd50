// Tests of georient/atomic_file.hpp: the target is replaced completely or not at all.
#include "georient/atomic_file.hpp"

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>  // NOLINT(modernize-deprecated-headers): POSIX kill, SIGKILL, SIGXFSZ
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "georient/error.hpp"
#include "test_util.hpp"

namespace georient {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class AtomicFileTest : public testing::TempDirTest {
 protected:
  std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename());
    return names;
  }
};

TEST_F(AtomicFileTest, CommitReplacesTarget) {
  const std::string target = path("out.txt");
  put(target, "old contents\n");
  {
    AtomicOutputFile out(target);
    out.stream() << "new contents\n";
    EXPECT_EQ(slurp(target), "old contents\n");  // not visible before commit
    out.commit();
    EXPECT_TRUE(out.committed());
  }
  EXPECT_EQ(slurp(target), "new contents\n");
  EXPECT_THAT(entries(), ::testing::ElementsAre("out.txt"));
}

TEST_F(AtomicFileTest, TemporaryIsHiddenAndInSameDirectory) {
  const std::string target = path("cloud.ply");
  AtomicOutputFile out(target);
  const fs::path tmp(out.temporary_path());
  EXPECT_EQ(tmp.parent_path(), fs::path(dir_));
  EXPECT_THAT(tmp.filename().string(), ::testing::StartsWith(".cloud.ply.tmp-"));
  EXPECT_TRUE(fs::exists(tmp));
}

TEST_F(AtomicFileTest, NoCommitLeavesOldFileAndNoTemporary) {
  const std::string target = path("out.txt");
  put(target, "old contents\n");
  std::string tmp;
  {
    AtomicOutputFile out(target);
    tmp = out.temporary_path();
    out.stream() << "half of the new con";
  }
  EXPECT_EQ(slurp(target), "old contents\n");
  EXPECT_FALSE(fs::exists(tmp));
  EXPECT_THAT(entries(), ::testing::ElementsAre("out.txt"));
}

TEST_F(AtomicFileTest, ExceptionWhileWritingLeavesNoFile) {
  const std::string target = path("new.txt");
  EXPECT_THROW(
      {
        AtomicOutputFile out(target);
        out.stream() << "partial";
        throw std::runtime_error("producer failed");
      },
      std::runtime_error);
  EXPECT_TRUE(entries().empty());
}

TEST_F(AtomicFileTest, MissingDirectoryThrowsNamingPath) {
  const std::string target = path("no_such_dir/out.txt");
  try {
    AtomicOutputFile out(target);
    FAIL() << "expected georient::Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(target));
    EXPECT_THAT(e.what(), HasSubstr("No such file or directory"));
  }
  EXPECT_THROW(write_file_atomically(target, "x"), Error);
}

// A file-size limit (RLIMIT_FSIZE) with SIGXFSZ ignored: write(2) beyond it fails with EFBIG,
// the way a full disk fails with ENOSPC. Restored by restore() or at the end of the scope.
struct FileSizeLimit {
  explicit FileSizeLimit(rlim_t bytes) {
    if (getrlimit(RLIMIT_FSIZE, &old_limit) != 0) return;
    old_handler = signal(SIGXFSZ, SIG_IGN);
    struct rlimit limit = old_limit;
    limit.rlim_cur = bytes;
    active = setrlimit(RLIMIT_FSIZE, &limit) == 0;
  }
  ~FileSizeLimit() { restore(); }
  FileSizeLimit(const FileSizeLimit&) = delete;
  FileSizeLimit& operator=(const FileSizeLimit&) = delete;
  void restore() {
    if (!active) return;
    setrlimit(RLIMIT_FSIZE, &old_limit);
    signal(SIGXFSZ, old_handler);
    active = false;
  }
  struct rlimit old_limit {};
  void (*old_handler)(int) = SIG_DFL;
  bool active = false;
};

TEST_F(AtomicFileTest, WriteFailureThrowsAtCommitAndKeepsOldFile) {
  // A file-size limit makes write(2) fail with EFBIG the way a full disk fails with ENOSPC.
  const std::string target = path("big.bin");
  put(target, "old");
  FileSizeLimit limit(1 << 20);
  ASSERT_TRUE(limit.active);
  std::string message;
  {
    AtomicOutputFile out(target);
    const std::string block(1 << 16, 'x');
    for (int i = 0; i < 64; ++i) out.stream().write(block.data(), block.size());  // 4 MiB
    try {
      out.commit();
    } catch (const Error& e) {
      message = e.what();
    }
  }
  limit.restore();
  EXPECT_THAT(message, HasSubstr(target));
  EXPECT_THAT(message, HasSubstr("File too large"));
  EXPECT_EQ(slurp(target), "old");
  EXPECT_THAT(entries(), ::testing::ElementsAre("big.bin"));
}

TEST_F(AtomicFileTest, WriteFileAtomicallyIsBinaryExact) {
  const std::string target = path("bytes.bin");
  std::string bytes;
  for (int i = 0; i < 256; ++i) bytes.push_back(static_cast<char>(i));
  bytes += std::string("\r\n\n\0end", 7);  // with the NUL: a const char* would stop there
  write_file_atomically(target, bytes);
  EXPECT_EQ(slurp(target), bytes);
}

TEST_F(AtomicFileTest, CommitTwiceThrows) {
  AtomicOutputFile out(path("a.txt"));
  out.commit();
  EXPECT_THROW(out.commit(), Error);
}

// remove_pending_temporaries() ends the process's writing for good: in a child process.
TEST_F(AtomicFileTest, RemovePendingTemporariesUnlinksLiveTemporaries) {
  const std::string target = path("a.txt");
  EXPECT_EXIT(
      {
        AtomicOutputFile out(target);
        out.stream() << "data";
        const std::string tmp = out.temporary_path();
        if (!fs::exists(tmp)) _exit(10);
        if (process_ending()) _exit(15);
        remove_pending_temporaries();
        if (fs::exists(tmp)) _exit(11);
        if (!process_ending()) _exit(16);
        bool commit_threw = false;
        try {
          out.commit();
        } catch (const Error&) {
          commit_threw = true;
        }
        bool create_threw = false;
        try {
          AtomicOutputFile later(target + ".2");
        } catch (const Error& e) {
          create_threw = std::string(e.what()).find("process is ending") != std::string::npos;
        }
        _exit(!commit_threw ? 12 : !create_threw ? 13 : fs::exists(target) ? 14 : 0);
      },
      ::testing::ExitedWithCode(0), "");
  EXPECT_TRUE(entries().empty());
}

TEST_F(AtomicFileTest, ReplacingKeepsTheModeOfTheOldFile) {
  const std::string target = path("secret.json");
  put(target, "old");
  ASSERT_EQ(chmod(target.c_str(), 0600), 0);
  write_file_atomically(target, "new");
  struct stat st {};
  ASSERT_EQ(stat(target.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0600u);
  EXPECT_EQ(slurp(target), "new");
  ASSERT_EQ(chmod(target.c_str(), 0640), 0);
  write_file_atomically(target, "newer");
  ASSERT_EQ(stat(target.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0640u);
}

TEST_F(AtomicFileTest, ReplacingKeepsTheOwnerAsRoot) {
  if (geteuid() != 0) GTEST_SKIP() << "only root can give a file away";
  const std::string target = path("owned.txt");
  put(target, "old");
  ASSERT_EQ(chown(target.c_str(), 4321, 4322), 0);
  write_file_atomically(target, "new");
  struct stat st {};
  ASSERT_EQ(stat(target.c_str(), &st), 0);
  EXPECT_EQ(st.st_uid, 4321u);
  EXPECT_EQ(st.st_gid, 4322u);
}

TEST_F(AtomicFileTest, SymlinkIsWrittenThroughToItsTarget) {
  fs::create_directory(path("a"));
  fs::create_directory(path("b"));
  put(path("b/real.txt"), "old");
  fs::create_symlink("../b/real.txt", path("a/link.txt"));
  {
    AtomicOutputFile out(path("a/link.txt"));
    // The temporary is made where the target is, so the rename stays in one directory.
    EXPECT_EQ(fs::path(out.temporary_path()).parent_path(), fs::path(path("a/../b")));
    out.stream() << "new";
    out.commit();
  }
  EXPECT_TRUE(fs::is_symlink(path("a/link.txt")));
  EXPECT_EQ(slurp(path("b/real.txt")), "new");
  // A dangling link: its target is created.
  fs::create_symlink("../b/later.txt", path("a/dangling.txt"));
  write_file_atomically(path("a/dangling.txt"), "created");
  EXPECT_TRUE(fs::is_symlink(path("a/dangling.txt")));
  EXPECT_EQ(slurp(path("b/later.txt")), "created");
  for (const char* d : {"a", "b"}) {
    for (const auto& e : fs::directory_iterator(path(d))) {
      EXPECT_FALSE(is_temporary_name(e.path().filename().string())) << e.path();
    }
  }
}

TEST_F(AtomicFileTest, LongNamesGetTemporariesWithinNameMax) {
  for (const std::size_t length : {200u, 222u, 245u, 255u}) {
    const std::string name = std::string(length - 5, 'n') + ".json";
    const std::string target = path(name);
    AtomicOutputFile out(target);
    const std::string tmp = fs::path(out.temporary_path()).filename().string();
    EXPECT_LE(tmp.size(), 255u) << length;
    EXPECT_TRUE(is_temporary_name(tmp)) << tmp;
    out.stream() << length;
    out.commit();
    EXPECT_EQ(slurp(target), std::to_string(length));
  }
  // Two long names that differ only at the end get different temporaries (the hash of the name).
  const std::string a = path(std::string(250, 'x') + "a"), b = path(std::string(250, 'x') + "b");
  AtomicOutputFile out_a(a), out_b(b);
  const std::string ta = fs::path(out_a.temporary_path()).filename().string();
  const std::string tb = fs::path(out_b.temporary_path()).filename().string();
  EXPECT_NE(ta.substr(0, ta.find(".tmp-")), tb.substr(0, tb.find(".tmp-")));
}

TEST_F(AtomicFileTest, FifoIsWrittenDirectly) {
  const std::string fifo = path("pipe");
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  std::string received;
  std::thread reader([&] {
    std::ifstream in(fifo, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    received = ss.str();
  });
  {
    AtomicOutputFile out(fifo);
    EXPECT_TRUE(out.direct());
    EXPECT_TRUE(out.temporary_path().empty());
    out.stream() << "through the pipe\n";
    out.commit();
  }
  reader.join();
  EXPECT_EQ(received, "through the pipe\n");
  struct stat st {};
  ASSERT_EQ(lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));  // still the FIFO, not a file renamed over it
  EXPECT_THAT(entries(), ::testing::ElementsAre("pipe"));
}

TEST_F(AtomicFileTest, DashIsStandardOutput) {
  const std::string captured = path("captured");
  const int fd = open(captured.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(write(fd, "before|", 7), 7);
  std::fflush(stdout);
  const int saved = dup(STDOUT_FILENO);
  dup2(fd, STDOUT_FILENO);
  write_files_atomically({{"-", "dash|"}, {path("file.txt"), "file"}});
  write_file_atomically("/dev/stdout", "dev-stdout");
  dup2(saved, STDOUT_FILENO);
  close(saved);
  close(fd);
  // Appended at the descriptor's position, never truncated or replaced.
  EXPECT_EQ(slurp(captured), "before|dash|dev-stdout");
  EXPECT_EQ(slurp(path("file.txt")), "file");
}

TEST_F(AtomicFileTest, DirectoryTargetIsRefused) {
  fs::create_directory(path("d"));
  try {
    AtomicOutputFile out(path("d"));
    FAIL() << "expected georient::Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("is a directory"));
  }
}

// All or none: the second output fails on write (file-size limit, as a full disk would), so the
// first, complete and fsynced, is not renamed either.
TEST_F(AtomicFileTest, WriteFilesAtomicallyIsAllOrNone) {
  put(path("first.txt"), "old first");
  put(path("second.txt"), "old second");
  FileSizeLimit limit(1 << 20);
  ASSERT_TRUE(limit.active);
  std::string message;
  try {
    write_files_atomically({{path("first.txt"), "new first"},
                            {path("second.txt"), std::string(3 << 20, 's')},
                            {path("third.txt"), "new third"}});
  } catch (const Error& e) {
    message = e.what();
  }
  limit.restore();
  EXPECT_THAT(message, HasSubstr("second.txt"));
  EXPECT_THAT(message, HasSubstr("File too large"));
  EXPECT_EQ(slurp(path("first.txt")), "old first");
  EXPECT_EQ(slurp(path("second.txt")), "old second");
  EXPECT_THAT(entries(), ::testing::UnorderedElementsAre("first.txt", "second.txt"));
}

TEST_F(AtomicFileTest, CommitAllRenamesEveryOutput) {
  AtomicOutputFile a(path("a.txt")), b(path("b.txt"));
  a.stream() << "A";
  b.stream() << "B";
  commit_all({&a, &b});
  EXPECT_TRUE(a.committed() && b.committed());
  EXPECT_EQ(slurp(path("a.txt")) + slurp(path("b.txt")), "AB");
  EXPECT_THROW(commit_all({&a}), Error);
}

TEST(AtomicFileNames, TemporaryNamesAreRecognised) {
  EXPECT_TRUE(is_temporary_name(".out.ply.tmp-1234-0123456789abcdef"));
  EXPECT_TRUE(is_temporary_name(".nnnn~1a2b3c4d.tmp-7-fedcba9876543210"));
  EXPECT_FALSE(is_temporary_name("out.ply.tmp-1234-0123456789abcdef"));   // not hidden
  EXPECT_FALSE(is_temporary_name(".out.ply.tmp-1234-0123456789abcde"));   // 15 digits
  EXPECT_FALSE(is_temporary_name(".out.ply.tmp-12x4-0123456789abcdef"));  // not a PID
  EXPECT_FALSE(is_temporary_name(".out.ply.tmp-1234-0123456789ABCDEF"));  // not ours
  EXPECT_FALSE(is_temporary_name(".out.ply"));
}

TEST_F(AtomicFileTest, RemoveStaleTemporariesKeepsThoseOfLiveProcesses) {
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) _exit(0);
  waitpid(child, nullptr, 0);  // its PID is now free (not reused this quickly)
  const std::string dead = ".r.json.tmp-" + std::to_string(child) + "-0123456789abcdef";
  const std::string live = ".r.txt.tmp-" + std::to_string(getppid()) + "-0123456789abcdef";
  const std::string mine = ".r.csv.tmp-" + std::to_string(getpid()) + "-0123456789abcdef";
  for (const std::string& n : {dead, live, mine, std::string("r.json")}) put(path(n), "x");
  EXPECT_EQ(remove_stale_temporaries(dir_), 1);
  EXPECT_THAT(entries(), ::testing::UnorderedElementsAre(live, mine, "r.json"));
}

TEST_F(AtomicFileTest, KilledWriterLeavesTargetIntact) {
  const std::string target = path("out.txt");
  put(target, "old contents\n");
  int pipe_fd[2];
  ASSERT_EQ(pipe(pipe_fd), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    AtomicOutputFile out(target);
    out.stream() << std::string(3 << 20, 'n');  // larger than the buffer: reaches the disk
    out.stream().flush();
    const char ready = 1;
    (void)!write(pipe_fd[1], &ready, 1);
    pause();  // killed here, mid-write, before commit
    _exit(0);
  }
  char ready = 0;
  ASSERT_EQ(read(pipe_fd[0], &ready, 1), 1);
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  close(pipe_fd[0]);
  close(pipe_fd[1]);
  EXPECT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(slurp(target), "old contents\n");
  // The stray temporary is recognisable and never the target.
  int strays = 0;
  for (const auto& name : entries()) {
    if (name != "out.txt") {
      EXPECT_THAT(name, ::testing::StartsWith(".out.txt.tmp-"));
      ++strays;
    }
  }
  EXPECT_EQ(strays, 1);
}

}  // namespace
}  // namespace georient
