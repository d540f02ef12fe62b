// Many robustness queries on one model: one engine per thread, progress and cancellation on the caller.
#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <tuple>

#include "poise/base/random.h"
#include "poise/statics/robustness.h"

namespace poise {

std::string PushField::describe() const {
  char text[160];
  switch (kind) {
    case Kind::Inward:
      return "into the surface (-n)";
    case Kind::Fixed: {
      const Eigen::Vector3d d = direction.normalized();
      std::snprintf(text, sizeof text, "along (%.4g, %.4g, %.4g)", d.x(), d.y(), d.z());
      return text;
    }
    case Kind::Tilted:
      std::snprintf(text, sizeof text, "-n turned by up to %g deg (seed %llu)", tiltDegrees,
                    static_cast<unsigned long long>(seed));
      return text;
  }
  return "";
}

std::vector<RobustnessQuery> fieldQueries(const std::vector<int>& bodyIds, const std::vector<Eigen::Vector3d>& points,
                                          const std::vector<Eigen::Vector3d>& normals, const PushField& push) {
  if (push.kind == PushField::Kind::Fixed && !(push.direction.norm() > 0)) {
    throw std::invalid_argument("push direction: must not be zero");
  }
  std::vector<RobustnessQuery> out;
  out.reserve(points.size());
  Rng rng(splitmix64(push.seed));
  for (std::size_t i = 0; i < points.size(); ++i) {
    Eigen::Vector3d e = -normals[i];
    if (push.kind == PushField::Kind::Fixed) {
      e = push.direction.normalized();
    } else if (push.kind == PushField::Kind::Tilted) {
      Eigen::Vector3d axis(rng.normal(), rng.normal(), rng.normal());
      axis -= axis.dot(normals[i]) * normals[i];
      if (axis.norm() < 1e-9) axis = normals[i].unitOrthogonal();
      // the share is drawn only when it matters, so that every point turned keeps its sequence of draws
      const bool turned = push.tiltedShare >= 1 || rng.uniform() < push.tiltedShare;
      const double turn = turned ? rng.uniform(0, push.tiltDegrees) * M_PI / 180 : 0.0;
      e = Eigen::AngleAxisd(turn, axis.normalized()) * e;
    }
    out.push_back({bodyIds[i], points[i], e});
  }
  return out;
}

namespace {

// queries with the same body and similar point and direction have similar optimal LP bases: solving them
// one after another keeps the warm starts short
std::vector<std::size_t> localityOrder(const std::vector<RobustnessQuery>& queries) {
  Aabb box;
  for (const auto& q : queries) box.extend(q.p_W);
  const Eigen::Vector3d extent = box.size().cwiseMax(1e-9);
  // Morton (z-order) code of the point on a 1024^3 grid: neighbours on the curve are neighbours in space
  auto morton = [&](const Eigen::Vector3d& p) {
    std::uint64_t code = 0;
    std::uint32_t c[3];
    for (int k = 0; k < 3; ++k)
      c[k] = static_cast<std::uint32_t>(std::min(1023.0, 1024.0 * (p[k] - box.min[k]) / extent[k]));
    for (int bit = 9; bit >= 0; --bit) {
      for (int k = 0; k < 3; ++k) code = (code << 1) | ((c[k] >> bit) & 1u);
    }
    return code;
  };
  std::vector<std::tuple<int, int, std::uint64_t, std::size_t>> keys;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const RobustnessQuery& q = queries[i];
    int axis = 0;  // dominant axis and sign of the direction: the face pushed on
    q.e_W.cwiseAbs().maxCoeff(&axis);
    keys.emplace_back(q.body, 2 * axis + (q.e_W[axis] > 0 ? 1 : 0), morton(q.p_W), i);
  }
  std::sort(keys.begin(), keys.end());
  std::vector<std::size_t> order;
  for (const auto& k : keys) order.push_back(std::get<3>(k));
  return order;
}

}  // namespace

RobustnessField::RobustnessField(const RobustnessEngine& engine, const RobustnessFieldOptions& options) {
  const int threads = options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
  for (int t = 0; t < std::max(1, threads); ++t) engines_.push_back(engine.clone());
}

