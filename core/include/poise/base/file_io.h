#pragma once
// Small file helpers shared by every writer: nothing is ever half-written.
#include <string>

namespace poise {

/// Which input limit (poise/base/limits.h) bounds a file's size: fileBytes, or documentBytes for a scene or object.
enum class FileKind { Any, Document };

/// Read a whole file; throws InputError("<path>: cannot read: <reason>") on failure: a file that does
/// not open, a folder, a pipe, a device or a socket (a read from those could wait for ever), or a file
/// above its kind's size limit. Inside an InputScope the file is noted as an input.
std::string readFile(const std::string& path, FileKind kind = FileKind::Any);

/// Throws readFile's InputError for a path that is not an existing regular file within its kind's size
/// limit, without reading it: for readers that open the file themselves (assimp). Notes it as an input.
void requireReadableFile(const std::string& path, FileKind kind = FileKind::Any);

/// Write to "<path>.tmp-<pid>-<n>" in the same folder, flush, then rename over `path`: the one output
/// policy of every command. Throws InputError naming the path; the temporary is removed on failure.
/// Refused, and left as they are: a path that exists and is not a regular file (a device, a folder, a
/// pipe), a symbolic link whose target does not exist (or a loop of links), and inside an InputScope a file
/// the command has read or one inside a folder it reads (noteInputFolder). A link to an existing file has
/// its target written (the link stays); a replaced file keeps its permission bits (and owner, for root).
/// Temporaries left beside `path` by a process that no longer runs (killed while writing) are removed first.
void writeFileAtomically(const std::string& path, const std::string& content);

/// writeFileAtomically's refusals, without writing: for outputs known before long work (train's model).
void checkWritable(const std::string& path);

/// While one is alive (the CLI holds one for each command it runs), the files that readFile and the other
/// readers open are the command's inputs, which writeFileAtomically will not replace. One at a time;
/// outside any, nothing is noted (the workbench saves onto the file it opened).
class InputScope {
 public:
  InputScope();
  ~InputScope();
  InputScope(const InputScope&) = delete;
  InputScope& operator=(const InputScope&) = delete;
};

/// Notes `path` (an existing file) as an input of the current InputScope; nothing outside one.
void noteInput(const std::string& path);
/// Notes a folder the command reads as a whole (a dataset): no file inside it, at any depth, is written.
void noteInputFolder(const std::string& folder);
/// The command replaces this input on purpose (`model upgrade F --out F`, train's checkpoint it resumes
/// from): writing it is allowed, even after it is read again.
void releaseInput(const std::string& path);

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
