// Engine 2, beyond the paper: four-bar linkages. The paper's toppling turns one connected group rigidly
// about one axis; a slab on two tall supports can instead rock as a frame — both supports turn about their
// feet while the slab, pivoting on each, follows (a parallelogram when the supports are alike) — and needs
// much less force than any rigid rotation (docs/robustness-engines.md). Each linkage is prepared once per
// model like the toppling candidates: a coupler resting on two movable rockers R1 and R2; R_j turns about a
// hinge on the bodies that stay put and the coupler pivots on a line of its contact with each rocker, all
// lines parallel to one direction u. The planar kinematics leave one degree of freedom (Kennedy's theorem:
// the coupler's instantaneous centre lies on both lines rocker hinge → coupler pivot); the fastest of the
// three rates is set to 1 rad/s.
// The coupler is a body T touching both rockers, alone or with what it carries (the bodies connected to it
// once the rockers are taken away), moving as one.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>

#include "statics/decoupled/decoupled_topple.h"

namespace poise::detail {
namespace {

bool parallel(const Eigen::Vector3d& a, const Eigen::Vector3d& u) { return a.cross(u).norm() <= 1e-7; }

// candidate pivots of a contact set for rotations about lines along u: the vertices of the hull of the
// points projected onto the plane normal to u (a pivot inside the hull would drive a contact into its
// neighbour)
std::vector<Eigen::Vector3d> pivots(const std::vector<CutContact>& contacts, const Eigen::Vector3d& u, double tol) {
  const Eigen::Vector3d e1 = u.unitOrthogonal(), e2 = u.cross(e1);
  std::vector<Eigen::Vector2d> q;
  for (const auto& c : contacts) q.push_back({c.p.dot(e1), c.p.dot(e2)});
  std::vector<Eigen::Vector3d> out;
  for (int i : hull2d(q, tol)) out.push_back(contacts[static_cast<std::size_t>(i)].p);
  return out;
}

class LinkageSearch {
 public:
  LinkageSearch(const ContactGraph& graph, std::vector<ToppleSet>& sets)
      : model_(graph.model),
        forces_(graph.forces),
        sets_(sets),
        first_(graph.first),
        neighbours_(graph.neighbours),
        extent_(std::max(1.0, movableBounds(graph.model).size().norm())),
        onAxis_(1e-9 * extent_),
        tol_(1e-7 * extent_) {}

  void run() {
    for (int T = 0; T < static_cast<int>(model_.bodies.size()); ++T) {
      if (!movable(T)) continue;
      const std::vector<int>& around = neighbours_[static_cast<std::size_t>(T)];
      for (std::size_t i1 = 0; i1 < around.size(); ++i1) {
        for (std::size_t i2 = i1 + 1; i2 < around.size(); ++i2) {
          const int r1 = around[i1], r2 = around[i2];
          // every body of a carried coupler that touches both rockers finds the same frame: try it once
          for (const std::vector<int>& coupler : {std::vector<int>{T}, component(T, r1, r2)}) {
            if (tried_.insert({r1, r2, coupler}).second) frame(r1, r2, coupler);
          }
        }
      }
    }
  }

 private:
  bool movable(int b) const { return !model_.bodies[static_cast<std::size_t>(b)].fixed; }

  // the movable bodies connected to T once r1 and r2 are taken away, sorted
  std::vector<int> component(int T, int r1, int r2) const {
    std::vector<int> out{T}, queue{T};
    while (!queue.empty()) {
      const int b = queue.back();
      queue.pop_back();
      for (int n : neighbours_[static_cast<std::size_t>(b)]) {
        if (n == r1 || n == r2 || std::find(out.begin(), out.end(), n) != out.end()) continue;
        out.push_back(n);
        queue.push_back(n);
      }
    }
    std::sort(out.begin(), out.end());
    return out;
  }

  // every four-bar of rockers r1, r2 and this coupler: each common direction of the rockers' hinges, each
  // choice of hinges and pivots along it, both senses
  void frame(int r1, int r2, const std::vector<int>& coupler) {
    auto inCoupler = [&](int b) { return std::binary_search(coupler.begin(), coupler.end(), b); };
    auto outside = [&](int b) { return b != r1 && b != r2 && !inCoupler(b); };
    const int R[2] = {r1, r2};
    std::vector<HingeAxis> hinges[2];
    std::vector<CutContact> patch[2];
    for (int j = 0; j < 2; ++j) {
      auto rocker = [&](int b) { return b == R[j]; };
      const std::vector<CutContact> stay = contactsBetween(model_, forces_, first_, rocker, outside);
      if (stay.empty()) return;  // a rocker on nothing that stays put cannot turn about a hinge
      for (const auto& a : candidateAxes(stay)) {
        if (!a.normal) hinges[j].push_back(a);
      }
      patch[j] = contactsBetween(model_, forces_, first_, inCoupler, rocker);
    }
    Mechanism m{R[0], R[1], coupler, {}};
    for (std::size_t f = 0; f < model_.interfaces.size(); ++f) {
      const ContactInterface& iface = model_.interfaces[f];
      if (outside(iface.a) && outside(iface.b)) continue;
      for (std::size_t k = 0; k < iface.points.size(); ++k) m.involved.push_back({f, k});
    }
    std::vector<Eigen::Vector3d> directions;
    for (const auto& a : hinges[0]) {
      const bool alsoR2 =
          std::any_of(hinges[1].begin(), hinges[1].end(), [&](const HingeAxis& b) { return parallel(b.u, a.u); });
      const bool seen =
          std::any_of(directions.begin(), directions.end(), [&](const Eigen::Vector3d& d) { return parallel(d, a.u); });
      if (alsoR2 && !seen) directions.push_back(a.u);
    }
    for (const Eigen::Vector3d& u : directions) {
      const std::vector<Eigen::Vector3d> c1s = pivots(patch[0], u, tol_), c2s = pivots(patch[1], u, tol_);
      for (const auto& a1 : hinges[0]) {
        if (!parallel(a1.u, u)) continue;
        for (const auto& a2 : hinges[1]) {
          if (!parallel(a2.u, u)) continue;
          for (const auto& c1 : c1s) {
            for (const auto& c2 : c2s) tryLinkage(m, u, a1.o, c1, a2.o, c2);
          }
        }
      }
    }
  }

