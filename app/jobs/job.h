#pragma once
// Job: core work on a worker thread, with poise::Progress adapted to queued Qt signals (QtCore only).
// Subclasses implement run() — called on the worker, never on the thread that owns the job — and keep their
// result in members that the owner reads after finished(). The GUI thread never runs a solver.
#include <QObject>
#include <QString>
#include <atomic>
#include <functional>
#include <memory>

#include "poise/base/progress.h"

class QThread;

namespace poise::app {

class Job : public QObject {
  Q_OBJECT

 public:
  enum class State { Idle, Running, Finished, Cancelled, Failed };

  explicit Job(QObject* parent = nullptr);
  /// Cancels and waits for the worker if it still runs. Every subclass's destructor must call
  /// stopWorker() first: by the time this one runs, the subclass's members that run() uses are gone.
  ~Job() override;

  /// Start run() on a new worker thread (once per job).
  void start();
  /// Ask the work to stop; cancelled() follows when it has.
  void cancel();
  /// Block until the worker is done (tests, shutdown); false on timeout.
  bool wait(int ms = -1);

  State state() const { return state_; }
  bool isRunning() const { return state_ == State::Running; }
  bool cancelRequested() const { return cancelRequested_.load(); }
  /// The failure message after failed().
  QString errorText() const { return error_; }

 Q_SIGNALS:
  /// fraction of the whole job in [0, 1] and the stage name, at most ~30 times a second
  void progress(double fraction, const QString& stage);
  void finished();
  void cancelled();
  void failed(const QString& message);
  /// after any of finished(), cancelled(), failed()
  void done();

 protected:
  /// Cancel the worker and wait for it to finish (idempotent); the first line of every subclass's destructor.
  void stopWorker();
  /// The work, on the worker thread. Report through `progress`; throw poise::Cancelled when
  /// progress.cancelled(), or any std::exception with a message that teaches.
  virtual void run(Progress& progress) = 0;

 private:
  class Reporter;
  void workerDone();

  State state_ = State::Idle;
  std::atomic<bool> cancelRequested_{false};
  QThread* thread_ = nullptr;
  // written on the worker, read after the thread has finished
  enum class Outcome { Finished, Cancelled, Failed } outcome_ = Outcome::Finished;
  QString error_;
};

/// Process events on the calling thread until `done()` holds or `ms` milliseconds have passed (tests,
/// shutdown: a job's done() arrives as a queued signal); returns done().
bool processEventsUntil(const std::function<bool()>& done, int ms);

/// Runs the latest of a stream of requests: a new request cancels the running job and starts when it has
/// stopped; results of superseded jobs are dropped. Used for the live status after each edit.
class LatestJobRunner : public QObject {
  Q_OBJECT

 public:
  using Factory = std::function<std::unique_ptr<Job>()>;
  explicit LatestJobRunner(QObject* parent = nullptr);
  ~LatestJobRunner() override;

  void request(Factory factory);
  bool isBusy() const { return current_ != nullptr; }
  /// Block until idle (tests).
  bool waitIdle(int ms);

 Q_SIGNALS:
  /// the latest job ended (finished, failed or cancelled without a newer request); it is deleted after
  void jobDone(poise::app::Job* job);

 private:
  void startPending();
  std::unique_ptr<Job> current_;
  Factory pending_;
};

}  // namespace poise::app
