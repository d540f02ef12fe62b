#include "poise/sim/agreement.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "poise/base/random.h"
#include "poise/geometry/convex_hull.h"
#include "poise/placement/settle.h"

namespace poise::sim {
namespace {

struct Drop {
  bool found = false;
  Pose X_WO;
  ValidityReport report;
};

// drops the object from above the scene at (x, y) with orientation q; kept when it lands penetration-free
// and in contact
Drop drop(const PlacementEvaluator& ev, double x, double y, const Eigen::Quaterniond& q, double top, double fall,
          const ValidityOptions& vo) {
  Pose X;
  X.position = {x, y, top};
  X.orientation = q;
  SettleOptions so;
  so.maxShift = fall;
  const SettleResult s = settleAlongGravity(ev, X, so);
  Drop d;
  if (!s.settled) return d;
  d.X_WO = s.X_WO;
  d.report = ev.evaluate(s.X_WO, vo);
  d.found = d.report.penetrationFree && d.report.inContact;
  return d;
}

// signed distance of `q` inside the convex hull of `points` (2-D; negative outside, -inf with no points)
double insideHull(std::vector<Eigen::Vector2d> points, const Eigen::Vector2d& q) {
  if (points.empty()) return -std::numeric_limits<double>::infinity();
  return insideConvexPolygon(convexHull2d(std::move(points), 1e-15), q);
}

double supportMargin(const PlacementEvaluator& ev, const Pose& X_WO) {
  const StaticsModel model = ev.placedModel(X_WO);
  const int object = static_cast<int>(model.bodies.size()) - 1;
  const Eigen::Vector3d up = -model.settings.gravity.normalized();
  // a horizontal frame (u, v) of the plane normal to up
  const Eigen::Vector3d u = up.unitOrthogonal(), v = up.cross(u);
  std::vector<Eigen::Vector2d> points;
  for (const auto& f : model.interfaces) {
    if (f.a != object && f.b != object) continue;
    for (const auto& c : f.points) {
      const Eigen::Vector3d intoObject = f.b == object ? c.n_W : Eigen::Vector3d(-c.n_W);
      if (intoObject.dot(up) > 1e-6) points.emplace_back(c.p_W.dot(u), c.p_W.dot(v));
    }
  }
  const Eigen::Vector3d& com = model.bodies[static_cast<std::size_t>(object)].com_W;
  return insideHull(points, {com.dot(u), com.dot(v)});
}

}  // namespace

std::size_t AgreementReport::agreeing() const {
  std::size_t n = 0;
  for (const auto& c : cases) n += c.agree ? 1 : 0;
  return n;
}

AgreementReport compareWithSimulator(const std::vector<SceneSpec>& scenes, const BodySpec& object,
                                     const std::string& objectBaseDirectory, const AgreementOptions& o,
                                     Progress& progress) {
  AgreementReport out;
  if (scenes.empty() || o.placements == 0) return out;
  SimulationOptions sim = o.simulation;
  sim.stopWhenMoved = true;
  sim.frameInterval = 0;
  ValidityOptions vo;
  vo.pyramid = o.pyramid;
  vo.computeRobustness = false;
  Rng root(o.seed);
  for (std::size_t s = 0; s < scenes.size(); ++s) {
    const std::size_t quota = o.placements / scenes.size() + (s < o.placements % scenes.size() ? 1 : 0);
    const PlacementEvaluator ev(scenes[s], object, objectBaseDirectory);
    Rng rng = root.derive(s);
    Aabb all;
    std::vector<Aabb> movable;
    for (const auto& g : ev.sceneGeometry()) {
      const Aabb box = worldBoundingBox(g);
      all.extend(box);
      if (!g.fixed) movable.push_back(box);
    }
    if (movable.empty()) continue;
    const Aabb objectBox = boundingBox(ev.objectGeometry().hull_B);
    const double radius = 0.5 * objectBox.size().norm();
    const double top = all.max.z() + 2 * radius;
    const double fall = top - all.min.z() + 2 * radius;
    std::size_t found = 0;
    for (std::size_t attempt = 0; found < quota && attempt < 100 * quota; ++attempt) {
      if (progress.cancelled()) throw Cancelled();
      ++out.drops;
      const Aabb& target = movable[rng.below(movable.size())];
      const double x = rng.uniform(target.min.x() - 0.5 * radius, target.max.x() + 0.5 * radius);
      const double y = rng.uniform(target.min.y() - 0.5 * radius, target.max.y() + 0.5 * radius);
      Eigen::Quaterniond q(Eigen::AngleAxisd(rng.uniform(-M_PI, M_PI), Eigen::Vector3d::UnitZ()));
      const double kind = rng.uniform();
      const double axisAngle = rng.uniform(-M_PI, M_PI);
      const double tilt = rng.uniform();
      const Eigen::Vector3d axis(std::cos(axisAngle), std::sin(axisAngle), 0);
      if (kind < o.steepTiltProbability) {
        q = Eigen::AngleAxisd(tilt * 45 * M_PI / 180, axis) * q;
      } else if (kind < o.steepTiltProbability + o.tiltProbability) {
        q = Eigen::AngleAxisd(tilt * 8 * M_PI / 180, axis) * q;
      }
      const Drop d = drop(ev, x, y, q, top, fall, vo);
      if (!d.found) continue;
      ++found;
      AgreementCase c;
      c.scene = s;
      c.X_WO = d.X_WO;
      c.statics = d.report.stable;
      c.staticsUnstableBody = d.report.unstableBody;
      c.supportBodies = d.report.supportBodies;
      c.supportMargin = supportMargin(ev, d.X_WO);
      c.simulation = simulate(withPlacedObject(scenes[s], object, objectBaseDirectory, d.X_WO), sim);
      const SimulationVerdict v = c.simulation.verdict;
      c.agree = (c.statics && v == SimulationVerdict::Settled) || (!c.statics && v == SimulationVerdict::Moved);
      if (!c.agree) {
        for (double shift : {0.01, 0.02, 0.05}) {
          for (int k = 0; k < 8 && c.flipDistance < 0; ++k) {
            const double a = k * M_PI / 4;
            const Drop f = drop(ev, d.X_WO.position.x() + shift * std::cos(a),
                                d.X_WO.position.y() + shift * std::sin(a), d.X_WO.orientation, top, fall, vo);
            if (f.found && f.report.stable != c.statics) c.flipDistance = shift;
          }
          if (c.flipDistance >= 0) break;
        }
      }
      out.cases.push_back(std::move(c));
      progress.report(static_cast<double>(out.cases.size()) / static_cast<double>(o.placements), "simulating");
    }
  }
  return out;
}

}  // namespace poise::sim
