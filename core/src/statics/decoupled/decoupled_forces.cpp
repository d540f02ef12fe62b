// Minimum-norm contact forces under gravity (engine 2, step a): min Σ‖f_k‖² subject to the equilibrium
// rows and the friction pyramid. With force variables the Hessian is the identity, so the QP is a
// least-distance program: eliminate the equality rows (particular solution + null space by SVD), then
// solve min ‖w‖ s.t. G w ≥ h exactly by Lawson–Hanson NNLS (Lawson & Hanson, ch. 23).
#include <Eigen/Dense>
#include <cmath>
#include <optional>

#include "poise/statics/robustness_decoupled.h"
#include "statics/decoupled/building_blocks.h"

namespace poise {
namespace {

// min ‖A x − b‖ subject to x ≥ 0 (Lawson–Hanson active set)
Eigen::VectorXd nnls(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  const Eigen::Index m = A.cols();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(m);
  std::vector<bool> passive(static_cast<std::size_t>(m), false);
  const double tol = 1e-12 * std::max(1.0, A.cwiseAbs().maxCoeff()) * std::max(1.0, b.norm());
  auto solvePassive = [&](Eigen::VectorXd& z) {
    std::vector<Eigen::Index> idx;
    for (Eigen::Index j = 0; j < m; ++j) {
      if (passive[static_cast<std::size_t>(j)]) idx.push_back(j);
    }
    Eigen::MatrixXd Ap(A.rows(), static_cast<Eigen::Index>(idx.size()));
    for (std::size_t k = 0; k < idx.size(); ++k) Ap.col(static_cast<Eigen::Index>(k)) = A.col(idx[k]);
    const Eigen::VectorXd zp = Ap.colPivHouseholderQr().solve(b);
    z.setZero(m);
    for (std::size_t k = 0; k < idx.size(); ++k) z[idx[k]] = zp[static_cast<Eigen::Index>(k)];
  };
  for (int outer = 0; outer < 3 * static_cast<int>(m) + 10; ++outer) {
    const Eigen::VectorXd w = A.transpose() * (b - A * x);
    Eigen::Index t = -1;
    double best = tol;
    for (Eigen::Index j = 0; j < m; ++j) {
      if (!passive[static_cast<std::size_t>(j)] && w[j] > best) {
        best = w[j];
        t = j;
      }
    }
    if (t < 0) break;
    passive[static_cast<std::size_t>(t)] = true;
    Eigen::VectorXd z;
    for (int inner = 0; inner < 3 * static_cast<int>(m) + 10; ++inner) {
      solvePassive(z);
      bool positive = true;
      for (Eigen::Index j = 0; j < m; ++j) {
        if (passive[static_cast<std::size_t>(j)] && z[j] <= 0) positive = false;
      }
      if (positive) break;
      // step back to the boundary and release the variables that reached zero
      double alpha = 1;
      for (Eigen::Index j = 0; j < m; ++j) {
        if (passive[static_cast<std::size_t>(j)] && z[j] <= 0) alpha = std::min(alpha, x[j] / (x[j] - z[j]));
      }
      x += alpha * (z - x);
      for (Eigen::Index j = 0; j < m; ++j) {
        if (passive[static_cast<std::size_t>(j)] && x[j] <= tol) {
          passive[static_cast<std::size_t>(j)] = false;
          x[j] = 0;
        }
      }
    }
    x = z;
  }
  return x;
}

// inward normals of the faces of the linearised cone of one contact (c·f ≥ 0 for every row)
std::vector<Eigen::Vector3d> pyramidFaces(const PointContact& c, const FrictionPyramid& pyramid) {
  const Eigen::Vector3d n = c.n_W;
  const Eigen::Vector3d t1 =
      (std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY()).cross(n).normalized();
  const Eigen::Vector3d t2 = n.cross(t1);
  std::vector<Eigen::Vector3d> faces;
  if (c.mu <= 0) {  // frictionless: f = f_n n
    faces = {n, t1, -t1, t2, -t2};
    return faces;
  }
  const int sides = std::max(3, pyramid.sides);
  const double mu = c.mu * (pyramid.circumscribed ? 1.0 / std::cos(M_PI / sides) : 1.0);
  auto generator = [&](int j) {
    const double th = 2 * M_PI * j / sides;
    return Eigen::Vector3d(n + mu * (std::cos(th) * t1 + std::sin(th) * t2));
  };
  for (int j = 0; j < sides; ++j) {
    Eigen::Vector3d face = generator(j).cross(generator(j + 1)).normalized();
    if (face.dot(n) < 0) face = -face;
    faces.push_back(face);
  }
  return faces;
}

// the equilibrium rows E f = b: 6 per movable body (force; moment about its centre of mass), 3 columns per
// contact; rowBase[i] is body i's first row (−1 for a fixed body)
struct EquilibriumSystem {
  std::vector<int> rowBase;
  std::vector<const PointContact*> contacts;
  std::vector<const ContactInterface*> owner;
  Eigen::MatrixXd E;
  Eigen::VectorXd rhs;
};

EquilibriumSystem equilibriumSystem(const StaticsModel& model) {
  EquilibriumSystem sys;
  sys.rowBase.assign(model.bodies.size(), -1);
  int rows = 0;
  for (std::size_t i = 0; i < model.bodies.size(); ++i) {
    if (!model.bodies[i].fixed) {
      sys.rowBase[i] = rows;
      rows += 6;
    }
  }
  for (const auto& iface : model.interfaces) {
    for (const auto& c : iface.points) {
      sys.contacts.push_back(&c);
      sys.owner.push_back(&iface);
    }
  }
  const Eigen::Index cols = 3 * static_cast<Eigen::Index>(sys.contacts.size());
  sys.E = Eigen::MatrixXd::Zero(rows, cols);
  sys.rhs = Eigen::VectorXd::Zero(rows);
  const Eigen::Vector3d g = model.settings.gravity;
  for (std::size_t i = 0; i < model.bodies.size(); ++i) {
    if (sys.rowBase[i] >= 0) sys.rhs.segment<3>(sys.rowBase[i]) = -model.bodies[i].mass * g;
  }
  auto cross = [](const Eigen::Vector3d& r) {
    Eigen::Matrix3d X;
    X << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
    return X;
  };
  for (std::size_t k = 0; k < sys.contacts.size(); ++k) {
    const Eigen::Index col = 3 * static_cast<Eigen::Index>(k);
    for (int body : {sys.owner[k]->b, sys.owner[k]->a}) {
      const int base = sys.rowBase[static_cast<std::size_t>(body)];
      if (base < 0) continue;
      const double sign = body == sys.owner[k]->b ? 1.0 : -1.0;
      sys.E.block<3, 3>(base, col) += sign * Eigen::Matrix3d::Identity();
      sys.E.block<3, 3>(base + 3, col) +=
          sign * cross(sys.contacts[k]->p_W - model.bodies[static_cast<std::size_t>(body)].com_W);
    }
  }
  return sys;
}

// the friction pyramids' rows C f ≥ 0, one per face of each contact's pyramid
Eigen::MatrixXd pyramidRows(const std::vector<const PointContact*>& contacts, const FrictionPyramid& pyramid) {
  std::vector<Eigen::Vector3d> faceRows;
  std::vector<std::size_t> faceContact;
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    for (const auto& c : pyramidFaces(*contacts[k], pyramid)) {
      faceRows.push_back(c);
      faceContact.push_back(k);
    }
  }
  const Eigen::Index m = static_cast<Eigen::Index>(faceRows.size());
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(m, 3 * static_cast<Eigen::Index>(contacts.size()));
  for (Eigen::Index r = 0; r < m; ++r)
    C.block<1, 3>(r, 3 * static_cast<Eigen::Index>(faceContact[r])) = faceRows[r].transpose();
  return C;
}

// least distance: the smallest w with G w ≥ h, from NNLS on [Gᵀ; hᵀ] u ≈ e_last; none when infeasible
std::optional<Eigen::VectorXd> leastDistance(const Eigen::MatrixXd& G, const Eigen::VectorXd& h) {
  const Eigen::Index n = G.cols();
  Eigen::MatrixXd A(n + 1, G.rows());
  A.topRows(n) = G.transpose();
  A.row(n) = h.transpose();
  Eigen::VectorXd target = Eigen::VectorXd::Zero(n + 1);
  target[n] = 1;
  const Eigen::VectorXd u = nnls(A, target);
  const Eigen::VectorXd r = A * u - target;
  if (std::abs(r[n]) < 1e-12) return std::nullopt;  // the rows are incompatible
  return Eigen::VectorXd(-r.head(n) / r[n]);
}

}  // namespace

