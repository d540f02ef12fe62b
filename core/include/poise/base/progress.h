#pragma once
// Progress and cancellation for long core work, with no Qt: the app adapts it to signals, the CLI to a
// progress bar on stderr.
#include <atomic>
#include <string>

namespace poise {

class Progress {
 public:
  virtual ~Progress() = default;
  /// fraction in [0, 1] of the whole job, and a short stage name ("sampling", "solving", ...)
  virtual void report(double fraction, const std::string& stage) = 0;
  /// true once cancellation was requested; long loops check it and stop early
  virtual bool cancelled() const = 0;
};

/// Progress that ignores reports and is never cancelled.
class NullProgress final : public Progress {
 public:
  void report(double, const std::string&) override {}
  bool cancelled() const override { return false; }
};

/// Thrown by core work that stopped because Progress::cancelled() became true.
class Cancelled : public std::exception {
 public:
  const char* what() const noexcept override { return "cancelled"; }
};

}  // namespace poise
