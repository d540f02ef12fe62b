// Statics against hand calculations (docs/statics.md): contacts, stability, limit-analysis robustness.
#include <QtTest>
#include <cmath>
#include <limits>

#include "poise/base/random.h"
#include "poise/placement/settle.h"
#include "poise/placement/validity.h"
#include "poise/scene/scene_io.h"
#include "poise/statics/robustness.h"
#include "poise/statics/scene_robustness.h"
#include "poise/statics/stability.h"
#include "poise/statics/statics_model.h"
#include "statics_fixtures.h"
#include "test_support.h"

using namespace poise;
using poise::test::sourcePath;
using namespace poise::test;

namespace {

double robustness(const SceneSpec& scene, const std::string& body, const Eigen::Vector3d& p, const Eigen::Vector3d& e,
                  bool circumscribed = false) {
  const StaticsModel model = compile(scene);
  FrictionPyramid pyramid;
  pyramid.circumscribed = circumscribed;
  auto engine = makeLimitAnalysisEngine(model, pyramid);
  const RobustnessResult r = engine->evaluate({model.findBody(body), p, e});
  if (r.sceneUnstable) throw std::runtime_error("scene unstable");
  return r.value;
}

bool within(double value, double expected, double relative) {
  return std::abs(value - expected) <= relative * std::abs(expected);
}

QByteArray describe(double got, double expected) {
  return QString("got %1, expected %2").arg(got, 0, 'g', 10).arg(expected, 0, 'g', 10).toUtf8();
}

SceneSpec withCube(SceneSpec scene, double x, double zBottom) {
  const double a = std::cbrt(2.0);
  scene.bodies.push_back(box("cube", Eigen::Vector3d::Constant(a), {x, 0, zBottom + a / 2}, 1.0));
  return scene;
}

}  // namespace

// the eight corners of the axis-aligned box [lo, hi] (a compound part)
static std::vector<Eigen::Vector3d> corners(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  std::vector<Eigen::Vector3d> c;
  for (int k = 0; k < 8; ++k) c.push_back({k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z()});
  return c;
}

// the ground plus `bodies`, compiled from their geometry (default materials)
static StaticsModel onGround(std::vector<BodyGeometry> bodies, double mu = 0.5) {
  const SceneSpec ground = groundScene(mu);
  std::vector<BodyGeometry> all = makeSceneGeometry(ground);
  for (auto& b : bodies) all.push_back(std::move(b));
  return compile(all, {}, ground.settings);
}

// an L-bracket (y from -0.1 to 0.1) standing on its post: the post x in [0, 0.1], z in [0, 0.6]; on top of it the
// arm x in [0, arm], z in [0.6, 0.7]; uniform density, 2 kg
static BodyGeometry bracketOnPost(double arm) {
  return compoundBodyGeometry("bracket",
                              {corners({0, -0.1, 0}, {0.1, 0.1, 0.6}), corners({0, -0.1, 0.6}, {arm, 0.1, 0.7})},
                              Pose(), false, 2.0, std::nullopt);
}

