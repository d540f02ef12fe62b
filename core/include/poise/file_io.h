#pragma once
// Small file helpers shared by every writer: nothing is ever half-written.
#include <string>

namespace poise {

/// Read a whole file; throws InputError("<path>: cannot read: <reason>") on failure.
std::string readFile(const std::string& path);

/// Write to "<path>.tmp-<pid>-<n>" in the same folder, flush, then rename over `path`.
/// Throws InputError naming the path and the system error; the temporary is removed on failure.
/// A symbolic link's target is written (the link stays); a path that exists and is not a regular file
/// (a device, a folder, a pipe) is refused with an InputError, and left as it is.
/// Temporaries left beside `path` by a process that no longer runs (killed while writing) are removed first.
void writeFileAtomically(const std::string& path, const std::string& content);

/// Removes the temporaries of the writes in progress; async-signal-safe, for a fatal-signal handler.
void removeTemporaryFiles() noexcept;

/// An exclusive lock on a folder that one process writes (a dataset): the file "<folder>/.lock" holds the
/// holder's pid, host and start time while it runs and is removed when the lock is released. A second
/// process is refused with an InputError naming the holder; a holder killed outright (SIGKILL) releases it.
class FolderLock {
 public:
  explicit FolderLock(const std::string& folder);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  std::string path_;
  int fd_ = -1;
};

/// A double as text that reads back to the same value ("%.17g"; inf, -inf and nan as such).
std::string exactText(double v);

/// Folder part of a path ("." for a bare file name) and the last path component.
std::string parentDirectory(const std::string& path);
std::string fileName(const std::string& path);

}  // namespace poise
