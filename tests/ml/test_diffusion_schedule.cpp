// The diffusion schedule (docs/model.md): its endpoints, the DDPM posterior against its closed form, DDIM.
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

class TestDiffusionSchedule : public QObject {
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
};

QTEST_GUILESS_MAIN(TestDiffusionSchedule)
#include "test_diffusion_schedule.moc"
