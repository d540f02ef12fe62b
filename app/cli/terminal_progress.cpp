#include "cli/terminal_progress.h"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>

#include "poise/base/file_io.h"

namespace poise::cli {
namespace {

// a fatal signal: remove the temporaries of the writes in progress, then die of the signal as usual
void onFatalSignal(int sig) {
  removeTemporaryFiles();
  std::signal(sig, SIG_DFL);
  ::raise(sig);
}

std::atomic<bool> interrupted{false};
// the first Ctrl-C asks the work to stop cleanly; a second one stops the process at once
void onInterrupt(int sig) {
  if (interrupted) onFatalSignal(sig);
  interrupted = true;
}
using Handler = void (*)(int);
Handler previous = SIG_DFL;

std::string clock(double seconds) {
  const long s = static_cast<long>(seconds + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

}  // namespace

void installSignalCleanup() {
  std::signal(SIGINT, onFatalSignal);
  std::signal(SIGTERM, onFatalSignal);
  // nohup's ignored hang-up stays ignored
  if (std::signal(SIGHUP, onFatalSignal) == SIG_IGN) std::signal(SIGHUP, SIG_IGN);
  // past a file-size limit a write fails (EFBIG, reported like a full disk) instead of killing the process
  std::signal(SIGXFSZ, SIG_IGN);
}

TerminalProgress::TerminalProgress(std::ostream& err)
    : err_(err), terminal_(::isatty(STDERR_FILENO) == 1), start_(std::chrono::steady_clock::now()) {
  interrupted = false;
  previous = std::signal(SIGINT, onInterrupt);
  stageStart_ = lastDraw_ = start_;
}

TerminalProgress::~TerminalProgress() {
  finish();
  std::signal(SIGINT, previous);
}

void TerminalProgress::report(double fraction, const std::string& stage) {
  const auto now = std::chrono::steady_clock::now();
  if (stage != stage_) {
    stage_ = stage;
    stageStart_ = now;
  } else if (now - lastDraw_ < std::chrono::milliseconds(200) && fraction < 1.0) {
    return;
  }
  lastDraw_ = now;
  if (!terminal_) return;
  const int width = 30;
  const int filled = static_cast<int>(fraction * width + 0.5);
  const double elapsed = std::chrono::duration<double>(now - stageStart_).count();
  std::string eta = "--:--";
  if (fraction > 0.01) eta = clock(elapsed * (1 - fraction) / fraction);
  char line[256];
  std::snprintf(line, sizeof line, "\r%-28.28s [%s%s] %3d%%  elapsed %s  ETA %s ", stage.c_str(),
                std::string(static_cast<std::size_t>(filled), '#').c_str(),
                std::string(static_cast<std::size_t>(width - filled), '.').c_str(), static_cast<int>(fraction * 100),
                clock(elapsed).c_str(), eta.c_str());
  err_ << line << std::flush;
  drawn_ = true;
}

bool TerminalProgress::cancelled() const { return interrupted; }

void TerminalProgress::finish() {
  if (drawn_) err_ << "\n";
  drawn_ = false;
}

}  // namespace poise::cli
