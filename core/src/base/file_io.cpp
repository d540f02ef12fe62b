#include "poise/base/file_io.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <vector>

#include "poise/base/diagnostics.h"
#include "poise/base/limits.h"

namespace poise {

namespace {

const char* kindOf(const struct stat& st) {
  return S_ISDIR(st.st_mode)                          ? "a folder"
         : S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) ? "a device"
         : S_ISFIFO(st.st_mode)                       ? "a pipe"
         : S_ISSOCK(st.st_mode)                       ? "a socket"
                                                      : "not a regular file";
}

// the inputs of the command running now (InputScope): files by identity, folders by their real path
struct Inputs {
  std::mutex mutex;
  bool active = false;
  std::map<std::pair<dev_t, ino_t>, std::string> files;
  std::set<std::pair<dev_t, ino_t>> released;                // inputs the command replaces on purpose
  std::vector<std::pair<std::string, std::string>> folders;  // real path, as given
};
Inputs& inputs() {
  static Inputs i;
  return i;
}

std::string realPath(const std::string& path) {
  char* r = ::realpath(path.c_str(), nullptr);
  if (!r) return {};
  std::string out = r;
  std::free(r);
  return out;
}

// the input that writing `path` (a link already followed) would replace, as the command was given it; "" if none
std::string inputAt(const std::string& path, bool& folder) {
  Inputs& in = inputs();
  const std::lock_guard<std::mutex> lock(in.mutex);
  if (!in.active) return {};
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    const auto it = in.files.find({st.st_dev, st.st_ino});
    if (it != in.files.end() && in.released.count(it->first) == 0) {
      folder = false;
      return it->second;
    }
  }
  const std::string parent = realPath(parentDirectory(path));
  if (parent.empty()) return {};
  for (const auto& [real, given] : in.folders) {
    if (parent == real || parent.compare(0, real.size() + 1, real + "/") == 0) {
      folder = true;
      return given;
    }
  }
  return {};
}

// a scope begins or ends with nothing noted
void resetInputs(bool active) {
  Inputs& in = inputs();
  const std::lock_guard<std::mutex> lock(in.mutex);
  in.active = active;
  in.files.clear();
  in.released.clear();
  in.folders.clear();
}

// `path`, already stat'ed as `st`, as an input of the current scope
void noteInput(const std::string& path, const struct stat& st) {
  Inputs& in = inputs();
  const std::lock_guard<std::mutex> lock(in.mutex);
  if (in.active) in.files.emplace(std::make_pair(st.st_dev, st.st_ino), path);
}

}  // namespace

InputScope::InputScope() { resetInputs(true); }

InputScope::~InputScope() { resetInputs(false); }

void noteInput(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) noteInput(path, st);
}

void noteInputFolder(const std::string& folder) {
  Inputs& in = inputs();
  const std::lock_guard<std::mutex> lock(in.mutex);
  if (!in.active) return;
  const std::string real = realPath(folder);
  if (!real.empty()) in.folders.emplace_back(real, folder);
}

void releaseInput(const std::string& path) {
  Inputs& in = inputs();
  const std::lock_guard<std::mutex> lock(in.mutex);
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) in.released.emplace(st.st_dev, st.st_ino);
}

void requireReadableFile(const std::string& path, FileKind kind) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    if (errno == ELOOP)
      throw InputError(path, "cannot read: it is a loop of symbolic links. Give the file's own path.");
    throw InputError(path, std::string("cannot read: ") + std::strerror(errno) + ". Check the path.");
  }
  if (S_ISDIR(st.st_mode)) throw InputError(path, "cannot read: it is a folder, not a file. Give the file inside it.");
  if (!S_ISREG(st.st_mode)) {
    throw InputError(path, std::string("cannot read: it is ") + kindOf(st) +
                               ", not a regular file (reading it could wait for ever). Give the path of a file.");
  }
  const bool document = kind == FileKind::Document;
  const std::size_t limit = document ? inputLimits().documentBytes : inputLimits().fileBytes;
  if (static_cast<std::size_t>(st.st_size) > limit) {
    const std::size_t raised = document ? raisedInputLimits().documentBytes : raisedInputLimits().fileBytes;
    throw InputError(path,
                     "cannot read: it " + sizeAboveLimit(static_cast<std::size_t>(st.st_size), limit, raised,
                                                         document ? "a scene or object file" : "a file read whole"));
  }
  noteInput(path, st);
}

