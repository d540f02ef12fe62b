#include "poise/ml/evaluation.h"

#include <chrono>

#include "poise/base/random.h"
#include "poise/scene/variation.h"

namespace poise::ml {
namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// validates the poses (robustness after placing only for the valid ones, and only if asked)
BatchResult judge(const PlacementEvaluator& evaluator, const std::vector<Pose>& poses, const EvaluationOptions& o) {
  const BatchValidity v = validateBatch(evaluator, poses, o.validity,
                                        o.robustnessAfterPlacing ? BatchRobustness::Valid : BatchRobustness::None);
  BatchResult batch;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const ValidityReport& r = v.reports[i];
    CandidateResult c;
    c.X_WO = poses[i];
    c.penetrationFree = r.penetrationFree;
    c.valid = r.valid;
    if (r.robustnessComputed) {  // the valid ones, when asked (BatchRobustness::Valid)
      c.minRobustness = r.minRobustness;
      c.medianRobustness = r.medianRobustness;
      c.robustnessComputed = true;
    }
    batch.candidates.push_back(c);
  }
  batch.validitySeconds = v.validitySeconds;
  batch.robustnessSeconds = v.robustnessSeconds;
  return batch;
}

}  // namespace

std::uint64_t VariationSeeds::plan(int i) const {
  return splitmix64(splitmix64(variation ^ 0x504C414EULL) + static_cast<std::uint64_t>(i));
}

VariationSeeds variationSeeds(std::uint64_t seed, int v) {
  const auto uv = static_cast<std::uint64_t>(v);
  VariationSeeds s;
  s.variation = splitmix64(seed + uv);
  s.clouds = splitmix64(seed ^ (0xC10D + uv));
  s.unguided = s.guided = splitmix64(seed + 1000003ULL * (uv + 1));  // both settings start from the same noise
  return s;
}

int BatchResult::valid() const {
  int n = 0;
  for (const auto& c : candidates) n += c.valid ? 1 : 0;
  return n;
}

int BatchResult::penetrationFree() const {
  int n = 0;
  for (const auto& c : candidates) n += c.penetrationFree ? 1 : 0;
  return n;
}

std::vector<VariationResult> evaluateModel(const SceneSpec& scene, const ObjectSpec& object,
                                           const DiffusionModel& model, const EvaluationOptions& options,
                                           Progress& progress, double from, double to) {
  ValidityOptions quick = options.validity;
  quick.computeRobustness = false;
  std::vector<VariationResult> results;
  for (int v = 0; v < options.variations; ++v) {
    VariationResult result;
    result.seeds = variationSeeds(options.seed, v);
    const SceneSpec varied = applyVariation(scene, drawVariation(result.seeds.variation));
    PlannerOptions po = options.clouds;
    po.cloudSeed = result.seeds.clouds;
    const auto problem = std::make_shared<const PlacementProblem>(varied, object, po);
    const Planner planner(problem);
    result.fieldSeconds = problem->robustnessSeconds();
    const SceneInput input = sceneInputFrom(*problem);
    std::vector<PlacementEvaluator> atTolerance;
    for (const double t : options.tolerances) {
      SceneSpec loose = varied;
      loose.settings.contactTolerance = loose.settings.penetrationTolerance = t;
      atTolerance.emplace_back(loose, object.body, object.baseDirectory);
    }
    for (const bool guided : {false, true}) {
      // the guided setting is the configuration; the other the network alone (no guidance, no corrections)
      SampleOptions so = options.sampling;
      if (!guided) static_cast<SamplerConfig&>(so) = options.sampling.unguided();
      so.seed = guided ? result.seeds.guided : result.seeds.unguided;
      const auto tSample = Clock::now();
      const auto poses = model.sample(input, problem->objectCloud().points, problem->objectCloud().normals, so);
      const double sampleSeconds = secondsSince(tSample);
      BatchResult& sampled = guided ? result.guided : result.unguided;
      sampled = judge(problem->evaluator(), poses, options);
      sampled.sampleSeconds = sampleSeconds;
      for (auto& c : sampled.candidates) {
        for (const auto& e : atTolerance) c.validAtTolerance.push_back(e.evaluate(c.X_WO, quick).valid);
      }
      if (!options.settle) continue;
      const auto tSettle = Clock::now();
      std::vector<Pose> settledPoses;
      for (const auto& s : settleBatch(problem->evaluator(), poses, *options.settle)) settledPoses.push_back(s.X_WO);
      const double settleSeconds = secondsSince(tSettle);
      BatchResult& settled = guided ? result.guidedSettled : result.unguidedSettled;
      settled = judge(problem->evaluator(), settledPoses, options);
      settled.sampleSeconds = sampleSeconds;
      settled.settleSeconds = settleSeconds;
    }
    ValidityOptions full = options.validity;
    full.computeRobustness = true;
    for (int i = 0; i < options.plannerPlacements; ++i) {
      PlannerPlacement p;
      p.seed = result.seeds.plan(i);
      Rng rng(p.seed);
      p.result = planner.plan(rng);
      if (p.result.success) {
        const auto tRobust = Clock::now();
        const ValidityReport r = problem->evaluator().evaluate(p.result.X_WO, full);
        p.robustnessSeconds = secondsSince(tRobust);
        p.minRobustness = r.minRobustness;
        p.medianRobustness = r.medianRobustness;
      }
      result.plans.push_back(p);
      if (progress.cancelled()) throw Cancelled();
    }
    results.push_back(std::move(result));
    progress.report(from + (to - from) * (v + 1.0) / options.variations, "evaluating");
    if (progress.cancelled()) throw Cancelled();
  }
  return results;
}

}  // namespace poise::ml
