// SceneInput from a planner's clouds (no torch here).
#include "poise/ml/diffusion_model.h"

namespace poise::ml {

SceneInput sceneInputFrom(const Planner& clouds) {
  SceneInput input{clouds.sceneCloud().points, clouds.sceneCloud().normals,
                   clouds.sceneCloud().scalar("robustness")->values, {}};
  for (const auto& body : clouds.evaluator().sceneModel().bodies) {
    ConvexPlanes planes;
    for (const auto& f : body.hull_W.faces) {
      planes.normals.push_back(f.normal);
      planes.offsets.push_back(f.offset);
    }
    input.bodies.push_back(std::move(planes));
  }
  return input;
}

}  // namespace poise::ml
