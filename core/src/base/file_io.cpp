#include "poise/file_io.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>

#include "poise/diagnostics.h"

namespace poise {

std::string readFile(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
    throw InputError(path, "cannot read: it is a folder, not a file. Give the file inside it.");
  }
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

void writeFileAtomically(const std::string& requested, const std::string& content) {
  // a symbolic link is followed: its target is replaced, the link stays; anything but a regular file
  // (a device, a folder, a pipe) is refused, since the rename would replace it by a file
  std::string path = requested;
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0 && S_ISLNK(st.st_mode)) {
    if (char* target = ::realpath(path.c_str(), nullptr)) {
      path = target;
      std::free(target);
    }
  }
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    const char* kind = S_ISDIR(st.st_mode) ? "a folder" : S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) ? "a device"
                       : S_ISFIFO(st.st_mode)                                     ? "a pipe"
                                                                                  : "not a regular file";
    throw InputError(requested, std::string("cannot write: it is ") + kind +
                                    "; outputs are written to regular files only. Give a file path.");
  }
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
      throw InputError(folder, "is being written by another run (" + (who.empty() ? std::string("holder unknown") : who) +
                                   "); wait for it to finish or choose another --out folder");
    }
    // the file may have been removed by a holder that just finished: lock the file the path names
    struct stat locked {}, named {};
    if (::fstat(fd_, &locked) == 0 && ::stat(path_.c_str(), &named) == 0 && locked.st_ino == named.st_ino &&
        locked.st_dev == named.st_dev) {
      char host[256] = "?";
      ::gethostname(host, sizeof host - 1);
      char started[64];
      const std::time_t now = std::time(nullptr);
      std::strftime(started, sizeof started, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
      const std::string text =
          "pid " + std::to_string(::getpid()) + " on " + host + ", started " + started + "\n";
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
