#pragma once
// MuJoCo's opinion on the scene with its object (SceneSpec::object) at its pose, on a worker: the report
// with the bodies' motion recorded for playback.
#include "jobs/job.h"
#include "poise/scene/scene_spec.h"
#include "poise/sim/export.h"
#include "poise/sim/simulate.h"

namespace poise::app {

class SimulationJob : public Job {
  Q_OBJECT
 public:
  ~SimulationJob() override { stopWorker(); }
  /// `options.frameInterval` 0 records 30 frames a second
  SimulationJob(SceneSpec scene, sim::SimulationOptions options = {}, QObject* parent = nullptr);
  const sim::SimulationReport& report() const { return report_; }
  const sim::SimulationOptions& options() const { return options_; }
  /// Pose of every scene body (scene order) and of the object at `frame` of the report.
  std::vector<Pose> framePoses(std::size_t frame) const;

 protected:
  void run(Progress& progress) override;

 private:
  SceneSpec placed_;  // the scene with its object as one more movable body
  sim::SimulationOptions options_;
  sim::SimulationReport report_;
};

/// Writes the scene (with its object placed) as MJCF or URDF to `path`, meshes beside it (as `export` does);
/// throws InputError or std::invalid_argument with the message to show.
void exportForSimulator(const SceneSpec& scene, sim::ExportFormat format, const std::string& path);

/// The scene with its object (if any) as one more movable body, the form the exporters take.
SceneSpec sceneWithObjectPlaced(const SceneSpec& scene);

}  // namespace poise::app
