#pragma once
// A progress bar with ETA on stderr (only when stderr is a terminal), cancelled by Ctrl-C.
#include <chrono>
#include <ostream>
#include <string>

#include "poise/base/progress.h"

namespace poise::cli {

/// For the headless process: SIGINT, SIGTERM and SIGHUP remove the temporaries of the writes in progress
/// before the process dies of the signal; SIGXFSZ is ignored, so a write past a file-size limit fails.
void installSignalCleanup();

class TerminalProgress final : public Progress {
 public:
  /// installs a SIGINT handler for its lifetime: the first Ctrl-C asks the work to stop cleanly
  explicit TerminalProgress(std::ostream& err);
  ~TerminalProgress() override;
  void report(double fraction, const std::string& stage) override;
  bool cancelled() const override;
  /// ends the bar's line (call before printing anything else)
  void finish();

 private:
  std::ostream& err_;
  bool terminal_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_, lastDraw_;
  std::string stage_;
  std::chrono::steady_clock::time_point stageStart_;
};

}  // namespace poise::cli
