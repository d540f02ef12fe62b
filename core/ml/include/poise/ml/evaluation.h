#pragma once
// The model-card evaluation (the paper's protocol): a model's candidates in seeded variations of a scene,
// sampled with guidance and without, as sampled and settled along gravity, every candidate validated —
// optionally with expert-planner placements on the same variations. One pipeline for `evaluate` and
// `reproduce`; the seeds of each variation are a function of (seed, variation index) only.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "poise/base/progress.h"
#include "poise/ml/diffusion_model.h"
#include "poise/placement/planner.h"
#include "poise/placement/settle.h"

namespace poise::ml {

struct EvaluationOptions {
  int variations = 10;
  std::uint64_t seed = 0;
  /// the guided setting's configuration (the other: its unguided(), the network alone), count and threads;
  /// the seed is set per batch
  SampleOptions sampling;
  PlannerOptions clouds;                ///< cloud sizes, pyramid, engine; cloudSeed is set per variation
  ValidityOptions validity;             ///< robustness after placing: engine, pyramid, points, threads
  std::optional<SettleOptions> settle;  ///< also score the same candidates settled along gravity
  bool robustnessAfterPlacing = true;   ///< min/median robustness of the scene with each valid candidate placed
  /// also judge the as-sampled candidates with the scene's contact and penetration tolerances both set to
  /// each of these (m)
  std::vector<double> tolerances;
  int plannerPlacements = 0;  ///< expert-planner placements per variation (same clouds and field)
};

/// The seeds of variation v: the scene variation, both clouds, the two batches and the planner's runs.
struct VariationSeeds {
  std::uint64_t variation = 0, clouds = 0, unguided = 0, guided = 0;
  std::uint64_t plan(int i) const;  ///< seed of the i-th planner placement
};
VariationSeeds variationSeeds(std::uint64_t seed, int v);

struct CandidateResult {
  Pose X_WO;
  bool penetrationFree = false, valid = false;
  double minRobustness = 0, medianRobustness = 0;  ///< N, when robustnessComputed (valid candidates only)
  bool robustnessComputed = false;
  std::vector<char> validAtTolerance;  ///< as sampled only: one per EvaluationOptions::tolerances
};

struct BatchResult {
  std::vector<CandidateResult> candidates;
  double sampleSeconds = 0;      ///< the network's batch (with guidance, if any)
  double settleSeconds = 0;      ///< settling the batch (settled batches)
  double validitySeconds = 0;    ///< validating every candidate
  double robustnessSeconds = 0;  ///< robustness after placing of the valid ones
  int valid() const;
  int penetrationFree() const;
};

struct PlannerPlacement {
  std::uint64_t seed = 0;
  PlanResult result;
  double minRobustness = 0, medianRobustness = 0;  ///< after placing, when result.success
  double robustnessSeconds = 0;
};

struct VariationResult {
  VariationSeeds seeds;
  double fieldSeconds = 0;       ///< the scene's robustness field (guidance's and the planner's input)
  BatchResult unguided, guided;  ///< as sampled
  BatchResult unguidedSettled, guidedSettled;
  std::vector<PlannerPlacement> plans;
};

/// Runs the evaluation; reports progress within [from, to] of `progress` and throws Cancelled when asked.
std::vector<VariationResult> evaluateModel(const SceneSpec& scene, const ObjectSpec& object,
                                           const DiffusionModel& model, const EvaluationOptions& options,
                                           Progress& progress, double from = 0, double to = 1);

}  // namespace poise::ml