MinimumNormForces minimumNormForces(const StaticsModel& model, const FrictionPyramid& pyramid) {
  MinimumNormForces out;
  const EquilibriumSystem sys = equilibriumSystem(model);
  const Eigen::MatrixXd& E = sys.E;
  const Eigen::VectorXd& rhs = sys.rhs;
  const Eigen::Index cols = E.cols();
  out.forces.assign(sys.contacts.size(), Eigen::Vector3d::Zero());
  if (E.rows() == 0) {
    out.feasible = true;
    return out;
  }
  // f = f_p + N w with f_p the minimum-norm solution of E f = b (in the row space, orthogonal to N)
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  const double cutoff = 1e-10 * std::max(1e-300, sigma.size() ? sigma[0] : 0.0);
  Eigen::Index rank = 0;
  while (rank < sigma.size() && sigma[rank] > cutoff) ++rank;
  Eigen::VectorXd fp = Eigen::VectorXd::Zero(cols);
  for (Eigen::Index i = 0; i < rank; ++i) fp += svd.matrixV().col(i) * (svd.matrixU().col(i).dot(rhs) / sigma[i]);
  const double weightScale = std::max(1e-12, rhs.norm());
  if ((E * fp - rhs).norm() > 1e-8 * weightScale) return out;  // gravity not in the span of contact wrenches
  const Eigen::MatrixXd N = svd.matrixV().rightCols(cols - rank);
  // pyramid rows C f ≥ 0  →  (C N) w ≥ −C f_p, scaled to unit weight for conditioning
  const Eigen::MatrixXd C = pyramidRows(sys.contacts, pyramid);
  const std::optional<Eigen::VectorXd> w = leastDistance(C * N, -(C * fp) / weightScale);
  if (!w) return out;  // no equilibrium within the pyramids
  const Eigen::VectorXd f = fp + N * (*w * weightScale);
  if ((C * f).minCoeff() < -1e-7 * weightScale) return out;
  for (std::size_t k = 0; k < sys.contacts.size(); ++k) out.forces[k] = f.segment<3>(3 * static_cast<Eigen::Index>(k));
  const Eigen::VectorXd residual = E * f - rhs;
  const double gNorm = std::max(model.settings.gravity.norm(), 1e-12);
  for (std::size_t i = 0; i < model.bodies.size(); ++i) {
    if (sys.rowBase[i] < 0) continue;
    const double weight = std::max(model.bodies[i].mass * gNorm, 1e-12);
    out.maxResidual = std::max(out.maxResidual, residual.segment<6>(sys.rowBase[i]).norm() / weight);
  }
  out.feasible = true;
  return out;
}

}  // namespace poise
