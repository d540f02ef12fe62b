#include "poise/statics/stability.h"

#include <cmath>
#include <limits>

#include "statics/equilibrium_lp.h"

namespace poise {
namespace detail {

EquilibriumLp::EquilibriumLp(const StaticsModel& m, const FrictionPyramid& pyramid) : model(m) {
  rowBase.assign(m.bodies.size(), -1);
  for (std::size_t i = 0; i < m.bodies.size(); ++i) {
    if (m.bodies[i].fixed) continue;
    rowBase[i] = rows;
    rows += 6;
  }
  rhs.assign(static_cast<std::size_t>(rows), 0.0);
  const Eigen::Vector3d g = m.settings.gravity;
  for (std::size_t i = 0; i < m.bodies.size(); ++i) {
    if (rowBase[i] < 0) continue;
    for (int k = 0; k < 3; ++k)
      rhs[static_cast<std::size_t>(rowBase[i]) + static_cast<std::size_t>(k)] = -m.bodies[i].mass * g[k];
  }
  const int sides = std::max(3, pyramid.sides);
  const double widen = pyramid.circumscribed ? 1.0 / std::cos(M_PI / sides) : 1.0;
  std::vector<int> colStarts{0};
  std::vector<int> rowIndex;
  std::vector<double> values;
  for (const auto& iface : m.interfaces) {
    for (const auto& c : iface.points) {
      const int flat = static_cast<int>(contacts.size());
      contacts.push_back(&c);
      contactInterface.push_back(&iface);
      // tangent basis of the contact plane
      const Eigen::Vector3d n = c.n_W;
      const Eigen::Vector3d t1 =
          (std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY()).cross(n).normalized();
      const Eigen::Vector3d t2 = n.cross(t1);
      const double mu = c.mu * widen;
      const int generatorsHere = c.mu > 0 ? sides : 1;
      for (int j = 0; j < generatorsHere; ++j) {
        const double th = 2 * M_PI * j / sides;
        const Eigen::Vector3d d = c.mu > 0 ? Eigen::Vector3d(n + mu * (std::cos(th) * t1 + std::sin(th) * t2)) : n;
        generators.push_back(d);
        columnContact.push_back(flat);
        for (int body : {iface.b, iface.a}) {
          if (rowBase[static_cast<std::size_t>(body)] < 0) continue;
          const Eigen::Vector3d onBody = body == iface.b ? d : Eigen::Vector3d(-d);
          const auto w = wrench(body, c.p_W, onBody);
          for (int r = 0; r < 6; ++r) {
            rowIndex.push_back(rowBase[static_cast<std::size_t>(body)] + r);
            values.push_back(w[r]);
          }
        }
        colStarts.push_back(static_cast<int>(values.size()));
      }
    }
  }
  const int cols = static_cast<int>(generators.size());
  std::vector<int> lengths(static_cast<std::size_t>(cols));
  for (int j = 0; j < cols; ++j) lengths[static_cast<std::size_t>(j)] = colStarts[j + 1] - colStarts[j];
  matrix = CoinPackedMatrix(true, rows, cols, static_cast<CoinBigIndex>(values.size()), values.data(), rowIndex.data(),
                            colStarts.data(), lengths.data());
}

Eigen::Matrix<double, 6, 1> EquilibriumLp::wrench(int body, const Eigen::Vector3d& p, const Eigen::Vector3d& d) const {
  return pushWrench(model.bodies[static_cast<std::size_t>(body)].com_W, p, d);
}

void EquilibriumLp::load(ClpSimplex& lp, double generatorCost) const {
  const std::size_t cols = generators.size();
  std::vector<double> lower(cols, 0.0), upper(cols, COIN_DBL_MAX), cost(cols, generatorCost);
  lp.loadProblem(matrix, lower.data(), upper.data(), cost.data(), rhs.data(), rhs.data());
  lp.setLogLevel(0);
}

std::vector<Eigen::Vector3d> EquilibriumLp::forces(const double* x) const {
  std::vector<Eigen::Vector3d> f(contacts.size(), Eigen::Vector3d::Zero());
  for (std::size_t j = 0; j < generators.size(); ++j)
    f[static_cast<std::size_t>(columnContact[j])] += x[j] * generators[j];
  return f;
}

namespace {

// per generator column: the lightest weight m g of the movable bodies it acts on
std::vector<double> columnScalesOf(const EquilibriumLp& eq) {
  const double g = std::max(eq.model.settings.gravity.norm(), 1e-12);
  std::vector<double> scale(eq.generators.size(), 1.0);
  for (std::size_t j = 0; j < scale.size(); ++j) {
    const ContactInterface& iface = *eq.contactInterface[static_cast<std::size_t>(eq.columnContact[j])];
    double lightest = std::numeric_limits<double>::infinity();
    for (const int body : {iface.a, iface.b}) {
      const auto b = static_cast<std::size_t>(body);
      if (eq.rowBase[b] >= 0) lightest = std::min(lightest, eq.model.bodies[b].mass * g);
    }
    scale[j] = std::isfinite(lightest) ? std::max(lightest, 1e-12) : 1.0;
  }
  return scale;
}

}  // namespace

std::vector<double> EquilibriumLp::loadPerBodyScaled(ClpSimplex& lp, double generatorCost) const {
  const double g = std::max(model.settings.gravity.norm(), 1e-12);
  std::vector<double> rowScale(static_cast<std::size_t>(rows), 1.0);
  for (std::size_t i = 0; i < model.bodies.size(); ++i) {
    if (rowBase[i] < 0) continue;
    for (int k = 0; k < 6; ++k)
      rowScale[static_cast<std::size_t>(rowBase[i]) + static_cast<std::size_t>(k)] =
          1.0 / std::max(model.bodies[i].mass * g, 1e-12);
  }
  // columns in units of the lightest weight they act on: bound tolerances relative too
  const std::vector<double> columnScale = columnScalesOf(*this);
  CoinPackedMatrix scaled(matrix);
  double* elements = scaled.getMutableElements();
  for (int j = 0; j < scaled.getNumCols(); ++j) {
    const CoinBigIndex start = scaled.getVectorStarts()[j];
    for (int k = 0; k < scaled.getVectorLengths()[j]; ++k) {
      elements[start + k] *=
          rowScale[static_cast<std::size_t>(scaled.getIndices()[start + k])] * columnScale[static_cast<std::size_t>(j)];
    }
  }
  std::vector<double> b(rhs);
  for (std::size_t r = 0; r < b.size(); ++r) b[r] *= rowScale[r];
  const std::size_t cols = generators.size();
  std::vector<double> lower(cols, 0.0), upper(cols, COIN_DBL_MAX), cost(cols, generatorCost);
  for (std::size_t j = 0; j < cols; ++j) cost[j] *= columnScale[j];  // the same total force minimised
  lp.loadProblem(scaled, lower.data(), upper.data(), cost.data(), b.data(), b.data());
  lp.scaling(0);
  lp.setLogLevel(0);
  return columnScale;
}

std::vector<double> EquilibriumLp::residuals(const double* x, double* maxResidual, int* worst) const {
  Eigen::VectorXd r = -Eigen::Map<const Eigen::VectorXd>(rhs.data(), rows);
  for (int j = 0; j < matrix.getNumCols(); ++j) {
    const CoinBigIndex start = matrix.getVectorStarts()[j];
    const double value = std::max(x[j], 0.0);  // CLP may return a generator a little below its bound 0
    for (int k = 0; k < matrix.getVectorLengths()[j]; ++k) {
      r[matrix.getIndices()[start + k]] += matrix.getElements()[start + k] * value;
    }
  }
  std::vector<double> out;
  *maxResidual = 0;
  if (worst) *worst = -1;
  const double g = std::max(model.settings.gravity.norm(), 1e-12);
  for (std::size_t i = 0; i < model.bodies.size(); ++i) {
    if (rowBase[i] < 0) continue;
    const double weight = std::max(model.bodies[i].mass * g, 1e-12);
    out.push_back(r.segment<6>(rowBase[i]).norm() / weight);
    if (worst && (*worst < 0 || out.back() > *maxResidual)) *worst = static_cast<int>(i);
    *maxResidual = std::max(*maxResidual, out.back());
  }
  return out;
}

}  // namespace detail

namespace {

// a residual of the equilibrium above this fraction of a body's weight is not a balance
constexpr double kOwnWeightResidual = 1e-6;

StabilityReport elasticReport(const detail::EquilibriumLp& eq, const StaticsModel& model, StabilityReport report,
                              bool scaledRows) {
  // infeasible: the elastic LP (slacks on every row, minimised) names the body that cannot be balanced
  ClpSimplex elastic;
  if (scaledRows)
    (void)eq.loadPerBodyScaled(elastic, 0.0);
  else
    eq.load(elastic, 0.0);
  for (int r = 0; r < eq.rows; ++r) {
    const double weightScale = 1.0;
    for (double sign : {1.0, -1.0}) {
      int row = r;
      double value = sign;
      elastic.addColumn(1, &row, &value, 0.0, COIN_DBL_MAX, weightScale);
    }
  }
  elastic.dual();
  if (elastic.status() == 0) {
    const double* x = elastic.primalColumnSolution();
    const std::size_t slack0 = eq.generators.size();
    double worst = -1;
    for (std::size_t i = 0; i < model.bodies.size(); ++i) {
      if (eq.rowBase[i] < 0) continue;
      double s = 0;
      for (int k = 0; k < 6; ++k) {
        const std::size_t r = static_cast<std::size_t>(eq.rowBase[i]) + static_cast<std::size_t>(k);
        s += x[slack0 + 2 * r] + x[slack0 + 2 * r + 1];
      }
      if (!scaledRows) s /= std::max(model.bodies[i].mass, 1e-12);  // scaled rows are in units of the weight
      if (s > worst) {
        worst = s;
        report.unstableBody = model.bodies[i].name;
      }
    }
  }
  return report;
}

}  // namespace

StabilityReport checkStability(const StaticsModel& model, const FrictionPyramid& pyramid) {
  StabilityReport report;
  const detail::EquilibriumLp eq(model, pyramid);
  if (eq.rows == 0) {  // nothing can move
    report.stable = true;
    return report;
  }
  ClpSimplex lp;
  eq.load(lp, 1.0);  // minimum total generator magnitude: bounded, well-conditioned forces
  lp.dual();
  // CLP's tolerances are absolute (1e-7 N): a body of a few milligrams passes as balanced with no force, or
  // with a pulling one. Such a solution is checked on each body's own weight, and failing that, the LP is
  // solved again with every body's rows in units of its weight
  const auto balanced = [&](const double* x) {
    int worst = -1;
    report.residual = eq.residuals(x, &report.maxResidual, &worst);
    if (report.maxResidual <= kOwnWeightResidual) {
      report.stable = true;
      report.forces = eq.forces(x);
      return true;
    }
    if (worst >= 0) report.unstableBody = model.bodies[static_cast<std::size_t>(worst)].name;
    return false;
  };
  if (lp.status() == 0 && balanced(lp.primalColumnSolution())) return report;
  if (lp.status() == 0) {
    ClpSimplex scaled;
    const std::vector<double> columnScale = eq.loadPerBodyScaled(scaled, 1.0);
    scaled.dual();
    if (scaled.status() == 0) {
      std::vector<double> x(scaled.primalColumnSolution(), scaled.primalColumnSolution() + eq.generators.size());
      for (std::size_t j = 0; j < x.size(); ++j) x[j] *= columnScale[j];
      if (balanced(x.data())) return report;
    }
    report.residual.clear();
    report.maxResidual = 0;
    return elasticReport(eq, model, report, /*scaledRows=*/true);
  }
  report.residual.clear();
  report.maxResidual = 0;
  return elasticReport(eq, model, report, /*scaledRows=*/false);
}

}  // namespace poise
