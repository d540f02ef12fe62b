// The expert planner and the dataset: mating poses, the scene truths of issue 5 on 800 placements per
// scene, re-validation, the robust variant's advantage, failure accounting.
#include <QtTest>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "poise/dataset.h"
#include "poise/file_io.h"
#include "poise/planner.h"
#include "poise/scene_io.h"
#include "test_support.h"

using namespace poise;
using poise::test::sourcePath;

namespace {

ObjectSpec cube() { return *loadObject(sourcePath("scenes/objects/cube.json")).value; }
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
    QVERIFY((X.orientation * na + np).norm() < 1e-12);         // opposing normals
    QVERIFY((X * a - p).norm() < 1e-12);                        // the points meet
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
    for (const char* s : {"table", "cantilever", "balance", "shelf"}) config.sceneFiles.push_back(sourcePath(std::string("scenes/") + s + ".json"));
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
        X.orientation = Eigen::Quaterniond(q[3].get<double>(), q[0].get<double>(), q[1].get<double>(), q[2].get<double>());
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
      if (std::abs(z - (0.3 + half)) < 1e-6 && std::abs(r.X_WO.position.x()) < 0.8 - half + 1e-6) ++inCavity;
      else if (std::abs(z - (1.3 + half)) < 1e-6) ++onWall;
    }
    QVERIFY2(inCavity >= 5, qPrintable(QString("%1 of 30 in the cavity").arg(inCavity)));
    QCOMPARE(inCavity + onWall, 30);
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
      threw = std::string(e.what()) == "the scene does not stand on its own (top cannot be balanced); nothing can be placed on it";
    }
    QVERIFY(threw);
  }
};

QTEST_GUILESS_MAIN(TestPlanner)
#include "test_planner.moc"
