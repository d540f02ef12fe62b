#include "poise/placement/settle.h"

#include <coin/ClpSimplex.hpp>
#include <coin/CoinPackedMatrix.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

namespace poise {
namespace {

struct Interval {
  double lo, hi;
  Eigen::Vector3d contact_W;  // a point of B touched at s = hi
};

// The translations s·up at which A + s·up meets B: max and min of s over (b, s) with b ∈ B and
// b − s·up ∈ A, each polyhedron as its face planes n·x ≤ offset. Empty when the vertical line misses.
std::optional<Interval> contactInterval(const ConvexPolyhedron& A, const ConvexPolyhedron& B,
                                        const Eigen::Vector3d& up) {
  const int rows = static_cast<int>(A.faces.size() + B.faces.size());
  if (A.faces.empty() || B.faces.empty()) return std::nullopt;
  std::vector<int> rowIndex, starts{0};
  std::vector<double> values, rowLower(static_cast<std::size_t>(rows), -COIN_DBL_MAX), rowUpper;
  for (const auto& f : B.faces) rowUpper.push_back(f.offset);
  for (const auto& f : A.faces) rowUpper.push_back(f.offset);
  // columns b_x, b_y, b_z, s
  for (int col = 0; col < 4; ++col) {
    int row = 0;
    for (const auto& f : B.faces) {
      if (col < 3) rowIndex.push_back(row), values.push_back(f.normal[col]);
      ++row;
    }
    for (const auto& f : A.faces) {
      rowIndex.push_back(row++);
      values.push_back(col < 3 ? f.normal[col] : -f.normal.dot(up));
    }
    starts.push_back(static_cast<int>(values.size()));
  }
  std::vector<int> lengths;
  for (int col = 0; col < 4; ++col) lengths.push_back(starts[col + 1] - starts[col]);
  const CoinPackedMatrix matrix(true, rows, 4, static_cast<CoinBigIndex>(values.size()), values.data(), rowIndex.data(),
                                starts.data(), lengths.data());
  std::vector<double> colLower(4, -COIN_DBL_MAX), colUpper(4, COIN_DBL_MAX), objective{0, 0, 0, -1};
  ClpSimplex lp;
  lp.setLogLevel(0);
  lp.loadProblem(matrix, colLower.data(), colUpper.data(), objective.data(), rowLower.data(), rowUpper.data());
  lp.primal();                                // minimise −s
  if (lp.status() != 0) return std::nullopt;  // infeasible: never meets B (or degenerate, treated alike)
  const double* x = lp.primalColumnSolution();
  Interval out{0, x[3], Eigen::Vector3d(x[0], x[1], x[2])};
  lp.setObjectiveCoefficient(3, 1.0);  // minimise s
  lp.primal();
  if (lp.status() != 0) return std::nullopt;
  out.lo = lp.primalColumnSolution()[3];
  return out;
}

struct Drop {
  bool settled = false;
  double shift = 0;
  int on = -1;                                          // the solid rested on (see solids())
  Eigen::Vector3d contact_W = Eigen::Vector3d::Zero();  // on the solid rested on, before the shift's clearance
};

// the convex solids the object can meet, each with its body: every body's solids() in turn
struct Solid {
  const ConvexPolyhedron* shape;
  int body;
};

std::vector<Solid> solids(const StaticsModel& model) {
  std::vector<Solid> out;
  for (std::size_t i = 0; i < model.bodies.size(); ++i) {
    for (const ConvexPolyhedron* shape : model.bodies[i].solids()) out.push_back({shape, static_cast<int>(i)});
  }
  return out;
}

// the vertical part: lift out of every solid met, or drop onto the first one below; the object's solids (its
// parts, or its hull) are met one pair at a time, and `on` names the scene solid of the pair rested on
Drop drop(const PlacementEvaluator& evaluator, const Pose& X_WO, const Eigen::Vector3d& up,
          const SettleOptions& options) {
  const std::vector<ConvexPolyhedron> object_W = evaluator.objectSolids_W(X_WO);
  // with gravity along z, a solid whose footprint misses the object's cannot be met
  const bool vertical = std::abs(std::abs(up.z()) - 1) < 1e-12;
  const std::vector<Solid> scene = solids(evaluator.sceneModel());
  struct Pair {
    int scene;
    const ConvexPolyhedron* object;
  };
  std::vector<Pair> bodies;
  std::vector<std::optional<Interval>> intervals;
  for (std::size_t i = 0; i < scene.size(); ++i) {
    const Aabb boxB = scene[i].shape->bounds();
    for (const ConvexPolyhedron& A : object_W) {
      const Aabb boxA = A.bounds();
      if (vertical && ((boxA.min.head<2>().array() > boxB.max.head<2>().array()).any() ||
                       (boxB.min.head<2>().array() > boxA.max.head<2>().array()).any())) {
        continue;
      }
      bodies.push_back({static_cast<int>(i), &A});
      intervals.push_back(contactInterval(A, *scene[i].shape, up));
    }
  }
  const auto hi = [&](int i) { return intervals[static_cast<std::size_t>(i)]->hi; };
  constexpr double eps = 1e-9;
  // a body met only at its side — overlapping by no more than the penetration tolerance, with its top
  // farther up than maxShift — is a wall the object leans on, not one to climb out of
  std::vector<char> side(bodies.size(), 0);
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const auto& I = intervals[i];
    if (I && I->lo + eps < 0 && 0 < I->hi - eps && I->hi > options.maxShift) {
      side[i] = penetrationDepth(*bodies[i].object, *scene[static_cast<std::size_t>(bodies[i].scene)].shape) <=
                evaluator.settings().penetrationTolerance;
    }
  }
  // lift out of every body met at the current shift, repeatedly (lifting may meet a body above)
  Drop d;
  double s = 0;
  for (std::size_t round = 0; round <= bodies.size(); ++round) {
    int top = -1;
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      const auto& I = intervals[i];
      if (I && !side[i] && I->lo + eps < s && s < I->hi - eps && (top < 0 || I->hi > hi(top)))
        top = static_cast<int>(i);
    }
    if (top < 0) break;
    s = hi(top) + options.clearance;
    d.on = top;
  }
  if (d.on < 0) {
    // meets nothing: drop onto the first body below (the largest hi at or below the current height)
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      const auto& I = intervals[i];
      if (I && I->hi <= eps && (d.on < 0 || I->hi > hi(d.on))) d.on = static_cast<int>(i);
    }
    if (d.on < 0) return d;  // nothing below
    s = hi(d.on) + options.clearance;
  }
  if (std::abs(s) > options.maxShift) return d;
  d.settled = true;
  d.shift = s;
  d.contact_W = intervals[static_cast<std::size_t>(d.on)]->contact_W;
  d.on = bodies[static_cast<std::size_t>(d.on)].scene;
  return d;
}

}  // namespace

