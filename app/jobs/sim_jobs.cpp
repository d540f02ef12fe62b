#include "jobs/sim_jobs.h"

#include "poise/sim/export.h"

namespace poise::app {

SceneSpec sceneWithObjectPlaced(const SceneSpec& scene) {
  if (!scene.object) return scene;
  SceneSpec base = scene;
  base.object.reset();
  return sim::withPlacedObject(base, *scene.object, scene.baseDirectory, scene.object->X_WB);
}

void exportForSimulator(const SceneSpec& scene, sim::ExportFormat format, const std::string& path) {
  sim::writeExport(sim::exportScene(sceneWithObjectPlaced(scene), format, sim::meshFolderFor(path)), path);
}

SimulationJob::SimulationJob(SceneSpec scene, sim::SimulationOptions options, QObject* parent)
    : Job(parent), placed_(sceneWithObjectPlaced(scene)), options_(options) {
  if (options_.frameInterval <= 0) options_.frameInterval = 1.0 / 30;
}

void SimulationJob::run(Progress& progress) { report_ = sim::simulate(placed_, options_, progress); }

std::vector<Pose> SimulationJob::framePoses(std::size_t frame) const {
  std::vector<Pose> out;
  if (report_.frames.empty()) {
    for (const auto& b : placed_.bodies) out.push_back(b.X_WB);
    return out;
  }
  const sim::SimulationFrame& f = report_.frames[std::min(frame, report_.frames.size() - 1)];
  std::size_t next = 0;
  for (const auto& b : placed_.bodies) out.push_back(b.fixed ? b.X_WB : f.X_WB[next++]);
  return out;
}

}  // namespace poise::app
