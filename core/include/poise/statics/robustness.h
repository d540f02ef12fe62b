#pragma once
// Robustness R(p, e): the largest force λ·e at point p of a movable body before any body moves.
// Engines plug in behind RobustnessEngine; RobustnessField evaluates many points in parallel.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "poise/base/progress.h"
#include "poise/statics/stability.h"
#include "poise/statics/statics_model.h"

namespace poise {

struct RobustnessQuery {
  int body = -1;        ///< movable body the force acts on
  Eigen::Vector3d p_W;  ///< application point, m
  Eigen::Vector3d e_W;  ///< unit direction
};

struct RobustnessResult {
  double value = 0;  ///< N; +inf when no force along e can move the assembly
  bool sceneUnstable = false;
  std::string mode;  ///< engine-specific diagnostics ("" for the LP)
  /// How far the value can be trusted. The LP's is exact for its pyramid; a decoupled value is unchecked
  /// unless the engine checks it: certified (an equilibrium at ≥ 1 / 1.02 of it was found, so it is at most
  /// 2 % above the LP on the same pyramid) or uncertified (none was found: it may overestimate).
  enum class Certainty { Exact, Unchecked, Certified, Uncertified };
  Certainty certainty = Certainty::Exact;
};

/// "exact", "unchecked", "certified", "uncertified"
std::string certaintyName(RobustnessResult::Certainty certainty);

/// Thrown when a robustness query is made on a scene that does not stand on its own.
class SceneUnstable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class RobustnessEngine {
 public:
  virtual ~RobustnessEngine() = default;
  virtual std::string name() const = 0;
  virtual RobustnessResult evaluate(const RobustnessQuery& q) = 0;
  /// an independent engine on the same model, for another thread
  virtual std::unique_ptr<RobustnessEngine> clone() const = 0;
};

/// The limit-analysis LP (engine 1, docs/statics.md): maximise λ subject to equilibrium with λ·e added.
/// Keeps one CLP model; between queries only the λ column changes (warm-started dual simplex).
std::unique_ptr<RobustnessEngine> makeLimitAnalysisEngine(const StaticsModel& model,
                                                          const FrictionPyramid& pyramid = {});

/// How a heatmap pushes its surface points: into the surface (e = −n(p), the paper's field), along one fixed
/// direction, or −n turned away by a seeded random angle in [0, tiltDegrees] about a random axis in the face.
struct PushField {
  enum class Kind { Inward, Fixed, Tilted };
  Kind kind = Kind::Inward;
  Eigen::Vector3d direction = -Eigen::Vector3d::UnitZ();  ///< Fixed: the push direction (normalised on use)
  double tiltDegrees = 0;                                 ///< Tilted: the largest turn away from −n
  double tiltedShare = 1;                                 ///< Tilted: the share of points turned (the rest: −n)
  std::uint64_t seed = 0;                                 ///< Tilted: seed of the turns
  /// "into the surface (-n)", "along (0, 0, -1)", "-n turned by up to 30 deg (seed 0)"
  std::string describe() const;
};

/// One query per point of a surface cloud (its body, its point, the push direction of `push`).
std::vector<RobustnessQuery> fieldQueries(const std::vector<int>& bodyIds, const std::vector<Eigen::Vector3d>& points,
                                          const std::vector<Eigen::Vector3d>& normals, const PushField& push = {});

struct RobustnessFieldOptions {
  int threads = 0;  ///< 0: hardware concurrency
};

/// Evaluates one engine on many queries of one model across threads, with progress and cancellation.
/// Holds one engine clone per thread, so repeated evaluations keep their warm-started solvers. The work is
/// split the same way on every call: a fresh field gives bit-identical results for the same queries.
class RobustnessField {
 public:
  explicit RobustnessField(const RobustnessEngine& engine, const RobustnessFieldOptions& options = {});
  ~RobustnessField();
  /// Results in query order. Progress is reported on the calling thread; throws Cancelled when cancelled.
  std::vector<RobustnessResult> evaluate(const std::vector<RobustnessQuery>& queries, Progress& progress);
  std::vector<RobustnessResult> evaluate(const std::vector<RobustnessQuery>& queries);

 private:
  std::vector<std::unique_ptr<RobustnessEngine>> engines_;
};

/// Which movable body of the model the point lies on (distance ≤ tolerance to its surface), or -1.
int bodyAtPoint(const StaticsModel& model, const Eigen::Vector3d& p_W, double tolerance = 1e-6);

/// min, median (+inf counted) and max-finite of robustness values
struct RobustnessSummary {
  double min = 0, median = 0, maxFinite = 0;
  std::size_t infinite = 0;
};
RobustnessSummary summarise(std::vector<double> values);

}  // namespace poise

namespace poise {
/// Engines by name ("lp"); throws std::invalid_argument listing the available names.
std::unique_ptr<RobustnessEngine> makeRobustnessEngine(const std::string& name, const StaticsModel& model,
                                                       const FrictionPyramid& pyramid = {});
std::vector<std::string> robustnessEngineNames();
}  // namespace poise
