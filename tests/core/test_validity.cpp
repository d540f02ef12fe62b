// Validity of cube placements on the benchmark scenes (docs/statics.md, docs/benchmark-scenes.md).
#include <QtTest>
#include <cmath>

#include "poise/placement/settle.h"
#include "poise/placement/validity.h"
#include "poise/scene/scene_io.h"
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
    // what follows from the penetration is said as a consequence, never as a contradiction
    for (std::size_t i = 1; i < sunk.reasons.size(); ++i)
      QVERIFY2(sunk.reasons[i].rfind("so ", 0) == 0, sunk.reasons[i].c_str());
    const ValidityReport deep = e.evaluate(at(0, 1.8), fast());  // the cube's middle at the top's underside
    QCOMPARE(deep.reasons.size(), std::size_t(3));
    QVERIFY(deep.reasons[0].rfind("penetrates top by ", 0) == 0);
    QCOMPARE(deep.reasons[1], std::string("so no resting contact: inside top, it meets no surface within the contact "
                                          "tolerance of 0.01 m"));
    QCOMPARE(deep.reasons[2], std::string("so unstable as placed: no contact forces balance cube"));
    // on the ground beside the table: stable, but the ground is no placement surface here
    const ValidityReport ground = e.evaluate(at(5, 0), fast());
    QVERIFY(ground.stable && ground.penetrationFree && !ground.inContact && !ground.valid);
    QCOMPARE(ground.reasons,
             std::vector<std::string>{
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
    for (double x : {-2.8, -1.0, 0.0, 1.5, 2.8})
      QVERIFY2(s.evaluate(at(x, 3.3), fast()).valid, qPrintable(QString::number(x)));
  }

  // settling along gravity (beyond the paper): shifts hand-computed from the scenes' dimensions
  void settleDropsAndLifts() {
    const PlacementEvaluator e = Fixture("scenes/table.json").evaluator();
    const SettleOptions o;  // max shift 0.1 m, clearance 0.1 mm
    // 5 cm above the top (z = 2.3): dropped by 5 cm less the clearance, then valid
    const SettleResult dropped = settleAlongGravity(e, at(1.7, 2.35), o);
    QVERIFY(dropped.settled);
    QCOMPARE(dropped.restingOn, std::string("top"));
    QVERIFY(std::abs(dropped.shift - (-0.05 + 1e-4)) < 1e-9);
    QVERIFY(std::abs(dropped.X_WO.position.z() - (2.3 + 1e-4 + a / 2)) < 1e-9);
    QCOMPARE(dropped.X_WO.position.x(), 1.7);
    QVERIFY(dropped.X_WO.orientation.isApprox(Eigen::Quaterniond::Identity()));
    QVERIFY(e.evaluate(dropped.X_WO, fast()).valid);
    // sunk 5 cm into the top: lifted by 5 cm plus the clearance
    const SettleResult lifted = settleAlongGravity(e, at(0, 2.25), o);
    QVERIFY(lifted.settled);
    QCOMPARE(lifted.restingOn, std::string("top"));
    QVERIFY(std::abs(lifted.shift - (0.05 + 1e-4)) < 1e-9);
    QVERIFY(e.evaluate(lifted.X_WO, fast()).valid);
    // rotated 45° about x, an edge lowest at a/√2 below the centre, 8 cm above the top: the edge lands
    Pose edge;
    edge.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitX()));
    edge.position = {0.5, 0, 2.3 + 0.08 + a / std::sqrt(2.0)};
    const SettleResult onEdge = settleAlongGravity(e, edge, o);
    QVERIFY(onEdge.settled);
    QVERIFY(std::abs(onEdge.shift - (-0.08 + 1e-4)) < 1e-9);
    QVERIFY(e.evaluate(onEdge.X_WO, fast()).inContact);
    // beside the table the first body below is the ground (settled; the placement stays invalid)
    const SettleResult ground = settleAlongGravity(e, at(5, 0.04), o);
    QVERIFY(ground.settled);
    QCOMPARE(ground.restingOn, std::string("ground"));
    QVERIFY(std::abs(ground.shift - (-0.04 + 1e-4)) < 1e-9);
    // 30 cm above the top is beyond the 10 cm limit: left where it is
    const SettleResult far = settleAlongGravity(e, at(0, 2.6), o);
    QVERIFY(!far.settled);
    QCOMPARE(far.shift, 0.0);
    QVERIFY(far.X_WO == at(0, 2.6));
    QVERIFY(far.restingOn.empty());
    SettleOptions wide;
    wide.maxShift = 0.5;
    QVERIFY(std::abs(settleAlongGravity(e, at(0, 2.6), wide).shift - (-0.3 + 1e-4)) < 1e-9);
  }

  void settleLevelsASmallTilt() {
    const PlacementEvaluator e = Fixture("scenes/table.json").evaluator();
    // tilted 5° about y, 3 cm above the top: it lands on its lowest edge (+x side) and turns about it until
    // its bottom face is flush — the centre moves by (a/2)(cos θ − sin θ − 1) in x
    const double theta = 5 * M_PI / 180;
    Pose tilted;
    tilted.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitY()));
    const double lowest = (a / 2) * (std::sin(theta) + std::cos(theta));
    tilted.position = {0.4, 0.2, 2.3 + 0.03 + lowest};
    QVERIFY(!e.evaluate(settleAlongGravity(e, tilted, SettleOptions{0.1, 1e-4, 0}).X_WO, fast()).stable);  // on an edge
    const SettleResult r = settleAlongGravity(e, tilted);
    QVERIFY(r.settled);
    QCOMPARE(r.restingOn, std::string("top"));
    QVERIFY(std::abs(r.levelledDegrees - 5) < 1e-9);
    QVERIFY(r.X_WO.orientation.angularDistance(Eigen::Quaterniond::Identity()) < 1e-9);
    QVERIFY(std::abs(r.X_WO.position.x() - (0.4 + (a / 2) * (std::cos(theta) - std::sin(theta) - 1))) < 1e-9);
    QVERIFY(std::abs(r.X_WO.position.y() - 0.2) < 1e-9);
    QVERIFY(std::abs(r.X_WO.position.z() - (2.3 + 1e-4 + a / 2)) < 1e-9);
    QVERIFY(std::abs(r.shift - (r.X_WO.position.z() - tilted.position.z())) < 1e-12);
    const ValidityReport flush = e.evaluate(r.X_WO, fast());
    QVERIFY(flush.valid);
    // 15° is beyond the default 10°: dropped onto its edge only, and unstable there
    Pose steep = tilted;
    steep.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(15 * M_PI / 180, Eigen::Vector3d::UnitY()));
    const SettleResult s = settleAlongGravity(e, steep);
    QVERIFY(s.settled);
    QCOMPARE(s.levelledDegrees, 0.0);
    QVERIFY(s.X_WO.orientation.isApprox(steep.orientation));
    QVERIFY(!e.evaluate(s.X_WO, fast()).stable);
  }

  void settleLevelsOverASupportsEdge() {
    // overhanging the table top's +y edge (y = 1.5) by 10 cm, tilted 5° about x with its +y side down:
    // it lands on that edge (the top's and its side face's planes both hold the contact) and, its centre
    // of mass over the top, falls flat onto the top about it
    const PlacementEvaluator e = Fixture("scenes/table.json").evaluator();
    const double theta = -5 * M_PI / 180;
    Pose tilted;
    tilted.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitX()));
    tilted.position = {0.4, 1.5 + 0.1 - a / 2, 2.3 + 0.03 + a / 2};
    const SettleResult onEdge = settleAlongGravity(e, tilted, SettleOptions{0.1, 1e-4, 0});  // not levelled
    QVERIFY(onEdge.settled);
    QVERIFY(!e.evaluate(onEdge.X_WO, fast()).stable);
    const SettleResult r = settleAlongGravity(e, tilted);
    QVERIFY(r.settled);
    QCOMPARE(r.restingOn, std::string("top"));
    QVERIFY(std::abs(r.levelledDegrees - 5) < 1e-9);
    QVERIFY(r.X_WO.orientation.angularDistance(Eigen::Quaterniond::Identity()) < 1e-9);
    QVERIFY(std::abs(r.X_WO.position.z() - (2.3 + 1e-4 + a / 2)) < 1e-9);
    QCOMPARE(r.X_WO.position.x(), 0.4);  // turned about an axis along the edge (x)
    QVERIFY(std::abs(r.X_WO.position.y() - tilted.position.y()) < 0.06);
    QVERIFY(e.evaluate(r.X_WO, fast()).valid);
    // its centre 10 cm beyond the edge: it would fall off; levelled onto the top it is unstable there
    Pose beyond = tilted;
    beyond.position.y() = 1.5 + 0.1;
    const SettleResult off = settleAlongGravity(e, beyond);
    QVERIFY(off.settled);
    QVERIFY(std::abs(off.levelledDegrees - 5) < 1e-9);
    QVERIFY(!e.evaluate(off.X_WO, fast()).stable);
  }

  void settleLiftsThroughABodyAbove() {
    // on Balance's lower slab (top z = 1.8) the upper slab is only 1.0 m above the 1.26 m cube: lifting
    // out of it means resting on top of the upper slab (z = 3.1), 1.3 m up
    const PlacementEvaluator e = Fixture("scenes/balance.json").evaluator();
    QVERIFY(!settleAlongGravity(e, at(1.5, 1.8)).settled);
    SettleOptions wide;
    wide.maxShift = 2;
    const SettleResult r = settleAlongGravity(e, at(1.5, 1.8), wide);
    QVERIFY(r.settled);
    QCOMPARE(r.restingOn, std::string("upper_slab"));
    QVERIFY(std::abs(r.shift - (1.3 + 1e-4)) < 1e-9);
    QVERIFY(e.evaluate(r.X_WO, fast()).penetrationFree);
  }

  void settleSlidesDownAWallItLeansOn() {
    // Shelf's right side (x 2.8 … 3.2, up to z = 3): a cube on the ground outside it, overlapping it by
    // 1 mm (inside the 5 mm tolerance) and 3 cm up, drops to the ground beside it instead of climbing it
    const PlacementEvaluator e = Fixture("scenes/shelf.json").evaluator();
    Pose leaning = at(3.2 + a / 2 - 0.001, 0.03);
    const SettleResult r = settleAlongGravity(e, leaning);
    QVERIFY(r.settled);
    QCOMPARE(r.restingOn, std::string("ground"));
    QVERIFY(std::abs(r.shift - (-0.03 + 1e-4)) < 1e-9);
    // 1 cm into the wall is a penetration: lifting out of it is beyond the limit, so it stays
    QVERIFY(!settleAlongGravity(e, at(3.2 + a / 2 - 0.01, 0.03)).settled);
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
