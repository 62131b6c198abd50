// georient: atomic file output — a reader never sees a half-written file.
//
// Model: every output is written to a temporary file in the target's own directory, named
//
//     <dir>/.<name>.tmp-<pid>-<16 hex digits>
//
// (same directory, so the final rename(2) never crosses a file system), and only on commit() is
// it flushed, fsync(2)ed and renamed over the target. POSIX rename(2) replaces the target
// atomically: any other process sees either the complete old file or the complete new one.
//
// Failure modes, all reported by throwing georient::Error with the path and strerror(errno):
//  - the temporary cannot be created (missing directory, no permission): thrown by the
//    constructor; nothing is created;
//  - a write fails (ENOSPC "No space left on device", EIO, ...): the stream goes bad and commit()
//    throws; the temporary is removed by the destructor and the old target stays intact;
//  - fsync, close or rename fail: commit() throws, the old target stays intact.
// Without commit() (an exception unwinding past the writer, an early return) the destructor
// removes the temporary. If the process is killed (SIGKILL, power loss) no destructor runs: the
// target is still intact (old content or absent), and a stray `.<name>.tmp-*` may remain; it is
// never mistaken for the output. remove_pending_temporaries() deletes the temporaries of live
// writers and is async-signal-safe, so a SIGINT/SIGTERM handler may call it before _exit().
//
// The temporary is created with mode 0666 & ~umask, like an ordinary file. After the rename the
// directory is fsync()ed too (best effort), so the new name survives a crash.
#pragma once

#include <memory>
#include <ostream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace georient {

/// Writes a file so that the target is replaced atomically, or not at all.
///
/// Usage: `AtomicOutputFile out(path); out.stream() << ...; out.commit();`
/// Not copyable or movable (the stream is handed out by reference). Not thread-safe; distinct
/// objects may be used from distinct threads.
class AtomicOutputFile {
 public:
  /// Creates the temporary next to `target_path`. Throws georient::Error naming the temporary's
  /// path and the cause when it cannot be created.
  explicit AtomicOutputFile(const std::string& target_path);
  /// Removes the temporary unless commit() succeeded; never throws.
  ~AtomicOutputFile();
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;

  /// Binary stream onto the temporary (no newline translation; unformatted writes are raw bytes).
  /// A failed write sets badbit; the cause is reported by commit().
  std::ostream& stream();

  /// Flushes, checks that every write succeeded, fsyncs, closes and renames the temporary over the
  /// target. Throws georient::Error (path, cause) on any failure, after which the object is
  /// finished and its destructor removes the temporary. Calling commit() twice throws.
  void commit();

  const std::string& target_path() const;
  const std::string& temporary_path() const;
  bool committed() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Replaces `path` atomically by `contents` (see AtomicOutputFile). Throws georient::Error.
void write_file_atomically(const std::string& path, std::string_view contents);

/// Writes several files as one step: every temporary is created and written first, and only
/// when all succeeded are they renamed, in order. A bad path or a write error therefore leaves
/// none of the outputs changed (only a failing rename, after the first, could leave a mix).
/// Each pair is (path, contents). Throws georient::Error.
void write_files_atomically(const std::vector<std::pair<std::string, std::string>>& files);

/// Unlinks the temporaries of every AtomicOutputFile not yet committed or destroyed. Only calls
/// unlink(2) on preallocated names, so it is async-signal-safe; for use in a signal handler
/// followed by _exit(). Tracks up to 64 live writers per process (further ones are not tracked).
void remove_pending_temporaries() noexcept;

}  // namespace georient
