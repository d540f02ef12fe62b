// The expert planner and the dataset: mating poses, the scene truths of issue 5 on 800 placements per
// scene, re-validation, the robust variant's advantage, failure accounting.
#include <QtTest>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "poise/base/file_io.h"
#include "poise/placement/dataset.h"
#include "poise/placement/planner.h"
#include "poise/placement/settle.h"
#include "poise/scene/scene_io.h"
#include "test_support.h"

using namespace poise;
using poise::test::sourcePath;

namespace {

ObjectSpec cube() { return *loadObject(sourcePath("scenes/objects/cube.json")).value; }
Pose at(double x, double y, double z, const Eigen::Quaterniond& q = Eigen::Quaterniond::Identity()) {
  Pose X;
  X.position = {x, y, z};
  X.orientation = q;
  return X;
}
ObjectSpec object(const char* name) {
  return *loadObject(sourcePath(std::string("scenes/objects/") + name + ".json")).value;
}
SceneSpec scene(const char* name) { return *loadScene(sourcePath(std::string("scenes/") + name + ".json")).value; }

double meanIterations(const Planner& planner, int runs) {
  double total = 0;
  for (int s = 0; s < runs; ++s) {
    Rng rng(static_cast<std::uint64_t>(s));
    total += planner.plan(rng).iterations;
  }
  return total / runs;
}

}  // namespace

class TestPlanner : public QObject {
  Q_OBJECT
 private Q_SLOTS:
  void matePoseOpposesNormalsAndAlignsDirections() {
    // cube bottom centre onto a table point: upright, lifted by half the edge
    Pose X = Planner::matePose({0, 0, -0.5}, {0, 0, -1}, {0, 0, 0.5}, {1, 2, 3}, {0, 0, 1}, {2, 2, 3});
    QVERIFY((X.position - Eigen::Vector3d(1, 2, 3.5)).norm() < 1e-12);
    QVERIFY(X.orientation.angularDistance(Eigen::Quaterniond::Identity()) < 1e-12);
    // a side point onto a floor point, the in-plane direction a→b turned along p→q
    const Eigen::Vector3d a(-0.5, 0, 0), na(-1, 0, 0), b(0.5, 0.3, 0.1), p(0, 0, 1), np(0, 0, 1), q(0, 1, 1);
    X = Planner::matePose(a, na, b, p, np, q);
    QVERIFY((X.orientation * na + np).norm() < 1e-12);  // opposing normals
    QVERIFY((X * a - p).norm() < 1e-12);                // the points meet
    Eigen::Vector3d d = X.orientation * (b - a);
    d -= d.dot(np) * np;
    QVERIFY(d.normalized().dot((q - p).normalized()) > 1 - 1e-12);  // a→b along p→q
    const auto v = poseVector(X);
    const Eigen::Matrix3d R = X.orientation.toRotationMatrix();
    QCOMPARE(v[0], X.position.x());
    QCOMPARE(v[3], R(0, 0));
    QCOMPARE(v[8], R(2, 1));
  }

  void sceneTruthsOn800PlacementsEach() {
    QTemporaryDir dir;
    DatasetConfig config;
    for (const char* s : {"table", "cantilever", "balance", "shelf"})
      config.sceneFiles.push_back(sourcePath(std::string("scenes/") + s + ".json"));
    config.objectFile = sourcePath("scenes/objects/cube.json");
    config.perScene = 800;
    config.seed = 11;
    NullProgress quiet;
    const DatasetRunSummary summary = generateDataset(config, dir.path().toStdString(), {}, quiet, 2);
    QVERIFY(summary.complete);
    QCOMPARE(summary.unitsTotal, 64);
    std::map<std::string, std::vector<nlohmann::json>> byScene;
    const std::string text = readFile(dir.path().toStdString() + "/placements.jsonl");
    for (std::size_t start = 0; start < text.size();) {
      const auto eol = text.find('\n', start);
      const auto p = nlohmann::json::parse(text.substr(start, eol - start));
      byScene[p["scene"].get<std::string>()].push_back(p);
      start = eol + 1;
    }
    QCOMPARE(int(byScene.size()), 4);
    for (auto& [name, placements] : byScene) {
      QCOMPARE(int(placements.size()), 800);
      // every placement re-validates with an independent evaluator
      const PlacementEvaluator check(scene(name.c_str()), cube().body, cube().baseDirectory);
      ValidityOptions fast;
      fast.computeRobustness = false;
      for (const auto& p : placements) {
        Pose X;
        const auto& pos = p["position"];
        const auto& q = p["quaternion"];
        X.position = Eigen::Vector3d(pos[0].get<double>(), pos[1].get<double>(), pos[2].get<double>());
        X.orientation =
            Eigen::Quaterniond(q[3].get<double>(), q[0].get<double>(), q[1].get<double>(), q[2].get<double>());
        QVERIFY2(check.evaluate(X, fast).valid, qPrintable(QString::fromStdString(name + " " + p.dump())));
      }
    }
    for (const auto& p : byScene["table"]) {
      QCOMPARE(p["support"].get<std::string>(), std::string("top"));
      QVERIFY(std::abs(p["position"][0].get<double>()) <= 1.8 + 1e-9);
    }
    for (const auto& p : byScene["balance"]) {
      QCOMPARE(p["support"].get<std::string>(), std::string("upper_slab"));
      QVERIFY(std::abs(p["position"][0].get<double>()) <= 0.6 + 1e-9);
    }
    int onBeam = 0;
    for (const auto& p : byScene["cantilever"]) {
      const std::string support = p["support"].get<std::string>();
      QVERIFY2((support == "beam" && p["position"][0].get<double>() <= 3.0 + 1e-9) || support == "counterweight",
               p.dump().c_str());
      onBeam += support == "beam";
    }
    QVERIFY(onBeam > 0);  // both modes appear
    // shelf: the placements cover at least 80 % of the top's length in 0.5 m bins (manifest figure)
    const auto manifest = nlohmann::json::parse(readFile(dir.path().toStdString() + "/manifest.json"));
    double shelfCoverage = -1;
    for (const auto& s : manifest["scenes"]) {
      if (s["name"] != "shelf") continue;
      for (const auto& c : s["coverage"]) {
        if (c["support"] == "top") shelfCoverage = c["coverage"].get<double>();
      }
    }
    QVERIFY2(shelfCoverage >= 0.8, qPrintable(QString::number(shelfCoverage)));
    QCOMPARE(manifest["counts"]["placements"].get<int>(), 3200);
  }

