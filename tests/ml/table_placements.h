#pragma once
// The fixture of the model's tests: the Table scene and the cube with 1,024 scene and 256 object points,
// and the first `count` successful planner placements (seeds 0, 1, ...) as training examples.
#include <vector>

#include "poise/ml/diffusion_model.h"
#include "poise/placement/planner.h"
#include "poise/scene/scene_io.h"
#include "test_support.h"

namespace poise::test {

struct TablePlacements {
  Planner planner;
  std::vector<Pose> placements;
  std::vector<ml::TrainingExample> examples;  // point into `planner`: not copyable

  explicit TablePlacements(std::size_t count = 8)
      : planner(*loadScene(sourcePath("scenes/table.json")).value,
                *loadObject(sourcePath("scenes/objects/cube.json")).value, options()) {
    for (std::uint64_t s = 0; placements.size() < count; ++s) {
      Rng rng(s);
      const PlanResult r = planner.plan(rng);
      if (r.success) placements.push_back(r.X_WO);
    }
    for (const auto& X : placements) {
      examples.push_back({&planner.sceneCloud().points, &planner.sceneCloud().normals, &planner.objectCloud().points, X,
                          &planner.sceneCloud().scalar("robustness")->values});
    }
  }
  TablePlacements(const TablePlacements&) = delete;
  TablePlacements& operator=(const TablePlacements&) = delete;

  /// the scene as the sampler takes it (no convex bodies: no penetration term)
  ml::SceneInput scene() const {
    const PointCloud& s = planner.sceneCloud();
    return {s.points, s.normals, s.scalar("robustness")->values, {}};
  }

 private:
  static PlannerOptions options() {
    PlannerOptions po;
    po.scenePoints = 1024;
    po.objectPoints = 256;
    return po;
  }
};

}  // namespace poise::test
