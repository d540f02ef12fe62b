// The LP's collapse mechanism for one query (the dual of its equilibrium rows): which bodies move, and
// whether they move as one rigid group, which is all the decoupled engine can represent.
#include <algorithm>
#include <cmath>
#include <limits>

#include "poise/statics/robustness_decoupled.h"
#include "statics/decoupled/decoupled_topple.h"
#include "statics/equilibrium_lp.h"

namespace poise {

LpMechanism lpCollapseMechanism(const StaticsModel& model, const RobustnessQuery& q, const FrictionPyramid& pyramid) {
  LpMechanism out;
  const detail::EquilibriumLp eq(model, pyramid);
  if (q.body < 0 || q.body >= static_cast<int>(model.bodies.size()) ||
      eq.rowBase[static_cast<std::size_t>(q.body)] < 0) {
    throw std::invalid_argument("lpCollapseMechanism: body " + std::to_string(q.body) + " is not a movable body");
  }
  ClpSimplex lp;
  eq.load(lp, 0.0);
  lp.setOptimizationDirection(-1);  // maximise λ
  const auto w = eq.wrench(q.body, q.p_W, q.e_W.normalized());
  std::vector<int> rows;
  std::vector<double> values;
  for (int k = 0; k < 6; ++k) {
    rows.push_back(eq.rowBase[static_cast<std::size_t>(q.body)] + k);
    values.push_back(w[k]);
  }
  lp.addColumn(6, rows.data(), values.data(), 0.0, COIN_DBL_MAX, 1.0);
  lp.primal();
  if (lp.status() == 2) {
    out.value = std::numeric_limits<double>::infinity();
    return out;
  }
  if (lp.status() != 0)
    throw std::runtime_error("lpCollapseMechanism: the LP failed (CLP status " + std::to_string(lp.status()) + ")");
  out.value = lp.primalColumnSolution()[lp.numberColumns() - 1];
  // row duals: (force rows, moment rows about the centre of mass) ↔ (velocity of the centre, angular velocity)
  const double* y = lp.dualRowSolution();
  const std::size_t n = model.bodies.size();
  out.v.assign(n, Eigen::Vector3d::Zero());
  out.omega.assign(n, Eigen::Vector3d::Zero());
  const double length = std::max(detail::movableBounds(model).size().norm(), 1e-9);
  double scale = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const int r = eq.rowBase[i];
    if (r < 0) continue;
    out.v[i] = Eigen::Vector3d(y[r], y[r + 1], y[r + 2]);
    out.omega[i] = Eigen::Vector3d(y[r + 3], y[r + 4], y[r + 5]);
    scale = std::max(scale, out.v[i].norm() + length * out.omega[i].norm());
  }
  if (scale <= 0) return out;
  const double tol = 1e-6 * scale;
  for (std::size_t i = 0; i < n; ++i) {
    if (eq.rowBase[i] >= 0 && out.v[i].norm() + length * out.omega[i].norm() > tol)
      out.moving.push_back(static_cast<int>(i));
  }
  // bodies a and b move as one rigid body iff ω_a = ω_b and v_b = v_a + ω_a × (c_b − c_a)
  std::vector<int> representative;
  for (int b : out.moving) {
    const bool joins = std::any_of(representative.begin(), representative.end(), [&](int a) {
      const Eigen::Vector3d arm =
          model.bodies[static_cast<std::size_t>(b)].com_W - model.bodies[static_cast<std::size_t>(a)].com_W;
      return length * (out.omega[b] - out.omega[a]).norm() <= 1e-4 * scale &&
             (out.v[b] - out.v[a] - out.omega[a].cross(arm)).norm() <= 1e-4 * scale;
    });
    if (!joins) representative.push_back(b);
  }
  out.rigidMotions = static_cast<int>(representative.size());
  return out;
}

}  // namespace poise