  struct Mechanism {
    int r1, r2;
    std::vector<int> coupler;
    std::vector<std::pair<std::size_t, std::size_t>> involved;  ///< (interface, point) touching a moving body
  };

  // rocker 1 about the line (o1, u), the coupler pivoting on it at c1 and on rocker 2 at c2, rocker 2 about
  // (o2, u): keep each sense that no contact blocks
  void tryLinkage(const Mechanism& m, const Eigen::Vector3d& u, const Eigen::Vector3d& o1, const Eigen::Vector3d& c1,
                  const Eigen::Vector3d& o2, const Eigen::Vector3d& c2) {
    // ω1 (c1 − o1) + ω_c (c2 − c1) + ω2 (o2 − c2) = 0 in the plane normal to u (the velocities of c1 and c2
    // agree on both bodies): the rates are the null vector of that 2 × 3 system, the fastest at 1 rad/s
    const Eigen::Vector3d e1 = u.unitOrthogonal(), e2 = u.cross(e1);
    const Eigen::Vector3d arms[3] = {c1 - o1, c2 - c1, o2 - c2};
    Eigen::Vector3d row1, row2;
    for (int k = 0; k < 3; ++k) {
      row1[k] = arms[k].dot(e1);
      row2[k] = arms[k].dot(e2);
    }
    Eigen::Vector3d rates = row1.cross(row2);
    // rank < 2 (e.g. every point on one line): no single motion
    if (rates.norm() <= 1e-9 * std::max(row1.norm() * row2.norm(), 1e-300)) return;
    rates /= rates.cwiseAbs().maxCoeff();
    for (double sense : {1.0, -1.0}) {
      Twist rocker1{o1, Eigen::Vector3d::Zero(), sense * rates[0] * u};
      Twist coupler{c1, rocker1.at(c1), sense * rates[1] * u};
      Twist rocker2{o2, Eigen::Vector3d::Zero(), sense * rates[2] * u};
      auto twistOf = [&](int body) -> const Twist* {
        if (body == m.r1) return &rocker1;
        if (body == m.r2) return &rocker2;
        return std::binary_search(m.coupler.begin(), m.coupler.end(), body) ? &coupler : nullptr;
      };
      MotionPower power;
      bool blocked = false;
      for (const auto& [f, k] : m.involved) {
        const ContactInterface& iface = model_.interfaces[f];
        const PointContact& c = iface.points[k];
        const Twist* ta = twistOf(iface.a);
        const Twist* tb = twistOf(iface.b);
        const Eigen::Vector3d v =
            (tb ? tb->at(c.p_W) : Eigen::Vector3d::Zero()) - (ta ? ta->at(c.p_W) : Eigen::Vector3d::Zero());
        if (!addContactPower({c.p_W, c.n_W, forces_[first_[f] + k], c.mu}, v, onAxis_, power)) {
          blocked = true;
          break;
        }
      }
      if (blocked) continue;
      // a body at rest in the motion (a rocker at a zero rate, the coupler pivoting about a still rocker's
      // point of contact) is no part of it
      const auto moves = [&](const Twist& t) { return t.omega.norm() > 1e-12 || t.v.norm() > 1e-12; };
      std::vector<int> bodies;
      if (moves(coupler)) bodies = m.coupler;
      if (moves(rocker1)) bodies.push_back(m.r1);
      if (moves(rocker2)) bodies.push_back(m.r2);
      std::sort(bodies.begin(), bodies.end());
      for (int body : bodies) {
        sets_[static_cast<std::size_t>(body)].linkages.push_back(
            {bodies, *twistOf(body), std::max(0.0, power.resist), power.sliding, power.dragging});
      }
    }
  }

  const StaticsModel& model_;
  const std::vector<Eigen::Vector3d>& forces_;
  std::vector<ToppleSet>& sets_;
  const std::vector<std::size_t>& first_;
  const std::vector<std::vector<int>>& neighbours_;  ///< movable neighbours per body, sorted
  double extent_ = 1, onAxis_ = 1e-9, tol_ = 1e-7;
  std::set<std::tuple<int, int, std::vector<int>>> tried_;  ///< (rocker 1, rocker 2, coupler) frames searched
};

}  // namespace

void prepareLinkages(const ContactGraph& graph, std::vector<ToppleSet>& sets) { LinkageSearch(graph, sets).run(); }

}  // namespace poise::detail