SettleResult settleAlongGravity(const PlacementEvaluator& evaluator, const Pose& X_WO, const SettleOptions& options) {
  SettleResult r;
  r.X_WO = X_WO;
  const Eigen::Vector3d g = evaluator.settings().gravity;
  const Eigen::Vector3d up = g.norm() > 0 ? Eigen::Vector3d(-g.normalized()) : Eigen::Vector3d::UnitZ();
  const auto& bodies = evaluator.sceneModel().bodies;
  const std::vector<Solid> solid = solids(evaluator.sceneModel());
  const Drop d = drop(evaluator, X_WO, up, options);
  if (!d.settled) return r;
  r.settled = true;
  r.shift = d.shift;
  r.restingOn = bodies[static_cast<std::size_t>(solid[static_cast<std::size_t>(d.on)].body)].name;
  r.X_WO.position += d.shift * up;
  if (options.maxTiltDegrees <= 0) return r;
  // levelling onto the face of the support it rests on: the one face whose interior holds the contact or,
  // where the contact is on an edge or corner of the support (the object overhangs it), the most upward of
  // the faces meeting there — a tilted box resting on a table's edge with its centre of mass over the top
  // falls flat onto the top; with its centre beyond the edge it would fall off, and levelled it is unstable
  const ConvexPolyhedron& B = *solid[static_cast<std::size_t>(d.on)].shape;
  int face = -1, active = 0;
  for (std::size_t f = 0; f < B.faces.size(); ++f) {
    if (std::abs(B.planeDistance(f, d.contact_W)) >= 1e-7) continue;
    ++active;
    if (face < 0 || B.faces[f].normal.dot(up) > B.faces[static_cast<std::size_t>(face)].normal.dot(up)) {
      face = static_cast<int>(f);
    }
  }
  if (active == 0) return r;
  const Eigen::Vector3d n = B.faces[static_cast<std::size_t>(face)].normal;  // out of the support
  if (active > 1 && n.dot(up) <= 0) return r;  // no face there faces up: nothing to lie on
  // the object's face turned most towards the support (a compound object: of any of its parts)
  double best = -2;
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  const Eigen::Matrix3d R_WO = r.X_WO.isometry().linear();
  for (const ConvexPolyhedron& solid : evaluator.objectSolids_B()) {
    for (const auto& f : solid.faces) {
      const Eigen::Vector3d f_W = R_WO * f.normal;
      if (f_W.dot(-n) > best) best = f_W.dot(-n), m = f_W;
    }
  }
  const double angle = std::acos(std::clamp(best, -1.0, 1.0));
  if (angle < 1e-12 || angle > options.maxTiltDegrees * M_PI / 180) return r;
  // turn about the contact point (which stays where it is) until that face is flush, then drop again
  const Eigen::Quaterniond Q = Eigen::Quaterniond::FromTwoVectors(m, -n);
  const Eigen::Vector3d pivot =
      d.contact_W + options.clearance * up;  // contact_W: touched at the shift less the clearance
  Pose turned;
  turned.orientation = (Q * r.X_WO.orientation).normalized();
  turned.position = pivot + Q * (r.X_WO.position - pivot);
  const Drop again = drop(evaluator, turned, up, options);
  if (!again.settled) return r;
  SettleResult levelled = r;
  levelled.X_WO = turned;
  levelled.X_WO.position += again.shift * up;
  levelled.shift = (levelled.X_WO.position - X_WO.position).dot(up);
  levelled.restingOn = bodies[static_cast<std::size_t>(solid[static_cast<std::size_t>(again.on)].body)].name;
  levelled.levelledDegrees = angle * 180 / M_PI;
  return levelled;
}

std::vector<SettleResult> settleBatch(const PlacementEvaluator& evaluator, const std::vector<Pose>& poses,
                                      const SettleOptions& options) {
  std::vector<SettleResult> settled;
  settled.reserve(poses.size());
  for (const Pose& X : poses) settled.push_back(settleAlongGravity(evaluator, X, options));
  return settled;
}

}  // namespace poise