  void robustVariantNeedsFewerIterations() {
    // the planner paper's claim, on fixed seeds (a count, not a timing)
    for (const char* name : {"table", "balance", "shelf"}) {
      PlannerOptions robust, uniform;
      uniform.variant = PlannerOptions::Variant::Uniform;
      const double r = meanIterations(Planner(scene(name), cube(), robust), 100);
      const double u = meanIterations(Planner(scene(name), cube(), uniform), 100);
      QVERIFY2(r < u, qPrintable(QString("%1: robust %2, uniform %3").arg(name).arg(r).arg(u)));
    }
  }

  void placementsInsideTheCradlesCavity() {
    // scenes/cradle.json: a compound U; the cube fits between its walls (base top z = 0.3) or rests on a wall
    // (top z = 1.3). Its convex hull would fill the cavity: every placement there would penetrate it
    const Planner planner(scene("cradle"), cube(), PlannerOptions{});
    const double half = 1.2599210498948732 / 2;
    int inCavity = 0, onWall = 0;
    for (std::uint64_t s = 0; s < 30; ++s) {
      Rng rng(100 + s);
      const PlanResult r = planner.plan(rng);
      QVERIFY(r.success);
      QVERIFY(r.report.valid);
      const double z = r.X_WO.position.z();
      if (std::abs(z - (0.3 + half)) < 1e-6 && std::abs(r.X_WO.position.x()) < 0.8 - half + 1e-6)
        ++inCavity;
      else if (std::abs(z - (1.3 + half)) < 1e-6)
        ++onWall;
    }
    QVERIFY2(inCavity >= 5, qPrintable(QString("%1 of 30 in the cavity").arg(inCavity)));
    QCOMPARE(inCavity + onWall, 30);
  }

