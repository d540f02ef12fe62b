#pragma once
// Static equilibrium (docs/statics.md): does a set of contact forces inside the linearised friction cones
// balance gravity on every movable body? A linear program solved with COIN-OR CLP.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "poise/statics/statics_model.h"

namespace poise {

struct FrictionPyramid {
  int sides = 8;               ///< N edges of the linearised cone
  bool circumscribed = false;  ///< false: inscribed (inside the exact cone, μ' = μ); true: μ' = μ / cos(π/N)
};

struct StabilityReport {
  bool stable = false;
  std::vector<Eigen::Vector3d> forces;  ///< per point contact (interface order), force on body b, N
  std::vector<double> residual;         ///< per movable body: ‖Σ wrench‖ / (m g), dimensionless
  double maxResidual = 0;
  std::string unstableBody;  ///< a body that cannot be balanced (best effort), "" if stable
};

StabilityReport checkStability(const StaticsModel& model, const FrictionPyramid& pyramid = {});

}  // namespace poise
