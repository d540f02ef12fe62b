// Foundations of the diffusion model (docs/model.md): schedule, posteriors, Gram–Schmidt, observation
// processing, robustness guidance and its autograd gradient.
#include <QtTest>
#include <array>
#include <cmath>

#include "cpu_kernels.h"  // core/ml's private few-row kernels (plain floats)
#include "poise/ml/corrections.h"
#include "poise/ml/diffusion_model.h"
#include "poise/ml/diffusion_schedule.h"
#include "poise/ml/guidance.h"
#include "poise/ml/observation.h"
#include "poise/ml/parallel.h"
#include "poise/ml/pose_representation.h"
#include "poise/ml/sampler_config.h"
#include "poise/planner.h"
#include "poise/random.h"
#include "poise/scene_io.h"
#include "test_support.h"

using namespace poise;
using namespace poise::ml;

namespace {

Eigen::Matrix3d randomRotation(Rng& rng) {
  Eigen::Quaterniond q(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  return q.normalized().toRotationMatrix();
}

// the Table's scene cloud with robustness and the cube's cloud, as the planner builds them
struct TableAndCube {
  Planner planner;
  TableAndCube()
      : planner(*loadScene(test::sourcePath("scenes/table.json")).value,
                *loadObject(test::sourcePath("scenes/objects/cube.json")).value, [] {
                  PlannerOptions o;
                  o.scenePoints = 2048;
                  o.objectPoints = 256;
                  return o;
                }()) {}
  GuidanceLoss loss(const GuidanceOptions& options = {}) const {
    const PointCloud& s = planner.sceneCloud();
    const PointCloud& o = planner.objectCloud();
    return GuidanceLoss(s.points, s.normals, s.scalar("robustness")->values, o.points, o.normals, options);
  }
};

Pose cubeOnTop(double x, double lift = 0) {
  Pose X;
  X.position = {x, 0.2, 2.3 + std::cbrt(2.0) / 2 + lift};
  return X;
}

// an axis-aligned box as the guidance's face planes
ConvexPlanes boxPlanes(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  ConvexPlanes b;
  for (int k = 0; k < 3; ++k) {
    b.normals.push_back(Eigen::Vector3d::Unit(k));
    b.offsets.push_back(hi[k]);
    b.normals.push_back(-Eigen::Vector3d::Unit(k));
    b.offsets.push_back(-lo[k]);
  }
  return b;
}

// the eight corners of a 0.2 m cube about the origin, normals along the diagonals
void cubeCorners(std::vector<Eigen::Vector3d>& points, std::vector<Eigen::Vector3d>& normals) {
  for (int c = 0; c < 8; ++c) {
    points.emplace_back(c & 1 ? 0.1 : -0.1, c & 2 ? 0.1 : -0.1, c & 4 ? 0.1 : -0.1);
    normals.push_back(points.back().normalized());
  }
}

// a 0.2 m cube's bottom face as a 5 x 5 grid at z = -0.1, normals -z
void cubeBottom(std::vector<Eigen::Vector3d>& points, std::vector<Eigen::Vector3d>& normals) {
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      points.emplace_back(-0.1 + 0.05 * i, -0.1 + 0.05 * j, -0.1);
      normals.emplace_back(0, 0, -1);
    }
  }
}

}  // namespace

class TestMlFoundations : public QObject {
  Q_OBJECT
 private Q_SLOTS:
  void scheduleEndpointsAndMonotonicity() {
    const CosineSchedule s(100);
    QCOMPARE(s.alphaBar(0), 1.0);
    QVERIFY(s.alphaBar(1) > 0.999 && s.alphaBar(1) < 1.0);
    QVERIFY(s.alphaBar(100) < 1e-4);  // almost pure noise at T
    for (int t = 1; t <= 100; ++t) {
      QVERIFY(s.alphaBar(t) < s.alphaBar(t - 1));
      QVERIFY(s.beta(t) > 0 && s.beta(t) <= 0.999 + 1e-12);
    }
    const auto steps = s.stridedSteps(50);
    QCOMPARE(int(steps.size()), 50);
    QCOMPARE(steps.front(), 100);
    QCOMPARE(steps.back(), 2);
    for (std::size_t i = 1; i < steps.size(); ++i) QCOMPARE(steps[i - 1] - steps[i], 2);
  }