std::string readFile(const std::string& path, FileKind kind) {
  requireReadableFile(path, kind);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, std::string("cannot read: ") + std::strerror(errno) + ". Check the path.");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path, "cannot read: I/O error");
  return ss.str();
}

namespace {

// the temporaries being written now, in fixed storage so that a signal handler can remove them
constexpr int kSlots = 64;
constexpr std::size_t kPathBytes = 4096;
struct TemporarySlot {
  std::atomic<bool> claimed{false}, live{false};
  char path[kPathBytes];
};
TemporarySlot slots[kSlots];

class RegisteredTemporary {
 public:
  explicit RegisteredTemporary(const std::string& path) {
    if (path.size() >= kPathBytes) return;
    for (int i = 0; i < kSlots; ++i) {
      bool expected = false;
      if (slots[i].claimed.compare_exchange_strong(expected, true)) {
        std::memcpy(slots[i].path, path.c_str(), path.size() + 1);
        slots[i].live = true;
        slot_ = i;
        return;
      }
    }
  }
  ~RegisteredTemporary() {
    if (slot_ < 0) return;
    slots[slot_].live = false;
    slots[slot_].claimed = false;
  }
  RegisteredTemporary(const RegisteredTemporary&) = delete;
  RegisteredTemporary& operator=(const RegisteredTemporary&) = delete;

 private:
  int slot_ = -1;
};

// "<name>.tmp-<pid>-<n>" beside `path` left by a process that no longer runs (killed while writing)
void removeStaleTemporaries(const std::string& path) {
  const std::string prefix = fileName(path) + ".tmp-", folder = parentDirectory(path);
  DIR* dir = ::opendir(folder.c_str());
  if (!dir) return;
  while (const dirent* entry = ::readdir(dir)) {
    const std::string name = entry->d_name;
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    char* end = nullptr;
    const long pid = std::strtol(name.c_str() + prefix.size(), &end, 10);
    if (pid <= 0 || *end != '-' || pid == ::getpid()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == -1 && errno == ESRCH) ::unlink((folder + "/" + name).c_str());
  }
  ::closedir(dir);
}

}  // namespace

void removeTemporaryFiles() noexcept {
  for (auto& slot : slots) {
    if (slot.live) ::unlink(slot.path);
  }
}

namespace {

// the file writeFileAtomically(requested) replaces (a link to an existing file followed), after every
// refusal of the output policy; `existing` is set when it is there
std::string outputTarget(const std::string& requested, struct stat& existing, bool& exists) {
  std::string path = requested;
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0 && S_ISLNK(st.st_mode)) {
    const std::string target = realPath(path);
    if (target.empty()) {
      if (errno == ELOOP) {
        throw InputError(requested, "cannot write: it is a loop of symbolic links. Give a file path.");
      }
      char link[4096];
      const ssize_t n = ::readlink(path.c_str(), link, sizeof link - 1);
      const std::string to = n > 0 ? std::string(link, static_cast<std::size_t>(n)) : std::string("?");
      throw InputError(requested, "cannot write: it is a symbolic link to " + to +
                                      ", which does not exist; an output follows a link only to an existing file. "
                                      "Give the file's own path.");
    }
    path = target;
  }
  exists = ::stat(path.c_str(), &existing) == 0;
  if (exists && !S_ISREG(existing.st_mode)) {
    throw InputError(requested, std::string("cannot write: it is ") + kindOf(existing) +
                                    "; outputs are written to regular files only. Give a file path.");
  }
  bool folder = false;
  const std::string input = inputAt(path, folder);
  if (!input.empty()) {
    throw InputError(requested,
                     folder ? "cannot write: it is inside " + input +
                                  ", a folder this command reads; writing there would change that input. "
                                  "Choose another output path."
                            : "cannot write: it is " +
                                  (input == requested ? std::string("an input") : "the input " + input) +
                                  " of this command; writing it would replace that input. Choose another output path.");
  }
  return path;
}

}  // namespace

