// georient: atomic file output — a reader never sees a half-written file.
//
// Model: a regular output is written to a temporary file in the target's own directory, named
//
//     <dir>/.<name>.tmp-<pid>-<16 hex digits>
//
// (same directory, so the final rename(2) never crosses a file system), and only on commit() is
// it flushed, fsync(2)ed and renamed over the target. POSIX rename(2) replaces the target
// atomically: any other process sees either the complete old file or the complete new one.
// When ".<name>" plus the suffix would exceed the directory's NAME_MAX (255 bytes on Linux), the
// name part is cut and an 8-hex-digit hash of the whole name is added (".<cut>~<hash>.tmp-..."),
// so every name that is valid for the target is valid for its temporary.
//
// What the target is decides how it is written (the path is resolved when the writer is made):
//  - "-" is standard output, and "/dev/stdout", "/dev/stderr", "/dev/fd/N", "/proc/self/fd/N"
//    are that descriptor: written directly at its current position, never opened, closed,
//    truncated or renamed;
//  - a symbolic link is followed (the whole chain, also when the last target does not exist yet):
//    the link stays, its target is replaced, the temporary is made in the target's directory;
//  - an existing regular file: replaced by rename; the new file keeps the old one's permission
//    bits (e.g. 0600) and, when the process may (root), its owner and group; other hard links to
//    the old file keep the old content (rename replaces a name, not an inode);
//  - a character device or a FIFO (/dev/null, a named pipe): opened and written directly, no
//    temporary, no rename — the node is never replaced. Such a write cannot be undone: what was
//    written before a failure has been delivered;
//  - a directory, block device or socket: refused (georient::Error), nothing is written;
//  - a missing file: created by the rename, mode 0666 & ~umask.
//
// Failure modes, all reported by throwing georient::Error with the path and strerror(errno):
//  - the temporary cannot be created (missing directory, no permission): thrown by the
//    constructor; nothing is created;
//  - a write fails (ENOSPC "No space left on device", EIO, EFBIG, ...): the stream goes bad and
//    commit() throws; the temporary is removed by the destructor and the old target stays intact;
//  - fsync, close or rename fail: commit() throws, the old target stays intact.
// Without commit() (an exception unwinding past the writer, an early return) the destructor
// removes the temporary. If the process is killed (SIGKILL, power loss) no destructor runs: the
// target is still intact (old content or absent), and a stray `.<name>.tmp-<pid>-*` may remain;
// it is never mistaken for the output, and remove_stale_temporaries() deletes it once that
// process is gone. remove_pending_temporaries() deletes the temporaries of live writers and is
// async-signal-safe, so a signal handler may call it before it ends the process.
//
// Several outputs of one step (commit_all, write_files_atomically): all temporaries are written,
// flushed, fsynced and closed first; then the direct outputs (devices, FIFOs, standard output)
// are flushed; only when everything succeeded are the temporaries renamed, in order. Any failure
// before the renames removes every temporary and leaves every old file. The one remaining window
// is between the renames: a rename that fails after an earlier one succeeded (EIO, a directory
// that cannot grow) leaves the earlier outputs new and the later ones old; the error then names
// both lists. A signal cannot open that window: every signal is blocked in the renaming thread
// during the renames, and remove_pending_temporaries() called from another thread waits (up to 2
// s) until they are done, so a SIGTERM lands before or after the whole set. Only SIGKILL or a
// power loss between two renames can still leave a mixed set.
//
// After the renames each directory is fsync()ed too (best effort), so the new names survive a
// crash.
// Layer: io (target georient_io, sources in lib/src/io/; docs/ARCHITECTURE.md).
#pragma once

#include <memory>
#include <ostream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace georient {

/// Writes a file so that the target is replaced atomically, or not at all (see the file comment
/// for devices, FIFOs, standard output and symbolic links).
///
/// Usage: `AtomicOutputFile out(path); out.stream() << ...; out.commit();`
/// Not copyable or movable (the stream is handed out by reference). Not thread-safe; distinct
/// objects may be used from distinct threads.
class AtomicOutputFile {
 public:
  /// Creates the temporary next to the (resolved) target, or opens a device/FIFO target. Throws
  /// georient::Error naming the path and the cause when it cannot. Opening a FIFO blocks until a
  /// reader opens it.
  explicit AtomicOutputFile(const std::string& target_path);
  /// Removes the temporary unless commit() succeeded; never throws.
  ~AtomicOutputFile();
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;

  /// Binary stream onto the temporary (no newline translation; unformatted writes are raw bytes).
  /// A failed write sets badbit; the cause is reported by commit().
  std::ostream& stream();

  /// Flushes, checks that every write succeeded, fsyncs, closes and renames the temporary over the
  /// target (direct targets: flushes and checks). Throws georient::Error (path, cause) on any
  /// failure, after which the object is finished and its destructor removes the temporary.
  /// Calling commit() twice throws.
  void commit();

  /// The path as given.
  const std::string& target_path() const;
  /// The file that is replaced: target_path() with its symbolic links followed.
  const std::string& resolved_path() const;
  /// The temporary; empty for a direct target (device, FIFO, standard output).
  const std::string& temporary_path() const;
  /// True when the target is written directly (no temporary, no rename).
  bool direct() const;
  bool committed() const;

 private:
  friend void commit_all(const std::vector<AtomicOutputFile*>& files);
  friend void write_files_atomically(const std::vector<std::pair<std::string, std::string>>& files);
  void prepare();  // flush, check, fsync, close: everything but the rename
  void publish();  // the rename (inside commit_all's critical section)
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Commits several writers as one step, all or none (see the file comment): prepares every
/// temporary, then flushes the direct targets, then renames the temporaries in order with all
/// signals blocked. On a failure before the renames nothing is replaced; the writers are finished
/// either way. Throws georient::Error naming the failing output.
void commit_all(const std::vector<AtomicOutputFile*>& files);

/// Replaces `path` atomically by `contents` (see AtomicOutputFile). Throws georient::Error.
void write_file_atomically(const std::string& path, std::string_view contents);

/// Writes several files as one step (commit_all): every temporary is created, written and
/// fsynced first, and only when all succeeded are they renamed, in order. Each pair is (path,
/// contents). Throws georient::Error.
void write_files_atomically(const std::vector<std::pair<std::string, std::string>>& files);

/// Unlinks the temporaries of every AtomicOutputFile not yet committed or destroyed, after
/// waiting (at most 2 s) for other threads that are creating or renaming temporaries. From then
/// on this process makes and renames no more temporaries (constructors and commits throw), so it
/// is meant for the end of the process: a signal handler calls it, then dies. Async-signal-safe
/// (atomics, unlink(2), clock_gettime(2) only). Tracks up to 256 live writers per process.
void remove_pending_temporaries() noexcept;

/// True once remove_pending_temporaries() was called: the process is ending (a signal), and
/// writers throw. A caller's clean-up (e.g. removing stale outputs after a failure) should then
/// leave the files as they are.
bool process_ending() noexcept;

/// Removes, in `directory`, the temporaries (`.NAME.tmp-PID-HEX`) left by processes that no
/// longer exist (kill(PID, 0) fails with ESRCH); a live process's temporaries are kept. Returns
/// the number removed. Errors reading the directory are ignored (returns 0).
int remove_stale_temporaries(const std::string& directory) noexcept;

/// True when `name` (a file name, no directory) has the form of a temporary of this module.
bool is_temporary_name(std::string_view name);

}  // namespace georient
