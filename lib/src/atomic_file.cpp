#include "georient/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <random>
#include <streambuf>
#include <vector>

#include "georient/error.hpp"

namespace georient {
namespace {

std::string errno_text(int err) { return std::strerror(err); }

// Registry of live temporaries for remove_pending_temporaries(): fixed storage, so the signal
// handler touches no allocator and no lock.
constexpr int kMaxTracked = 64;
constexpr std::size_t kMaxTrackedPath = 4096;
struct TrackedSlot {
  std::atomic<int> state{0};  // 0 free, 1 being filled or cleared, 2 live
  char path[kMaxTrackedPath];
};
std::array<TrackedSlot, kMaxTracked> g_slots;

int track(const std::string& path) {
  if (path.size() >= kMaxTrackedPath) return -1;
  for (int i = 0; i < kMaxTracked; ++i) {
    int expected = 0;
    if (g_slots[i].state.compare_exchange_strong(expected, 1)) {
      std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
      g_slots[i].state.store(2);
      return i;
    }
  }
  return -1;
}

void untrack(int slot) {
  if (slot >= 0) g_slots[slot].state.store(0);
}

// A streambuf over a POSIX file descriptor, so that write errors keep their errno (ENOSPC) and
// commit() can fsync the very descriptor that was written.
class FdStreamBuf : public std::streambuf {
 public:
  explicit FdStreamBuf(int fd) : fd_(fd), buffer_(1 << 20) {
    setp(buffer_.data(), buffer_.data() + buffer_.size());
  }
  int error() const { return error_; }

 protected:
  int_type overflow(int_type ch) override {
    if (!flush_buffer()) return traits_type::eof();
    if (!traits_type::eq_int_type(ch, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(ch);
      pbump(1);
    }
    return traits_type::not_eof(ch);
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    if (n <= epptr() - pptr()) {
      std::memcpy(pptr(), s, static_cast<std::size_t>(n));
      pbump(static_cast<int>(n));
      return n;
    }
    if (!flush_buffer()) return 0;
    if (n < static_cast<std::streamsize>(buffer_.size())) {
      std::memcpy(pptr(), s, static_cast<std::size_t>(n));
      pbump(static_cast<int>(n));
      return n;
    }
    return write_all(s, static_cast<std::size_t>(n)) ? n : 0;  // large block: no extra copy
  }
  int sync() override { return flush_buffer() ? 0 : -1; }

 private:
  bool write_all(const char* data, std::size_t size) {
    if (error_ != 0) return false;
    while (size > 0) {
      ssize_t written = ::write(fd_, data, size);
      if (written < 0) {
        if (errno == EINTR) continue;
        error_ = errno;
        return false;
      }
      data += written;
      size -= static_cast<std::size_t>(written);
    }
    return true;
  }
  bool flush_buffer() {
    const std::size_t size = static_cast<std::size_t>(pptr() - pbase());
    setp(buffer_.data(), buffer_.data() + buffer_.size());
    return write_all(buffer_.data(), size);
  }

  int fd_;
  int error_ = 0;
  std::vector<char> buffer_;
};

std::string directory_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

}  // namespace

struct AtomicOutputFile::Impl {
  std::string target;
  std::string temporary;
  int fd = -1;
  int slot = -1;
  bool committed = false;
  bool finished = false;
  std::unique_ptr<FdStreamBuf> buf;
  std::unique_ptr<std::ostream> stream;
};

AtomicOutputFile::AtomicOutputFile(const std::string& target_path) : impl_(new Impl) {
  if (target_path.empty() || target_path.back() == '/') {
    throw Error("cannot write \"" + target_path + "\": not a file name");
  }
  impl_->target = target_path;
  const auto slash = target_path.find_last_of('/');
  const std::string dir_prefix =
      slash == std::string::npos ? std::string() : target_path.substr(0, slash + 1);
  const std::string name = target_path.substr(dir_prefix.size());
  std::random_device device;
  std::mt19937_64 rng((static_cast<std::uint64_t>(device()) << 32) ^ device());
  for (int attempt = 0; attempt < 100; ++attempt) {
    char suffix[64];
    std::snprintf(suffix, sizeof suffix, ".tmp-%ld-%016llx", static_cast<long>(::getpid()),
                  static_cast<unsigned long long>(rng()));
    std::string candidate = dir_prefix + "." + name + suffix;
    // O_EXCL: never reuse or clobber another writer's temporary.
    const int fd = ::open(candidate.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) {
      impl_->temporary = std::move(candidate);
      impl_->fd = fd;
      break;
    }
    if (errno != EEXIST) {
      const int err = errno;
      throw Error("cannot create temporary \"" + candidate + "\" for \"" + target_path +
                  "\": " + errno_text(err));
    }
  }
  if (impl_->fd < 0) {
    throw Error("cannot create a unique temporary for \"" + target_path + "\"");
  }
  impl_->slot = track(impl_->temporary);
  impl_->buf = std::make_unique<FdStreamBuf>(impl_->fd);
  impl_->stream = std::make_unique<std::ostream>(impl_->buf.get());
}

AtomicOutputFile::~AtomicOutputFile() {
  if (!impl_) return;
  if (impl_->fd >= 0) ::close(impl_->fd);
  if (!impl_->committed && !impl_->temporary.empty()) ::unlink(impl_->temporary.c_str());
  untrack(impl_->slot);
}

std::ostream& AtomicOutputFile::stream() { return *impl_->stream; }

const std::string& AtomicOutputFile::target_path() const { return impl_->target; }

const std::string& AtomicOutputFile::temporary_path() const { return impl_->temporary; }

bool AtomicOutputFile::committed() const { return impl_->committed; }

void AtomicOutputFile::commit() {
  Impl& m = *impl_;
  if (m.finished) throw Error("\"" + m.target + "\": commit() called twice");
  m.finished = true;
  const std::string what =
      "cannot write \"" + m.target + "\" (temporary \"" + m.temporary + "\"): ";
  m.stream->flush();
  if (m.buf->error() != 0) throw Error(what + errno_text(m.buf->error()));
  if (!*m.stream) throw Error(what + "stream error");
  if (::fsync(m.fd) != 0) throw Error(what + "fsync: " + errno_text(errno));
  const int fd = m.fd;
  m.fd = -1;
  if (::close(fd) != 0) throw Error(what + "close: " + errno_text(errno));
  if (::rename(m.temporary.c_str(), m.target.c_str()) != 0) {
    throw Error(what + "rename: " + errno_text(errno));
  }
  m.committed = true;
  untrack(m.slot);
  m.slot = -1;
  // Best effort: make the new directory entry durable; the rename itself already succeeded.
  const int dir_fd = ::open(directory_of(m.target).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd >= 0) {
    ::fsync(dir_fd);
    ::close(dir_fd);
  }
}

void write_file_atomically(const std::string& path, std::string_view contents) {
  AtomicOutputFile out(path);
  out.stream().write(contents.data(), static_cast<std::streamsize>(contents.size()));
  out.commit();
}

void write_files_atomically(const std::vector<std::pair<std::string, std::string>>& files) {
  std::vector<std::unique_ptr<AtomicOutputFile>> outs;
  for (const auto& [path, contents] : files) {
    outs.push_back(std::make_unique<AtomicOutputFile>(path));
    outs.back()->stream().write(contents.data(), static_cast<std::streamsize>(contents.size()));
  }
  for (auto& out : outs) out->commit();
}

void remove_pending_temporaries() noexcept {
  for (auto& slot : g_slots) {
    if (slot.state.load() == 2) ::unlink(slot.path);
  }
}

}  // namespace georient
