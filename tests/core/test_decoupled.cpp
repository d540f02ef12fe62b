// Engine 2 (docs/statics.md) (the decoupled method of Nadeau & Kelly): its building blocks against brute force
// and hand-built cases, hand-solvable cases, and a cross-check against the LP engine.
#include <QtTest>
#include <algorithm>
#include <cmath>
#include <limits>

#include "poise/base/random.h"
#include "poise/cloud/point_cloud.h"
#include "poise/scene/scene_io.h"
#include "poise/scene/variation.h"
#include "poise/statics/robustness.h"
#include "poise/statics/robustness_decoupled.h"
#include "poise/statics/stability.h"
#include "poise/statics/statics_model.h"
#include "statics/decoupled/building_blocks.h"  // internal: test-only include path core/src
#include "statics_fixtures.h"
#include "test_support.h"

using namespace poise;
using poise::test::sourcePath;
using namespace poise::test;

namespace {

DecoupledExplanation explain(const SceneSpec& scene, const std::string& body, const Eigen::Vector3d& p,
                             const Eigen::Vector3d& e) {
  const StaticsModel model = compile(scene);
  DecoupledEngine engine(model);
  const DecoupledExplanation r = engine.explain({model.findBody(body), p, e});
  if (r.result.sceneUnstable) throw std::runtime_error("scene unstable");
  return r;
}

double decoupled(const SceneSpec& scene, const std::string& body, const Eigen::Vector3d& p, const Eigen::Vector3d& e) {
  return explain(scene, body, p, e).result.value;
}

double lp(const SceneSpec& scene, const std::string& body, const Eigen::Vector3d& p, const Eigen::Vector3d& e,
          bool circumscribed = false) {
  const StaticsModel model = compile(scene);
  FrictionPyramid pyramid;
  pyramid.circumscribed = circumscribed;
  return makeLimitAnalysisEngine(model, pyramid)->evaluate({model.findBody(body), p, e}).value;
}

bool within(double value, double expected, double relative) {
  return std::abs(value - expected) <= relative * std::abs(expected);
}

QByteArray describe(double got, double expected) {
  return QString("got %1, expected %2").arg(got, 0, 'g', 10).arg(expected, 0, 'g', 10).toUtf8();
}

bool insideCone(const Eigen::Vector3d& f, const Eigen::Vector3d& n, double mu) {
  const double fn = f.dot(n);
  return fn >= 0 && (f - fn * n).norm() <= mu * fn;
}

// a shipped scene's model and one push per seeded surface point of its movable bodies, as `push` says
struct SceneQueries {
  StaticsModel model;
  std::vector<RobustnessQuery> queries;
};
SceneQueries sceneQueries(const char* file, std::size_t points, std::uint64_t seed, const PushField& push = {}) {
  const SceneSpec scene = loadShipped(file);
  CloudOptions co;
  co.points = points;
  co.seed = seed;
  const PointCloud cloud = sampleSurfaceCloud(makeSceneGeometry(scene), co);
  return {compile(scene), fieldQueries(cloud.bodyIds, cloud.points, cloud.normals, push)};
}

Eigen::Vector3d randomUnit(Rng& rng) {
  for (;;) {
    const Eigen::Vector3d v(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    if (v.norm() > 0.1 && v.norm() <= 1) return v.normalized();
  }
}

// min cut by enumerating every source side that holds the source and not the sink
double bruteForceMinCut(const FlowNetwork& net, int s, int t) {
  double best = kInf;
  const int free = net.nodes;
  for (unsigned mask = 0; mask < (1u << free); ++mask) {
    if (!(mask & (1u << s)) || (mask & (1u << t))) continue;
    double cut = 0;
    for (const auto& a : net.arcs) {
      if ((mask & (1u << a.from)) && !(mask & (1u << a.to))) cut += a.capacity;
    }
    best = std::min(best, cut);
  }
  return best;
}

}  // namespace

class TestDecoupled : public QObject {
  Q_OBJECT
 private Q_SLOTS:
  void slipCapacityClosedFormMatchesRayMarching() {
    // 2,000 seeded random contacts: the closed form against marching f + s d in small steps on the exact
    // cone, then bisecting the exit
    Rng rng(41);
    int finite = 0;
    for (int trial = 0; trial < 2000; ++trial) {
      const Eigen::Vector3d n = randomUnit(rng);
      const double mu = rng.uniform(0.1, 1.5);
      Eigen::Vector3d t = randomUnit(rng);
      t = (t - t.dot(n) * n).normalized();
      const double fn = rng.uniform(0.0, 10.0);
      const Eigen::Vector3d f = fn * n + rng.uniform(0.0, 1.0) * mu * fn * t;
      const Eigen::Vector3d d = rng.uniform(0.2, 3.0) * randomUnit(rng);
      const double closed = slipCapacity(f, d, n, mu);
      // the points of the ray inside the cone form an interval [0, s*]: bracket s* by doubling, march
      // through the bracket in 1,000 steps, bisect the last one
      double reach = 1e-3 * (1 + f.norm()) / d.norm();
      while (reach < 1e12 && insideCone(f + reach * d, n, mu)) reach *= 2;
      if (reach >= 1e12) {
        QVERIFY2(std::isinf(closed),
                 qPrintable(QString("trial %1: marching found no exit, closed form %2").arg(trial).arg(closed)));
        continue;
      }
      const double step = reach / 1000;
      double s = 0;
      while (insideCone(f + (s + step) * d, n, mu)) s += step;
      double lo = s, hi = s + step;
      for (int k = 0; k < 60; ++k) (insideCone(f + 0.5 * (lo + hi) * d, n, mu) ? lo : hi) = 0.5 * (lo + hi);
      ++finite;
      QVERIFY2(std::abs(closed - lo) <= 1e-7 * (1 + lo),
               qPrintable(QString("trial %1: closed %2, marched %3").arg(trial).arg(closed).arg(lo)));
    }
    QVERIFY2(finite > 1000, qPrintable(QString::number(finite)));
    // special cases by hand: pushing into the cone, pulling straight out, sliding a loaded and an idle contact
    const Eigen::Vector3d z = Eigen::Vector3d::UnitZ(), x = Eigen::Vector3d::UnitX();
    QCOMPARE(slipCapacity({0, 0, 2}, z, z, 0.5), kInf);
    QCOMPARE(slipCapacity({0, 0, 2}, z + 0.5 * x, z, 0.5), kInf);  // on the cone's surface
    QVERIFY(std::abs(slipCapacity({0.4, 0, 2}, -z, z, 0.5) - (2 - 0.4 / 0.5)) < 1e-12);
    QVERIFY(std::abs(slipCapacity({0, 0, 2}, x, z, 0.5) - 1.0) < 1e-12);
    QCOMPARE(slipCapacity({0, 0, 0}, x, z, 0.5), 0.0);
    // on the boundary: moving inwards it crosses the cone and leaves on the other side
    QVERIFY(std::abs(slipCapacity({1, 0, 2}, -x, z, 0.5) - 2.0) < 1e-12);
    QCOMPARE(slipCapacity({1, 0, 2}, x, z, 0.5), 0.0);
  }

