#pragma once
// proposePlacements: the one sample → settle → validate → rank pipeline of a model in a scene, used by
// `sample`, `serve` and the workbench's denoising panel alike. The candidates are denoised in one batch,
// optionally settled along gravity (beyond the paper), each validated (with the robustness after placing
// when the validity options ask for it); "best" is the valid candidate of highest minimum robustness.
#include <optional>
#include <vector>

#include "poise/base/progress.h"
#include "poise/ml/diffusion_model.h"
#include "poise/placement/planner.h"
#include "poise/placement/settle.h"

namespace poise::ml {

struct ProposalOptions {
  SampleOptions sampling;
  std::optional<SettleOptions> settle;  ///< settle each candidate along gravity before it is validated
  ValidityOptions validity;             ///< computeRobustness: min/median robustness after placing
  bool trace = false;                   ///< keep the full denoising trace
  /// the penetration and gap of every candidate at every step (x_T, each step's pose, the settled pose):
  /// what the workbench charts over the steps; implies the trace
  bool stepClearance = false;
};

struct ProposedCandidate {
  Pose sampled;                        ///< the network's final pose
  std::optional<SettleResult> settle;  ///< when settling was asked for
  Pose X_WO;                           ///< the pose validated: the settled one, else the sampled one
  ValidityReport report;
};

struct Proposal {
  std::vector<ProposedCandidate> candidates;
  int best = -1;  ///< index of the valid candidate with the highest min robustness; -1: none
  int validCount = 0;
  SampleTrace trace;  ///< when ProposalOptions::trace or stepClearance
  /// with the trace: the network's inputs — the scene cloud with its robustness field, the object cloud
  /// (frame O) — so that the guidance loss can be looked into at any traced pose
  SceneInput scene;
  std::vector<Eigen::Vector3d> objectPoints, objectNormals;
  /// [step][candidate]: step 0 = x_T, step s = after denoising step s, then the settled pose when settling
  std::vector<std::vector<PoseClearance>> clearance;
  SampleTiming timing;
  double settleSeconds = 0, validitySeconds = 0, clearanceSeconds = 0;
  /// the batch as the paper times it: sampling, settling and validity
  double batchSeconds() const { return timing.total + settleSeconds + validitySeconds; }
};

/// Runs the pipeline on the problem's clouds and robustness field. With `progress`, reports within [0, 1]
/// and throws Cancelled between the stages when asked.
Proposal proposePlacements(const PlacementProblem& problem, const DiffusionModel& model, const ProposalOptions& options,
                           Progress* progress = nullptr);

}  // namespace poise::ml
