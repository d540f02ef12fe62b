// Engine 2, step d: toppling candidates (groups, hinge axes, senses, resisting torques) and the
// form-closure test that skips groups no twist can move.
#include "statics/decoupled/decoupled_topple.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <coin/ClpSimplex.hpp>
#include <set>
#include <stdexcept>

#include "poise/geometry/convex_hull.h"
#include "poise/geometry/convex_polyhedron.h"
#include "poise/statics/robustness_decoupled.h"
#include "statics/decoupled/building_blocks.h"

namespace poise {

bool isFormClosed(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals) {
  if (points.size() < 7) return false;  // positively spanning R^6 needs at least 7 unit wrenches
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : points) c += p;
  c /= static_cast<double>(points.size());
  double length = 0;
  for (const auto& p : points) length = std::max(length, (p - c).norm());
  length = std::max(length, 1e-9);
  // contact k admits the twist t = (v, ω) iff w_k·t = n·v + ((p − c) × n)·ω ≥ 0 (lengths scaled to ~1)
  const int rows = static_cast<int>(points.size());
  Eigen::MatrixXd W(rows, 6);
  for (int k = 0; k < rows; ++k) {
    W.block<1, 3>(k, 0) = normals[static_cast<std::size_t>(k)].transpose();
    W.block<1, 3>(k, 3) =
        ((points[static_cast<std::size_t>(k)] - c) / length).cross(normals[static_cast<std::size_t>(k)]).transpose();
  }
  // a twist sliding along every contact (W t = 0, t ≠ 0) is a motion: no form closure
  if (Eigen::FullPivLU<Eigen::MatrixXd>(W).setThreshold(1e-9).rank() < 6) return false;
  // maximise Σ_k w_k·t over admissible twists in the unit box: 0 iff only t = 0 is admissible
  ClpSimplex lp;
  lp.setLogLevel(0);
  std::vector<double> colLower(6, -1.0), colUpper(6, 1.0), objective(6, 0.0),
      rowLower(static_cast<std::size_t>(rows), 0.0), rowUpper(static_cast<std::size_t>(rows), COIN_DBL_MAX);
  std::vector<int> starts{0}, index;
  std::vector<double> values;
  for (int j = 0; j < 6; ++j) {
    for (int k = 0; k < rows; ++k) {
      index.push_back(k);
      values.push_back(W(k, j));
      objective[static_cast<std::size_t>(j)] -= W(k, j);  // CLP minimises
    }
    starts.push_back(static_cast<int>(values.size()));
  }
  std::vector<int> lengths(6, rows);
  const CoinPackedMatrix matrix(true, rows, 6, static_cast<CoinBigIndex>(values.size()), values.data(), index.data(),
                                starts.data(), lengths.data());
  lp.loadProblem(matrix, colLower.data(), colUpper.data(), objective.data(), rowLower.data(), rowUpper.data());
  lp.dual();
  return lp.status() == 0 && -lp.objectiveValue() < 1e-9 * rows;
}

