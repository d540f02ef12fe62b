// Validity of cube placements on the benchmark scenes (STATICS.md, SCENES.md).
#include <QtTest>
#include <cmath>

#include "poise/scene_io.h"
#include "poise/validity.h"
#include "test_support.h"

using namespace poise;
using poise::test::sourcePath;

namespace {

struct Fixture {
  SceneSpec scene;
  ObjectSpec cube;
  explicit Fixture(const char* file) {
    auto s = loadScene(sourcePath(file));
    auto c = loadObject(sourcePath("scenes/objects/cube.json"));
    if (!s.ok() || !c.ok()) throw std::runtime_error(s.diagnostics.format() + c.diagnostics.format());
    scene = *s.value;
    cube = *c.value;
  }
  PlacementEvaluator evaluator() const { return PlacementEvaluator(scene, cube.body, cube.baseDirectory); }
};

const double a = std::cbrt(2.0);

Pose at(double x, double zBottom, double y = 0) {
  Pose p;
  p.position = {x, y, zBottom + a / 2};
  return p;
}

ValidityOptions fast() {
  ValidityOptions o;
  o.computeRobustness = false;
  return o;
}

}  // namespace

class TestValidity : public QObject {
  Q_OBJECT
 private Q_SLOTS:
  void cubeOnTableTop() {
    const PlacementEvaluator e = Fixture("scenes/table.json").evaluator();
    const ValidityReport ok = e.evaluate(at(1.7, 2.3));
    QVERIFY(ok.valid && ok.penetrationFree && ok.inContact && ok.stable);
    QVERIFY(ok.reasons.empty());
    QCOMPARE(ok.contactBodies, std::vector<std::string>{"top"});
    QVERIFY(ok.robustnessComputed);
    QVERIFY(ok.minRobustness > 0 && ok.minRobustness < ok.medianRobustness);
    const ValidityReport tips = e.evaluate(at(1.9, 2.3), fast());
    QVERIFY(!tips.valid && tips.penetrationFree && tips.inContact && !tips.stable);
    QCOMPARE(tips.reasons, std::vector<std::string>{"unstable: no contact forces balance cube"});
    QVERIFY(!tips.robustnessComputed);
  }

  void liftedSunkAndOnTheGround() {
    const PlacementEvaluator e = Fixture("scenes/table.json").evaluator();
    const ValidityReport lifted = e.evaluate(at(0, 2.35), fast());
    QVERIFY(!lifted.valid && lifted.penetrationFree && !lifted.inContact && !lifted.stable);
    QCOMPARE(lifted.reasons, (std::vector<std::string>{"not in contact: no body within the contact tolerance of 0.01 m",
                                                       "unstable: no contact forces balance cube"}));
    const ValidityReport sunk = e.evaluate(at(0, 2.25), fast());
    QVERIFY(!sunk.valid && !sunk.penetrationFree);
    QCOMPARE(sunk.penetratedBody, std::string("top"));
    QVERIFY(std::abs(sunk.maxPenetration - 0.05) < 1e-6);
    QCOMPARE(sunk.reasons.front(), std::string("penetrates top by 0.05 m (tolerance 0.005 m)"));
    // on the ground beside the table: stable, but the ground is no placement surface here
    const ValidityReport ground = e.evaluate(at(5, 0), fast());
    QVERIFY(ground.stable && ground.penetrationFree && !ground.inContact && !ground.valid);
    QCOMPARE(ground.reasons, std::vector<std::string>{
                                 "not in contact with a movable body: touches only fixed bodies (placement_on_fixed is false)"});
  }

  void balanceGapAndUpperSlab() {
    const PlacementEvaluator e = Fixture("scenes/balance.json").evaluator();
    // on the lower slab, outside the pivot: the upper slab is only 1.0 m above
    const ValidityReport gap = e.evaluate(at(1.5, 1.8), fast());
    QVERIFY(!gap.penetrationFree && !gap.valid);
    QCOMPARE(gap.penetratedBody, std::string("upper_slab"));
    QVERIFY(std::abs(gap.maxPenetration - (a - 1.0)) < 1e-6);
    // upper slab: stable iff |x| <= 0.6
    QVERIFY(e.evaluate(at(0.55, 3.1), fast()).valid);
    QVERIFY(!e.evaluate(at(0.65, 3.1), fast()).stable);
  }

  void cantileverBeamAndShelf() {
    const PlacementEvaluator c = Fixture("scenes/cantilever.json").evaluator();
    QVERIFY(c.evaluate(at(2.95, 2.3), fast()).valid);
    QVERIFY(!c.evaluate(at(3.05, 2.3), fast()).stable);
    const PlacementEvaluator s = Fixture("scenes/shelf.json").evaluator();
    for (double x : {-2.8, -1.0, 0.0, 1.5, 2.8}) QVERIFY2(s.evaluate(at(x, 3.3), fast()).valid, qPrintable(QString::number(x)));
  }

  void robustnessAfterPlacingIsSeeded() {
    const PlacementEvaluator e = Fixture("scenes/shelf.json").evaluator();
    ValidityOptions o;
    o.robustnessPoints = 256;
    o.seed = 3;
    const ValidityReport r1 = e.evaluate(at(0, 3.3), o), r2 = e.evaluate(at(0, 3.3), o);
    QVERIFY(r1.robustnessComputed);
    QCOMPARE(r1.minRobustness, r2.minRobustness);
    QCOMPARE(r1.medianRobustness, r2.medianRobustness);
    QVERIFY(std::isinf(r1.medianRobustness) || r1.medianRobustness > r1.minRobustness);
  }
};

QTEST_GUILESS_MAIN(TestValidity)
#include "test_validity.moc"