  void posteriorMatchesTheClosedForm() {
    // Bayes for scalar Gaussians: q(x_t | x_prev) = N(√α x_prev, 1 − α), q(x_prev | x0) = N(√ᾱ_prev x0, 1 − ᾱ_prev)
    const CosineSchedule s(100);
    // to step 0 the posterior is the point x0 itself
    const auto last = s.posterior(2, 0);
    QVERIFY(std::abs(last.coefX0 - 1) < 1e-12 && std::abs(last.coefXt) < 1e-12 && std::abs(last.variance) < 1e-12);
    for (auto [t, prev] : {std::pair{100, 98}, {50, 49}, {3, 1}, {37, 12}}) {
      const double abT = s.alphaBar(t), abP = s.alphaBar(prev), alpha = abT / abP;
      const double precision = 1 / (1 - abP) + alpha / (1 - alpha);
      const double variance = 1 / precision;
      const double coefX0 = variance * std::sqrt(abP) / (1 - abP);
      const double coefXt = variance * std::sqrt(alpha) / (1 - alpha);
      const auto p = s.posterior(t, prev);
      QVERIFY(std::abs(p.variance - variance) < 1e-12 * std::max(1.0, variance));
      QVERIFY(std::abs(p.coefX0 - coefX0) < 1e-10);
      QVERIFY(std::abs(p.coefXt - coefXt) < 1e-10);
    }
  }

  void ddimStepIsTheDdpmPosteriorAtEtaOneAndDeterministicAtZero() {
    const CosineSchedule s(100);
    for (auto [t, prev] : {std::pair{100, 98}, {50, 49}, {3, 1}, {37, 12}, {2, 0}}) {
      const auto ddpm = s.posterior(t, prev), one = s.ddimPosterior(t, prev, 1);
      QVERIFY(std::abs(one.coefX0 - ddpm.coefX0) < 1e-10 && std::abs(one.coefXt - ddpm.coefXt) < 1e-10);
      QVERIFY(std::abs(one.variance - ddpm.variance) < 1e-12);
      QCOMPARE(s.ddimPosterior(t, prev, 0.5).variance, 0.25 * ddpm.variance);
      // η = 0 moves x_t = √ᾱ_t x0 + √(1 − ᾱ_t) ε, the network's x0 exact, to √ᾱ_prev x0 + √(1 − ᾱ_prev) ε
      const auto zero = s.ddimPosterior(t, prev, 0);
      QCOMPARE(zero.variance, 0.0);
      const double x0 = 0.7, eps = -1.3;
      const double xt = std::sqrt(s.alphaBar(t)) * x0 + std::sqrt(1 - s.alphaBar(t)) * eps;
      const double expected = std::sqrt(s.alphaBar(prev)) * x0 + std::sqrt(1 - s.alphaBar(prev)) * eps;
      QVERIFY(std::abs(zero.coefX0 * x0 + zero.coefXt * xt - expected) < 1e-12);
    }
  }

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

  // the loops really run on the threads asked for (they had silently run on one while poise_ml was not
  // compiled with OpenMP), and the guidance of a batch does not depend on how many there are
  void parallelLoopsUseTheirThreads() {
    QCOMPARE(parallelLoopThreads(1, 10), 1);
    QCOMPARE(parallelLoopThreads(2, 10), 2);
    QCOMPARE(parallelLoopThreads(2, 1), 1);
    const TableAndCube f;
    const GuidanceLoss loss = f.loss();
    std::vector<Vector9d> xs;
    for (int i = 0; i < 6; ++i) xs.push_back(toVector9(cubeOnTop(-0.6 + 0.2 * i, 0.01 * i)));
    const auto one = loss.evaluate(xs, 1);
    const auto two = loss.evaluate(xs, 2);
    for (std::size_t i = 0; i < xs.size(); ++i) {
      QCOMPARE(two[i].J, one[i].J);
      QVERIFY(two[i].gradient == one[i].gradient);
    }
    QVERIFY(one[0].J < 0);  // flush on the table: pairs counted
  }

