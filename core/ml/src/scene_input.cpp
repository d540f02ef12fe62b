// The model's inputs from core types: SceneInput from a placement problem, training examples from a dataset
// (no torch here).
#include "poise/ml/diffusion_model.h"

#include <algorithm>
#include <cmath>

namespace poise::ml {

SceneInput sceneInputFrom(const PlacementProblem& problem) {
  SceneInput input{problem.sceneCloud().points, problem.sceneCloud().normals, problem.robustness(), {},
                   problem.objectCom_O()};
  // one convex body per solid: a compound body's parts (its hull would fill its cavities)
  for (const auto& body : problem.evaluator().sceneModel().bodies) {
    for (const ConvexPolyhedron* solid : body.solids()) {
      ConvexPlanes planes;
      for (const auto& f : solid->faces) {
        planes.normals.push_back(f.normal);
        planes.offsets.push_back(f.offset);
      }
      input.bodies.push_back(std::move(planes));
    }
  }
  return input;
}

TrainingSet trainingSet(const Dataset& data, const std::string& excludedScene) {
  TrainingSet set;
  double sumSquares = 0;
  for (const auto& s : data.scenes) {
    if (s.name == excludedScene) continue;
    ++set.scenes;
    for (const auto& X : s.placements) {
      const auto* robustness = s.cloud.scalar("robustness");
      set.examples.push_back({&s.cloud.points, &s.cloud.normals, &data.object.points, X, robustness ? &robustness->values : nullptr});
      sumSquares += X.position.squaredNorm();
    }
  }
  if (!set.examples.empty()) {
    set.positionScale = std::max(0.1, std::sqrt(sumSquares / (3.0 * static_cast<double>(set.examples.size()))));
  }
  return set;
}

}  // namespace poise::ml
