#pragma once
// The equilibrium rows shared by the stability and robustness LPs (docs/statics.md): 6 rows per movable body
// (force; moment about its centre of mass), one column per friction-pyramid generator of every point
// contact. Private to core/src.
#include <coin/ClpSimplex.hpp>
#include <coin/CoinPackedMatrix.hpp>
#include <vector>

#include "poise/statics/robustness.h"
#include "poise/statics/stability.h"

namespace poise::detail {

/// The 6 wrench entries [d; (p − c) × d] of a force d at point p on a body with centre of mass c
inline Eigen::Matrix<double, 6, 1> pushWrench(const Eigen::Vector3d& com_W, const Eigen::Vector3d& p_W,
                                              const Eigen::Vector3d& d) {
  Eigen::Matrix<double, 6, 1> w;
  w.head<3>() = d;
  w.tail<3>() = (p_W - com_W).cross(d);
  return w;
}

struct EquilibriumLp {
  EquilibriumLp(const StaticsModel& model, const FrictionPyramid& pyramid);

  const StaticsModel& model;
  std::vector<int> rowBase;  ///< per body: first of its 6 rows, -1 for fixed bodies
  int rows = 0;
  std::vector<Eigen::Vector3d> generators;                ///< per column: force direction on body b of the contact
  std::vector<int> columnContact;                         ///< per column: flat point-contact index
  std::vector<const PointContact*> contacts;              ///< flat list of point contacts
  std::vector<const ContactInterface*> contactInterface;  ///< per flat contact
  CoinPackedMatrix matrix;                                ///< rows x generator columns
  std::vector<double> rhs;                                ///< −(weight wrench) per row

  /// the 6 wrench entries of a force d at point p acting on body `body`
  Eigen::Matrix<double, 6, 1> wrench(int body, const Eigen::Vector3d& p, const Eigen::Vector3d& d) const;
  /// load into a CLP model: generator columns ≥ 0 with the given costs, equality rows
  void load(ClpSimplex& lp, double generatorCost) const;
  /// the same with each body's rows divided by its weight m g and each column by the lightest weight it acts
  /// on, so that CLP's absolute tolerances (1e-7) are relative to every body's own load; CLP's own scaling
  /// off (it would undo this one). Returns the column scales: generator j is scale[j] times CLP's value
  std::vector<double> loadPerBodyScaled(ClpSimplex& lp, double generatorCost) const;
  /// contact forces from a primal solution of the generator columns
  std::vector<Eigen::Vector3d> forces(const double* columnValues) const;
  /// per movable body ‖A x − b‖ over its rows / (m g), with every generator value below 0 taken as 0 (a
  /// contact only pushes); `worst` (if given) is the body of the largest
  std::vector<double> residuals(const double* columnValues, double* maxResidual, int* worst = nullptr) const;
};

/// The robustness LP of one model: maximise λ subject to equilibrium with λ·w(p, e) added to the pushed
/// body's rows. One CLP model; between queries only the λ column changes (warm-started dual simplex).
class RobustnessLp {
 public:
  RobustnessLp(const StaticsModel& model, const FrictionPyramid& pyramid);
  bool unstable() const { return unstable_; }
  /// R of q (+inf when unbounded); throws std::invalid_argument for a body that is not movable
  double solve(const RobustnessQuery& q);
  const EquilibriumLp& equilibrium() const { return eq_; }

 private:
  EquilibriumLp eq_;
  ClpSimplex lp_;
  int lambda_ = -1;
  int lastBody_ = -1;
  bool unstable_ = false;
};

}  // namespace poise::detail
