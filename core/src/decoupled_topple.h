#pragma once
// Engine 2, step d (private to core/src): the toppling candidates of a pushed body, prepared once per model.
// A candidate is a connected group of movable bodies containing the pushed body, a hinge axis and a sense
// of rotation that no cut contact blocks, with the torque that resists that rotation under the
// minimum-norm forces. A query only divides that torque by the moment of its push about the axis.
#include <Eigen/Core>
#include <vector>

#include "poise/statics_model.h"

namespace poise::detail {

struct ToppleCandidate {
  int group = -1;                                ///< index into ToppleSet::groups
  Eigen::Vector3d o = Eigen::Vector3d::Zero();   ///< a point of the axis, m
  Eigen::Vector3d u = Eigen::Vector3d::UnitZ();  ///< unit direction: the group turns positively about u
  double resist = 0;                             ///< N·m per unit rotation rate: the resisting torque
  bool normalAxis = false;                       ///< twist about the cut's normal through the centre of friction
  int sliding = 0;                               ///< cut contacts that slide (not on the axis, not separating)
};

struct ToppleSet {
  std::vector<std::vector<int>> groups;  ///< body indices, sorted
  std::vector<ToppleCandidate> candidates;
  bool truncated = false;  ///< the group enumeration stopped at the cap
};

/// Enumerates the connected groups of movable bodies that contain `body` (the fixed bodies never belong to
/// one), skips form-closed groups, and classifies the cut contacts for each hinge axis of each group.
/// `forces` are the minimum-norm forces per point contact (interface order, on body b).
ToppleSet prepareToppling(const StaticsModel& model, const std::vector<Eigen::Vector3d>& forces, int body,
                          std::size_t maxGroups);

}  // namespace poise::detail
