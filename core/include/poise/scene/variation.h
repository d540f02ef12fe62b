#pragma once
// Scene variations (docs/scene-format.md): rotation about gravity, translation, point shuffle; reproducible from
// (scene, seed).
#include <cstdint>

#include "poise/geometry/geometry.h"
#include "poise/scene/scene_spec.h"

namespace poise {

/// Ranges of a variation (defaults as in docs/scene-format.md).
struct VariationRanges {
  double maxTranslationXY = 2.0;  ///< m, uniform in [-v, v] along x and y
  double maxTranslationZ = 0.5;   ///< m, uniform in [-v, v] along z
};

struct SceneVariation {
  double yaw = 0;                                         ///< rad, about the gravity axis, in [0, 2π)
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  ///< m
  std::uint64_t shuffleSeed = 0;                          ///< seed for the cloud's point shuffle
  /// X_W'W: maps the nominal scene frame to the varied one (rotation about the world origin, then shift)
  Pose transform(const Eigen::Vector3d& gravity) const;
};

/// The variation drawn for `seed`.
SceneVariation drawVariation(std::uint64_t seed, const VariationRanges& ranges = {});

/// Apply a variation to every body (the ground moves with the scene) and to the object's pose.
SceneSpec applyVariation(const SceneSpec& scene, const SceneVariation& variation);

}  // namespace poise
