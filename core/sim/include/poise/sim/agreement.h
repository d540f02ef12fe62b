#pragma once
// Poise's statics against MuJoCo: seeded random placements of an object, dropped along gravity onto the
// scenes, each judged by the stability LP (validity.h) and by a MuJoCo run (simulate.h).
#include <cstdint>
#include <string>
#include <vector>

#include "poise/base/progress.h"
#include "poise/placement/validity.h"
#include "poise/sim/simulate.h"

namespace poise::sim {

struct AgreementOptions {
  std::size_t placements = 500;  ///< penetration-free placements in contact, spread evenly over the scenes
  std::uint64_t seed = 0;
  double tiltProbability = 0.35;      ///< share of drops tilted by up to 8 degrees (levelled when they land)
  double steepTiltProbability = 0.1;  ///< share tilted by up to 45 degrees (they land on an edge or corner)
  SimulationOptions simulation;
  FrictionPyramid pyramid;
};

/// One placement and both opinions on it.
struct AgreementCase {
  std::size_t scene = 0;  ///< index into the scenes given
  Pose X_WO;
  bool statics = false;             ///< Poise: stable
  std::string staticsUnstableBody;  ///< the body the LP could not balance
  std::vector<std::string> supportBodies;
  SimulationReport simulation;
  bool agree = false;  ///< stable and settled, or unstable and moved; diverged never agrees
  /// smallest horizontal shift (m) of the drop point that flips Poise's verdict, found for disagreements
  /// only (0.01, 0.02, 0.05 m in 8 directions; < 0: none within 0.05 m)
  double flipDistance = -1;
  /// distance (m) of the object's centre of mass, seen along gravity, inside the polygon of its upward-facing
  /// contacts (negative: outside it); how near the object is to tipping over an edge on its own
  double supportMargin = 0;
};

struct AgreementReport {
  std::vector<AgreementCase> cases;
  std::size_t drops = 0;  ///< drops made to find the placements (the rest penetrated or found no support)
  std::size_t agreeing() const;
};

/// Runs the comparison; `progress` counts placements. Throws Cancelled when cancelled.
AgreementReport compareWithSimulator(const std::vector<SceneSpec>& scenes, const BodySpec& object,
                                     const std::string& objectBaseDirectory, const AgreementOptions& options,
                                     Progress& progress);

}  // namespace poise::sim
