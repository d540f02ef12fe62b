#pragma once
// The decoupled engine's building blocks: the exact cone's slip capacity, max-flow / min-cut, form closure,
// the minimum-norm forces. Internal to poise_core; test_decoupled checks each against brute force (the tests
// see core/src as an include path).
#include <Eigen/Core>
#include <vector>

#include "poise/statics/robustness.h"
#include "poise/statics/statics_model.h"

namespace poise {

/// Slip capacity of one point contact on the exact circular cone {‖f_t‖ ≤ μ f_n}: the largest s ≥ 0 with
/// f + s·d still inside, where f is the current force on the body the unit normal n points into and d the
/// force increment per newton of push. With a = μ²d_n² − ‖d_t‖², b = μ²f_n d_n − f_t·d_t,
/// c0 = μ²f_n² − ‖f_t‖² it is the root of a s² + 2 b s + c0 = 0 where the ray leaves the cone; +inf when d
/// points into the cone. A force already outside the cone (c0 < 0) has capacity 0.
double slipCapacity(const Eigen::Vector3d& f, const Eigen::Vector3d& d, const Eigen::Vector3d& n, double mu);

/// A directed graph with arc capacities; a capacity may be +inf.
struct FlowNetwork {
  struct Arc {
    int from = -1, to = -1;
    double capacity = 0;
  };
  int nodes = 0;
  std::vector<Arc> arcs;
};

struct MinCut {
  double flow = 0;               ///< the max-flow value = the capacity of the min cut; +inf if no finite cut exists
  std::vector<bool> sourceSide;  ///< per node: on the source side of the min cut
  std::vector<int> cutArcs;      ///< arcs from the source side to the sink side (empty when flow is +inf)
};

/// Max-flow / min-cut from `source` to `sink` (Boost Graph push-relabel). Arcs of infinite capacity are
/// kept exact: a path of them gives +inf; otherwise no min cut contains one.
MinCut maxFlowMinCut(const FlowNetwork& network, int source, int sink);

/// True when the contacts (positions, unit normals pointing into the group) leave the group no motion at
/// all: no twist (ω, v) ≠ 0 with n·(v + ω × p) ≥ 0 at every contact. A small LP over twists (CLP).
bool isFormClosed(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals);

struct MinimumNormForces {
  bool feasible = false;
  std::vector<Eigen::Vector3d> forces;  ///< per point contact (interface order), force on body b, N
  double maxResidual = 0;               ///< max over movable bodies of ‖Σ wrench‖ / (m g)
};

/// The minimum-norm contact forces under gravity: min Σ‖f_k‖² subject to the equilibrium rows of every
/// movable body and f_k inside the friction pyramid of its contact. Solved exactly as a least-distance
/// program (equality rows eliminated, then Lawson–Hanson NNLS).
MinimumNormForces minimumNormForces(const StaticsModel& model, const FrictionPyramid& pyramid = {});

}  // namespace poise
