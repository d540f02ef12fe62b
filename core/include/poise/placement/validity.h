#pragma once
// Validity of a placement (docs/statics.md): penetration-free, in contact, stable — each reported with the
// reason — plus the min/median robustness of the scene after placing.
#include <cstdint>
#include <string>
#include <vector>

#include "poise/scene/body_geometry.h"
#include "poise/scene/scene_spec.h"
#include "poise/statics/robustness.h"
#include "poise/statics/statics_model.h"

namespace poise {

struct ValidityOptions {
  FrictionPyramid pyramid;
  std::string engine = "lp";            ///< robustness engine for the metrics after placing
  bool computeRobustness = true;        ///< min/median robustness of the scene after placing
  std::size_t robustnessPoints = 1024;  ///< surface points of the post-placement scene (movable bodies)
  std::uint64_t seed = 0;               ///< seed of that cloud
  int threads = 0;                      ///< for the robustness field; 0 = all cores
};

struct ValidityReport {
  bool penetrationFree = true;
  bool inContact = false;
  bool stable = false;
  bool valid = false;
  std::vector<std::string> reasons;  ///< one sentence per failed condition
  double maxPenetration = 0;         ///< m, deepest penetration of the object into a scene body
  std::string penetratedBody;
  std::vector<std::string> contactBodies;  ///< bodies the object touches
  std::vector<std::string> supportBodies;  ///< those touching it from below (contact normal with an upward part)
  std::string unstableBody;
  bool robustnessComputed = false;
  double minRobustness = 0, medianRobustness = 0;  ///< N, may be +inf
};

/// How far a pose is from resting contact: its deepest penetration and its gap to the nearest scene body.
struct PoseClearance {
  double penetration = 0;  ///< m, deepest penetration of the object into a scene body (0: none)
  std::string penetrated;  ///< that body ("" when none)
  double gap = 0;          ///< m, distance to the nearest scene body (0 when touching or penetrating)
  std::string nearest;     ///< that body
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
  /// the object's convex solids in its body frame: a compound object's parts, else its hull alone
  const std::vector<ConvexPolyhedron>& objectSolids_B() const { return objectSolids_B_; }
  /// those solids at X_WO, in the world frame
  std::vector<ConvexPolyhedron> objectSolids_W(const Pose& X_WO) const;
  const SceneSettings& settings() const { return scene_.settings; }

 private:
  SceneSpec scene_;
  std::vector<BodyGeometry> sceneGeometry_;
  BodyGeometry objectGeometry_;
  ConvexPolyhedron objectHull_B_;
  std::vector<ConvexPolyhedron> objectSolids_B_;
  std::string objectMaterial_;
  StaticsModel sceneModel_;
};

/// Which candidates of a batch get the robustness after placing: none, every stable one (one pass with the
/// options as given), or only the valid ones (a quick pass over all, then the robustness of the valid ones,
/// timed apart: the evaluation's protocol).
enum class BatchRobustness { None, Stable, Valid };

struct BatchValidity {
  std::vector<ValidityReport> reports;  ///< one per pose, in order
  double validitySeconds = 0;           ///< the validity of every pose (with Stable: and its robustness)
  double robustnessSeconds = 0;         ///< Valid: the robustness of the valid ones
};

/// The validation step of every batch pipeline (sampling, evaluation): each pose's report, with the robustness
/// after placing (options' points, seed, engine) for the candidates `which` names.
BatchValidity validateBatch(const PlacementEvaluator& evaluator, const std::vector<Pose>& poses,
                            const ValidityOptions& options, BatchRobustness which);

}  // namespace poise
