#include "poise/scene/variation.h"

#include <cmath>

#include "poise/base/random.h"

namespace poise {

Pose SceneVariation::transform(const Eigen::Vector3d& gravity) const {
  const Eigen::Vector3d up = gravity.norm() > 0 ? Eigen::Vector3d(-gravity.normalized()) : Eigen::Vector3d::UnitZ();
  Pose X;
  X.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, up));
  X.position = translation;
  return X;
}

SceneVariation drawVariation(std::uint64_t seed, const VariationRanges& ranges) {
  Rng rng(seed);
  SceneVariation v;
  v.yaw = rng.uniform(0.0, 2.0 * M_PI);
  v.translation.x() = rng.uniform(-ranges.maxTranslationXY, ranges.maxTranslationXY);
  v.translation.y() = rng.uniform(-ranges.maxTranslationXY, ranges.maxTranslationXY);
  v.translation.z() = rng.uniform(-ranges.maxTranslationZ, ranges.maxTranslationZ);
  v.shuffleSeed = rng.next();
  return v;
}

SceneSpec applyVariation(const SceneSpec& scene, const SceneVariation& variation) {
  SceneSpec out = scene;
  const Pose X_VW = variation.transform(scene.settings.gravity);  // nominal world W -> varied world V
  for (auto& b : out.bodies) b.X_WB = X_VW * b.X_WB;
  if (out.object) out.object->X_WB = X_VW * out.object->X_WB;
  return out;
}

}  // namespace poise
