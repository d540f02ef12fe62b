#pragma once
// A second, independent physical opinion: the scene exported to MJCF (export.h) is loaded into MuJoCo
// in-process and run forward from rest; each movable body's motion decides the verdict. Divergence (MuJoCo's
// bad-acceleration warnings, non-finite or runaway state) is reported as such, never as settled.
#include <string>
#include <vector>

#include "poise/base/progress.h"
#include "poise/geometry/geometry.h"
#include "poise/scene/scene_spec.h"
#include "poise/sim/export.h"

namespace poise::sim {

struct SimulationOptions {
  MujocoSettings mujoco;
  double seconds = 2;                   ///< simulated time from rest
  double displacementTolerance = 0.02;  ///< m, the most a body's centre of mass may travel and still count as settled
  double rotationToleranceDegrees = 2;  ///< degrees, likewise for its orientation
  double frameInterval = 0;             ///< s between recorded frames (0: none recorded)
  bool stopWhenMoved = false;           ///< stop as soon as a body has moved beyond the tolerances
};

/// How far one movable body went: from its pose at rest to the end, and the most at any step.
struct BodyMotion {
  std::string name;
  Eigen::Vector3d finalDisplacement = Eigen::Vector3d::Zero();  ///< m, of the centre of mass, world frame
  double maxDisplacement = 0;                                   ///< m
  double finalRotationDegrees = 0, maxRotationDegrees = 0;
  bool moved = false;  ///< beyond either tolerance at some step
};

/// The poses of the movable bodies (in the order of SimulationReport::bodies) at one time.
struct SimulationFrame {
  double time = 0;
  std::vector<Pose> X_WB;
};

enum class SimulationVerdict { Settled, Moved, Diverged };
std::string verdictName(SimulationVerdict v);  ///< "settled", "moved", "diverged"

struct SimulationReport {
  SimulationVerdict verdict = SimulationVerdict::Settled;
  std::vector<BodyMotion> bodies;     ///< movable bodies, scene order
  std::string movedBody;              ///< the body that moved most (empty when settled)
  std::vector<std::string> warnings;  ///< MuJoCo's, while loading and stepping
  std::string divergence;             ///< why the run counts as diverged (empty otherwise)
  double simulatedSeconds = 0;
  long steps = 0;
  std::vector<SimulationFrame> frames;  ///< first frame at t = 0 when frames are recorded
  /// "settled: every body within 0.02 m and 2 deg over 2 s", "moved: cube travelled 0.31 m, turned 41 deg", ...
  std::string summary(const SimulationOptions& options) const;
};

/// MuJoCo's version as text ("2.2.2").
std::string mujocoVersion();

/// Exports `scene` to MJCF (in a temporary folder, removed afterwards), loads it and runs it, reporting the
/// fraction of simulated time done; throws Cancelled when `progress` is cancelled, InputError for a scene
/// that does not export, std::runtime_error when MuJoCo refuses the model.
SimulationReport simulate(const SceneSpec& scene, const SimulationOptions& options = {});
SimulationReport simulate(const SceneSpec& scene, const SimulationOptions& options, Progress& progress);

}  // namespace poise::sim