  void compoundObjectMeetsTheScenePartByPart() {
    // scenes/objects/bracket.json: an L of a 1.2 x 1.0 x 0.3 foot (z in [-0.6, -0.3]) and a 0.3 x 1.0 x 0.9 post
    // (x in [-0.6, -0.3]); centre of mass at x = z = (0.27 * -0.45 + 0.36 * 0 ...) = -0.1215 / 0.63 by hand
    const ObjectSpec bracket = object("bracket");
    const PlacementEvaluator e(scene("table"), bracket.body, bracket.baseDirectory);
    const double com = (0.27 * -0.45) / 0.63;
    QVERIFY(std::abs(e.objectGeometry().mass.centerOfMass.x() - com) < 1e-12);
    QVERIFY(std::abs(e.objectGeometry().mass.centerOfMass.z() - (0.36 * -0.45 + 0.27 * 0.15) / 0.63) < 1e-12);
    QCOMPARE(e.objectSolids_B().size(), std::size_t(2));
    // on its foot on the table's top (z = 2.3): valid, one interface, the foot's four corners
    ValidityOptions quick;
    quick.computeRobustness = false;
    ValidityReport r = e.evaluate(at(0, 0, 2.9), quick);
    QVERIFY2(r.valid, r.reasons.empty() ? "" : r.reasons.front().c_str());
    StaticsModel m = e.placedModel(at(0, 0, 2.9));
    int objectInterfaces = 0;
    for (const auto& c : m.interfaces)
      objectInterfaces += c.b == static_cast<int>(m.bodies.size()) - 1 || c.a == static_cast<int>(m.bodies.size()) - 1;
    QCOMPARE(objectInterfaces, 1);
    // on the post's back (x = -0.6 down, turned +90 deg about y): the foot's end and the post's back lie in
    // one plane, two touching parts: two interfaces, stable (the centre of mass, z = -0.193, lies over them)
    const Eigen::Quaterniond down(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY()));  // body x -> world z
    QVERIFY((down * Eigen::Vector3d(-1, 0, 0) - Eigen::Vector3d(0, 0, -1)).norm() < 1e-12);
    r = e.evaluate(at(0, 0, 2.9, down), quick);
    QVERIFY2(r.valid, r.reasons.empty() ? "" : r.reasons.front().c_str());
    m = e.placedModel(at(0, 0, 2.9, down));
    objectInterfaces = 0;
    for (const auto& c : m.interfaces)
      objectInterfaces += c.b == static_cast<int>(m.bodies.size()) - 1 || c.a == static_cast<int>(m.bodies.size()) - 1;
    QCOMPARE(objectInterfaces, 2);
    // upside down on the post's end (x in [-0.6, -0.3] after the half turn about x, centre of mass at
    // x = -0.193 beside it): it tips
    const Eigen::Quaterniond flipped(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
    r = e.evaluate(at(0, 0, 2.9, flipped), quick);
    QVERIFY(r.penetrationFree && r.inContact && !r.stable);
    // clearance part by part: 10 cm above the top, the gap is the foot's 0.1
    PoseClearance c = e.clearance(at(0, 0, 3.0));
    QVERIFY(std::abs(c.gap - 0.1) < 1e-9 && c.penetration == 0);
    // turned half about z (the post at x in [0.3, 0.6], the cavity open towards -x) with the top's edge
    // (x = 3, z in [2.0, 2.3]) inside the cavity: the post 5 cm beyond the edge, the foot 10 cm below the
    // top; the L's hull would hold the edge
    const Pose around = at(2.75, 0, 2.2, Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ())));
    c = e.clearance(around);
    QVERIFY2(c.penetration == 0 && std::abs(c.gap - 0.05) < 1e-9, qPrintable(QString::number(c.gap)));
    QCOMPARE(c.nearest, std::string("top"));
    const ConvexPolyhedron hull_W = e.objectHull_B().transformed(around.isometry());
    QVERIFY(hull_W.signedPlaneDistance({2.9, 0, 2.15}) < 0);  // a point of the top inside the hull
  }

  void compoundObjectSettlesAndIsPlanned() {
    const ObjectSpec bracket = object("bracket");
    const Planner planner(scene("table"), bracket, PlannerOptions{});
    // 4 cm above the top and tilted 3 deg: drops onto the foot's lowest corner, levels onto the foot, valid
    const Pose tilted =
        at(0.5, 0, 2.94, Eigen::Quaterniond(Eigen::AngleAxisd(3 * M_PI / 180, Eigen::Vector3d::UnitX())));
    const SettleResult s = settleAlongGravity(planner.evaluator(), tilted, SettleOptions{});
    QVERIFY(s.settled);
    QCOMPARE(s.restingOn, std::string("top"));
    QVERIFY(std::abs(s.levelledDegrees - 3) < 1e-6);
    QVERIFY2(std::abs(s.X_WO.position.z() - 2.9 - SettleOptions{}.clearance) < 1e-6,
             qPrintable(QString::number(s.X_WO.position.z())));
    ValidityOptions quick;
    quick.computeRobustness = false;
    QVERIFY(planner.evaluator().evaluate(s.X_WO, quick).valid);
    // the planner finds valid placements of it, on the foot, on the post's back or standing on a side
    for (std::uint64_t seed = 0; seed < 10; ++seed) {
      Rng rng(seed);
      const PlanResult r = planner.plan(rng);
      QVERIFY(r.success && r.report.valid);
    }
  }

  void failuresAreCounted() {
    PlannerOptions few;
    few.maxIterations = 3;
    few.variant = PlannerOptions::Variant::Uniform;
    const Planner planner(scene("balance"), cube(), few);
    int failures = 0;
    for (std::uint64_t s = 0; s < 30; ++s) {
      Rng rng(s);
      const PlanResult r = planner.plan(rng);
      if (r.success) continue;
      ++failures;
      QCOMPARE(r.iterations, 3);
      QVERIFY(r.penetrating + r.noContact + r.unstable >= 3);
      QVERIFY(!r.report.valid);
    }
    QVERIFY(failures > 0);
    // an unstable scene is refused up front
    SceneSpec table = scene("table");
    table.bodies.erase(table.bodies.begin() + table.findBody("leg_right"));
    bool threw = false;
    try {
      Planner p(table, cube());
    } catch (const SceneUnstable& e) {
      threw = std::string(e.what()) ==
              "the scene does not stand on its own (top cannot be balanced); nothing can be placed on it";
    }
    QVERIFY(threw);
  }
};

QTEST_GUILESS_MAIN(TestPlanner)
#include "test_planner.moc"
