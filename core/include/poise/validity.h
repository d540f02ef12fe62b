#pragma once
// Validity of a placement (docs/statics.md): penetration-free, in contact, stable — each reported with the
// reason — plus the min/median robustness of the scene after placing.
#include <cstdint>
#include <string>
#include <vector>

#include "poise/body_geometry.h"
#include "poise/robustness.h"
#include "poise/scene_spec.h"
#include "poise/statics_model.h"

namespace poise {

struct ValidityOptions {
  FrictionPyramid pyramid;
  std::string engine = "lp";             ///< robustness engine for the metrics after placing
  bool computeRobustness = true;         ///< min/median robustness of the scene after placing
  std::size_t robustnessPoints = 1024;   ///< surface points of the post-placement scene (movable bodies)
  std::uint64_t seed = 0;                ///< seed of that cloud
  int threads = 0;                       ///< for the robustness field; 0 = all cores
};

struct ValidityReport {
  bool penetrationFree = true;
  bool inContact = false;
  bool stable = false;
  bool valid = false;
  std::vector<std::string> reasons;      ///< one sentence per failed condition
  double maxPenetration = 0;             ///< m, deepest penetration of the object into a scene body
  std::string penetratedBody;
  std::vector<std::string> contactBodies;///< bodies the object touches
  std::vector<std::string> supportBodies;///< those touching it from below (contact normal with an upward part)
  std::string unstableBody;
  bool robustnessComputed = false;
  double minRobustness = 0, medianRobustness = 0;  ///< N, may be +inf
};

/// How far a pose is from resting contact: its deepest penetration and its gap to the nearest scene body.
struct PoseClearance {
  double penetration = 0;   ///< m, deepest penetration of the object into a scene body (0: none)
  std::string penetrated;   ///< that body ("" when none)
  double gap = 0;           ///< m, distance to the nearest scene body (0 when touching or penetrating)
  std::string nearest;      ///< that body
};

/// Evaluates poses of one object in one scene. The scene's own contacts are compiled once; each pose
/// adds only the object's contacts.
class PlacementEvaluator {
 public:
  /// Throws InputError if a mesh cannot be read, SceneUnstable never (an unstable scene makes every pose unstable).
  PlacementEvaluator(const SceneSpec& scene, const BodySpec& object, const std::string& objectBaseDirectory);

  ValidityReport evaluate(const Pose& X_WO, const ValidityOptions& options = {}) const;
  /// penetration and gap of the object at X_WO (no contacts, no statics: cheap enough for every step of a
  /// denoising trace)
  PoseClearance clearance(const Pose& X_WO) const;

  /// the statics model of the scene with the object at X_WO (object last)
  StaticsModel placedModel(const Pose& X_WO) const;
  const StaticsModel& sceneModel() const { return sceneModel_; }
  const std::vector<BodyGeometry>& sceneGeometry() const { return sceneGeometry_; }
  const BodyGeometry& objectGeometry() const { return objectGeometry_; }
  /// the object's convex hull in its body frame, as statics sees it
  const ConvexPolyhedron& objectHull_B() const { return objectHull_B_; }
  const SceneSettings& settings() const { return scene_.settings; }

 private:
  SceneSpec scene_;
  std::vector<BodyGeometry> sceneGeometry_;
  BodyGeometry objectGeometry_;
  ConvexPolyhedron objectHull_B_;
  std::string objectMaterial_;
  StaticsModel sceneModel_;
};

}  // namespace poise
