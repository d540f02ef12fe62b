// Many robustness queries on one model: one engine per thread, progress and cancellation on the caller.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <thread>

#include "poise/robustness.h"

namespace poise {

std::vector<RobustnessResult> evaluateField(const RobustnessEngine& engine, const std::vector<RobustnessQuery>& queries,
                                            Progress& progress, const RobustnessFieldOptions& options) {
  std::vector<RobustnessResult> results(queries.size());
  int threads = options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::clamp(threads, 1, std::max(1, static_cast<int>(queries.size())));
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<bool> stop{false};
  std::exception_ptr failure;
  std::mutex failureMutex;
  auto work = [&](std::unique_ptr<RobustnessEngine> mine) {
    try {
      for (std::size_t i = next++; i < queries.size() && !stop; i = next++) {
        results[i] = mine->evaluate(queries[i]);
        ++done;
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(failureMutex);
      if (!failure) failure = std::current_exception();
      stop = true;
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, engine.clone());
  // the caller's thread works too, and between queries reports progress
  {
    auto mine = engine.clone();
    auto last = std::chrono::steady_clock::now();
    try {
      for (std::size_t i = next++; i < queries.size() && !stop; i = next++) {
        results[i] = mine->evaluate(queries[i]);
        ++done;
        const auto now = std::chrono::steady_clock::now();
        if (now - last > std::chrono::milliseconds(50)) {
          last = now;
          progress.report(static_cast<double>(done) / static_cast<double>(queries.size()), "robustness");
          if (progress.cancelled()) stop = true;
        }
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(failureMutex);
      if (!failure) failure = std::current_exception();
      stop = true;
    }
  }
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  if (progress.cancelled()) throw Cancelled();
  progress.report(1.0, "robustness");
  return results;
}

int bodyAtPoint(const StaticsModel& model, const Eigen::Vector3d& p_W, double tolerance) {
  int best = -1;
  double bestDistance = tolerance;
  for (std::size_t i = 0; i < model.bodies.size(); ++i) {
    if (model.bodies[i].fixed) continue;
    const double d = std::abs(model.bodies[i].hull_W.signedPlaneDistance(p_W));
    if (d <= bestDistance) {
      // the first body wins ties (a point on a shared contact face lies on both)
      if (best < 0 || d < bestDistance) best = static_cast<int>(i);
      bestDistance = d;
    }
  }
  return best;
}

RobustnessSummary summarise(std::vector<double> values) {
  RobustnessSummary s;
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());  // +inf sorts last
  s.min = values.front();
  const std::size_t n = values.size();
  s.median = n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);  // inf if either is inf
  s.infinite = static_cast<std::size_t>(std::count_if(values.begin(), values.end(), [](double v) { return std::isinf(v); }));
  s.maxFinite = 0;
  for (double v : values) {
    if (std::isfinite(v)) s.maxFinite = std::max(s.maxFinite, v);
  }
  return s;
}

}  // namespace poise
