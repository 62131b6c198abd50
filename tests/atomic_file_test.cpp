// Tests of georient/atomic_file.hpp: the target is replaced completely or not at all.
#include "georient/atomic_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>  // NOLINT(modernize-deprecated-headers): POSIX kill, SIGKILL, SIGXFSZ
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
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

TEST_F(AtomicFileTest, WriteFailureThrowsAtCommitAndKeepsOldFile) {
  // A file-size limit makes write(2) fail with EFBIG the way a full disk fails with ENOSPC.
  const std::string target = path("big.bin");
  put(target, "old");
  struct rlimit old_limit;
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old_limit), 0);
  auto old_handler = signal(SIGXFSZ, SIG_IGN);
  struct rlimit limit = old_limit;
  limit.rlim_cur = 1 << 20;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &limit), 0);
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
  setrlimit(RLIMIT_FSIZE, &old_limit);
  signal(SIGXFSZ, old_handler);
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

TEST_F(AtomicFileTest, RemovePendingTemporariesUnlinksLiveTemporaries) {
  AtomicOutputFile out(path("a.txt"));
  out.stream() << "data";
  ASSERT_TRUE(fs::exists(out.temporary_path()));
  remove_pending_temporaries();
  EXPECT_FALSE(fs::exists(out.temporary_path()));
  EXPECT_THROW(out.commit(), Error);  // the rename finds no temporary
  EXPECT_FALSE(fs::exists(path("a.txt")));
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