namespace detail {

std::vector<std::size_t> firstContactIndices(const StaticsModel& model) {
  std::vector<std::size_t> first;
  std::size_t flat = 0;
  for (const auto& iface : model.interfaces) {
    first.push_back(flat);
    flat += iface.points.size();
  }
  return first;
}

bool addContactPower(const CutContact& c, const Eigen::Vector3d& v, double onAxis, MotionPower& power) {
  const double speed = v.norm();
  if (speed <= onAxis) return true;  // on the hinge
  // near the axis the direction of v is rounding noise: an absolute slack as well as a relative one
  const double vn = v.dot(c.n), slack = std::max(1e-7 * speed, onAxis);
  if (vn < -slack) return false;
  power.resist += c.f.dot(v);
  const double vt = (v - vn * c.n).norm();
  if (vn <= slack) {
    power.resist += c.mu * std::max(0.0, c.f.dot(c.n)) * vt;
    ++power.sliding;
  } else if (vn < c.mu * vt) {
    ++power.dragging;
  }
  return true;
}

std::vector<std::vector<int>> movableNeighbours(const StaticsModel& model) {
  std::vector<std::vector<int>> out(model.bodies.size());
  auto movable = [&](int b) { return !model.bodies[static_cast<std::size_t>(b)].fixed; };
  for (const auto& iface : model.interfaces) {
    if (!movable(iface.a) || !movable(iface.b) || iface.a == iface.b) continue;
    for (const auto& [s, o] : {std::pair{iface.a, iface.b}, std::pair{iface.b, iface.a}}) {
      auto& n = out[static_cast<std::size_t>(s)];
      const auto at = std::lower_bound(n.begin(), n.end(), o);
      if (at == n.end() || *at != o) n.insert(at, o);
    }
  }
  return out;
}

Aabb movableBounds(const StaticsModel& model) {
  Aabb box;
  for (const auto& b : model.bodies) {
    if (!b.fixed) box.extend(b.hull_W.bounds());
  }
  return box;
}

// 2-D convex hull by gift wrapping, counter-clockwise, collinear points dropped. Robust to the near-ties
// that rotated scenes produce (a sort by x would order the points of a vertical edge by rounding noise).
std::vector<int> hull2d(const std::vector<Eigen::Vector2d>& q, double tol) {
  if (q.size() < 2) return q.empty() ? std::vector<int>{} : std::vector<int>{0};
  int start = 0;
  for (int i = 1; i < static_cast<int>(q.size()); ++i) {
    const double dx = q[i].x() - q[start].x();
    if (dx < -tol || (std::abs(dx) <= tol && q[i].y() < q[start].y())) start = i;
  }
  auto cross = [&](int o, int a, int b) {
    const Eigen::Vector2d u = q[a] - q[o], v = q[b] - q[o];
    return u.x() * v.y() - u.y() * v.x();
  };
  double length = 0;
  for (const auto& p : q) length = std::max(length, (p - q[start]).norm());
  const double areaTol = tol * std::max(length, 1e-300);
  std::vector<int> hull;
  int p = start;
  do {
    hull.push_back(p);
    int next = p == 0 ? 1 : 0;
    for (int r = 0; r < static_cast<int>(q.size()); ++r) {
      if (r == p) continue;
      const double c = cross(p, next, r);
      // r right of p → next, or on that line and farther: it wraps tighter
      if (c < -areaTol || (std::abs(c) <= areaTol && (q[r] - q[p]).squaredNorm() > (q[next] - q[p]).squaredNorm()))
        next = r;
    }
    p = next;
  } while (p != start && hull.size() <= q.size());
  if ((q[hull.back()] - q[start]).norm() <= tol && hull.size() > 1) hull.pop_back();
  return hull;
}

std::vector<HingeAxis> candidateAxes(const std::vector<CutContact>& cut) {
  std::vector<Eigen::Vector3d> pts;
  for (const auto& c : cut) {
    if (std::none_of(pts.begin(), pts.end(), [&](const Eigen::Vector3d& q) { return (q - c.p).norm() < 1e-9; })) {
      pts.push_back(c.p);
    }
  }
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : pts) centroid += p;
  centroid /= static_cast<double>(pts.size());
  double extent = 0;
  for (const auto& p : pts) extent = std::max(extent, (p - centroid).norm());
  const double tol = 1e-7 * std::max(1.0, extent);
  std::vector<HingeAxis> axes;
  auto edge = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    if ((b - a).norm() > tol) axes.push_back({a, (b - a).normalized(), false});
  };
  // best-fit plane of the points
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - centroid) * (p - centroid).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d planeNormal = eig.eigenvectors().col(0);
  double thickness = 0;
  for (const auto& p : pts) thickness = std::max(thickness, std::abs((p - centroid).dot(planeNormal)));
  bool planar = thickness <= tol;
  if (!planar) {
    try {
      const ConvexPolyhedron hull = ConvexPolyhedron::fromConvexMesh(convexHull(pts));
      std::set<std::pair<int, int>> seen;
      for (const auto& f : hull.faces) {
        for (std::size_t i = 0; i < f.vertices.size(); ++i) {
          int a = f.vertices[i], b = f.vertices[(i + 1) % f.vertices.size()];
          if (seen.insert({std::min(a, b), std::max(a, b)}).second) {
            edge(hull.vertices[static_cast<std::size_t>(a)], hull.vertices[static_cast<std::size_t>(b)]);
          }
        }
      }
    } catch (const std::invalid_argument&) {
      planar = true;  // numerically flat: treat as planar
    }
  }
  if (planar) {
    const Eigen::Vector3d e1 = eig.eigenvectors().col(2), e2 = planeNormal.cross(e1);
    std::vector<Eigen::Vector2d> q;
    for (const auto& p : pts) q.push_back({(p - centroid).dot(e1), (p - centroid).dot(e2)});
    const std::vector<int> h = hull2d(q, tol);
    if (h.size() >= 3) {
      for (std::size_t i = 0; i < h.size(); ++i)
        edge(pts[static_cast<std::size_t>(h[i])], pts[static_cast<std::size_t>(h[(i + 1) % h.size()])]);
    } else if (h.size() == 2) {
      edge(pts[static_cast<std::size_t>(h[0])], pts[static_cast<std::size_t>(h[1])]);
    } else {
      // a single contact point: lines through it in the contact plane
      axes.push_back({pts.front(), e1, false});
      axes.push_back({pts.front(), e2, false});
    }
    // a planar cut whose normals are all along the plane normal may also twist about that normal
    // through its centre of friction (normal forces × μ as weights)
    const bool normalsAlong = std::all_of(cut.begin(), cut.end(), [&](const CutContact& c) {
      return std::abs(std::abs(c.n.dot(planeNormal)) - 1) < 1e-9;
    });
    if (normalsAlong) {
      Eigen::Vector3d centre = Eigen::Vector3d::Zero();
      double weight = 0;
      for (const auto& c : cut) {
        const double w = c.mu * std::max(0.0, c.f.dot(c.n));
        centre += w * c.p;
        weight += w;
      }
      axes.push_back({weight > 0 ? Eigen::Vector3d(centre / weight) : centroid, planeNormal, true});
    }
  }
  return axes;
}