  void maxFlowMinCutOnHandBuiltGraphs() {
    // the textbook network (Cormen et al., fig. 26.1): max flow 23, min cut {s, v1, v2, v4}
    FlowNetwork net;
    net.nodes = 6;  // s = 0, v1..v4 = 1..4, t = 5
    net.arcs = {{0, 1, 16}, {0, 2, 13}, {2, 1, 4}, {1, 3, 12}, {3, 2, 9}, {2, 4, 14}, {4, 3, 7}, {3, 5, 20}, {4, 5, 4}};
    MinCut cut = maxFlowMinCut(net, 0, 5);
    QVERIFY2(std::abs(cut.flow - 23) < 1e-12, qPrintable(QString::number(cut.flow)));
    QCOMPARE(cut.sourceSide, std::vector<bool>({true, true, true, false, true, false}));
    std::vector<int> arcs = cut.cutArcs;
    std::sort(arcs.begin(), arcs.end());
    QCOMPARE(arcs, std::vector<int>({3, 6, 8}));  // v1→v3 12, v4→v3 7, v4→t 4
    // infinite arcs stay exact: s→a is never cut, the flow is the sum of the finite arcs into t
    net = {};
    net.nodes = 3;
    net.arcs = {{0, 1, kInf}, {1, 2, 3}, {0, 2, 2}};
    cut = maxFlowMinCut(net, 0, 2);
    QCOMPARE(cut.flow, 5.0);
    QCOMPARE(int(cut.cutArcs.size()), 2);
    QCOMPARE(cut.sourceSide, std::vector<bool>({true, true, false}));
    // a path of infinite arcs: +inf, no cut
    net.arcs.push_back({1, 2, kInf});
    cut = maxFlowMinCut(net, 0, 2);
    QCOMPARE(cut.flow, kInf);
    QVERIFY(cut.cutArcs.empty());
    // no path at all: 0, the source alone on its side
    net = {};
    net.nodes = 3;
    net.arcs = {{1, 0, 5}, {2, 1, 5}};
    cut = maxFlowMinCut(net, 0, 2);
    QCOMPARE(cut.flow, 0.0);
    QCOMPARE(cut.sourceSide, std::vector<bool>({true, false, false}));
    // 300 seeded random graphs of 6 nodes: the flow equals the brute-force min cut, and the reported cut
    // arcs add up to it
    Rng rng(7);
    for (int trial = 0; trial < 300; ++trial) {
      FlowNetwork r;
      r.nodes = 6;
      for (int a = 0; a < 6; ++a) {
        for (int b = 0; b < 6; ++b) {
          if (a != b && rng.uniform() < 0.45)
            r.arcs.push_back({a, b, rng.uniform() < 0.1 ? kInf : std::floor(rng.uniform(0, 10))});
        }
      }
      const MinCut c = maxFlowMinCut(r, 0, 5);
      const double expected = bruteForceMinCut(r, 0, 5);
      QVERIFY2(c.flow == expected || std::abs(c.flow - expected) < 1e-9,
               qPrintable(QString("trial %1: %2 vs %3").arg(trial).arg(c.flow).arg(expected)));
      if (std::isfinite(c.flow)) {
        double sum = 0;
        for (int a : c.cutArcs) sum += r.arcs[static_cast<std::size_t>(a)].capacity;
        QVERIFY2(std::abs(sum - c.flow) < 1e-9,
                 qPrintable(QString("trial %1: cut arcs %2, flow %3").arg(trial).arg(sum).arg(c.flow)));
      }
    }
  }

  void formClosure() {
    // a unit cube with its 8 corners on each of its 6 faces, normals pointing in: form-closed
    std::vector<Eigen::Vector3d> points, normals;
    for (int axis = 0; axis < 3; ++axis) {
      for (double side : {-0.5, 0.5}) {
        for (double u : {-0.5, 0.5}) {
          for (double v : {-0.5, 0.5}) {
            Eigen::Vector3d p;
            p[axis] = side;
            p[(axis + 1) % 3] = u;
            p[(axis + 2) % 3] = v;
            points.push_back(p);
            Eigen::Vector3d n = Eigen::Vector3d::Zero();
            n[axis] = -side / 0.5;
            normals.push_back(n);
          }
        }
      }
    }
    QVERIFY(isFormClosed(points, normals));
    // without its lid it can be lifted out; on the floor alone it can slide and lift
    std::vector<Eigen::Vector3d> p5(points.begin(), points.end() - 4), n5(normals.begin(), normals.end() - 4);
    QVERIFY(!isFormClosed(p5, n5));
    std::vector<Eigen::Vector3d> floorP(points.begin() + 8, points.begin() + 12),
        floorN(normals.begin() + 8, normals.begin() + 12);
    QVERIFY(!isFormClosed(floorP, floorN));
    // a box clamped between two walls only (x faces): it can still move along y and z
    std::vector<Eigen::Vector3d> pw(points.begin(), points.begin() + 8), nw(normals.begin(), normals.begin() + 8);
    QVERIFY(!isFormClosed(pw, nw));
  }

