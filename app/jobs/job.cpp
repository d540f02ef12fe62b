#include "jobs/job.h"

#include <QCoreApplication>
#include <QDeadlineTimer>
#include <QElapsedTimer>
#include <QMetaObject>
#include <QPointer>
#include <QThread>
#include <exception>
#include <mutex>

namespace poise::app {

// the Progress given to run(): throttled queued reports, cancellation from the job's flag
class Job::Reporter final : public Progress {
 public:
  explicit Reporter(Job* job) : job_(job) { clock_.start(); }
  void report(double fraction, const std::string& stage) override {
    if (clock_.elapsed() < 33 && fraction < 1.0 && stage == lastStage_) return;
    clock_.restart();
    lastStage_ = stage;
    const QString text = QString::fromStdString(stage);
    QPointer<Job> job(job_);
    QMetaObject::invokeMethod(
        job_,
        [job, fraction, text] {
          if (job) Q_EMIT job->progress(fraction, text);
        },
        Qt::QueuedConnection);
  }
  bool cancelled() const override { return job_->cancelRequested_.load(); }

 private:
  Job* job_;
  QElapsedTimer clock_;
  std::string lastStage_;
};

Job::Job(QObject* parent) : QObject(parent) {}

Job::~Job() {
  stopWorker();
  delete thread_;
}

void Job::stopWorker() {
  if (!thread_) return;
  cancelRequested_ = true;
  thread_->wait();
}

void Job::start() {
  if (state_ != State::Idle) return;
  state_ = State::Running;
  thread_ = QThread::create([this] {
    Reporter reporter(this);
    try {
      run(reporter);
      outcome_ = cancelRequested_ ? Outcome::Cancelled : Outcome::Finished;
    } catch (const Cancelled&) {
      outcome_ = Outcome::Cancelled;
    } catch (const std::exception& e) {
      outcome_ = Outcome::Failed;
      error_ = QString::fromStdString(e.what());
    } catch (...) {
      outcome_ = Outcome::Failed;
      error_ = tr("unknown error");
    }
  });
  thread_->setObjectName(QStringLiteral("poise-job"));
  // QThread::finished is emitted from the worker: queue it to this job's thread
  connect(thread_, &QThread::finished, this, &Job::workerDone, Qt::QueuedConnection);
  thread_->start();
}

void Job::cancel() { cancelRequested_ = true; }

bool Job::wait(int ms) {
  if (!thread_) return true;
  const bool ok = thread_->wait(ms < 0 ? QDeadlineTimer(QDeadlineTimer::Forever) : QDeadlineTimer(ms));
  if (ok) QCoreApplication::sendPostedEvents(this);  // deliver workerDone
  return ok;
}

void Job::workerDone() {
  if (state_ != State::Running) return;
  switch (outcome_) {
    case Outcome::Finished:
      state_ = State::Finished;
      Q_EMIT finished();
      break;
    case Outcome::Cancelled:
      state_ = State::Cancelled;
      Q_EMIT cancelled();
      break;
    case Outcome::Failed:
      state_ = State::Failed;
      Q_EMIT failed(error_);
      break;
  }
  Q_EMIT done();
}

LatestJobRunner::LatestJobRunner(QObject* parent) : QObject(parent) {}

LatestJobRunner::~LatestJobRunner() {
  if (current_) current_->cancel();
}

void LatestJobRunner::request(Factory factory) {
  pending_ = std::move(factory);
  if (current_) {
    current_->cancel();
    return;
  }
  startPending();
}

void LatestJobRunner::startPending() {
  if (!pending_) return;
  current_ = pending_();
  pending_ = nullptr;
  Job* job = current_.get();
  connect(job, &Job::done, this, [this, job] {
    std::unique_ptr<Job> ended = std::move(current_);
    if (pending_) {
      ended.release()->deleteLater();
      startPending();
      return;
    }
    Q_EMIT jobDone(job);
    ended.release()->deleteLater();
  });
  job->start();
}

bool processEventsUntil(const std::function<bool()>& done, int ms) {
  QElapsedTimer clock;
  clock.start();
  while (!done() && clock.elapsed() < ms) QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
  return done();
}

bool LatestJobRunner::waitIdle(int ms) {
  return processEventsUntil([this] { return !current_; }, ms);
}

}  // namespace poise::app
