#include "poise/ml/proposal.h"

#include <chrono>

#include "parallel_for.h"
#include "poise/ml/pose_representation.h"

namespace poise::ml {
namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

void stage(Progress* progress, double fraction, const char* what) {
  if (!progress) return;
  if (progress->cancelled()) throw Cancelled();
  progress->report(fraction, what);
}

}  // namespace

Proposal proposePlacements(const PlacementProblem& problem, const DiffusionModel& model, const ProposalOptions& options,
                           Progress* progress) {
  Proposal p;
  stage(progress, 0, "denoising");
  const bool keepTrace = options.trace || options.stepClearance;
  SceneInput input = sceneInputFrom(problem);
  const std::vector<Pose> poses = model.sample(input, problem.objectCloud().points, problem.objectCloud().normals,
                                               options.sampling, keepTrace ? &p.trace : nullptr, &p.timing);
  if (keepTrace) {
    p.scene = std::move(input);
    p.objectPoints = problem.objectCloud().points;
    p.objectNormals = problem.objectCloud().normals;
  }
  const PlacementEvaluator& evaluator = problem.evaluator();
  stage(progress, 0.6, "settling");
  const auto tSettle = Clock::now();
  p.candidates.resize(poses.size());
  const std::vector<SettleResult> settled =
      options.settle ? settleBatch(evaluator, poses, *options.settle) : std::vector<SettleResult>{};
  std::vector<Pose> judged = poses;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    ProposedCandidate& c = p.candidates[i];
    c.sampled = poses[i];
    if (options.settle) {
      c.settle = settled[i];
      judged[i] = settled[i].X_WO;
    }
    c.X_WO = judged[i];
  }
  p.settleSeconds = secondsSince(tSettle);
  stage(progress, 0.7, "validity");
  BatchValidity validity = validateBatch(evaluator, judged, options.validity, BatchRobustness::Stable);
  p.validitySeconds = validity.validitySeconds;
  double bestRobustness = -1;
  for (std::size_t i = 0; i < p.candidates.size(); ++i) {
    ProposedCandidate& c = p.candidates[i];
    c.report = std::move(validity.reports[i]);
    if (!c.report.valid) continue;
    ++p.validCount;
    if (c.report.minRobustness > bestRobustness) {
      bestRobustness = c.report.minRobustness;
      p.best = static_cast<int>(i);
    }
  }
  if (options.stepClearance) {
    stage(progress, 0.9, "clearance per step");
    const auto tClear = Clock::now();
    // one row per step, the candidates of a row on the sampler's threads; Cancel is checked between rows
    const auto row = [&](const auto& poseOf) {
      if (progress && progress->cancelled()) throw Cancelled();
      std::vector<PoseClearance> r(p.candidates.size());
      parallelFor(static_cast<long>(r.size()), options.sampling.threads, [&](long i) {
        r[static_cast<std::size_t>(i)] = evaluator.clearance(poseOf(static_cast<std::size_t>(i)));
      });
      p.clearance.push_back(std::move(r));
    };
    row([&](std::size_t i) { return fromVector9(p.trace.start[i]); });
    for (const auto& step : p.trace.poses) row([&](std::size_t i) { return fromVector9(step[i]); });
    if (options.settle) row([&](std::size_t i) { return p.candidates[i].X_WO; });
    p.clearanceSeconds = secondsSince(tClear);
  }
  if (progress) progress->report(1, "done");
  return p;
}

}  // namespace poise::ml