// the sides of a twist about (o, u): every contact off the axis has its normal along ±u (else: none)
std::vector<ToppleCandidate::TwistSide> twistSides(const std::vector<CutContact>& cut, const Eigen::Vector3d& o,
                                                   const Eigen::Vector3d& u, double onAxis) {
  std::vector<ToppleCandidate::TwistSide> sides;
  for (const auto& c : cut) {
    const double speed = u.cross(c.p - o).norm();
    if (speed <= onAxis) continue;
    const Eigen::Vector3d n = c.n.normalized();
    if (std::abs(std::abs(n.dot(u)) - 1) > 1e-9) return {};
    const Eigen::Vector3d into = n.dot(u) > 0 ? u : Eigen::Vector3d(-u);
    auto side = std::find_if(sides.begin(), sides.end(), [&](const auto& s) { return s.into.dot(into) > 0; });
    if (side == sides.end()) side = sides.insert(sides.end(), {into, 0.0, 0.0});
    const double N = std::max(0.0, c.f.dot(n));
    side->normalForce += N;
    side->friction += c.mu * N * speed;
  }
  return sides;
}

ToppleSet prepareToppling(const ContactGraph& graph, int body, std::size_t maxGroups) {
  ToppleSet out;
  const StaticsModel& model = graph.model;
  const std::size_t nb = model.bodies.size();
  const std::vector<std::vector<int>>& neighbours = graph.neighbours;
  // connected groups containing `body`, grown one neighbour at a time (breadth first: small groups first)
  std::set<std::vector<int>> seen{{body}};
  std::vector<std::vector<int>> queue{{body}};
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const std::vector<int> group = queue[head];
    for (int member : group) {
      for (int next : neighbours[static_cast<std::size_t>(member)]) {
        if (std::binary_search(group.begin(), group.end(), next)) continue;
        std::vector<int> grown = group;
        grown.insert(std::upper_bound(grown.begin(), grown.end(), next), next);
        if (!seen.insert(grown).second) continue;
        if (queue.size() >= maxGroups) {
          out.truncated = true;
          continue;
        }
        queue.push_back(grown);
      }
    }
  }
  for (const auto& group : queue) {
    std::vector<char> inGroup(nb, 0);
    for (int b : group) inGroup[static_cast<std::size_t>(b)] = 1;
    const std::vector<CutContact> cut = contactsBetween(
        model, graph.forces, graph.first, [&](int b) { return inGroup[static_cast<std::size_t>(b)] != 0; },
        [&](int b) { return inGroup[static_cast<std::size_t>(b)] == 0; });
    if (cut.empty()) continue;
    std::vector<Eigen::Vector3d> points, normals;
    for (const auto& c : cut) {
      points.push_back(c.p);
      normals.push_back(c.n);
    }
    if (isFormClosed(points, normals)) continue;
    const int groupIndex = static_cast<int>(out.groups.size());
    bool used = false;
    double extent = 0;
    for (const auto& p : points) extent = std::max(extent, (p - points.front()).norm());
    const double onAxis = 1e-9 * std::max(1.0, extent);
    for (const HingeAxis& axis : candidateAxes(cut)) {
      for (double sense : {1.0, -1.0}) {
        const Eigen::Vector3d u = sense * axis.u;
        // virtual power of the cut forces at the onset of rotation: separating contacts give up their
        // current force, sliding ones add their friction, contacts on the axis act as the hinge
        MotionPower power;
        bool blocked = false;
        for (const auto& c : cut) {
          if (!addContactPower(c, u.cross(c.p - axis.o), onAxis, power)) {
            blocked = true;
            break;
          }
        }
        if (blocked) continue;
        out.candidates.push_back({groupIndex, axis.o, u, std::max(0.0, power.resist), axis.normal, power.sliding,
                                  power.dragging, twistSides(cut, axis.o, u, onAxis)});
        used = true;
      }
    }
    if (used) out.groups.push_back(group);
  }
  return out;
}

}  // namespace detail
}  // namespace poise
