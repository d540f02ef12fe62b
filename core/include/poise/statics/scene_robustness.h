#pragma once
// A scene's robustness field, the one pipeline behind heatmaps, the planner's weights and the robustness after
// placing: surface cloud → queries → engine → does the scene stand? → every point in parallel.
#include <string>
#include <vector>

#include "poise/cloud/point_cloud.h"
#include "poise/statics/robustness.h"
#include "poise/statics/robustness_decoupled.h"

namespace poise {

class Progress;

/// What an unstable or interpenetrating scene means for a robustness query: the end of their texts below.
inline constexpr const char* kRobustnessUndefined = "robustness is undefined";

/// The one wording of an unstable scene: "the scene does not stand on its own (top cannot be balanced); "
/// followed by what it means for the caller (`consequence`, e.g. "nothing can be placed on it").
std::string sceneUnstableText(const std::string& unstableBody, const std::string& consequence = kRobustnessUndefined);

/// The one wording of an interpenetrating scene: "bodies \"a\" and \"b\" interpenetrate by 0.05 m
/// (penetration_tolerance 0.005 m); move them apart" (the deepest pair's; "" if none is deeper than the tolerance).
std::string sceneInterpenetrationText(const StaticsModel& model);

struct SceneFieldOptions {
  std::string engine = "lp";  ///< makeRobustnessEngine's names
  FrictionPyramid pyramid;
  DecoupledOptions::Check check = DecoupledOptions::Check::Off;  ///< decoupled engines only
  PushField push;                                                ///< the paper's field: into the surface
  int threads = 0;                                               ///< 0: hardware concurrency
  /// What an unstable scene means to the caller, the end of its SceneUnstable text.
  std::string unstableConsequence = kRobustnessUndefined;
  /// false: the caller knows the scene is separated and stands (the placed scene of a stable placement),
  /// so neither is checked again.
  bool checkScene = true;
};

struct SceneField {
  std::vector<RobustnessQuery> queries;   ///< one per cloud point, in cloud order
  std::vector<RobustnessResult> results;  ///< in query order
  std::string engine;                     ///< the engine's name
  bool groupsTruncated = false;           ///< a decoupled engine stopped enumerating toppling groups
  std::vector<double> values() const;     ///< results[i].value
};

/// R(p, e) at every point of `cloud`, a surface cloud whose bodyIds index `model`'s bodies.
/// Throws SceneUnstable (sceneUnstableText, or sceneInterpenetrationText + "; robustness is undefined") when the
/// scene is checked and does not stand or interpenetrates, std::invalid_argument for an empty cloud, an unknown
/// engine or a check on the LP, Cancelled when `progress` asks to stop.
SceneField sceneRobustnessField(const StaticsModel& model, const PointCloud& cloud, const SceneFieldOptions& options,
                                Progress* progress = nullptr);

}  // namespace poise
