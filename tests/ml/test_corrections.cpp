// Poise's corrections of the clean estimate (docs/model.md, beyond the paper): the chain, the contact step and
// the drop, the level, support and load steps, each by hand.
#include <QtTest>
#include <array>
#include <cmath>
#include "cpu_kernels.h"  // core/ml's private few-row kernels (plain floats)
#include "ml_fixtures.h"
#include "poise/base/random.h"
#include "poise/ml/corrections.h"
#include "poise/ml/diffusion_model.h"
#include "poise/ml/diffusion_schedule.h"
#include "poise/ml/guidance.h"
#include "poise/ml/observation.h"
#include "poise/ml/parallel.h"
#include "poise/ml/pose_representation.h"
#include "poise/ml/sampler_config.h"
#include "poise/placement/planner.h"
#include "poise/scene/scene_io.h"
#include "test_support.h"
using namespace poise;
using namespace poise::ml;
using namespace poise::ml::test_fixtures;

class TestCorrections : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  // the corrections as the sampler applies them: the chain holds those a preset switches on, in their
  // order, and moves a candidate given in normalised units by what the loss measures in metres
  void correctionChainHoldsThePresetsCorrectionsInOrder() {
    const std::vector<ConvexPlanes> bodies{boxPlanes({-1, -1, 0}, {1, 1, 1})};
    std::vector<Eigen::Vector3d> op, on;
    cubeCorners(op, on);
    const std::vector<Eigen::Vector3d> sp{{0, 0, 1}}, sn{{0, 0, 1}};
    const std::vector<double> R{10};
    const SamplerConfig poise, paper = SamplerConfig::preset("paper");
    const GuidanceLoss loss(sp, sn, R, op, on, poise.guidanceOptions, bodies);
    QCOMPARE(CorrectionChain(loss, poise.guidanceOptions).keys(),
             (std::vector<std::string>{"contact_step", "level_step", "support_step", "load_step"}));
    QVERIFY(CorrectionChain(loss, paper.guidanceOptions).empty());
    QVERIFY(CorrectionChain(loss, poise.withoutCorrections().guidanceOptions).empty());
    // the contact step alone: 3 cm above the top, position scale 2 m; down to 1 mm above it
    GuidanceOptions contact;
    contact.contactStep = 1;
    const GuidanceLoss touching(sp, sn, R, op, on, contact, bodies);
    const CorrectionChain chain(touching, contact);
    QCOMPARE(chain.keys(), std::vector<std::string>{"contact_step"});
    Vector9d v = toVector9(Pose{Eigen::Vector3d(0.85, 0, 1.13), Eigen::Quaterniond::Identity()});
    v.head<3>() /= 2;
    chain.apply(v, 2);
    QVERIFY(std::abs(2 * v[2] - 1.101) < 1e-12);
    QVERIFY(std::abs(2 * v[0] - 0.85) < 1e-15);
    // on its support already: a second pass leaves it there
    const Vector9d settled = v;
    chain.apply(v, 2);
    QVERIFY((v - settled).norm() < 1e-12);
  }

  // beyond the paper: the contact step. A table top (box 2 × 2 × 1 m, top face z = 1) and beside it a wall
  // (x from 1.02 m) whose side face is nearer to the object than the top but faces sideways; the object is
  // the eight corners of a 0.2 m cube. The step moves the position along the top's normal by
  // contactStep · (target − gap), the gap that of the lowest corner; never sideways towards the wall.
  void contactStepClosesTheGapToTheSupportBelow() {
    const std::vector<ConvexPlanes> bodies{boxPlanes({-1, -1, 0}, {1, 1, 1}), boxPlanes({1.02, -1, 0}, {1.2, 1, 3})};
    std::vector<Eigen::Vector3d> op, on;
    cubeCorners(op, on);
    const std::vector<Eigen::Vector3d> sp{{0, 0, 1}}, sn{{0, 0, 1}};
    const std::vector<double> R{10};
    GuidanceOptions o;
    const auto at = [](double z) {
      return toVector9(Pose{Eigen::Vector3d(0.85, 0, z), Eigen::Quaterniond::Identity()});
    };
    QCOMPARE(GuidanceLoss(sp, sn, R, op, on, o, bodies).contactMove(at(1.13)), Eigen::Vector3d::Zero());  // off
    o.contactStep = 1;
    const GuidanceLoss full(sp, sn, R, op, on, o, bodies);
    // 3 cm above the top: down by 3 cm less the 1 mm target
    QVERIFY((full.contactMove(at(1.13)) - Eigen::Vector3d(0, 0, -0.029)).norm() < 1e-12);
    // 3 mm inside: up by 4 mm
    QVERIFY((full.contactMove(at(1.097)) - Eigen::Vector3d(0, 0, 0.004)).norm() < 1e-12);
    // beyond the 10 cm gate: no move
    QCOMPARE(full.contactMove(at(1.3)), Eigen::Vector3d::Zero());
    // half a step moves half as far; no bodies, no move
    o.contactStep = 0.5;
    QVERIFY((GuidanceLoss(sp, sn, R, op, on, o, bodies).contactMove(at(1.13)) - Eigen::Vector3d(0, 0, -0.0145)).norm() <
            1e-12);
    QCOMPARE(GuidanceLoss(sp, sn, R, op, on, o).contactMove(at(1.13)), Eigen::Vector3d::Zero());
    // tilted by 10° about y: the lowest corner sets the gap
    Pose tilted{Eigen::Vector3d(0.5, 0, 1.2),
                Eigen::Quaterniond(Eigen::AngleAxisd(10 * M_PI / 180, Eigen::Vector3d::UnitY()))};
    double lowest = 1e9;
    for (const auto& p : op) lowest = std::min(lowest, (tilted.orientation * p + tilted.position).z());
    o.contactStep = 1;
    const Eigen::Vector3d m = GuidanceLoss(sp, sn, R, op, on, o, bodies).contactMove(toVector9(tilted));
    QVERIFY2(std::abs(m.z() - (0.001 - (lowest - 1))) < 1e-12 && m.head<2>().norm() == 0,
             qPrintable(QString::number(m.z())));
    // over the table's edge, 5 cm into its top: the corners at x = 0.97 lie nearer its side (3 cm) than its top
    // (5 cm) and still count, their way out is up; those at x = 1.17 are inside the wall, 2 m below its top
    // (deeper than the gate), and do not: up by 5.1 cm
    const Eigen::Vector3d edge =
        GuidanceLoss(sp, sn, R, op, on, o, bodies)
            .contactMove(toVector9(Pose{Eigen::Vector3d(1.07, 0, 1.05), Eigen::Quaterniond::Identity()}));
    QVERIFY2((edge - Eigen::Vector3d(0, 0, 0.051)).norm() < 1e-12, qPrintable(QString::number(edge.z())));
    // beside the wall and above its top, over neither: its nearest corner is 5 cm out of the side and 7 cm
    // above the top's plane, but over an edge, not the face: no support
    const Pose beside{Eigen::Vector3d(1.35, 0, 3.17), Eigen::Quaterniond::Identity()};
    QCOMPARE(GuidanceLoss(sp, sn, R, op, on, o, bodies).contactMove(toVector9(beside)), Eigen::Vector3d::Zero());
  }

  // the drop: a table top at z = 1 for |x|, |y| <= 1 and a wall at x in [1.02, 1.4] up to z = 3; a 0.2 m cube whose
  // bottom hangs 1.4 m above the top, beyond the contact gate, is lowered onto it when the drop reaches that far, onto
  // the wall's top when above the wall, and not at all beside them
  void dropLowersAFloatingCandidateOntoTheFaceBelow() {
    const std::vector<ConvexPlanes> bodies{boxPlanes({-1, -1, 0}, {1, 1, 1}), boxPlanes({1.02, -1, 0}, {1.4, 1, 3})};
    std::vector<Eigen::Vector3d> op, on;
    cubeCorners(op, on);
    const std::vector<Eigen::Vector3d> sp{{0, 0, 1}}, sn{{0, 0, 1}};
    const std::vector<double> R{10};
    const auto at = [](double x, double z) {
      return toVector9(Pose{Eigen::Vector3d(x, 0, z), Eigen::Quaterniond::Identity()});
    };
    GuidanceOptions o;
    o.contactStep = 1;
    QCOMPARE(GuidanceLoss(sp, sn, R, op, on, o, bodies).contactMove(at(0.5, 2.5)), Eigen::Vector3d::Zero());  // off
    o.dropGate = 3;
    const GuidanceLoss drop(sp, sn, R, op, on, o, bodies);
    QVERIFY((drop.contactMove(at(0.5, 2.5)) - Eigen::Vector3d(0, 0, 0.001 - 1.4)).norm() < 1e-12);
    // over the table's edge, the corners at x = 1.01 above the 2 cm gap: the others land on the top
    QVERIFY((drop.contactMove(at(0.91, 2.5)) - Eigen::Vector3d(0, 0, 0.001 - 1.4)).norm() < 1e-12);
    // above the wall: onto its top at z = 3, 0.4 m below the bottom
    QVERIFY((drop.contactMove(at(1.2, 3.5)) - Eigen::Vector3d(0, 0, 0.001 - 0.4)).norm() < 1e-12);
    // beside everything, below the wall's top beside it, and within the gate (the contact step itself)
    QCOMPARE(drop.contactMove(at(3, 2.5)), Eigen::Vector3d::Zero());
    QCOMPARE(drop.contactMove(at(1.6, 2.5)), Eigen::Vector3d::Zero());
    QVERIFY((drop.contactMove(at(0.5, 1.13)) - Eigen::Vector3d(0, 0, -0.029)).norm() < 1e-12);
    // a drop gate of 1 m does not reach the top; half a step drops half as far
    o.dropGate = 1;
    QCOMPARE(GuidanceLoss(sp, sn, R, op, on, o, bodies).contactMove(at(0.5, 2.5)), Eigen::Vector3d::Zero());
    o.dropGate = 3;
    o.contactStep = 0.5;
    QVERIFY((GuidanceLoss(sp, sn, R, op, on, o, bodies).contactMove(at(0.5, 2.5)) -
             Eigen::Vector3d(0, 0, 0.5 * (0.001 - 1.4)))
                .norm() < 1e-12);
  }

  // the load step on the benchmark scenes' load paths (sceneInputFrom), by hand with the cube (1 kg, edge
  // 2^(1/3) m) 1 mm above its support. Balance: the upper slab (1 kg, centre x = 0) rests on the pivot, whose
  // top spans |x| <= 0.3; the pivot on the lower slab, which rests on two legs. Cantilever: the beam (1 kg,
  // centre x = 2.5) carries the counterweight (2 kg, x = -0.75) and rests on the pier's top, |x| <= 1.
  void loadStepPutsTheLoadOverItsSupport() {
    const auto inputOf = [](const char* scene) {
      PlannerOptions po;
      po.scenePoints = 256;
      po.objectPoints = 256;
      const PlacementProblem problem(*loadScene(test::sourcePath(scene)).value,
                                     *loadObject(test::sourcePath("scenes/objects/cube.json")).value, po);
      return std::make_pair(sceneInputFrom(problem), problem.objectCloud());
    };
    const double half = std::cbrt(2.0) / 2;
    const auto at = [half](double x, double top) {
      return toVector9(Pose{Eigen::Vector3d(x, 0, top + half + 0.001), Eigen::Quaterniond::Identity()});
    };
    GuidanceOptions o;
    const auto lossOf = [&o](const std::pair<SceneInput, PointCloud>& in) {
      const SceneInput& s = in.first;
      return GuidanceLoss(s.points, s.normals, s.robustness, in.second.points, in.second.normals, o, s.bodies,
                          s.objectCom_O, s.loads);
    };
    const auto balance = inputOf("scenes/balance.json");
    const LoadPaths& paths = balance.first.loads;
    QCOMPARE(paths.objectMass, 1.0);
    QCOMPARE(paths.bodies.size(), std::size_t(6));  // ground, leg_a, leg_b, lower_slab, pivot, upper_slab
    QCOMPARE(paths.bodies[5].supporters, std::vector<int>{4});
    QCOMPARE(paths.bodies[5].loadMass, 1.0);
    QCOMPARE(paths.bodies[4].loadMass, 2.0);
    QCOMPARE(paths.bodies[3].supporters, (std::vector<int>{1, 2}));
    QCOMPARE(paths.bodies[3].loadMass, 3.0);
    QCOMPARE(paths.bodies[1].loadMass, 1.0);  // the slabs share their weight between the legs: not in it
    QCOMPARE(paths.bodies[5].support.size(), std::size_t(4));
    QVERIFY(std::abs(paths.bodies[5].support[1].x() - 0.3) < 1e-9);
    QCOMPARE(lossOf(balance).loadMove(at(-2.5, 3.1)), Eigen::Vector3d::Zero());  // off
    o.loadStep = 1;
    // at x = -2.5 the load's centre is at -1.25, to be 0.1 m inside the pivot's top (-0.2): the object moves
    // twice as far, +2.1 m
    QVERIFY((lossOf(balance).loadMove(at(-2.5, 3.1)) - Eigen::Vector3d(2.1, 0, 0)).norm() < 1e-9);
    // at x = 0.5 the centre (0.25) is 5 cm inside: 5 cm more towards the middle, the object 0.1 m
    QVERIFY((lossOf(balance).loadMove(at(0.5, 3.1)) - Eigen::Vector3d(-0.1, 0, 0)).norm() < 1e-9);
    QCOMPARE(lossOf(balance).loadMove(at(0.2, 3.1)), Eigen::Vector3d::Zero());
    // on the cantilever's beam at x = 6: the load's centre (1 + 6) / 4 = 1.75 goes to 0.9, the object 3.4 m
    const auto cantilever = inputOf("scenes/cantilever.json");
    QVERIFY((lossOf(cantilever).loadMove(at(6, 2.3)) - Eigen::Vector3d(-3.4, 0, 0)).norm() < 1e-9);
    QCOMPARE(lossOf(cantilever).loadMove(at(2.6, 2.3)).norm() < 1e-9, true);
    // on the counterweight: it, the beam and the pier carry their loads with the cube
    QCOMPARE(lossOf(cantilever).loadMove(at(-0.75, 3.3)), Eigen::Vector3d::Zero());
    o.loadStep = 0.5;
    QVERIFY((lossOf(cantilever).loadMove(at(6, 2.3)) - Eigen::Vector3d(-1.7, 0, 0)).norm() < 1e-9);
  }

  // the level step: a cube's bottom (a 5 x 5 grid, normals -z) tilted about y over a table top (z = 1) is
  // turned flat: the turn undoes the tilt, by the step's fraction, up to 10°, only with the top within the gate
  void levelStepTurnsACandidateFlatOntoItsSupport() {
    const ConvexPlanes top = boxPlanes({-1, -1, 0}, {1, 1, 1});
    std::vector<Eigen::Vector3d> op, on;
    cubeBottom(op, on);
    const std::vector<Eigen::Vector3d> sp{{0, 0, 1}}, sn{{0, 0, 1}};
    const std::vector<double> R{10};
    const auto tilted = [](double degrees, double z) {
      return Pose{Eigen::Vector3d(0, 0, z),
                  Eigen::Quaterniond(Eigen::AngleAxisd(degrees * M_PI / 180, Eigen::Vector3d::UnitY()))};
    };
    const auto angleAfter = [&](const GuidanceLoss& loss, const Pose& X) {
      const Eigen::Matrix3d turned = loss.levelTurn(toVector9(X)) * X.orientation.toRotationMatrix();
      return Eigen::AngleAxisd(turned).angle() * 180 / M_PI;
    };
    GuidanceOptions o;
    QCOMPARE(GuidanceLoss(sp, sn, R, op, on, o, {top}).levelTurn(toVector9(tilted(3, 1.11))),
             Eigen::Matrix3d::Identity());
    o.levelStep = 1;
    const GuidanceLoss level(sp, sn, R, op, on, o, {top});
    QVERIFY(angleAfter(level, tilted(3, 1.11)) < 1e-9);
    QVERIFY(angleAfter(level, tilted(-8, 1.11)) < 1e-9);
    QCOMPARE(level.levelTurn(toVector9(tilted(12, 1.11))), Eigen::Matrix3d::Identity());  // beyond 10°
    QCOMPARE(level.levelTurn(toVector9(tilted(3, 1.5))), Eigen::Matrix3d::Identity());    // beyond the gate
    QCOMPARE(level.levelTurn(toVector9(tilted(0, 1.11))), Eigen::Matrix3d::Identity());   // flat already
    o.levelStep = 0.5;
    QVERIFY(std::abs(angleAfter(GuidanceLoss(sp, sn, R, op, on, o, {top}), tilted(3, 1.11)) - 1.5) < 1e-9);
  }

  // the support step: a cube of 0.2 m (its bottom a 5 x 5 grid) 1 mm above a table top ending at x = 1 is moved
  // along x towards the hull of its points over the top (its feet), by hand
  void supportStepMovesTheCentreOfMassOverTheFeet() {
    const ConvexPlanes top = boxPlanes({-1, -1, 0}, {1, 1, 1});
    std::vector<Eigen::Vector3d> op, on;
    cubeBottom(op, on);
    const std::vector<Eigen::Vector3d> sp{{0, 0, 1}}, sn{{0, 0, 1}};
    const std::vector<double> R{10};
    const auto at = [](double x, double z) {
      return toVector9(Pose{Eigen::Vector3d(x, 0, z), Eigen::Quaterniond::Identity()});
    };
    GuidanceOptions o;
    QCOMPARE(GuidanceLoss(sp, sn, R, op, on, o, {top}).supportMove(at(1.05, 1.101)), Eigen::Vector3d::Zero());  // off
    o.supportStep = 1;
    const GuidanceLoss loss(sp, sn, R, op, on, o, {top});
    // centre 5 cm beyond the edge: feet x in [0.95, 1.0]; to the nearest foot (1.0) and on towards the feet's
    // centroid (0.975), at most the 0.3 m margin: -0.075 m
    QVERIFY((loss.supportMove(at(1.05, 1.101)) - Eigen::Vector3d(-0.075, 0, 0)).norm() < 1e-12);
    // over the feet (x in [0.85, 1.0]) but 5 cm from their edge: to their centroid 0.925
    QVERIFY((loss.supportMove(at(0.95, 1.101)) - Eigen::Vector3d(-0.025, 0, 0)).norm() < 1e-12);
    // feet down to 10 cm inside the top count (the contact gate): 3 cm inside, the points at x = 1.0 are nearest
    // to the top's side, so the feet are the row at x = 0.95, a segment, and the centre moves onto it; 5 cm
    // above the top the cube has no feet
    QVERIFY((loss.supportMove(at(1.05, 1.07)) - Eigen::Vector3d(-0.1, 0, 0)).norm() < 1e-12);
    QCOMPARE(loss.supportMove(at(1.05, 1.15)), Eigen::Vector3d::Zero());
    // deep inside the top with the 0.1 m margin: no move
    o.supportMargin = 0.1;
    QCOMPARE(GuidanceLoss(sp, sn, R, op, on, o, {top}).supportMove(at(0, 1.101)), Eigen::Vector3d::Zero());
    // half a step, and a centre of mass 5 cm off the frame's origin (at x = 1.05 with the cube at 1.0: feet
    // [0.9, 1.0], centroid 0.95): half of -0.1 m
    o.supportStep = 0.5;
    const GuidanceLoss offset(sp, sn, R, op, on, o, {top}, Eigen::Vector3d(0.05, 0, 0));
    QVERIFY((offset.supportMove(at(1.0, 1.101)) - Eigen::Vector3d(-0.05, 0, 0)).norm() < 1e-12);
  }
};

QTEST_GUILESS_MAIN(TestCorrections)
#include "test_corrections.moc"
