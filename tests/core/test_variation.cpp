// Scene variations: reproducible from (scene, seed), within the ranges of docs/scene-format.md, rigid
// (relative poses kept).
#include <QtTest>
#include <cmath>

#include "poise/scene/scene_io.h"
#include "poise/scene/variation.h"
#include "test_support.h"

using namespace poise;

class TestVariation : public QObject {
  Q_OBJECT
 private Q_SLOTS:
  void seededAndWithinRanges() {
    const SceneVariation a = drawVariation(11), b = drawVariation(11), c = drawVariation(12);
    QCOMPARE(a.yaw, b.yaw);
    QCOMPARE(a.translation, b.translation);
    QCOMPARE(a.shuffleSeed, b.shuffleSeed);
    QVERIFY(a.yaw != c.yaw);
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
    double yawLo = 10, yawHi = -10;
    for (std::uint64_t s = 0; s < 2000; ++s) {
      const SceneVariation v = drawVariation(s);
      lo = lo.cwiseMin(v.translation);
      hi = hi.cwiseMax(v.translation);
      yawLo = std::min(yawLo, v.yaw);
      yawHi = std::max(yawHi, v.yaw);
    }
    QVERIFY(yawLo >= 0 && yawHi < 2 * M_PI && yawLo < 0.05 && yawHi > 2 * M_PI - 0.05);
    QVERIFY(lo.x() >= -2 && hi.x() <= 2 && lo.x() < -1.95 && hi.x() > 1.95);
    QVERIFY(lo.y() >= -2 && hi.y() <= 2 && lo.y() < -1.95 && hi.y() > 1.95);
    QVERIFY(lo.z() >= -0.5 && hi.z() <= 0.5 && lo.z() < -0.49 && hi.z() > 0.49);
  }

  void variationIsRigidAboutGravity() {
    auto r = loadScene(test::sourcePath("scenes/cantilever.json"));
    QVERIFY(r.ok());
    SceneSpec scene = *r.value;
    BodySpec cube;
    cube.name = "cube";
    cube.mass = 1;
    cube.X_WB.position = {2, 0, 3};
    scene.object = cube;
    const SceneVariation v = drawVariation(99);
    const SceneSpec varied = applyVariation(scene, v);
    QCOMPARE(varied.bodies.size(), scene.bodies.size());
    const Eigen::Isometry3d X_VW = v.transform(scene.settings.gravity).isometry();
    for (std::size_t i = 0; i < scene.bodies.size(); ++i) {
      const Eigen::Isometry3d before = scene.bodies[i].X_WB.isometry(), after = varied.bodies[i].X_WB.isometry();
      QVERIFY((after.matrix() - (X_VW * before).matrix()).cwiseAbs().maxCoeff() < 1e-12);
      // z stays up: a rotation about gravity only
      QVERIFY(((after.linear() * Eigen::Vector3d::UnitZ()) - Eigen::Vector3d::UnitZ()).norm() < 1e-12);
      // relative poses between bodies are unchanged
      const Eigen::Isometry3d rel0 = scene.bodies[0].X_WB.isometry().inverse() * before;
      const Eigen::Isometry3d rel1 = varied.bodies[0].X_WB.isometry().inverse() * after;
      QVERIFY((rel0.matrix() - rel1.matrix()).cwiseAbs().maxCoeff() < 1e-12);
    }
    // the ground moved with the scene, by the drawn translation
    QVERIFY((varied.bodies[0].X_WB.position - (X_VW * Eigen::Vector3d(0, 0, -0.5))).norm() < 1e-12);
    QVERIFY(std::abs(varied.bodies[0].X_WB.position.z() - (-0.5 + v.translation.z())) < 1e-12);
    QVERIFY((varied.object->X_WB.position - X_VW * Eigen::Vector3d(2, 0, 3)).norm() < 1e-12);
    // same (scene, seed) → same scene
    QVERIFY(applyVariation(scene, drawVariation(99)) == varied);
  }
};

QTEST_GUILESS_MAIN(TestVariation)
#include "test_variation.moc"