  void minimumNormForcesByHand() {
    // a box on the ground: each footprint corner carries m g / 4 straight up, no friction
    SceneSpec s = groundScene();
    s.bodies.push_back(box("box", {1, 2, 1}, {0.3, 0, 0.5}, 2));
    const MinimumNormForces f = minimumNormForces(compile(s));
    QVERIFY(f.feasible);
    QVERIFY(f.maxResidual < 1e-9);
    for (const auto& force : f.forces)
      QVERIFY2((force - Eigen::Vector3d(0, 0, 2 * g / 4)).norm() < 1e-9, qPrintable(QString::number(force.z())));
    // Table: by symmetry each leg corner on the ground carries (1 + 0.5) g / 4, each slab corner g / 8
    const StaticsModel table = compile(loadShipped("scenes/table.json"));
    const MinimumNormForces t = minimumNormForces(table);
    QVERIFY(t.feasible);
    std::size_t k = 0;
    for (const auto& iface : table.interfaces) {
      const bool ground = table.bodies[iface.a].fixed || table.bodies[iface.b].fixed;
      for (std::size_t j = 0; j < iface.points.size(); ++j, ++k) {
        const Eigen::Vector3d expected(0, 0, ground ? 1.5 * g / 4 : g / 8);
        QVERIFY2((t.forces[k] - expected).norm() < 1e-8,
                 qPrintable(QString("%1 vs %2").arg(t.forces[k].z()).arg(expected.z())));
      }
    }
    // 100 seeded random stacks: balanced, inside the pyramids, and never of larger norm than the
    // stability LP's (feasible) forces
    Rng rng(2025);
    int stable = 0;
    for (int trial = 0; trial < 100; ++trial) {
      SceneSpec r = groundScene(rng.uniform(0.2, 1.0));
      double z = 0;
      Eigen::Vector2d c(0, 0);
      const int n = 2 + static_cast<int>(rng.below(3));
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d size(rng.uniform(0.5, 2.0), rng.uniform(0.5, 2.0), rng.uniform(0.2, 1.0));
        if (i > 0) c += Eigen::Vector2d(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5));
        r.bodies.push_back(box("b" + std::to_string(i), size, {c.x(), c.y(), z + size.z() / 2}, rng.uniform(0.5, 5.0)));
        z += size.z();
      }
      const StaticsModel m = compile(r);
      const StabilityReport lpForces = checkStability(m);
      const MinimumNormForces qp = minimumNormForces(m);
      QCOMPARE(qp.feasible, lpForces.stable);
      if (!qp.feasible) continue;
      ++stable;
      QVERIFY2(qp.maxResidual < 1e-8, qPrintable(QString("trial %1: residual %2").arg(trial).arg(qp.maxResidual)));
      double qpNorm = 0, lpNorm = 0;
      std::size_t j = 0;
      for (const auto& iface : m.interfaces) {
        for (const auto& pc : iface.points) {
          const Eigen::Vector3d f = qp.forces[j];
          const double fn = f.dot(pc.n_W);
          QVERIFY2(fn >= -1e-8 && (f - fn * pc.n_W).norm() <= pc.mu * fn + 1e-8,
                   qPrintable(QString("trial %1").arg(trial)));
          qpNorm += f.squaredNorm();
          lpNorm += lpForces.forces[j].squaredNorm();
          ++j;
        }
      }
      QVERIFY2(qpNorm <= lpNorm * (1 + 1e-9) + 1e-12,
               qPrintable(QString("trial %1: %2 > %3").arg(trial).arg(qpNorm).arg(lpNorm)));
    }
    QVERIFY2(stable > 10, qPrintable(QString::number(stable)));
  }

  void boxOnGroundHandCases() {
    // box 1 x 1 x 1 (w = 0.5), m = 2 kg, μ = 0.5: the same cases as the LP engine
    const double m = 2, w = 0.5, mu = 0.5;
    SceneSpec s = groundScene(mu);
    s.bodies.push_back(box("box", {1, 1, 1}, {0, 0, 0.5}, m));
    const Eigen::Vector3d e = Eigen::Vector3d::UnitX();
    // sliding on the exact cone: μ m g, inside the bracket of the two pyramids of the LP
    DecoupledExplanation r = explain(s, "box", {-0.5, 0, 0.5}, e);
    QVERIFY2(within(r.result.value, mu * m * g, 1e-9), describe(r.result.value, mu * m * g));
    QCOMPARE(r.result.mode, std::string("slip"));
    QCOMPARE(r.slidingInterfaces, std::vector<int>({0}));
    QCOMPARE(r.slipBodies, std::vector<int>({1}));
    const Eigen::Vector3d e2(std::cos(M_PI / 8), std::sin(M_PI / 8), 0);
    const Eigen::Vector3d p2 = Eigen::Vector3d(0, 0, 0.5) - 0.5 * e2 / std::cos(M_PI / 8);
    const double between = decoupled(s, "box", p2, e2);
    QVERIFY2(within(between, mu * m * g, 1e-9), describe(between, mu * m * g));
    QVERIFY(lp(s, "box", p2, e2, false) <= between * (1 + 1e-9) && between <= lp(s, "box", p2, e2, true) * (1 + 1e-9));
    // higher up with more friction: tipping about the far bottom edge, m g w / z, exactly
    SceneSpec high = groundScene(0.9);
    high.bodies.push_back(box("box", {1, 1, 1}, {0, 0, 0.5}, m));
    r = explain(high, "box", {-0.5, 0, 0.9}, e);
    QVERIFY2(within(r.result.value, m * g * w / 0.9, 1e-9), describe(r.result.value, m * g * w / 0.9));
    QCOMPARE(r.result.mode, std::string("topple"));
    QCOMPARE(r.toppleBodies, std::vector<int>({1}));
    QVERIFY(std::abs(r.axisPoint.x() - 0.5) < 1e-12 && std::abs(r.axisPoint.z()) < 1e-12);
    QVERIFY((r.axisDirection.cwiseAbs() - Eigen::Vector3d::UnitY()).norm() < 1e-12);
    QVERIFY2(within(r.slip, 0.9 * m * g, 1e-9), describe(r.slip, 0.9 * m * g));
    // straight down anywhere on the top: +inf, neither mode; straight up: lift-off at m g
    r = explain(s, "box", {0.3, -0.2, 1}, -Eigen::Vector3d::UnitZ());
    QCOMPARE(r.result.value, kInf);
    QCOMPARE(r.result.mode, std::string());
    const double lift = decoupled(s, "box", {0, 0, 1}, Eigen::Vector3d::UnitZ());
    QVERIFY2(within(lift, m * g, 1e-9), describe(lift, m * g));
  }

  void stackHandCases() {
    SceneSpec s = groundScene(0.5);
    s.bodies.push_back(box("bottom", {2, 2, 1}, {0, 0, 0.5}, 3));
    s.bodies.push_back(box("top", {1, 1, 1}, {0, 0, 1.5}, 1));
    QCOMPARE(decoupled(s, "top", {0.1, 0.1, 2}, -Eigen::Vector3d::UnitZ()), kInf);
    // sideways on the top box at mid-height: it slides on the bottom box at μ m_top g (the min cut is the
    // top interface, not the ground, which would need μ (m_top + m_bottom) g)
    const DecoupledExplanation r = explain(s, "top", {-0.5, 0, 1.5}, Eigen::Vector3d::UnitX());
    QVERIFY2(within(r.result.value, 0.5 * g, 1e-9), describe(r.result.value, 0.5 * g));
    QCOMPARE(r.result.mode, std::string("slip"));
    const StaticsModel model = compile(s);
    QCOMPARE(int(r.slidingInterfaces.size()), 1);
    const ContactInterface& sliding = model.interfaces[static_cast<std::size_t>(r.slidingInterfaces[0])];
    QCOMPARE(std::min(sliding.a, sliding.b), model.findBody("bottom"));
    QCOMPARE(std::max(sliding.a, sliding.b), model.findBody("top"));
    // with μ = 0.9 and pushed higher (z = 1.9), the top box tips first: m_top g 0.5 / 0.9 < μ m_top g
    s.settings.defaultFriction = 0.9;
    const double tip = decoupled(s, "top", {-0.5, 0, 1.9}, Eigen::Vector3d::UnitX());
    QVERIFY2(within(tip, g * 0.5 / 0.9, 1e-9), describe(tip, g * 0.5 / 0.9));
  }

  void tableSlabHandCases() {
    const SceneSpec table = loadShipped("scenes/table.json");
    for (double x : {0.0, 0.5, -0.85, 0.9})
      QCOMPARE(decoupled(table, "top", {x, 0, 2.3}, -Eigen::Vector3d::UnitZ()), kInf);
    for (double x : {1.2, 2.0, -2.5, 3.0}) {
      const double expected = 1 * g * 0.9 / (std::abs(x) - 0.9);
      const DecoupledExplanation r = explain(table, "top", {x, 0, 2.3}, -Eigen::Vector3d::UnitZ());
      QVERIFY2(within(r.result.value, expected, 1e-9), describe(r.result.value, expected));
      // tipping about the outer edge of the nearer leg: the slab alone turns about x = ±0.9, z = 2
      QCOMPARE(r.result.mode, std::string("topple"));
      const StaticsModel model = compile(table);
      QCOMPARE(r.toppleBodies, std::vector<int>({model.findBody("top")}));
      QVERIFY(std::abs(std::abs(r.axisPoint.x()) - 0.9) < 1e-12 && std::abs(r.axisPoint.z() - 2) < 1e-12);
      QCOMPARE(r.axisKind, std::string("hull edge"));
    }
  }

  // a slab on two thin posts pushed sideways at a corner pivots on the far post and drags over the near
  // one: with point supports of W/2 at x = ±0.9 the rotation about the far post costs
  // F = μ (W/2) · 1.8 / (0.99 + 0.9), well below the translation slip μ W; the posts' 1 cm patches move it
  // by far less than 1 %
  void rotationalSlipOfASlabOnTwoPosts() {
    SceneSpec s = groundScene(0.5);
    s.bodies.push_back(box("post_left", {0.01, 0.01, 0.5}, {-0.9, 0, 0.25}, 0, true));
    s.bodies.push_back(box("post_right", {0.01, 0.01, 0.5}, {0.9, 0, 0.25}, 0, true));
    s.bodies.push_back(box("slab", {2, 1, 0.1}, {0, 0, 0.55}, 1));
    const Eigen::Vector3d p(0.99, 0.5, 0.501), e(0, -1, 0);
    const DecoupledExplanation r = explain(s, "slab", p, e);
    const double expected = 0.5 * (g / 2) * 1.8 / (0.99 + 0.9);
    QVERIFY2(within(r.result.value, expected, 0.01), describe(r.result.value, expected));
    QCOMPARE(r.result.mode, std::string("rotational slip"));
    QVERIFY2(within(r.slip, 0.5 * g, 1e-9), describe(r.slip, 0.5 * g));
    QVERIFY((r.rotationCentre.head<2>() - Eigen::Vector2d(-0.9, 0)).norm() < 0.01);
    QVERIFY(std::abs(r.rotationCentre.z() - 0.5) < 1e-12);
    QCOMPARE(std::abs(r.rotationAxis.z()), 1.0);
    // the LP (64-sided pyramid) resists about as much: a few per cent more, as it may shift the posts' loads
    FrictionPyramid fine;
    fine.sides = 64;
    const StaticsModel model = compile(s);
    const double exact = makeLimitAnalysisEngine(model, fine)->evaluate({model.findBody("slab"), p, e}).value;
    QVERIFY2(within(r.result.value, exact, 0.05), describe(r.result.value, exact));
    // the paper's candidates turn the slab about its centre of friction only (between the posts):
    // μ (W/2) · 1.8 / 0.99
    DecoupledOptions paper;
    paper.linkages = false;
    paper.rotationalSlip = false;
    paper.pressedTwist = false;
    const double centred = DecoupledEngine(model, paper).evaluate({model.findBody("slab"), p, e}).value;
    QVERIFY2(within(centred, 0.5 * (g / 2) * 1.8 / 0.99, 0.01), describe(centred, 0.5 * (g / 2) * 1.8 / 0.99));
  }

  // the same slab pushed at its bottom face right over the right post, 30° below the horizontal: the push's
  // normal part all lands on that post (the minimum-norm increments balance its force and moments), so the
  // turn about the far post costs F cos θ · 1.8 = μ (W/2 + F sin θ) · 1.8, F = μ (W/2) / (cos θ − μ sin θ);
  // spread over both posts in proportion to their loads it would be μ (W/2) / (cos θ − μ sin θ / 2), 17 % less
  void rotationalSlipPressedOntoOnePost() {
    SceneSpec s = groundScene(0.5);
    s.bodies.push_back(box("post_left", {0.01, 0.01, 0.5}, {-0.9, 0, 0.25}, 0, true));
    s.bodies.push_back(box("post_right", {0.01, 0.01, 0.5}, {0.9, 0, 0.25}, 0, true));
    s.bodies.push_back(box("slab", {2, 1, 0.1}, {0, 0, 0.55}, 1));
    const double theta = M_PI / 6;
    const Eigen::Vector3d p(0.9, 0, 0.5), e(0, -std::cos(theta), -std::sin(theta));
    const DecoupledExplanation r = explain(s, "slab", p, e);
    const double expected = 0.5 * (g / 2) / (std::cos(theta) - 0.5 * std::sin(theta));
    QCOMPARE(r.result.mode, std::string("rotational slip"));
    QVERIFY2(within(r.result.value, expected, 0.01), describe(r.result.value, expected));
    QVERIFY((r.rotationCentre.head<2>() - Eigen::Vector2d(-0.9, 0)).norm() < 0.01);
    FrictionPyramid fine;
    fine.sides = 64;
    const StaticsModel model = compile(s);
    const double exact = makeLimitAnalysisEngine(model, fine)->evaluate({model.findBody("slab"), p, e}).value;
    QVERIFY2(within(r.result.value, exact, 0.05), describe(r.result.value, exact));
  }

  // twists whose friction grows with the push. Balance's lower slab pushed down onto its top, 17° off the vertical: its
  // twist about the normal of its supports is driven by the push's sideways part, but the push's downward part raises
  // the supports' normal forces — and the friction — faster than it drives the twist, so the slab never turns (the LP:
  // +∞). With the frozen forces of gravity alone (the paper's candidates) the twist starts at ~3.5 kN
  void pressedTwistNeverStarts() {
    const StaticsModel m = compile(loadShipped("scenes/balance.json"));
    const RobustnessQuery q{
        m.findBody("lower_slab"), {-0.903, 0.059, 1.8}, Eigen::Vector3d(-0.299, 0.008, -0.954).normalized()};
    QCOMPARE(makeLimitAnalysisEngine(m)->evaluate(q).value, kInf);
    QCOMPARE(DecoupledEngine(m).evaluate(q).value, kInf);
    DecoupledOptions paper;
    paper.linkages = false;
    paper.rotationalSlip = false;
    paper.pressedTwist = false;
    const DecoupledExplanation frozen = DecoupledEngine(m, paper).explain(q);
    QVERIFY2(frozen.result.value > 3000 && frozen.result.value < 4000, describe(frozen.result.value, 3540));
    QCOMPARE(frozen.axisKind, std::string("normal"));
    // the Cantilever's pier pressed down on its top, under the beam it carries, 17° off the vertical: its twist
    // about a vertical corner edge slides its foot on the ground and its top under the beam; pressed onto the
    // ground, the foot's friction grows faster than the twist is driven (the LP: +∞; frozen forces: 96 N)
    const StaticsModel c = compile(loadShipped("scenes/cantilever.json"));
    const RobustnessQuery pier{
        c.findBody("pier"), {-0.496, -1.36, 2.0}, Eigen::Vector3d(0.269, 0.132, -0.954).normalized()};
    QCOMPARE(makeLimitAnalysisEngine(c)->evaluate(pier).value, kInf);
    QCOMPARE(DecoupledEngine(c).evaluate(pier).value, kInf);
    DecoupledOptions unpressed;
    unpressed.pressedTwist = false;
    const DecoupledExplanation twisted = DecoupledEngine(c, unpressed).explain(pier);
    QVERIFY2(std::abs(twisted.result.value - 96.01) < 0.01, describe(twisted.result.value, 96.01));
    QCOMPARE(twisted.axisKind, std::string("hull edge"));
    QCOMPARE(std::abs(twisted.axisDirection.z()), 1.0);
  }

  // the side and oblique pushes that the engine overestimated by up to 60 % before rotational slip
  // (64-sided pyramids; LP values of the limit-analysis engine). The Cantilever pier's push lifts a little
  // and tips the pier: the normal forces it takes off the contacts on one side (the minimum-norm increments)
  // leave less friction than the LP finds, 8.4 % below it; before the increments it was 3.1 % below, but
  // the pushes that lift a body were overestimated instead (the check brings all four within 2 %)
  void sidePushesNearTheLp_data() {
    QTest::addColumn<QString>("file");
    QTest::addColumn<QString>("body");
    QTest::addColumn<QList<double>>("pe");
    QTest::addColumn<double>("below");
    QTest::addColumn<double>("above");
    QTest::newRow("table") << "scenes/table.json"
                           << "top" << QList<double>{3.0, 1.418, 2.104, -1, 0, 0} << 0.10 << 0.0;
    QTest::newRow("shelf") << "scenes/shelf.json"
                           << "top" << QList<double>{2.754, 1.5, 3.177, 0, -1, 0} << 0.02 << 0.0;
    QTest::newRow("balance") << "scenes/balance.json"
                             << "upper_slab" << QList<double>{1.465, 1.5, 2.87, 0, -1, 0} << 0.0 << 0.01;
    QTest::newRow("cantilever") << "scenes/cantilever.json"
                                << "pier" << QList<double>{-1.0, -1.351, 0.596, 0.881, -0.45, 0.149} << 0.09 << 0.0;
  }
  void sidePushesNearTheLp() {
    QFETCH(QString, file);
    QFETCH(QString, body);
    QFETCH(QList<double>, pe);
    const Eigen::Vector3d p(pe[0], pe[1], pe[2]), e(pe[3], pe[4], pe[5]);
    QFETCH(double, below);
    QFETCH(double, above);
    const SceneSpec s = loadShipped(file.toStdString().c_str());
    const StaticsModel model = compile(s);
    FrictionPyramid fine;
    fine.sides = 64;
    const RobustnessQuery q{model.findBody(body.toStdString()), p, e.normalized()};
    const double exact = makeLimitAnalysisEngine(model, fine)->evaluate(q).value;
    DecoupledOptions o;
    o.pyramid = fine;
    const DecoupledExplanation r = DecoupledEngine(model, o).explain(q);
    QCOMPARE(r.result.mode, std::string("rotational slip"));
    // on the safe side of the LP or within 1 % above it, no longer far above
    QVERIFY2(r.result.value >= (1 - below) * exact && r.result.value <= (1 + above) * exact,
             describe(r.result.value, exact));
  }

  void cantileverTipPush() {
    const SceneSpec c = loadShipped("scenes/cantilever.json");
    const DecoupledExplanation r = explain(c, "beam", {6.5, 0, 2.3}, -Eigen::Vector3d::UnitZ());
    const double expected = 2.0 * g / 5.5;  // 3.567 N: beam and counterweight turn about the pier edge x = 1
    QVERIFY2(within(r.result.value, expected, 1e-9), describe(r.result.value, expected));
    const StaticsModel model = compile(c);
    std::vector<int> group{model.findBody("beam"), model.findBody("counterweight")};
    std::sort(group.begin(), group.end());
    QCOMPARE(r.toppleBodies, group);
    QVERIFY(std::abs(r.axisPoint.x() - 1) < 1e-12 && std::abs(r.axisPoint.z() - 2) < 1e-12);
  }

  void unstableSceneReportedAndFixedBodyRejected() {
    SceneSpec table = loadShipped("scenes/table.json");
    table.bodies.erase(table.bodies.begin() + table.findBody("leg_right"));
    const StaticsModel m = compile(table);
    DecoupledEngine engine(m);
    QVERIFY(engine.evaluate({m.findBody("top"), {0, 0, 2.3}, -Eigen::Vector3d::UnitZ()}).sceneUnstable);
    QVERIFY(!minimumNormForces(m).feasible);
    // the cube of docs/benchmark-scenes.md on the Table top: standing at x = 1.7, toppling the slab at x = 1.9
    for (const auto& [x, standing] : {std::pair{1.7, true}, std::pair{1.9, false}}) {
      SceneSpec placed = loadShipped("scenes/table.json");
      const double a = std::cbrt(2.0);
      placed.bodies.push_back(box("cube", Eigen::Vector3d::Constant(a), {x, 0, 2.3 + a / 2}, 1.0));
      const StaticsModel pm = compile(placed);
      QCOMPARE(minimumNormForces(pm).feasible, standing);
      QCOMPARE(
          DecoupledEngine(pm).evaluate({pm.findBody("cube"), {x, 0, 2.3 + a}, -Eigen::Vector3d::UnitZ()}).sceneUnstable,
          !standing);
    }
    // the ground cannot be pushed
    DecoupledEngine stable(compile(loadShipped("scenes/table.json")));
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, stable.evaluate({0, {0, 0, 0}, Eigen::Vector3d::UnitZ()}));
  }

  void formClosedGroupIsSkipped() {
    // a box in a closed cage of six fixed walls: no toppling candidate, and every push is +inf
    SceneSpec s;
    s.bodies.push_back(box("box", {1, 1, 1}, {0, 0, 0.5}, 1));
    const double t = 0.5;
    for (int axis = 0; axis < 3; ++axis) {
      for (double side : {-1.0, 1.0}) {
        Eigen::Vector3d size = Eigen::Vector3d::Constant(1), centre(0, 0, 0.5);
        size[axis] = t;
        centre[axis] += side * (0.5 + t / 2);
        s.bodies.push_back(box("wall" + std::to_string(2 * axis + (side > 0)), size, centre, 0, true));
      }
    }
    const StaticsModel m = compile(s);
    QCOMPARE(int(std::count_if(m.interfaces.begin(), m.interfaces.end(),
                               [](const ContactInterface& c) { return c.a == 0 || c.b == 0; })),
             6);
    DecoupledEngine engine(m);
    QCOMPARE(engine.toppleCandidates(0), std::size_t(0));
    for (const Eigen::Vector3d& e : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(0, 0, 1)}) {
      QCOMPARE(engine.evaluate({0, Eigen::Vector3d(0, 0, 0.5) - 0.5 * e, e}).value, kInf);
    }
  }

  void invariantUnderSceneVariations() {
    // the exact cone has no preferred tangent direction: rotating and shifting the Table (docs/benchmark-scenes.md
    // variations) leaves every value of the decoupled field unchanged; the LP's pyramid turns with the
    // world frame, not with the scene, so it is not invariant (hence no LP check here)
    const SceneSpec table = loadShipped("scenes/table.json");
    const StaticsModel nominal = compile(table);
    CloudOptions co;
    co.points = 128;
    co.seed = 3;
    const PointCloud cloud = sampleSurfaceCloud(makeSceneGeometry(table), co);
    DecoupledEngine reference(nominal);
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      const SceneVariation v = drawVariation(seed);
      const Eigen::Isometry3d X = v.transform(table.settings.gravity).isometry();
      const StaticsModel varied = compile(applyVariation(table, v));
      DecoupledEngine engine(varied);
      for (std::size_t i = 0; i < cloud.size(); ++i) {
        const double a = reference.evaluate({cloud.bodyIds[i], cloud.points[i], -cloud.normals[i]}).value;
        const double b =
            engine.evaluate({cloud.bodyIds[i], X * cloud.points[i], -(X.linear() * cloud.normals[i])}).value;
        QVERIFY2(a == b || within(b, a, 1e-8),
                 qPrintable(QString("seed %1 point %2: %3 vs %4").arg(seed).arg(i).arg(b).arg(a)));
      }
    }
  }

  void randomStacksClassifyLikeTheLp() {
    // 120 seeded stacks of 2-4 boxes (every third with a turned top box), 32 pushes e = -n(p) each: both
    // engines call the same pushes +inf
    Rng rng(5);
    int stable = 0;
    for (int trial = 0; trial < 120; ++trial) {
      SceneSpec s = groundScene(rng.uniform(0.2, 1.0));
      const int n = 2 + static_cast<int>(rng.below(3));
      double z = 0;
      Eigen::Vector2d c(0, 0);
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d size(rng.uniform(0.5, 2.0), rng.uniform(0.5, 2.0), rng.uniform(0.2, 1.0));
        if (i > 0) c += Eigen::Vector2d(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5));
        s.bodies.push_back(box("b" + std::to_string(i), size, {c.x(), c.y(), z + size.z() / 2}, rng.uniform(0.5, 5.0)));
        z += size.z();
      }
      if (trial % 3 == 0)
        s.bodies.back().X_WB.orientation = Eigen::AngleAxisd(rng.uniform(0, 1), Eigen::Vector3d::UnitZ());
      const StaticsModel m = compile(s);
      if (!m.penetrations.empty() || !checkStability(m).stable) continue;
      ++stable;
      CloudOptions co;
      co.points = 32;
      co.seed = static_cast<std::uint64_t>(trial);
      const PointCloud cloud = sampleSurfaceCloud(makeSceneGeometry(s), co);
      auto reference = makeLimitAnalysisEngine(m);
      DecoupledEngine engine(m);
      for (std::size_t i = 0; i < cloud.size(); ++i) {
        const RobustnessQuery q{cloud.bodyIds[i], cloud.points[i], -cloud.normals[i]};
        const double a = reference->evaluate(q).value, b = engine.evaluate(q).value;
        QVERIFY2(std::isinf(a) == std::isinf(b),
                 qPrintable(QString("trial %1 point %2: lp %3, decoupled %4").arg(trial).arg(i).arg(a).arg(b)));
      }
    }
    QVERIFY2(stable > 50, qPrintable(QString::number(stable)));
  }

  void shelfRocksAsAFrame() {
    // Shelf: sides 0.4 x 3 x 3 m (1 kg) at x = ±3, top 7 x 3 x 0.3 m (1 kg) on them. Pushed along +x, the
    // frame rocks: both sides turn about their feet's +x edges (x = −2.8 and 3.2), the top rests on their
    // −x top edges and translates. Per unit rotation rate the sides' centres rise b/2 = 0.2 m/s and the
    // top 0.4 m/s, so R = g (2 · 0.2 + 0.4) / h for a push at height h on a side (v_x = h per rad/s) —
    // and the same with h = 3 m (the top moves like the sides' top edges) on the top's end face.
    const SceneSpec scene = loadShipped("scenes/shelf.json");
    const StaticsModel model = compile(scene);
    const int left = model.findBody("side_left"), right = model.findBody("side_right"), top = model.findBody("top");
    const double work = g * (2 * 0.2 + 0.4);
    DecoupledEngine engine(model);
    DecoupledOptions paper;
    paper.linkages = false;
    DecoupledEngine rigidOnly(model, paper);
    auto lpEngine = makeLimitAnalysisEngine(model);
    std::vector<int> frame{left, right, top};
    std::sort(frame.begin(), frame.end());
    for (double h : {1.0, 2.0, 2.9}) {
      const RobustnessQuery q{left, {-3.2, 0.3, h}, Eigen::Vector3d::UnitX()};
      const DecoupledExplanation r = engine.explain(q);
      QVERIFY2(within(r.result.value, work / h, 1e-9), describe(r.result.value, work / h));
      QVERIFY2(within(lpEngine->evaluate(q).value, work / h, 1e-6), describe(lpEngine->evaluate(q).value, work / h));
      QCOMPARE(r.result.mode, std::string("topple"));
      QCOMPARE(r.axisKind, std::string("four-bar linkage"));
      QCOMPARE(r.toppleBodies, frame);
      QCOMPARE(r.slidingContacts, 0);
      QVERIFY(r.upperBound());
      // the pushed side's own axis: its foot's +x edge, along ±y
      QVERIFY2(std::abs(std::abs(r.axisDirection.y()) - 1) < 1e-12, qPrintable(QString::number(r.axisDirection.y())));
      QVERIFY2(std::abs(r.axisPoint.x() + 2.8) < 1e-9 && std::abs(r.axisPoint.z()) < 1e-9,
               qPrintable(QString("%1 %2").arg(r.axisPoint.x()).arg(r.axisPoint.z())));
      // the paper's rigid groups alone cannot turn in this frame: the top slides or a group tips, far above
      const double paperValue = rigidOnly.evaluate(q).value;
      QVERIFY2(paperValue > 1.1 * work / h, describe(paperValue, work / h));
    }
    // the right side pushed along −x: the mirror image, about its foot's −x edge
    const DecoupledExplanation mirror = engine.explain({right, {3.2, -0.5, 2.0}, -Eigen::Vector3d::UnitX()});
    QVERIFY2(within(mirror.result.value, work / 2.0, 1e-9), describe(mirror.result.value, work / 2.0));
    QVERIFY(std::abs(mirror.axisPoint.x() - 2.8) < 1e-9);
    // the top's end face: the top translates (no axis of its own), μ W_top = 4.905 N without linkages
    const RobustnessQuery end{top, {-3.5, 0, 3.15}, Eigen::Vector3d::UnitX()};
    const DecoupledExplanation r = engine.explain(end);
    QVERIFY2(within(r.result.value, work / 3.0, 1e-9), describe(r.result.value, work / 3.0));
    QVERIFY2(within(lpEngine->evaluate(end).value, work / 3.0, 1e-6),
             describe(lpEngine->evaluate(end).value, work / 3.0));
    QCOMPARE(r.axisKind, std::string("four-bar linkage"));
    QCOMPARE(r.axisDirection, Eigen::Vector3d::Zero().eval());
    const double slide = rigidOnly.evaluate(end).value;
    QVERIFY2(within(slide, 0.5 * g, 1e-9), describe(slide, 0.5 * g));
    // a 2 kg box carried on the top rides with it (the coupler is the top and what rests on it): its centre
    // rises 0.4 m/s too, R = g (2 · 0.2 + 0.4 + 2 · 0.4) / h; a frame leaving it behind would be blocked
    SceneSpec loaded = scene;
    loaded.bodies.push_back(box("load", {1, 1, 1}, {1.0, 0.2, 3.8}, 2));
    const StaticsModel loadedModel = compile(loaded);
    DecoupledEngine loadedEngine(loadedModel);
    const RobustnessQuery side{loadedModel.findBody("side_left"), {-3.2, 0.3, 2.0}, Eigen::Vector3d::UnitX()};
    const DecoupledExplanation carried = loadedEngine.explain(side);
    const double carriedHand = g * (2 * 0.2 + 0.4 + 2 * 0.4) / 2.0;
    QVERIFY2(within(carried.result.value, carriedHand, 1e-9), describe(carried.result.value, carriedHand));
    const double carriedLp = makeLimitAnalysisEngine(loadedModel)->evaluate(side).value;
    QVERIFY2(within(carriedLp, carriedHand, 1e-6), describe(carriedLp, carriedHand));
    QCOMPARE(carried.toppleBodies.size(), std::size_t(4));
    QCOMPARE(carried.axisKind, std::string("four-bar linkage"));
    // a fixed wall against the right side's outer face blocks the frame rocking toward it (the right side
    // would turn into the wall), not the one rocking away from it
    SceneSpec walled = scene;
    walled.bodies.push_back(box("wall", {0.5, 3, 3}, {3.45, 0, 1.5}, 0, true));
    const StaticsModel walledModel = compile(walled);
    DecoupledEngine walledEngine(walledModel);
    auto walledLp = makeLimitAnalysisEngine(walledModel);
    const int walledLeft = walledModel.findBody("side_left");
    const RobustnessQuery towards{walledLeft, {-3.2, 0.3, 2.0}, Eigen::Vector3d::UnitX()};
    const DecoupledExplanation blocked = walledEngine.explain(towards);
    QVERIFY(walledEngine.linkageCandidates(walledLeft) < engine.linkageCandidates(left));
    QCOMPARE(rigidOnly.linkageCandidates(left), std::size_t(0));
    QVERIFY2(blocked.axisKind != "four-bar linkage", blocked.axisKind.c_str());
    QVERIFY2(blocked.result.value > 1.1 * work / 2.0, describe(blocked.result.value, work / 2.0));
    const double blockedLp = walledLp->evaluate(towards).value;
    QVERIFY2(blocked.result.value >= blockedLp * (1 - 1e-9), describe(blocked.result.value, blockedLp));
    QVERIFY2(blockedLp > 1.1 * work / 2.0, describe(blockedLp, work / 2.0));
    const RobustnessQuery away{walledLeft, {-2.8, 0.3, 2.0}, -Eigen::Vector3d::UnitX()};
    const DecoupledExplanation free = walledEngine.explain(away);
    // the right side's outer face slides up along the wall as it turns: friction from the frozen
    // minimum-norm wall forces adds to the work against gravity, and the value is no bound on the LP's
    // (which may press the wall harder, cause 3 of docs/robustness-engines.md)
    QCOMPARE(free.axisKind, std::string("four-bar linkage"));
    QVERIFY(!free.upperBound());
    QVERIFY2(free.result.value >= work / 2.0 * (1 - 1e-9), describe(free.result.value, work / 2.0));
    // pushing down on the top or into a side's inner face drives no linkage: as before
    QCOMPARE(engine.evaluate({top, {0, 0, 3.3}, -Eigen::Vector3d::UnitZ()}).value,
             rigidOnly.evaluate({top, {0, 0, 3.3}, -Eigen::Vector3d::UnitZ()}).value);
  }

  void unequalSupportsMakeAFourBarWhoseCouplerTurns() {
    // a slab on a narrow and a wide leg of the same height: the lines from each leg's hinge to the slab's
    // pivot on it are not parallel, so the slab turns about their intersection (Kennedy's theorem) as the
    // legs rock at different rates. No contact slides (μ = 0.9), so the kinematic bound is exact: the LP
    // (which finds the best mechanism itself) must give the same value wherever this linkage governs.
    SceneSpec s = groundScene(0.9);
    s.bodies.push_back(box("narrow", {0.3, 1, 3}, {-2, 0, 1.5}, 1));
    s.bodies.push_back(box("wide", {0.9, 1, 3}, {2, 0, 1.5}, 2));
    s.bodies.push_back(box("slab", {5, 1, 0.2}, {0, 0, 3.1}, 1.5));
    const StaticsModel model = compile(s);
    DecoupledEngine engine(model);
    auto lpEngine = makeLimitAnalysisEngine(model);
    int governed = 0;
    for (double h : {1.5, 2.2, 2.9}) {
      for (double sign : {1.0, -1.0}) {
        const RobustnessQuery q{model.findBody("narrow"), {-2 - sign * 0.15, 0.1, h}, sign * Eigen::Vector3d::UnitX()};
        const DecoupledExplanation r = engine.explain(q);
        const double reference = lpEngine->evaluate(q).value;
        // a motion without sliding or dragging contacts never needs less force than the LP's
        if (r.upperBound()) QVERIFY2(r.result.value >= reference * (1 - 1e-9), describe(r.result.value, reference));
        if (r.axisKind != "four-bar linkage") continue;
        ++governed;
        QVERIFY(r.upperBound());
        QVERIFY2(within(r.result.value, reference, 1e-6), describe(r.result.value, reference));
        // and the LP's own mechanism there is this one: the slab turns (about y), not only translates
        const LpMechanism m = lpCollapseMechanism(model, q);
        const int slab = model.findBody("slab"), narrow = model.findBody("narrow");
        QCOMPARE(m.rigidMotions, 3);
        QVERIFY2(std::abs(m.omega[slab].y()) > 0.05 * std::abs(m.omega[narrow].y()),
                 qPrintable(QString("%1 %2").arg(m.omega[slab].y()).arg(m.omega[narrow].y())));
      }
    }
    QVERIFY2(governed >= 4, qPrintable(QString::number(governed)));
  }

  // --- the check against the LP's equilibria ---

  void lowBoxSlipIsProvenExactly() {
    // a 2 × 2 × 0.2 m box of 2 kg on the ground, μ 0.5, pushed along +x on its −x face on the centre line at a
    // height that is no calibration push: it slides at μ m g = 9.81 N (tipping needs m g · 1 m / 0.2 m ≈ 98 N).
    // Every push on that line along +x is carried up to 9.81 N, so the hull of the calibration loads holds it.
    SceneSpec s = groundScene(0.5);
    s.bodies.push_back(box("slab", {2, 2, 0.2}, {0, 0, 0.1}, 2.0));
    const StaticsModel m = compile(s);
    DecoupledOptions options;
    options.check = DecoupledOptions::Check::Flag;
    DecoupledEngine engine(m, options);
    QCOMPARE(engine.certificateCount(), std::size_t{0});  // a body is calibrated on its first push
    const int slab = m.findBody("slab");
    const DecoupledExplanation x = engine.explain({slab, {-1, 0, 0.07}, {1, 0, 0}});
    // its six faces: 9 points × 49 directions each, a carried load or a ray (or nothing where R = 0)
    QVERIFY(engine.certificateCount() > 5 * 9 * 49 && engine.certificateCount() <= 6 * 9 * 49);
    QCOMPARE(x.result.certainty, RobustnessResult::Certainty::Certified);
    QVERIFY2(within(x.result.value, 0.5 * 2 * g, 1e-9), describe(x.result.value, 0.5 * 2 * g));
    QVERIFY2(within(x.provenLowerBound, 0.5 * 2 * g, 1e-9), describe(x.provenLowerBound, 0.5 * 2 * g));
    QCOMPARE(x.unchecked, x.result.value);  // proven, so not raised
    // off the centre line (y = 0.37 m) the slab also turns while it slides: the LP carries 8.85 N, the decoupled
    // engine says 9.25 N (its rotational slip takes the contact forces of gravity alone). The check proves the
    // LP's value and flags the engine's as not certified
    const DecoupledExplanation off = engine.explain({slab, {-1, 0.37, 0.07}, {1, 0, 0}});
    const double lpValue = lp(s, "slab", {-1, 0.37, 0.07}, {1, 0, 0});
    QVERIFY2(within(lpValue, 8.8508, 1e-4), describe(lpValue, 8.8508));
    QVERIFY2(off.result.value > lpValue * (1 + kCertifiedSlack), describe(off.result.value, lpValue));
    QCOMPARE(off.result.certainty, RobustnessResult::Certainty::Uncertified);
    QVERIFY2(within(off.provenLowerBound, lpValue, 1e-9), describe(off.provenLowerBound, lpValue));
    // pushed straight down onto the top: carried without bound, and the hull has the ray that proves it
    const DecoupledExplanation down = engine.explain({slab, {0.3, -0.2, 0.2}, {0, 0, -1}});
    QCOMPARE(down.result.value, kInf);
    QCOMPARE(down.result.certainty, RobustnessResult::Certainty::Certified);
    // without a check nothing is proven and the value is unchecked
    DecoupledEngine plain(m);
    QCOMPARE(plain.evaluate({slab, {-1, 0, 0.07}, {1, 0, 0}}).certainty, RobustnessResult::Certainty::Unchecked);
    QCOMPARE(plain.certificateCount(), std::size_t{0});
  }

  void checkedValuesNeverExceedTheLp() {
    // seeded oblique pushes (−n turned by up to 60°) on two benchmark scenes: a certified value is never more
    // than 2 % above the LP on the same pyramid; an uncertified one is the engine's own value (Flag) or the
    // LP's (LpFallback); both kinds occur
    for (const char* f : {"scenes/table.json", "scenes/balance.json"}) {
      PushField push;
      push.kind = PushField::Kind::Tilted;
      push.tiltDegrees = 60;
      push.seed = 5;
      const auto [m, queries] = sceneQueries(f, 160, 5, push);
      auto reference = makeLimitAnalysisEngine(m);
      DecoupledEngine unchecked(m);
      DecoupledOptions flag, fallback;
      flag.check = DecoupledOptions::Check::Flag;
      fallback.check = DecoupledOptions::Check::LpFallback;
      DecoupledEngine flagged(m, flag), solved(m, fallback);
      int certified = 0, uncertified = 0;
      for (std::size_t i = 0; i < queries.size(); ++i) {
        const double lpValue = reference->evaluate(queries[i]).value;
        const RobustnessResult a = flagged.evaluate(queries[i]), b = solved.evaluate(queries[i]);
        const QString where = QString("%1 point %2: lp %3, checked %4").arg(f).arg(i).arg(lpValue).arg(a.value);
        if (a.certainty == RobustnessResult::Certainty::Certified) {
          ++certified;
          QVERIFY2(a.value <= lpValue * (1 + kCertifiedSlack) + 1e-9, qPrintable(where));
          QCOMPARE(b.certainty, RobustnessResult::Certainty::Certified);
          QCOMPARE(b.value, a.value);
        } else {
          ++uncertified;
          QCOMPARE(a.certainty, RobustnessResult::Certainty::Uncertified);
          QCOMPARE(a.value, unchecked.evaluate(queries[i]).value);
          QCOMPARE(b.certainty, RobustnessResult::Certainty::Exact);
          QVERIFY2(std::isinf(lpValue) ? std::isinf(b.value) : within(b.value, lpValue, 1e-9), qPrintable(where));
        }
      }
      QVERIFY2(certified > 20 && uncertified > 20,
               qPrintable(QString("%1: %2 certified, %3 not").arg(f).arg(certified).arg(uncertified)));
    }
  }

  void issueExamplesCheckedNearTheLp() {
    // the four pushes the decoupled engine got most wrong (64-sided pyramids): checked, within 2 % of the LP
    struct Example {
      const char* scene;
      Eigen::Vector3d p, e;
    };
    const Example examples[] = {{"scenes/table.json", {3.0, 1.418, 2.104}, {-1, 0, 0}},
                                {"scenes/shelf.json", {2.754, 1.5, 3.177}, {0, -1, 0}},
                                {"scenes/balance.json", {1.465, 1.5, 2.87}, {0, -1, 0}},
                                {"scenes/cantilever.json", {-1.0, -1.351, 0.596}, {0.881, -0.45, 0.149}}};
    FrictionPyramid fine;
    fine.sides = 64;
    for (const auto& x : examples) {
      const StaticsModel m = compile(loadShipped(x.scene));
      const int body = bodyAtPoint(m, x.p, 1e-6);
      QVERIFY2(body >= 0, x.scene);
      const double lpValue = makeLimitAnalysisEngine(m, fine)->evaluate({body, x.p, x.e}).value;
      DecoupledOptions options;
      options.pyramid = fine;
      options.check = DecoupledOptions::Check::LpFallback;
      const double checked = DecoupledEngine(m, options).evaluate({body, x.p, x.e}).value;
      QVERIFY2(within(checked, lpValue, 0.02),
               qPrintable(QString("%1: lp %2, checked %3").arg(x.scene).arg(lpValue).arg(checked)));
    }
  }

  void crossCheckWithTheLpOnBenchmarkScenes() {
    // 256 seeded surface points per scene, e = -n(p): the engines agree on finite vs +inf at every point,
    // and on every scene half of the finite points differ by under 5 % (Shelf only with the four-bar
    // linkages: docs/robustness-engines.md).
    for (const char* f : {"scenes/table.json", "scenes/cantilever.json", "scenes/balance.json", "scenes/shelf.json"}) {
      const auto [m, queries] = sceneQueries(f, 256, 11);
      auto reference = makeLimitAnalysisEngine(m);
      DecoupledEngine engine(m);
      RobustnessFieldOptions two;
      two.threads = 2;
      const auto field = RobustnessField(engine, two).evaluate(queries);
      std::vector<double> relative;
      for (std::size_t i = 0; i < queries.size(); ++i) {
        const double a = reference->evaluate(queries[i]).value;
        const double b = field[i].value;
        QCOMPARE(b, engine.evaluate(queries[i]).value);  // clones in the field give the single-query value
        QVERIFY2(std::isinf(a) == std::isinf(b),
                 qPrintable(QString("%1 point %2: lp %3, decoupled %4").arg(f).arg(i).arg(a).arg(b)));
        if (std::isfinite(a) && std::isfinite(b)) relative.push_back(std::abs(b - a) / a);
        // where the governing motion slides and drags no contact it is admissible for the LP too: the
        // decoupled value is an upper bound of the LP's
        const DecoupledExplanation x = engine.explain(queries[i]);
        if (x.upperBound())
          QVERIFY2(b >= a * (1 - 1e-9),
                   qPrintable(QString("%1 point %2: lp %3, decoupled %4").arg(f).arg(i).arg(a).arg(b)));
      }
      std::sort(relative.begin(), relative.end());
      const double median = relative[relative.size() / 2];
      QVERIFY2(median <= 0.05, qPrintable(QString("%1: median %2").arg(f).arg(median)));
    }
  }
};

QTEST_GUILESS_MAIN(TestDecoupled)
#include "test_decoupled.moc"