  // the sampler's few-row kernels against plain double loops (every instruction-set clone computes the same
  // sums in another order: agreement to float rounding, never a layout slip)
  void smallKernelsMatchPlainLoops() {
    // by hand: [1 2; 3 4] · [5 6; 7 8] + [1, −1] = [20 21; 44 49], exact in floats
    const std::vector<float> a{1, 2, 3, 4}, w{5, 6, 7, 8}, b{1, -1};
    std::vector<float> y(4);
    smallGemm(a.data(), 2, 2, w.data(), b.data(), 2, y.data());
    QCOMPARE(y, (std::vector<float>{20, 21, 44, 49}));
    Rng rng(11);
    auto randoms = [&](std::size_t n) {
      std::vector<float> v(n);
      for (auto& x : v) x = static_cast<float>(rng.uniform(-1, 1));
      return v;
    };
    for (const auto& [M, K, N] :
         std::vector<std::array<long, 3>>{{1, 3, 1}, {4, 8, 64}, {5, 70, 64}, {7, 64, 100}, {13, 9, 130}, {3, 0, 5}}) {
      const auto x = randoms(static_cast<std::size_t>(M * K)), wt = randoms(static_cast<std::size_t>(K * N)),
                 bias = randoms(static_cast<std::size_t>(N));
      std::vector<float> got(static_cast<std::size_t>(M * N));
      smallGemm(x.data(), M, K, wt.data(), bias.data(), N, got.data());
      for (long m = 0; m < M; ++m) {
        for (long n = 0; n < N; ++n) {
          double ref = bias[static_cast<std::size_t>(n)];
          for (long k = 0; k < K; ++k)
            ref += double(x[static_cast<std::size_t>(m * K + k)]) * wt[static_cast<std::size_t>(k * N + n)];
          QVERIFY2(std::abs(got[static_cast<std::size_t>(m * N + n)] - ref) <= 1e-5 * K,
                   qPrintable(QString("M %1 K %2 N %3").arg(M).arg(K).arg(N)));
        }
      }
    }
    // Conv1d [B, C, L] -> [B, O, Lout] as the U-Net uses it: k 3 padding 1, k 3 stride 2 padding 1, k 1
    for (const auto& [k, stride, padding] : std::vector<std::array<long, 3>>{{3, 1, 1}, {3, 2, 1}, {1, 1, 0}}) {
      const long B = 3, C = 5, L = 9, O = 7, Lout = (L + 2 * padding - k) / stride + 1;
      const auto x = randoms(static_cast<std::size_t>(B * C * L)),
                 weight = randoms(static_cast<std::size_t>(O * C * k)), bias = randoms(static_cast<std::size_t>(O));
      std::vector<float> wt(static_cast<std::size_t>(C * k * O));  // [C·k, O] from torch's [O, C, k]
      for (long o = 0; o < O; ++o) {
        for (long i = 0; i < C * k; ++i)
          wt[static_cast<std::size_t>(i * O + o)] = weight[static_cast<std::size_t>(o * C * k + i)];
      }
      std::vector<float> got(static_cast<std::size_t>(B * O * Lout));
      conv1dRows(x.data(), B, C, L, k, stride, padding, wt.data(), bias.data(), O, got.data());
      for (long bb = 0; bb < B; ++bb) {
        for (long o = 0; o < O; ++o) {
          for (long l = 0; l < Lout; ++l) {
            double ref = bias[static_cast<std::size_t>(o)];
            for (long c = 0; c < C; ++c) {
              for (long j = 0; j < k; ++j) {
                const long at = l * stride + j - padding;
                if (at >= 0 && at < L) {
                  ref += double(weight[static_cast<std::size_t>((o * C + c) * k + j)]) *
                         x[static_cast<std::size_t>((bb * C + c) * L + at)];
                }
              }
            }
            QVERIFY(std::abs(got[static_cast<std::size_t>((bb * O + o) * Lout + l)] - ref) < 1e-5);
          }
        }
      }
    }
    // Mish(GroupNorm) with and without FiLM, against torch's definitions in double (softplus: log(1 + e^v))
    for (bool film : {false, true}) {
      const long B = 2, C = 16, L = 5, G = 8;
      const auto x = randoms(static_cast<std::size_t>(B * C * L));
      auto gamma = randoms(static_cast<std::size_t>(C)), beta = randoms(static_cast<std::size_t>(C));
      const auto scale = randoms(static_cast<std::size_t>(B * C)), shift = randoms(static_cast<std::size_t>(B * C));
      for (auto& g : gamma) g *= 30;  // normalised values ±~2 → ±~60 with offsets of ±25: both of Mish's tails
      for (auto& b : beta) b *= 25;
      std::vector<float> got(x.size());
      groupNormMish(x.data(), B, C, L, G, gamma.data(), beta.data(), 1e-5, film ? scale.data() : nullptr,
                    film ? shift.data() : nullptr, got.data());
      for (long bb = 0; bb < B; ++bb) {
        for (long g = 0; g < G; ++g) {
          const long per = C / G;
          double mean = 0, var = 0;
          for (long i = 0; i < per * L; ++i) mean += x[static_cast<std::size_t>((bb * C + g * per) * L + i)];
          mean /= double(per * L);
          for (long i = 0; i < per * L; ++i)
            var += std::pow(x[static_cast<std::size_t>((bb * C + g * per) * L + i)] - mean, 2);
          var /= double(per * L);
          for (long c = g * per; c < (g + 1) * per; ++c) {
            for (long l = 0; l < L; ++l) {
              const auto at = static_cast<std::size_t>((bb * C + c) * L + l);
              const double v = (x[at] - mean) / std::sqrt(var + 1e-5) * gamma[static_cast<std::size_t>(c)] +
                               beta[static_cast<std::size_t>(c)];
              double ref = v * std::tanh(std::log1p(std::exp(v)));
              if (film)
                ref = ref * (1 + scale[static_cast<std::size_t>(bb * C + c)]) +
                      shift[static_cast<std::size_t>(bb * C + c)];
              QVERIFY(std::abs(got[at] - ref) < 1e-5 * (1 + std::abs(ref)));
            }
          }
        }
      }
    }
    // a PointNet layer and its max-pool in one pass
    const long B = 2, P = 13, K = 6, N = 128;
    const auto x = randoms(static_cast<std::size_t>(B * P * K)), wt = randoms(static_cast<std::size_t>(K * N));
    std::vector<float> got(static_cast<std::size_t>(B * N));
    maxPooledGemm(x.data(), B, P, K, wt.data(), N, got.data());
    for (long bb = 0; bb < B; ++bb) {
      for (long n = 0; n < N; ++n) {
        double best = -1e300;
        for (long p = 0; p < P; ++p) {
          double z = 0;
          for (long k = 0; k < K; ++k)
            z += double(x[static_cast<std::size_t>((bb * P + p) * K + k)]) * wt[static_cast<std::size_t>(k * N + n)];
          best = std::max(best, z);
        }
        QVERIFY(std::abs(got[static_cast<std::size_t>(bb * N + n)] - best) < 1e-5);
      }
    }
  }
};

QTEST_GUILESS_MAIN(TestMlFoundations)
#include "test_ml_foundations.moc"
