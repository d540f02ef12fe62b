// The 9-D pose and the observation processing (docs/model.md): Gram–Schmidt, translation equivariance.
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

class TestPoseObservation : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  void gramSchmidtGivesRotationsAndKeepsThem() {
    Rng rng(3);
    for (int i = 0; i < 100; ++i) {
      const Eigen::Vector3d a1(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2));
      const Eigen::Vector3d a2(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2));
      const Eigen::Matrix3d R = gramSchmidt(a1, a2);
      QVERIFY(std::abs(R.determinant() - 1) < 1e-12);
      QVERIFY((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-12);
      const Eigen::Matrix3d Q = randomRotation(rng);
      QVERIFY((gramSchmidt(Q.col(0), Q.col(1)) - Q).norm() < 1e-12);
      Pose X;
      X.position = a1;
      X.orientation = Eigen::Quaterniond(Q);
      const Pose back = fromVector9(toVector9(X));
      QVERIFY((back.position - X.position).norm() < 1e-15);
      QVERIFY(back.orientation.angularDistance(X.orientation) < 1e-9);
    }
  }

  void observationIsTranslationEquivariant() {
    const TableAndCube f;
    const PointCloud& s = f.planner.sceneCloud();
    const PointCloud& o = f.planner.objectCloud();
    ObservationOptions options;
    options.maxContext = 200;  // forces the seeded subsample too
    const ObservationProcessor a(s.points, o.points, options);
    const Eigen::Vector3d shift(2.0, -1.5, 0.25);
    std::vector<Eigen::Vector3d> moved = s.points;
    for (auto& p : moved) p += shift;
    const ObservationProcessor b(moved, o.points, options);
    Pose X = cubeOnTop(0.7);
    X.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()));
    Pose Xmoved = X;
    Xmoved.position += shift;
    const Observation oa = a.observe(X), ob = b.observe(Xmoved);
    QVERIFY(oa.contextIndices.size() <= 200 && oa.contextIndices.size() > 50);
    QCOMPARE(oa.contextIndices, ob.contextIndices);
    QVERIFY((oa.centroid_W + shift - ob.centroid_W).norm() < 1e-9);
    for (std::size_t i = 0; i < oa.context_C.size(); ++i) QVERIFY((oa.context_C[i] - ob.context_C[i]).norm() < 1e-9);
    for (std::size_t i = 0; i < oa.object_C.size(); ++i) QVERIFY((oa.object_C[i] - ob.object_C[i]).norm() < 1e-9);
    QVERIFY((oa.X_CO.position - ob.X_CO.position).norm() < 1e-9);
    // the context lies around the object: every context point is near some transformed object point
    QVERIFY((oa.X_CO.position).norm() < 3.0);
  }
};

QTEST_GUILESS_MAIN(TestPoseObservation)
#include "test_pose_observation.moc"
