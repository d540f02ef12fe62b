#pragma once
// The workbench's core jobs: scene stability, the robustness heatmap field, placement validity and the
// expert planner. Each copies its inputs, runs on a worker (Job) and keeps its result for the owner.
#include <QString>
#include <optional>
#include <string>
#include <vector>

#include "jobs/job.h"
#include "poise/cloud/point_cloud.h"
#include "poise/placement/planner.h"
#include "poise/placement/validity.h"
#include "poise/scene/scene_spec.h"
#include "poise/statics/robustness.h"
#include "poise/statics/robustness_decoupled.h"
#include "poise/statics/stability.h"

namespace poise::app {

/// Is the scene stable on its own? compile() + checkStability().
class StabilityJob : public Job {
  Q_OBJECT
 public:
  ~StabilityJob() override { stopWorker(); }
  explicit StabilityJob(SceneSpec scene, FrictionPyramid pyramid = {}, QObject* parent = nullptr);
  const StabilityReport& report() const { return report_; }
  /// deepest penetration between scene bodies (names and depth in m), empty if none
  const std::string& penetration() const { return penetration_; }
  /// "Stable (4 bodies, 12 contacts)" / "Unstable: 'top' cannot be balanced" / why it could not be checked
  QString summary() const { return summary_; }
  bool stable() const { return report_.stable && penetration_.empty(); }

 protected:
  void run(Progress& progress) override;

 private:
  SceneSpec scene_;
  FrictionPyramid pyramid_;
  StabilityReport report_;
  std::string penetration_;
  QString summary_;
};

struct RobustnessJobOptions {
  std::size_t points = 1024;  ///< surface points on the movable bodies
  std::uint64_t seed = 0;     ///< seed of the cloud
  std::string engine = "lp";  ///< one of poise::robustnessEngineNames()
  int pyramidSides = 8;
  int threads = 0;  ///< 0: all cores
  PushField push;   ///< into the surface (the paper's field), a fixed direction, or −n tilted
  /// decoupled engines: check each value against the LP's proven loads (flag, or solve uncertified points)
  DecoupledOptions::Check check = DecoupledOptions::Check::Off;
};

/// The robustness heatmap: a surface cloud with the scalar "robustness" (N, +inf kept), pushed as
/// options.push says (e = −n(p) by default).
class RobustnessJob : public Job {
  Q_OBJECT
 public:
  ~RobustnessJob() override { stopWorker(); }
  explicit RobustnessJob(SceneSpec scene, RobustnessJobOptions options, QObject* parent = nullptr);
  /// the cloud with its "robustness" scalar (after finished())
  const PointCloud& cloud() const { return cloud_; }
  /// per point: the engine's governing mode ("" when the engine gives none)
  const std::vector<std::string>& modes() const { return modes_; }
  /// per point: how far its value can be trusted (RobustnessResult::certainty)
  const std::vector<RobustnessResult::Certainty>& certainties() const { return certainties_; }
  const RobustnessJobOptions& options() const { return options_; }

 protected:
  void run(Progress& progress) override;

 private:
  SceneSpec scene_;
  RobustnessJobOptions options_;
  PointCloud cloud_;
  std::vector<std::string> modes_;
  std::vector<RobustnessResult::Certainty> certainties_;
};

/// Validity of the scene's object (SceneSpec::object) at its pose.
class ValidityJob : public Job {
  Q_OBJECT
 public:
  ~ValidityJob() override { stopWorker(); }
  ValidityJob(SceneSpec scene, ValidityOptions options = {}, QObject* parent = nullptr);
  const ValidityReport& report() const { return report_; }
  /// one line: "Valid — min 1.2 N, median 3.4 N" or "Invalid: <reasons>"
  QString summary() const;

 protected:
  void run(Progress& progress) override;

 private:
  SceneSpec scene_;
  ValidityOptions options_;
  ValidityReport report_;
};

/// The expert planner for the scene's object; `seed` drives its randomness.
class PlanJob : public Job {
  Q_OBJECT
 public:
  ~PlanJob() override { stopWorker(); }
  PlanJob(SceneSpec scene, PlannerOptions options, std::uint64_t seed, QObject* parent = nullptr);
  const PlanResult& result() const { return result_; }

 protected:
  void run(Progress& progress) override;

 private:
  SceneSpec scene_;
  PlannerOptions options_;
  std::uint64_t seed_;
  PlanResult result_;
};

/// "1.23 N", "+∞"
QString formatNewtons(double value);

}  // namespace poise::app