void checkWritable(const std::string& path) {
  struct stat st {};
  bool exists = false;
  (void)outputTarget(path, st, exists);
}

void writeFileAtomically(const std::string& requested, const std::string& content) {
  struct stat st {};
  bool exists = false;
  const std::string path = outputTarget(requested, st, exists);
  removeStaleTemporaries(path);
  static std::atomic<unsigned> counter{0};
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  const RegisteredTemporary registered(tmp);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) {
    // the temporary beside the file failed: the folder is the problem, name it
    throw InputError(path, std::string("cannot write: cannot create a file in ") + parentDirectory(path) + " (" +
                               std::strerror(errno) + "). Check that the folder exists and is writable.");
  }
  if (exists) {  // the replaced file's permission bits (and, for root, its owner) carry over
    if (::fchmod(::fileno(f), st.st_mode & 07777) != 0) {
      // a file system without modes keeps the default
    }
    if (::geteuid() == 0 && ::fchown(::fileno(f), st.st_uid, st.st_gid) != 0) {
      // the owner stays root
    }
  }
  const bool written = std::fwrite(content.data(), 1, content.size(), f) == content.size();
  const bool flushed = std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  const int saved = errno;
  std::fclose(f);
  if (!written || !flushed) {
    std::remove(tmp.c_str());
    throw InputError(path, std::string("cannot write: ") + std::strerror(saved));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    std::remove(tmp.c_str());
    throw InputError(path, std::string("cannot replace file: ") + std::strerror(e));
  }
}

FolderLock::FolderLock(const std::string& folder) : path_(folder + "/.lock") {
  for (int attempt = 0; attempt < 100; ++attempt) {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) {
      throw InputError(folder, std::string("cannot create its lock file .lock: ") + std::strerror(errno) +
                                   ". Check that the folder is writable.");
    }
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int e = errno;
      char holder[512] = {0};
      const ssize_t n = ::pread(fd_, holder, sizeof holder - 1, 0);
      ::close(fd_);
      fd_ = -1;
      if (e != EWOULDBLOCK) throw InputError(path_, std::string("cannot lock: ") + std::strerror(e));
      std::string who(holder, n > 0 ? static_cast<std::size_t>(n) : 0);
      while (!who.empty() && (who.back() == '\n' || who.back() == ' ')) who.pop_back();
      throw InputError(folder, "is being written by another run (" +
                                   (who.empty() ? std::string("holder unknown") : who) +
                                   "); wait for it to finish or choose another --out folder");
    }
    // the file may have been removed by a holder that just finished: lock the file the path names
    struct stat locked {
    }, named{};
    if (::fstat(fd_, &locked) == 0 && ::stat(path_.c_str(), &named) == 0 && locked.st_ino == named.st_ino &&
        locked.st_dev == named.st_dev) {
      char host[256] = "?";
      ::gethostname(host, sizeof host - 1);
      char started[64];
      const std::time_t now = std::time(nullptr);
      std::strftime(started, sizeof started, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
      const std::string text = "pid " + std::to_string(::getpid()) + " on " + host + ", started " + started + "\n";
      if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, text.data(), text.size(), 0) < 0) {
        // the lock holds without its description
      }
      return;
    }
    ::close(fd_);
    fd_ = -1;
  }
  throw InputError(path_, "cannot lock: the lock file keeps being replaced");
}

FolderLock::~FolderLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());  // while still holding the lock: a waiting run then finds no file or a new one
  ::close(fd_);
}

std::string exactText(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string parentDirectory(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

std::string fileName(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace poise
