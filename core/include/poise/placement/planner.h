#pragma once
// The expert planner of Nadeau & Kelly, "Stable Object Placement Planning from Contact Point Robustness"
// (IEEE T-RO 2025), as used to generate training data and as the baseline (docs/planner.md).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "poise/base/progress.h"
#include "poise/base/random.h"
#include "poise/cloud/point_cloud.h"
#include "poise/placement/validity.h"
#include "poise/scene/scene_spec.h"
#include "poise/statics/robustness.h"

namespace poise {

struct PlannerOptions {
  enum class Variant { Robust, Uniform };
  Variant variant = Variant::Robust;
  int maxIterations = 500;
  std::size_t scenePoints = 1024;   ///< scene surface cloud (movable bodies) whose robustness weights the sampling
  std::size_t objectPoints = 1024;  ///< object surface cloud
  std::uint64_t cloudSeed = 0;      ///< seed of both clouds (fixed per scene, not per placement)
  std::string engine = "lp";        ///< robustness engine for the scene field
  FrictionPyramid pyramid;
  /// Cap schedule: the sampling weight of a scene point is min(R, cap_k) with cap_k falling geometrically from
  /// the capHighQuantile to the capLowQuantile of the field's robustness values over the iterations, so that
  /// sampling drifts from robustness-proportional towards uniform (+inf counts as the cap).
  double capHighQuantile = 0.95;
  double capLowQuantile = 0.05;
  /// object point pairs: how many random candidates for the second point (the one whose joining line passes
  /// closest to the centre of mass is kept); 0 = all object points
  std::size_t pairCandidates = 0;
  /// validity as these statics see it (this pyramid and engine), with the robustness after placing on
  /// `robustnessPoints` surface points (0: none) computed with `threads`
  ValidityOptions validity(std::size_t robustnessPoints = 0, int threads = 0) const;
};

const char* variantName(PlannerOptions::Variant v);

struct PlanResult {
  bool success = false;
  Pose X_WO;           ///< the pose found (the last one tried on failure)
  int iterations = 0;  ///< poses validated
  double samplingSeconds = 0, validationSeconds = 0;
  int penetrating = 0, noContact = 0, unstable = 0;  ///< failure counts over the iterations (a pose may count twice)
  ValidityReport report;                             ///< validity of X_WO
};

/// One (scene, object) pair as every placement pipeline sees it — the planner, the model's sampling and its
/// evaluation — built once: the placement evaluator, the scene's surface cloud (movable bodies) with its
/// robustness field R(p, −n(p)), and the object's surface cloud, as `options` says (points, seed, engine,
/// pyramid).
class PlacementProblem {
 public:
  /// Throws InputError for unreadable meshes, SceneUnstable if the scene does not stand on its own.
  /// `progress` (optional) sees the scene's robustness field being computed and may cancel it (Cancelled).
  PlacementProblem(const SceneSpec& scene, const ObjectSpec& object, const PlannerOptions& options = {},
                   Progress* progress = nullptr);

  const PointCloud& sceneCloud() const { return sceneCloud_; }    ///< world frame, "robustness" scalar
  const PointCloud& objectCloud() const { return objectCloud_; }  ///< object frame O
  /// R at each scene cloud point (N): the cloud's "robustness" scalar
  const std::vector<double>& robustness() const { return sceneCloud_.scalar("robustness")->values; }
  double robustnessSeconds() const { return robustnessSeconds_; }
  const PlacementEvaluator& evaluator() const { return evaluator_; }
  const PlannerOptions& options() const { return options_; }
  const Eigen::Vector3d& objectCom_O() const { return objectCom_O_; }

 private:
  PlannerOptions options_;
  PlacementEvaluator evaluator_;
  PointCloud sceneCloud_, objectCloud_;
  double robustnessSeconds_ = 0;
  Eigen::Vector3d objectCom_O_;
};

/// The expert planner on one placement problem: robustness-weighted contact sampling.
class Planner {
 public:
  /// Builds its placement problem (see PlacementProblem for the errors and `progress`).
  Planner(const SceneSpec& scene, const ObjectSpec& object, const PlannerOptions& options = {},
          Progress* progress = nullptr);
  /// On a problem built before (and perhaps shared with the model's pipelines); its options are the planner's.
  explicit Planner(std::shared_ptr<const PlacementProblem> problem);

  /// One placement; all randomness comes from `rng`.
  PlanResult plan(Rng& rng) const;

  const PlacementProblem& problem() const { return *problem_; }
  const PointCloud& sceneCloud() const { return problem_->sceneCloud(); }
  const PointCloud& objectCloud() const { return problem_->objectCloud(); }
  double robustnessSeconds() const { return problem_->robustnessSeconds(); }
  const PlacementEvaluator& evaluator() const { return problem_->evaluator(); }
  const PlannerOptions& options() const { return problem_->options(); }

  /// the pose mating object point a to scene point p with opposing normals, the in-plane rotation aligning
  /// the direction a→b with p→q (exposed for tests)
  static Pose matePose(const Eigen::Vector3d& a_O, const Eigen::Vector3d& na_O, const Eigen::Vector3d& b_O,
                       const Eigen::Vector3d& p_W, const Eigen::Vector3d& np_W, const Eigen::Vector3d& q_W);

 private:
  std::shared_ptr<const PlacementProblem> problem_;
  double capHigh_ = 1, capLow_ = 1;
};

/// The 9-D pose vector of docs/model.md: position, then the first two columns of the rotation matrix.
std::array<double, 9> poseVector(const Pose& X);

}  // namespace poise