class TestStatics : public QObject {
  Q_OBJECT
 private Q_SLOTS:
  // the heatmap's push directions: −n, one fixed direction, or −n tilted by a seeded angle within the limit
  void fieldQueriesPushAsAsked() {
    const std::vector<int> bodies = {1, 2, 1};
    const std::vector<Eigen::Vector3d> points = {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}};
    const std::vector<Eigen::Vector3d> normals = {{0, 0, 1}, {1, 0, 0}, Eigen::Vector3d(0, 1, 1).normalized()};
    const auto inward = fieldQueries(bodies, points, normals);
    QCOMPARE(inward.size(), std::size_t(3));
    for (std::size_t i = 0; i < 3; ++i) {
      QCOMPARE(inward[i].body, bodies[i]);
      QVERIFY(inward[i].p_W == points[i]);
      QVERIFY((inward[i].e_W + normals[i]).norm() < 1e-15);
    }
    PushField fixed;
    fixed.kind = PushField::Kind::Fixed;
    fixed.direction = {3, 0, 4};
    for (const auto& q : fieldQueries(bodies, points, normals, fixed))
      QVERIFY((q.e_W - Eigen::Vector3d(0.6, 0, 0.8)).norm() < 1e-15);
    QCOMPARE(fixed.describe(), std::string("along (0.6, 0, 0.8)"));
    PushField tilted;
    tilted.kind = PushField::Kind::Tilted;
    tilted.tiltDegrees = 30;
    tilted.seed = 5;
    std::vector<Eigen::Vector3d> big(200, Eigen::Vector3d::UnitZ());
    std::vector<Eigen::Vector3d> at(200, Eigen::Vector3d::Zero());
    const auto a = fieldQueries(std::vector<int>(200, 1), at, big, tilted);
    double most = 0;
    for (const auto& q : a) {
      QVERIFY(std::abs(q.e_W.norm() - 1) < 1e-12);
      const double angle = std::acos(std::clamp(-q.e_W.z(), -1.0, 1.0)) * 180 / M_PI;
      QVERIFY(angle <= 30 + 1e-9);
      most = std::max(most, angle);
    }
    QVERIFY(most > 25);  // the turns fill the range
    const auto again = fieldQueries(std::vector<int>(200, 1), at, big, tilted);
    for (std::size_t i = 0; i < a.size(); ++i) QVERIFY(a[i].e_W == again[i].e_W);
    tilted.seed = 6;
    QVERIFY(fieldQueries(std::vector<int>(200, 1), at, big, tilted)[0].e_W != a[0].e_W);
    fixed.direction.setZero();
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, fieldQueries(bodies, points, normals, fixed));
  }

  // a compound body is the rigid union of its parts: mass properties of the union, contacts part by part
  void compoundMassPropertiesAreTheUnions() {
    // an L of two equal boxes (0.6 x 0.2 x 0.1 foot, 0.1 x 0.2 x 0.6 post): centre of mass by hand
    const BodyGeometry L =
        compoundBodyGeometry("L", {corners({0, -0.1, 0}, {0.6, 0.1, 0.1}), corners({0, -0.1, 0.1}, {0.1, 0.1, 0.7})},
                             Pose(), false, 3.0, std::nullopt);
    QCOMPARE(L.parts_B.size(), std::size_t(2));
    QVERIFY(std::abs(L.mass.volume - 0.024) < 1e-12);
    QVERIFY(std::abs(L.mass.mass - 3.0) < 1e-12);
    QVERIFY((L.mass.centerOfMass - Eigen::Vector3d(0.175, 0, 0.225)).norm() < 1e-12);
    // I_yy about the union's centre: each box's own (m/12)(a² + c²) plus m d² (parallel axes), 1.5 kg each
    const double own = 1.5 / 12 * (0.36 + 0.01) + 1.5 / 12 * (0.01 + 0.36);
    const double shift = 1.5 * (0.125 * 0.125 + 0.175 * 0.175) + 1.5 * (0.125 * 0.125 + 0.175 * 0.175);
    QVERIFY(std::abs(L.mass.inertia(1, 1) - (own + shift)) < 1e-9);
    const BodyGeometry dense =
        compoundBodyGeometry("L", {corners({0, -0.1, 0}, {0.6, 0.1, 0.1}), corners({0, -0.1, 0.1}, {0.1, 0.1, 0.7})},
                             Pose(), false, std::nullopt, 500.0);
    QVERIFY(std::abs(dense.mass.mass - 12.0) < 1e-9);  // 500 kg/m³ x 0.024 m³
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, compoundBodyGeometry("one", {corners({0, 0, 0}, {1, 1, 1})}, Pose(),
                                                                         false, 1.0, std::nullopt));
  }

  void compoundBracketTipsWhereTheHandComputationSays() {
    // on its 0.1 m post the bracket stands while its centre of mass is above the post's foot print, x <= 0.1:
    // (0.012·0.05 + 0.02 a · a/2) / (0.012 + 0.02 a) = 0.1 gives the arm a = (0.2 + √0.28) / 2 = 0.36458 m
    const double critical = (0.2 + std::sqrt(0.28)) / 2;
    for (const double arm : {0.15, 0.35, critical - 0.005}) {
      const StaticsModel m = onGround({bracketOnPost(arm)});
      QVERIFY2(m.penetrations.empty(), "the parts touch, they do not penetrate the ground");
      QVERIFY2(checkStability(m).stable, qPrintable(QString("arm %1 m should stand").arg(arm)));
    }
    for (const double arm : {critical + 0.005, 0.38, 0.6}) {
      const StaticsModel m = onGround({bracketOnPost(arm)});
      QVERIFY2(!checkStability(m).stable, qPrintable(QString("arm %1 m should tip").arg(arm)));
    }
    // lying on its arm (turned upside down: the arm at the bottom) it stands whatever the arm's length
    const BodyGeometry lying = compoundBodyGeometry(
        "bracket", {corners({0, -0.1, 0.1}, {0.1, 0.1, 0.7}), corners({0, -0.1, 0}, {0.6, 0.1, 0.1})}, Pose(), false,
        2.0, std::nullopt);
    const StaticsModel m = onGround({lying});
    QVERIFY(checkStability(m).stable);
    QCOMPARE(m.interfaces.size(), std::size_t(1));  // the arm's bottom on the ground; the post touches nothing
    QCOMPARE(m.interfaces[0].points.size(), std::size_t(4));
  }

  void boxRestsInsideACompoundBodysCorner() {
    // a 0.2 m cube on the L's foot beside its post, inside the L's convex hull: the parts hold it, the hull
    // would have it 0.1 m deep in the bracket
    const auto L = [] {
      return compoundBodyGeometry("L",
                                  {corners({0, -0.1, 0}, {0.6, 0.1, 0.1}), corners({0, -0.1, 0.1}, {0.1, 0.1, 0.7})},
                                  Pose(), false, 2.0, std::nullopt);
    };
    BodySpec cubeSpec = box("cube", {0.2, 0.2, 0.2}, {0.35, 0, 0.2}, 0.5);
    Diagnostics diag;
    const BodyGeometry cube = *makeBodyGeometry(cubeSpec, "", diag);
    const StaticsModel parts = onGround({L(), cube});
    QVERIFY(parts.penetrations.empty());
    QVERIFY(checkStability(parts).stable);
    const int cubeIndex = parts.findBody("cube"), bracket = parts.findBody("L");
    int cubeOnBracket = 0;
    for (const auto& c : parts.interfaces) {
      if ((c.a == bracket && c.b == cubeIndex) || (c.a == cubeIndex && c.b == bracket)) {
        ++cubeOnBracket;
        QVERIFY(std::abs(std::abs(c.points.front().n_W.z()) - 1) < 1e-12);  // on the foot's top face, z = 0.1
        for (const auto& p : c.points) QVERIFY(std::abs(p.p_W.z() - 0.1) < 1e-12);
      }
    }
    QCOMPARE(cubeOnBracket, 1);
    // the same bracket as one convex shape (its hull): the cube is inside it
    BodyGeometry hullOnly = L();
    hullOnly.parts_B.clear();
    const StaticsModel hull = onGround({hullOnly, cube});
    QCOMPARE(hull.penetrations.size(), std::size_t(1));
  }

  void tableAsOneCompoundBody() {
    // scenes/table.json's legs and top as the parts of one rigid body (3 kg, uniform): it stands on both legs
    std::vector<std::vector<Eigen::Vector3d>> parts = {corners({-0.9, -1.2, 0}, {-0.3, 1.2, 2}),
                                                       corners({0.3, -1.2, 0}, {0.9, 1.2, 2}),
                                                       corners({-3, -1.5, 2}, {3, 1.5, 2.3})};
    const StaticsModel m = onGround({compoundBodyGeometry("table", parts, Pose(), false, 3.0, std::nullopt)});
    QVERIFY(m.penetrations.empty());
    QVERIFY(checkStability(m).stable);
    QCOMPARE(m.interfaces.size(), std::size_t(2));  // each leg on the ground; the top on the legs is within the body
    // the centre of mass by volume: legs 2.88 m³ each at z = 1, the top 5.4 m³ at z = 2.15
    QVERIFY((m.bodies[1].com_W - Eigen::Vector3d(0, 0, (2 * 2.88 + 5.4 * 2.15) / 11.16)).norm() < 1e-12);
    // pushed down at the top's end (x = 3) it tips about the right leg's outer edge (x = 0.9): no leg lifts
    // off before, the legs cannot slide apart (they are one body), so F · 2.1 = m g · 0.9
    auto engine = makeLimitAnalysisEngine(m, FrictionPyramid{});
    const RobustnessResult r = engine->evaluate({m.findBody("table"), {3, 0, 2.3}, -Eigen::Vector3d::UnitZ()});
    QVERIFY2(within(r.value, 3 * g * 0.9 / 2.1, 1e-6), qPrintable(QString::number(r.value, 'g', 10)));
  }

  void bracketStandIsMadeOfItsMeshesParts() {
    // scenes/bracket_stand.json: the bracket's mesh file holds two meshes, a 1 x 1 x 0.3 m foot and a
    // 0.3 x 1 x 0.9 m upright on its end (frame B: x from 0, z from 0), density 500 kg/m³: one body of two parts
    SceneSpec stand = loadShipped("scenes/bracket_stand.json");
    const std::vector<BodyGeometry> g = makeSceneGeometry(stand);
    const BodyGeometry& bracket = g[static_cast<std::size_t>(stand.findBody("bracket"))];
    QCOMPARE(bracket.parts_B.size(), std::size_t(2));
    QVERIFY(std::abs(bracket.mass.mass - 500 * 0.57) < 1e-4);  // the file's coordinates are single precision
    // the centre of mass by volume: the foot's 0.3 m³ at (0.5, 0.15), the upright's 0.27 m³ at (0.15, 0.75)
    const double comX = (0.3 * 0.5 + 0.27 * 0.15) / 0.57, comZ = (0.3 * 0.15 + 0.27 * 0.75) / 0.57;
    QVERIFY((bracket.mass.centerOfMass - Eigen::Vector3d(comX, 0, comZ)).norm() < 1e-6);
    const StaticsModel m = compile(stand);
    QVERIFY(m.penetrations.empty());
    QVERIFY(checkStability(m).stable);
    // slid along x on the 1.5 m pedestal (x in [-0.75, 0.75]) it stands while its centre of mass is over the
    // pedestal: origin x <= 0.75 - comX = 0.41579 m
    const int b = stand.findBody("bracket");
    for (const double x : {0.0, 0.3, 0.75 - comX - 0.005}) {
      stand.bodies[static_cast<std::size_t>(b)].X_WB.position.x() = x;
      QVERIFY2(checkStability(compile(stand)).stable, qPrintable(QString("at x = %1 it should stand").arg(x)));
    }
    for (const double x : {0.75 - comX + 0.005, 0.5, 0.7}) {
      stand.bodies[static_cast<std::size_t>(b)].X_WB.position.x() = x;
      QVERIFY2(!checkStability(compile(stand)).stable, qPrintable(QString("at x = %1 it should tip").arg(x)));
    }
    // the cube-sized gap in the L's corner is free: a 0.5 m cube on the foot against the upright touches both
    // parts and penetrates neither (the L's hull, the old contact shape, holds most of that cube)
    stand.bodies[static_cast<std::size_t>(b)].X_WB.position.x() = -0.4;
    stand.bodies.push_back(box("block", Eigen::Vector3d::Constant(0.5), {-0.4 + 0.3 + 0.25, 0, 0.8 + 0.3 + 0.25}, 1.0));
    const StaticsModel withBlock = compile(stand);
    QVERIFY(withBlock.penetrations.empty());
    QVERIFY(checkStability(withBlock).stable);
    int blockInterfaces = 0;
    for (const auto& c : withBlock.interfaces)
      blockInterfaces += c.a == withBlock.findBody("block") || c.b == withBlock.findBody("block");
    QCOMPARE(blockInterfaces, 2);  // on the foot's top, against the upright's side
  }

  void cradleHoldsTheCubeInItsCavity() {
    // scenes/cradle.json: a U of a 2.2 x 1.6 x 0.3 m base and two 0.3 m walls 1 m high, inner width 1.6 m
    const SceneSpec cradle = loadShipped("scenes/cradle.json");
    const StaticsModel m = compile(cradle);
    QVERIFY(m.penetrations.empty());
    QVERIFY(checkStability(m).stable);
    QCOMPARE(m.interfaces.size(), std::size_t(1));  // the base on the ground; the walls stand on the base
    // the centre of mass by volume: the base's 1.056 m³ at z = 0.15, the walls' 2 x 0.48 m³ at z = 0.8
    QVERIFY(std::abs(m.bodies[1].com_W.z() - (1.056 * 0.15 + 0.96 * 0.8) / 2.016) < 1e-12);
    // the cube (1.26 m) on the base between the walls, 0.17 m of play each side, resting on the base part at z = 0.3
    const auto cube = loadObject(sourcePath("scenes/objects/cube.json"));
    QVERIFY(cube.ok());
    const PlacementEvaluator evaluator(cradle, cube.value->body, cube.value->baseDirectory);
    Pose X;
    X.position = {0, 0, 0.3 + 1.2599210498948732 / 2};
    const ValidityReport r = evaluator.evaluate(X, ValidityOptions{});
    QVERIFY2(r.valid, r.reasons.empty() ? "" : r.reasons.front().c_str());
    QCOMPARE(r.supportBodies, std::vector<std::string>{"cradle"});
    const StaticsModel placed = evaluator.placedModel(X);
    for (const auto& c : placed.interfaces) {
      if (c.a == 2 || c.b == 2) {
        for (const auto& p : c.points) QVERIFY(std::abs(p.p_W.z() - 0.3) < 1e-9);
      }
    }
    // 7 cm above the base, between the walls (inside the cradle's hull), it settles down onto the base part
    Pose above = X;
    above.position.z() += 0.07;
    const SettleResult settled = settleAlongGravity(evaluator, above, SettleOptions{});
    QVERIFY(settled.settled);
    QCOMPARE(settled.restingOn, std::string("cradle"));
    QVERIFY(std::abs(settled.X_WO.position.z() - (X.position.z() + SettleOptions{}.clearance)) < 1e-9);
    QVERIFY(evaluator.evaluate(settled.X_WO, ValidityOptions{}).valid);
    // 0.2 m to the side it is inside a wall
    X.position.x() = 0.2;
    const ValidityReport into = evaluator.evaluate(X, ValidityOptions{});
    QVERIFY(!into.penetrationFree);
    QCOMPARE(into.penetratedBody, std::string("cradle"));
    QVERIFY(std::abs(into.maxPenetration - (0.2 + 1.2599210498948732 / 2 - 0.8)) < 1e-4);
  }

  void boxOnGroundContacts() {
    SceneSpec s = groundScene();
    s.bodies.push_back(box("box", {1, 2, 1}, {0.3, 0, 0.5}, 2));
    const StaticsModel m = compile(s);
    QCOMPARE(int(m.interfaces.size()), 1);
    const ContactInterface& c = m.interfaces[0];
    QCOMPARE(c.kind, ContactInterface::Kind::Polygon);
    QCOMPARE(int(c.points.size()), 4);
    // the footprint's corners, normal pointing from the ground into the box
    Aabb footprint;
    for (const auto& p : c.points) {
      footprint.extend(p.p_W);
      QVERIFY((p.n_W - Eigen::Vector3d::UnitZ()).norm() < 1e-12);
      QCOMPARE(p.mu, 0.5);
    }
    QVERIFY((footprint.min - Eigen::Vector3d(-0.2, -1, 0)).norm() < 1e-12);
    QVERIFY((footprint.max - Eigen::Vector3d(0.8, 1, 0)).norm() < 1e-12);
    QCOMPARE(m.bodies[c.b].name, std::string("box"));
    QVERIFY(m.penetrations.empty());
  }

  void edgeAndVertexContacts() {
    SceneSpec s = groundScene();
    // a box rolled 30° about x rests on an edge: a segment contact, its centre of mass 0.183 m beside it
    const double c30 = std::cos(M_PI / 6), s30 = std::sin(M_PI / 6);
    BodySpec edge = box("edge", {1, 1, 1}, {0, 0, 0.5 * (c30 + s30)}, 1);
    edge.X_WB.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitX()));
    s.bodies.push_back(edge);
    // a box balanced on a corner: a point contact
    BodySpec corner = box("corner", {1, 1, 1}, {5, 0, std::sqrt(3.0) / 2}, 1);
    corner.X_WB.orientation =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d(1, 1, 1).normalized(), Eigen::Vector3d::UnitZ());
    s.bodies.push_back(corner);
    const StaticsModel m = compile(s);
    QCOMPARE(int(m.interfaces.size()), 2);
    QCOMPARE(m.interfaces[0].kind, ContactInterface::Kind::Segment);
    QCOMPARE(int(m.interfaces[0].points.size()), 2);
    QVERIFY(std::abs((m.interfaces[0].points[0].p_W - m.interfaces[0].points[1].p_W).norm() - 1.0) < 1e-9);
    QCOMPARE(m.interfaces[1].kind, ContactInterface::Kind::Point);
    QVERIFY((m.interfaces[1].points[0].p_W - Eigen::Vector3d(5, 0, 0)).norm() < 1e-9);
    QVERIFY(std::abs(m.interfaces[0].points[0].p_W.y() - 0.5 * (s30 - c30)) < 1e-9);
    // it tips; the box on its corner, centre of mass right above the corner, is in equilibrium
    const StabilityReport r = checkStability(m);
    QVERIFY(!r.stable);
    QCOMPARE(r.unstableBody, std::string("edge"));
    s.bodies.erase(s.bodies.begin() + 1);
    QVERIFY(checkStability(compile(s)).stable);
  }

  void boxOnGroundHandCases() {
    // box 1 x 1 x 1 (w = 0.5), m = 2 kg, μ = 0.5
    const double m = 2, w = 0.5, mu = 0.5;
    SceneSpec s = groundScene(mu);
    s.bodies.push_back(box("box", {1, 1, 1}, {0, 0, 0.5}, m));
    // horizontal push through the centre line at height z = 0.5: sliding, μ m g, bracketed by the pyramids
    const Eigen::Vector3d p(-0.5, 0, 0.5), e = Eigen::Vector3d::UnitX();
    const double inscribed = robustness(s, "box", p, e, false);
    const double circumscribed = robustness(s, "box", p, e, true);
    const double slide = mu * m * g;
    QVERIFY2(inscribed <= slide * (1 + 1e-9) && slide <= circumscribed * (1 + 1e-9), describe(inscribed, slide));
    QVERIFY2(circumscribed > inscribed, describe(circumscribed, inscribed));
    // x is an edge of the pyramid (inscribed exact); between two edges the inscribed pyramid gives
    // μ cos(π/8) m g and the circumscribed one exactly μ m g (its face touches the cone there)
    QVERIFY2(within(inscribed, slide, 1e-9), describe(inscribed, slide));
    const Eigen::Vector3d e2 = Eigen::Vector3d(std::cos(M_PI / 8), std::sin(M_PI / 8), 0);
    const double in2 = robustness(s, "box", Eigen::Vector3d(0, 0, 0.5) - 0.5 * e2 / std::cos(M_PI / 8), e2, false);
    const double out2 = robustness(s, "box", Eigen::Vector3d(0, 0, 0.5) - 0.5 * e2 / std::cos(M_PI / 8), e2, true);
    QVERIFY2(within(in2, slide * std::cos(M_PI / 8), 1e-6), describe(in2, slide * std::cos(M_PI / 8)));
    QVERIFY2(within(out2, slide, 1e-6), describe(out2, slide));
    // higher up with more friction: tipping, m g w / z, within 0.5 %
    SceneSpec high = groundScene(0.9);
    high.bodies.push_back(box("box", {1, 1, 1}, {0, 0, 0.5}, m));
    const double tip = robustness(high, "box", {-0.5, 0, 0.9}, e);
    QVERIFY2(within(tip, m * g * w / 0.9, 0.005), describe(tip, m * g * w / 0.9));
    // straight down anywhere on the top: +inf; straight up at the top centre: lift-off at m g
    QCOMPARE(robustness(s, "box", {0.3, -0.2, 1}, -Eigen::Vector3d::UnitZ()), kInf);
    const double lift = robustness(s, "box", {0, 0, 1}, Eigen::Vector3d::UnitZ());
    QVERIFY2(within(lift, m * g, 0.005), describe(lift, m * g));
  }

  void stackHandCases() {
    SceneSpec s = groundScene(0.5);
    s.bodies.push_back(box("bottom", {2, 2, 1}, {0, 0, 0.5}, 3));
    s.bodies.push_back(box("top", {1, 1, 1}, {0, 0, 1.5}, 1));
    QVERIFY(checkStability(compile(s)).stable);
    QCOMPARE(robustness(s, "top", {0.1, 0.1, 2}, -Eigen::Vector3d::UnitZ()), kInf);
    // sideways on the top box at its mid-height: it slides on the bottom box at μ m_top g
    // (tipping would need m_top g 0.5 / 0.5 = 9.81 N > 4.905 N)
    const double in = robustness(s, "top", {-0.5, 0, 1.5}, Eigen::Vector3d::UnitX(), false);
    const double out = robustness(s, "top", {-0.5, 0, 1.5}, Eigen::Vector3d::UnitX(), true);
    const double slide = 0.5 * 1 * g;
    QVERIFY2(in <= slide * (1 + 1e-9) && slide <= out * (1 + 1e-9), describe(in, out));
  }

  void tableSlabHandCases() {
    const SceneSpec table = loadShipped("scenes/table.json");
    for (double x : {0.0, 0.5, -0.85, 0.9}) {
      QCOMPARE(robustness(table, "top", {x, 0, 2.3}, -Eigen::Vector3d::UnitZ()), kInf);
    }
    for (double x : {1.2, 2.0, -2.5, 3.0}) {
      const double expected = 1 * g * 0.9 / (std::abs(x) - 0.9);
      const double got = robustness(table, "top", {x, 0, 2.3}, -Eigen::Vector3d::UnitZ());
      QVERIFY2(within(got, expected, 0.005), describe(got, expected));
    }
  }

  void cantileverTipPush() {
    const SceneSpec c = loadShipped("scenes/cantilever.json");
    const double got = robustness(c, "beam", {6.5, 0, 2.3}, -Eigen::Vector3d::UnitZ());
    const double expected = 2.0 * g / 5.5;  // 3.567 N
    QVERIFY2(within(got, expected, 0.005), describe(got, expected));
  }

  void benchmarkScenesStableAndTableWithoutLegIsNot() {
    for (const char* f : {"scenes/table.json", "scenes/cantilever.json", "scenes/balance.json", "scenes/shelf.json"}) {
      const StaticsModel m = compile(loadShipped(f));
      const StabilityReport r = checkStability(m);
      QVERIFY2(r.stable, f);
      QVERIFY2(r.maxResidual < 1e-6, qPrintable(QString("%1: residual %2").arg(f).arg(r.maxResidual)));
      QVERIFY(m.penetrations.empty());
    }
    SceneSpec table = loadShipped("scenes/table.json");
    table.bodies.erase(table.bodies.begin() + table.findBody("leg_right"));
    const StabilityReport r = checkStability(compile(table));
    QVERIFY(!r.stable);
    QCOMPARE(r.unstableBody, std::string("top"));
    // robustness on an unstable scene says so instead of returning a number
    auto engine = makeLimitAnalysisEngine(compile(table));
    QVERIFY(engine->evaluate({compile(table).findBody("top"), {0, 0, 2.3}, -Eigen::Vector3d::UnitZ()}).sceneUnstable);
  }

  void cubeOnTableTop() {
    const SceneSpec table = loadShipped("scenes/table.json");
    QVERIFY(checkStability(compile(withCube(table, 1.7, 2.3))).stable);
    QVERIFY(!checkStability(compile(withCube(table, 1.9, 2.3))).stable);
    QVERIFY(checkStability(compile(withCube(table, -1.75, 2.3))).stable);
    QVERIFY(!checkStability(compile(withCube(table, -1.85, 2.3))).stable);
    // sunk 5 cm: a penetration of the top; lifted 5 cm: no contact with it
    const StaticsModel sunk = compile(withCube(table, 0, 2.25));
    QCOMPARE(int(sunk.penetrations.size()), 1);
    QVERIFY(std::abs(sunk.penetrations[0].depth - 0.05) < 1e-6);
    const StaticsModel lifted = compile(withCube(table, 0, 2.35));
    const int cube = lifted.findBody("cube");
    for (const auto& c : lifted.interfaces) QVERIFY(c.a != cube && c.b != cube);
  }

  void randomStacks() {
    // 200 seeded stacks of 2-5 boxes: every stable verdict balances each body to 1e-6 with forces inside
    // the pyramids; taking away the support of a stacked box always makes the stack unstable
    Rng rng(2024);
    int stableCount = 0;
    for (int trial = 0; trial < 200; ++trial) {
      SceneSpec s = groundScene(rng.uniform(0.2, 1.0));
      const int n = 2 + static_cast<int>(rng.below(4));
      double z = 0;
      Eigen::Vector2d centre(0, 0);
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d size(rng.uniform(0.5, 2.0), rng.uniform(0.5, 2.0), rng.uniform(0.2, 1.0));
        if (i > 0) centre += Eigen::Vector2d(rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6));
        s.bodies.push_back(
            box("b" + std::to_string(i), size, {centre.x(), centre.y(), z + size.z() / 2}, rng.uniform(0.5, 5.0)));
        z += size.z();
      }
      const StaticsModel m = compile(s);
      const StabilityReport r = checkStability(m);
      if (r.stable) {
        ++stableCount;
        QVERIFY2(r.maxResidual < 1e-6, qPrintable(QString("trial %1: residual %2").arg(trial).arg(r.maxResidual)));
        std::size_t k = 0;
        for (const auto& iface : m.interfaces) {
          for (const auto& c : iface.points) {
            const Eigen::Vector3d f = r.forces[k++];
            const double fn = f.dot(c.n_W);
            const double ft = (f - fn * c.n_W).norm();
            QVERIFY2(fn >= -1e-6, qPrintable(QString("trial %1: pulling contact force %2").arg(trial).arg(fn)));
            QVERIFY2(ft <= c.mu * fn + 1e-6,
                     qPrintable(QString("trial %1: friction %2 > μ %3").arg(trial).arg(ft).arg(c.mu * fn)));
          }
        }
      }
      // remove the box under a stacked box (or its support, the ground, for the lowest): always unstable
      const int removed = static_cast<int>(rng.below(static_cast<std::uint64_t>(n - 1))) + 1;  // body index ≥ 1
      SceneSpec broken = s;
      broken.bodies.erase(broken.bodies.begin() + removed);
      QVERIFY2(!checkStability(compile(broken)).stable,
               qPrintable(QString("trial %1 without b%2").arg(trial).arg(removed - 1)));
    }
    QVERIFY2(stableCount > 20 && stableCount < 200, qPrintable(QString::number(stableCount)));
  }

  void sceneFieldIsOnePipelineWithOneWording() {
    SceneSpec table = loadShipped("scenes/table.json");
    const StaticsModel m = compile(table);
    PointCloud cloud;  // the top's upper face, where the hand values are known
    for (int i = 0; i < 40; ++i) {
      cloud.points.push_back({-3 + 0.15 * i, 0, 2.3});
      cloud.normals.push_back(Eigen::Vector3d::UnitZ());
      cloud.bodyIds.push_back(m.findBody("top"));
    }
    SceneFieldOptions options;
    options.threads = 2;
    const SceneField field = sceneRobustnessField(m, cloud, options);
    QCOMPARE(field.engine, std::string("lp"));
    QCOMPARE(field.results.size(), cloud.size());
    const std::vector<double> values = field.values();
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      QCOMPARE(field.queries[i].e_W, Eigen::Vector3d(-Eigen::Vector3d::UnitZ()));  // the paper's push: into the face
      const double x = cloud.points[i].x();
      const double expected = std::abs(x) <= 0.9 ? kInf : g * 0.9 / (std::abs(x) - 0.9);
      QVERIFY2(expected == kInf ? values[i] == kInf : within(values[i], expected, 0.005),
               describe(values[i], expected));
    }
    options.push.kind = PushField::Kind::Fixed;
    options.push.direction = Eigen::Vector3d(1, 0, 0);
    QCOMPARE(sceneRobustnessField(m, cloud, options).queries[3].e_W, Eigen::Vector3d(1, 0, 0));

    auto message = [&](const SceneSpec& scene, const SceneFieldOptions& o) -> std::string {
      try {
        sceneRobustnessField(compile(scene), cloud, o);
      } catch (const SceneUnstable& e) {
        return e.what();
      } catch (const std::invalid_argument& e) {
        return std::string("invalid: ") + e.what();
      }
      return "no error";
    };
    SceneSpec floating = table;
    floating.bodies[static_cast<std::size_t>(floating.findBody("top"))].X_WB.position.z() += 1;
    SceneFieldOptions inward;
    QCOMPARE(message(floating, inward),
             std::string("the scene does not stand on its own (top cannot be balanced); robustness is undefined"));
    inward.unstableConsequence = "nothing can be placed on it";
    QCOMPARE(message(floating, inward),
             std::string("the scene does not stand on its own (top cannot be balanced); nothing can be placed on it"));
    QCOMPARE(sceneUnstableText("", "robustness is undefined"),
             std::string("the scene does not stand on its own; robustness is undefined"));
    // a caller that knows better skips the check: every value is then flagged by the engine itself
    inward.checkScene = false;
    for (const auto& r : sceneRobustnessField(compile(floating), cloud, inward).results) QVERIFY(r.sceneUnstable);
    SceneSpec sunk = table;
    sunk.bodies[static_cast<std::size_t>(sunk.findBody("top"))].X_WB.position.z() -= 0.15;
    QCOMPARE(message(sunk, SceneFieldOptions{}), std::string("bodies \"leg_left\" and \"top\" interpenetrate by 0.15 m "
                                                             "(penetration_tolerance 0.005 m); move them apart; "
                                                             "robustness is undefined"));
    SceneFieldOptions checkedLp;
    checkedLp.check = DecoupledOptions::Check::Flag;
    QCOMPARE(message(table, checkedLp),
             std::string("invalid: the lp engine is exact: a check applies to the decoupled engines only"));
    cloud = PointCloud();
    QCOMPARE(message(table, SceneFieldOptions{}), std::string("invalid: the scene has no movable body to sample"));
  }

  void fieldMatchesSingleQueriesAndCancels() {
    const SceneSpec table = loadShipped("scenes/table.json");
    const StaticsModel m = compile(table);
    auto engine = makeLimitAnalysisEngine(m);
    std::vector<RobustnessQuery> queries;
    for (int i = 0; i < 40; ++i)
      queries.push_back({m.findBody("top"), {-3 + 0.15 * i, 0, 2.3}, -Eigen::Vector3d::UnitZ()});
    NullProgress none;
    RobustnessFieldOptions two;
    two.threads = 2;
    RobustnessField robustnessField(*engine, two);
    const auto field = robustnessField.evaluate(queries, none);
    // a second evaluation on the same field (warm engines) gives the same numbers
    const auto again = robustnessField.evaluate(queries, none);
    for (std::size_t i = 0; i < field.size(); ++i)
      QVERIFY(field[i].value == again[i].value || within(field[i].value, again[i].value, 1e-9));
    for (std::size_t i = 0; i < queries.size(); ++i) {
      const double x = queries[i].p_W.x();
      const double expected = std::abs(x) <= 0.9 ? kInf : g * 0.9 / (std::abs(x) - 0.9);
      QVERIFY2(expected == kInf ? field[i].value == kInf : within(field[i].value, expected, 0.005),
               describe(field[i].value, expected));
    }
    struct CancelAtOnce : Progress {
      void report(double, const std::string&) override {}
      bool cancelled() const override { return true; }
    } cancel;
    bool threw = false;
    try {
      robustnessField.evaluate(queries, cancel);
    } catch (const Cancelled&) {
      threw = true;
    }
    QVERIFY(threw);
    const RobustnessSummary s = summarise({3, kInf, 1, kInf, 2});
    QCOMPARE(s.min, 1.0);
    QCOMPARE(s.median, 3.0);
    QCOMPARE(s.maxFinite, 3.0);
    QCOMPARE(s.infinite, std::size_t(2));
    QCOMPARE(summarise({1, kInf}).median, kInf);
  }
};

QTEST_GUILESS_MAIN(TestStatics)
#include "test_statics.moc"