RobustnessField::~RobustnessField() = default;

std::vector<RobustnessResult> RobustnessField::evaluate(const std::vector<RobustnessQuery>& queries) {
  NullProgress quiet;
  return evaluate(queries, quiet);
}

std::vector<RobustnessResult> RobustnessField::evaluate(const std::vector<RobustnessQuery>& queries,
                                                        Progress& progress) {
  std::vector<RobustnessResult> results(queries.size());
  if (queries.empty()) return results;
  const int threads = std::min(static_cast<int>(engines_.size()), static_cast<int>(queries.size()));
  const std::vector<std::size_t> order = localityOrder(queries);
  std::atomic<std::size_t> done{0};
  std::atomic<bool> stop{false};
  std::exception_ptr failure;
  std::mutex failureMutex;
  // thread t takes chunks t, t + T, t + 2T, ... of consecutive queries in locality order: warm starts stay
  // short, the load stays balanced, and every run solves the same sequence on each engine, so the results
  // are bit-for-bit reproducible
  const std::size_t n = queries.size();
  const std::size_t chunk = std::clamp<std::size_t>(n / (32 * static_cast<std::size_t>(threads)), 1, 16);
  const std::size_t stride = chunk * static_cast<std::size_t>(threads);
  auto work = [&](RobustnessEngine* mine, std::size_t first, bool reports) {
    auto last = std::chrono::steady_clock::now();
    try {
      for (std::size_t begin = first; begin < n && !stop; begin += stride) {
        for (std::size_t k = begin; k < std::min(n, begin + chunk) && !stop; ++k) {
          results[order[k]] = mine->evaluate(queries[order[k]]);
          ++done;
        }
        if (!reports) continue;
        const auto now = std::chrono::steady_clock::now();
        if (now - last > std::chrono::milliseconds(50)) {
          last = now;
          progress.report(static_cast<double>(done) / static_cast<double>(n), "robustness");
          if (progress.cancelled()) stop = true;
        }
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(failureMutex);
      if (!failure) failure = std::current_exception();
      stop = true;
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) {
    pool.emplace_back(work, engines_[static_cast<std::size_t>(t)].get(), chunk * static_cast<std::size_t>(t), false);
  }
  // the caller's thread works too and reports progress (Progress is only called on this thread)
  work(engines_.front().get(), 0, true);
  // then waits for the others, still reporting and honouring cancellation
  while (done < n && !stop) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
    progress.report(static_cast<double>(done) / static_cast<double>(n), "robustness");
    if (progress.cancelled()) stop = true;
  }
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  if (progress.cancelled() || done < n) throw Cancelled();
  progress.report(1.0, "robustness");
  return results;
}

int bodyAtPoint(const StaticsModel& model, const Eigen::Vector3d& p_W, double tolerance) {
  int best = -1;
  double bestDistance = tolerance;
  for (std::size_t i = 0; i < model.bodies.size(); ++i) {
    if (model.bodies[i].fixed) continue;
    double d = std::numeric_limits<double>::infinity();  // to the nearest of its solids' surfaces
    for (const ConvexPolyhedron* solid : model.bodies[i].solids())
      d = std::min(d, std::abs(solid->signedPlaneDistance(p_W)));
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
  s.infinite =
      static_cast<std::size_t>(std::count_if(values.begin(), values.end(), [](double v) { return std::isinf(v); }));
  s.maxFinite = 0;
  for (double v : values) {
    if (std::isfinite(v)) s.maxFinite = std::max(s.maxFinite, v);
  }
  return s;
}

std::string certaintyName(RobustnessResult::Certainty certainty) {
  switch (certainty) {
    case RobustnessResult::Certainty::Exact:
      return "exact";
    case RobustnessResult::Certainty::Unchecked:
      return "unchecked";
    case RobustnessResult::Certainty::Certified:
      return "certified";
    case RobustnessResult::Certainty::Uncertified:
      return "uncertified";
  }
  return "unchecked";
}

}  // namespace poise
