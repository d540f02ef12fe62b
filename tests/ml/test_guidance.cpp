// The guidance loss (docs/model.md, "Guidance"): the paper's J and its autograd gradient, each scene point's
// share, and the lateral pull beyond the paper.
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

class TestGuidance : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  void guidanceGradientMatchesFiniteDifferences_data() {
    QTest::addColumn<bool>("fullSum");
    QTest::newRow("knn pairs") << false;
    QTest::newRow("full sum") << true;
  }

  void guidanceGradientMatchesFiniteDifferences() {
    QFETCH(bool, fullSum);
    const TableAndCube f;
    GuidanceOptions options;
    options.fullSum = fullSum;
    options.dMax = 0.3;  // a smooth field at this test's scale
    const GuidanceLoss loss = f.loss(options);
    Pose X = cubeOnTop(0.4, 0.02);
    X.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
    Vector9d x = toVector9(X);
    x[4] += 0.05;  // off the rotation manifold: Gram–Schmidt's own derivative is exercised
    const auto v = loss.evaluate(x);
    QVERIFY(v.J < 0);
    const double h = 1e-6;
    for (int k = 0; k < 9; ++k) {
      Vector9d xp = x, xm = x;
      xp[k] += h;
      xm[k] -= h;
      const double fd = (loss.evaluate(xp).J - loss.evaluate(xm).J) / (2 * h);
      const double scale = std::max(std::abs(fd), 1e-3 * v.gradient.norm());
      QVERIFY2(std::abs(v.gradient[k] - fd) < 1e-3 * scale,
               qPrintable(QString("component %1: autograd %2, finite difference %3")
                              .arg(k)
                              .arg(v.gradient[k], 0, 'g', 10)
                              .arg(fd, 0, 'g', 10)));
    }
  }

  void flushContactWithRobustPointsLowersJ() {
    const TableAndCube f;
    const GuidanceLoss loss = f.loss();
    const double flush = loss.evaluate(toVector9(cubeOnTop(0.0))).J;
    const double lifted = loss.evaluate(toVector9(cubeOnTop(0.0, 0.10))).J;
    QVERIFY2(flush < lifted, qPrintable(QString("flush %1, 10 cm above %2").arg(flush).arg(lifted)));
    // and moving down the gradient lowers J
    const auto v = loss.evaluate(toVector9(cubeOnTop(0.0, 0.03)));
    const double stepped = loss.evaluate(toVector9(cubeOnTop(0.0, 0.03)) - 1e-3 * v.gradient / v.gradient.norm()).J;
    QVERIFY(stepped < v.J);
  }

  // each scene point's share of the pair sum: they add up to −J (the paper's loss alone), lie on the top
  // under a cube resting on it, and a point far beyond the cut-off has none
  void sceneSharesAddUpToThePairSum() {
    const TableAndCube f;
    const GuidanceLoss loss = f.loss();
    const Vector9d x = toVector9(cubeOnTop(0.3, 0.01));
    const std::vector<double> shares = loss.sceneShares(x);
    const PointCloud& scene = f.planner.sceneCloud();
    QCOMPARE(shares.size(), scene.size());
    double sum = 0, onTop = 0;
    for (std::size_t i = 0; i < shares.size(); ++i) {
      QVERIFY(shares[i] >= 0);
      sum += shares[i];
      if (std::abs(scene.points[i].z() - 2.3) < 1e-6 && scene.normals[i].z() > 0.99) onTop += shares[i];
      if ((scene.points[i] - x.head<3>()).norm() > GuidanceLoss::kCutoff * GuidanceOptions{}.dMax + 2)
        QCOMPARE(shares[i], 0.0);
    }
    const double J = loss.evaluate(x).J;
    QVERIFY2(std::abs(sum + J) <= 1e-12 * std::abs(J) && J < 0, qPrintable(QString("%1 vs %2").arg(sum).arg(J)));
    QVERIFY2(onTop > 0.95 * sum, qPrintable(QString("%1 of %2").arg(onTop).arg(sum)));
  }

  // beyond the paper: the lateral pull. A flat support (z = 0, normals up) sturdier for x < 0 (R 50 N → R̃ 1)
  // than for x ≥ 0 (5 N → 0.1); one object point 2 cm above it, facing down. Its support point is the
  // nearest grid point s = (0.1, 0, 0); the pull's J is −w (R̄_s + ∇R̄_s · u), R̄_s the Gaussian-weighted
  // mean of R̃ around s, u = (0.02, 0, 0) the point's offset along the plane; the gradient on the position only
  void lateralPullMovesTowardsTheSturdierSide() {
    std::vector<Eigen::Vector3d> sp, sn;
    std::vector<double> R;
    for (int i = -10; i <= 10; ++i) {
      for (int j = -10; j <= 10; ++j) {
        sp.emplace_back(0.1 * i, 0.1 * j, 0.0);
        sn.emplace_back(0, 0, 1);
        R.push_back(i < 0 ? 50.0 : 5.0);
      }
    }
    GuidanceOptions paper;
    GuidanceOptions pulled = paper;
    pulled.lateralWeight = 2.0;
    pulled.lateralSigma = 0.21;  // 3σ = 0.63 m: no grid point on the cut-off's sphere
    const std::vector<Eigen::Vector3d> op{{0, 0, 0}}, on{{0, 0, -1}};
    const GuidanceLoss a(sp, sn, R, op, on, paper), b(sp, sn, R, op, on, pulled);
    const Vector9d x = toVector9(Pose{Eigen::Vector3d(0.12, 0.0, 0.02), Eigen::Quaterniond::Identity()});
    const auto va = a.evaluate(x), vb = b.evaluate(x);
    // R̄_s and ∇R̄_s by hand: the grid points within 3σ = 0.63 m of s, weights e^(−|s − p|²/2σ²)
    const Eigen::Vector3d s(0.1, 0, 0);
    double W = 0, S = 0;
    Eigen::Vector3d G = Eigen::Vector3d::Zero(), G1 = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < sp.size(); ++i) {
      const Eigen::Vector3d u = s - sp[i];
      if (u.norm() > 0.63) continue;
      const double w = std::exp(-u.squaredNorm() / (2 * 0.21 * 0.21)), r = R[i] == 50.0 ? 1.0 : 0.1;
      W += w;
      S += w * r;
      G += w * r * u;
      G1 += w * u;
    }
    const double mean = S / W;
    const Eigen::Vector3d gradient = -(G - mean * G1) / (0.21 * 0.21 * W);
    QVERIFY(gradient.x() < -0.5);  // R̄ rises towards x < 0
    QVERIFY2(std::abs((vb.J - va.J) - (-2.0 * (mean + 0.02 * gradient.x()))) < 1e-9,
             qPrintable(QString::number(vb.J - va.J)));
    QVERIFY(mean > 0.1 && mean < 0.55);  // mostly on the weaker side, seeing the sturdier one
    QVERIFY((vb.gradient - va.gradient).head<3>().isApprox(-2.0 * gradient, 1e-12));
    const Vector9d pull = vb.gradient - va.gradient;
    QVERIFY2(pull[0] > 0.1, qPrintable(QString::number(pull[0])));  // a step −γ∇J moves the point towards x < 0
    QVERIFY(std::abs(pull[1]) < 1e-9);                              // the grid is symmetric in y
    QCOMPARE(pull[2], 0.0);                                         // tangential: never into or off the support
    for (int k = 3; k < 9; ++k) QCOMPARE(pull[k], 0.0);             // the position only: no tilt
    // the position gradient is the derivative of J (within the support point's cell)
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      Vector9d xp = x, xm = x;
      xp[k] += h;
      xm[k] -= h;
      const double fd = ((b.evaluate(xp).J - a.evaluate(xp).J) - (b.evaluate(xm).J - a.evaluate(xm).J)) / (2 * h);
      QVERIFY2(std::abs(pull[k] - fd) < 1e-6,
               qPrintable(QString("component %1: %2 against %3").arg(k).arg(pull[k]).arg(fd)));
    }
    // beyond the gate (20 cm above, gate 10 cm) and facing away (normal up) there is no pull
    const Vector9d high = toVector9(Pose{Eigen::Vector3d(0.12, 0.0, 0.2), Eigen::Quaterniond::Identity()});
    QCOMPARE(b.evaluate(high).J, a.evaluate(high).J);
    const std::vector<Eigen::Vector3d> up{{0, 0, 1}};
    const GuidanceLoss c(sp, sn, R, op, up, pulled), d(sp, sn, R, op, up, paper);
    QCOMPARE(c.evaluate(x).J, d.evaluate(x).J);
  }
};

QTEST_GUILESS_MAIN(TestGuidance)
#include "test_guidance.moc"
