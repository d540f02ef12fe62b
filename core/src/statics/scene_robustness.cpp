// A scene's robustness field: the one implementation of cloud → queries → engine → scene check → field.
#include "poise/statics/scene_robustness.h"

#include <cstdio>
#include <stdexcept>

#include "poise/base/progress.h"
#include "poise/statics/stability.h"

namespace poise {

std::string sceneUnstableText(const std::string& unstableBody, const std::string& consequence) {
  return "the scene does not stand on its own" +
         (unstableBody.empty() ? std::string() : " (" + unstableBody + " cannot be balanced)") + "; " + consequence;
}

std::string sceneInterpenetrationText(const StaticsModel& model) {
  const Penetration* deepest = nullptr;
  for (const auto& p : model.penetrations) {
    if (!deepest || p.depth > deepest->depth) deepest = &p;
  }
  if (!deepest) return "";
  char depth[96];
  std::snprintf(depth, sizeof depth, "%.4g m (penetration_tolerance %.4g m)", deepest->depth,
                model.settings.penetrationTolerance);
  return "bodies \"" + model.bodies[static_cast<std::size_t>(deepest->a)].name + "\" and \"" +
         model.bodies[static_cast<std::size_t>(deepest->b)].name + "\" interpenetrate by " + depth +
         "; move them apart";
}

std::vector<double> SceneField::values() const {
  std::vector<double> v;
  v.reserve(results.size());
  for (const auto& r : results) v.push_back(r.value);
  return v;
}

SceneField sceneRobustnessField(const StaticsModel& model, const PointCloud& cloud, const SceneFieldOptions& options,
                                Progress* progress) {
  if (cloud.size() == 0) throw std::invalid_argument("the scene has no movable body to sample");
  if (options.checkScene && !model.penetrations.empty()) {
    throw SceneUnstable(sceneInterpenetrationText(model) + "; " + kRobustnessUndefined);
  }
  SceneField field;
  field.queries = fieldQueries(cloud.bodyIds, cloud.points, cloud.normals, options.push);
  if (progress && options.check != DecoupledOptions::Check::Off) progress->report(0, "calibrating the check");
  auto engine = makeRobustnessEngine(options.engine, model, options.pyramid, options.check);
  field.engine = engine->name();
  if (const auto* decoupled = dynamic_cast<const DecoupledEngine*>(engine.get())) {
    field.groupsTruncated = decoupled->groupsTruncated();
  }
  if (options.checkScene && engine->evaluate(field.queries.front()).sceneUnstable) {
    throw SceneUnstable(
        sceneUnstableText(checkStability(model, options.pyramid).unstableBody, options.unstableConsequence));
  }
  RobustnessFieldOptions fieldOptions;
  fieldOptions.threads = options.threads;
  RobustnessField parallel(*engine, fieldOptions);
  field.results = progress ? parallel.evaluate(field.queries, *progress) : parallel.evaluate(field.queries);
  return field;
}

}  // namespace poise
