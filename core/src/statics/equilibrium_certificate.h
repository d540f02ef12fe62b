#pragma once
// Proven lower bounds on the LP's robustness, by convexity (private to core/src).
//
// The loads a scene carries — the wrenches W (6-D, on one movable body's rows) for which an equilibrium of
// gravity and W exists inside every friction pyramid — form a convex set that contains 0 when the scene
// stands. An LP solve at a push w_k gives one point of it, R_k w_k, or, where R_k = +∞, a ray (every
// multiple of w_k is carried). A convex combination of points plus a non-negative combination of rays is
// carried too (the same combination of the equilibria is one), so for a new push w the largest f with
// f·w in that hull is a lower bound on the LP's R: a 7-row LP over the calibration loads of the pushed body
// (all its faces: a push near an edge is a combination of pushes on both faces).
#include <Eigen/Core>
#include <memory>
#include <mutex>
#include <vector>

#include "statics/equilibrium_lp.h"

namespace poise::detail {

/// The pushes one face of a movable body is calibrated at: at its centroid, its corners and halfway
/// between, along −n and −n turned by 20°, 40°, 60° and 90° towards twelve directions in the face.
std::vector<RobustnessQuery> calibrationQueries(const StaticsModel& model, int body, std::size_t face);

/// The carried loads of every movable body, each body calibrated (by LP solves at the pushes of all its
/// faces) on first use and then shared by every engine of the model, read-only.
class CarriedLoads {
 public:
  CarriedLoads(std::shared_ptr<const StaticsModel> model, const FrictionPyramid& pyramid);
  struct Loads {
    std::vector<Eigen::Matrix<double, 6, 1>> points, rays;
  };
  /// the body's loads, calibrated if they were not yet (thread-safe)
  const Loads& of(int body) const;
  /// the loads calibrated so far (not while another thread calibrates)
  std::size_t count() const;

 private:
  struct Slot {
    std::once_flag once;
    Loads loads;
  };
  std::shared_ptr<const StaticsModel> model_;
  FrictionPyramid pyramid_;
  std::vector<std::unique_ptr<Slot>> bodies_;
};

/// One engine's hull LPs (one CLP model per pushed body, made on first use, warm-started between pushes)
class LoadHull {
 public:
  explicit LoadHull(std::shared_ptr<const CarriedLoads> loads);
  ~LoadHull();
  /// the largest f with f·w(q) inside the hull of the body's carried loads (+∞ along a ray; 0 at least)
  double lowerBound(const StaticsModel& model, const RobustnessQuery& q);

 private:
  std::shared_ptr<const CarriedLoads> loads_;
  std::vector<std::unique_ptr<ClpSimplex>> lp_;  // per body
};

}  // namespace poise::detail
