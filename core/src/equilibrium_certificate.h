#pragma once
// Proven lower bounds on the LP's robustness, by convexity (private to core/src).
//
// The loads a scene carries — the wrenches W (6-D, on one movable body's rows) for which an equilibrium of
// gravity and W exists inside every friction pyramid — form a convex set that contains 0 when the scene
// stands. An LP solve at a push w_k gives one point of it, R_k w_k, or, where R_k = +∞, a ray (every
// multiple of w_k is carried). A convex combination of points plus a non-negative combination of rays is
// carried too (the same combination of the equilibria is one), so for a new push w the largest f with
// f·w in that hull is a lower bound on the LP's R: a 7-row LP over the calibration points, per body.
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "equilibrium_lp.h"

namespace poise::detail {

/// The pushes the hull is learnt at, from the model alone: on every face of every movable body, at its
/// corners, its centroid and halfway between, along −n, −n turned by 30°, 60° and 90° towards four in-face
/// directions.
std::vector<RobustnessQuery> calibrationQueries(const StaticsModel& model);

/// The carried loads at the calibration pushes, per movable body (solved once, shared by the hulls)
struct CarriedLoads {
  std::vector<std::vector<Eigen::Matrix<double, 6, 1>>> points, rays;  ///< per body index
};
CarriedLoads carriedLoads(const StaticsModel& model, const FrictionPyramid& pyramid,
                          const std::vector<RobustnessQuery>& calibration);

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
