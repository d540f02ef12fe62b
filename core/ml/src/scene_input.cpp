// The model's inputs from core types: SceneInput from a placement problem, training examples from a dataset
// (no torch here).
#include "poise/ml/diffusion_model.h"

#include <algorithm>
#include <cmath>

#include "poise/geometry/convex_hull.h"
#include "poise/statics/statics_model.h"

namespace poise::ml {
namespace {

// which body rests on which (an interface whose normal, from a into b, is within ~45° of +z: b rests on a),
// each body's support polygon, and its load (LoadBody)
LoadPaths loadPathsOf(const StaticsModel& model, double objectMass) {
  LoadPaths paths;
  paths.objectMass = objectMass;
  const std::size_t n = model.bodies.size();
  paths.bodies.resize(n);
  std::vector<std::vector<Eigen::Vector2d>> contacts(n);
  for (const auto& f : model.interfaces) {
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    for (const auto& c : f.points) normal += c.n_W;
    if (f.points.empty() || normal.norm() == 0) continue;
    const double up = normal.normalized().z();
    if (std::abs(up) < kUpwardCos) continue;
    const int below = up > 0 ? f.a : f.b, above = up > 0 ? f.b : f.a;
    paths.bodies[static_cast<std::size_t>(above)].supporters.push_back(below);
    for (const auto& c : f.points) contacts[static_cast<std::size_t>(above)].push_back(c.p_W.head<2>());
  }
  std::vector<double> carried(n, 0.0);
  std::vector<Eigen::Vector3d> carriedMoment(n, Eigen::Vector3d::Zero());
  for (std::size_t i = 0; i < n; ++i) {
    LoadBody& b = paths.bodies[i];
    std::sort(b.supporters.begin(), b.supporters.end());
    b.supporters.erase(std::unique(b.supporters.begin(), b.supporters.end()), b.supporters.end());
    b.fixed = model.bodies[i].fixed;
    b.support = contacts[i].empty() ? std::vector<Eigen::Vector2d>{} : convexHull2d(std::move(contacts[i]));
  }
  // i's weight counts in the load of i and, down a chain of bodies each resting on one body only, of the
  // bodies under it: a body on several shares its load among them in a way the load step does not model
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = i, links = 0; links <= n; ++links) {
      carried[k] += model.bodies[i].mass;
      carriedMoment[k] += model.bodies[i].mass * model.bodies[i].com_W;
      if (paths.bodies[k].supporters.size() != 1) break;
      k = static_cast<std::size_t>(paths.bodies[k].supporters.front());
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    paths.bodies[i].loadMass = carried[i];
    if (carried[i] > 0) paths.bodies[i].loadCom_W = carriedMoment[i] / carried[i];
  }
  return paths;
}

}  // namespace

SceneInput sceneInputFrom(const PlacementProblem& problem) {
  SceneInput input{
      problem.sceneCloud().points, problem.sceneCloud().normals, problem.robustness(), {}, problem.objectCom_O()};
  // one convex body per solid: a compound body's parts (its hull would fill its cavities)
  const StaticsModel& model = problem.evaluator().sceneModel();
  input.loads = loadPathsOf(model, problem.evaluator().objectGeometry().mass.mass);
  for (std::size_t k = 0; k < model.bodies.size(); ++k) {
    for (const ConvexPolyhedron* solid : model.bodies[k].solids()) {
      input.loads.solidBody.push_back(static_cast<int>(k));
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

std::string objectMismatch(const ModelMetadata& model, const std::string& objectName) {
  if (model.objectName.empty() || model.objectName == objectName) return "";
  return "was trained to place \"" + model.objectName + "\", not \"" + objectName +
         "\"; its placements of another object are not meaningful";
}

TrainingSet trainingSet(const Dataset& data, const std::string& excludedScene) {
  TrainingSet set;
  double sumSquares = 0;
  for (const auto& s : data.scenes) {
    if (s.name == excludedScene) continue;
    ++set.scenes;
    for (const auto& X : s.placements) {
      const auto* robustness = s.cloud.scalar("robustness");
      set.examples.push_back(
          {&s.cloud.points, &s.cloud.normals, &data.object.points, X, robustness ? &robustness->values : nullptr});
      sumSquares += X.position.squaredNorm();
    }
  }
  if (!set.examples.empty()) {
    set.positionScale = std::max(0.1, std::sqrt(sumSquares / (3.0 * static_cast<double>(set.examples.size()))));
  }
  return set;
}

}  // namespace poise::ml
