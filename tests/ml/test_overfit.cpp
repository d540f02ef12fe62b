// The model issue's overfit acceptance: one scene (Table), 8 planner placements of the cube, no
// augmentation. Training must lower the loss at least 10× and the samples must land within 5 cm and 5° of
// some training placement (at least 19 of 20: see the measurement below). Real training and sampling,
// a small network so that it runs in about a minute.
//
// The configuration is the test's, not the shipped models': the whole scene cloud as context (a fixed
// frame — the KNN-centred context is translation-invariant by design, so it cannot tell which of the 8
// places on the flat table top it is at, only that it is on the top) and min-SNR weighting with γ = 50:
// the paper's plain x0 MSE has an irreducible floor here (E‖x0 − E[x0 | x_t]‖² over the 8 placements is
// about 0.12 of an initial ~0.6, so it cannot fall 10×), and it barely rewards the last few centimetres at
// low noise, where the 8 modes must be told apart.
#include <QtTest>
#include <cmath>

#include "table_placements.h"

using namespace poise;
using namespace poise::ml;

class TestOverfit : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  void eightPlacementsAreMemorised() {
    const test::TablePlacements table;
    const std::vector<Pose>& placements = table.placements;
    ModelConfig config;
    config.context = "global";
    config.sceneNetworkPoints = config.objectNetworkPoints = 64;
    config.latent = 256;
    config.width = 128;
    config.positionScale = 2.0;
    config.seed = 7;
    DiffusionModel model(config);
    TrainOptions options;
    options.epochs = 6000;  // one batch of all 8 per epoch
    options.batch = 8;
    options.augment = false;
    options.learningRate = 3e-3;
    options.minSnrGamma = 50;
    options.seed = 3;
    NullProgress quiet;
    const auto log = model.train(table.examples, options, quiet);
    QCOMPARE(int(log.size()), options.epochs);
    // each epoch's loss is one batch at random timesteps: compare means
    double first = 0, last = 0;
    for (int i = 0; i < 5; ++i) first += log[static_cast<std::size_t>(i)].loss / 5;
    for (std::size_t i = log.size() - 50; i < log.size(); ++i) last += log[i].loss / 50;
    QVERIFY2(last * 10 <= first, qPrintable(QString("mean loss %1 -> %2").arg(first).arg(last)));

    SampleOptions so(SamplerConfig::preset("paper"));  // the paper's sampler, which these tests measure
    so.count = 20;
    so.guidance = 0;
    so.seed = 1;     // not the model's seed: the observation's subsets must not depend on it
    so.steps = 100;  // every step of the chain (with the default 50 strided steps: 17-20 of 20, below)
    const PointCloud& object = table.planner.objectCloud();
    const auto samples = model.sample(table.scene(), object.points, object.normals, so);
    QCOMPARE(int(samples.size()), so.count);
    int within = 0;
    QStringList misses;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      double best = 1e9, distance = 0, angle = 0;
      for (const auto& P : placements) {
        const double d = (samples[i].position - P.position).norm();
        const double a = samples[i].orientation.angularDistance(P.orientation) * 180 / M_PI;
        if (std::max(d / 0.05, a / 5) < best) {
          best = std::max(d / 0.05, a / 5);
          distance = d;
          angle = a;
        }
      }
      if (best <= 1)
        ++within;
      else
        misses << QString("sample %1: %2 m, %3 deg").arg(i).arg(distance, 0, 'f', 3).arg(angle, 0, 'f', 1);
    }
    // measured: 20/20 for this seed, 79 of 80 over sampling seeds 1-4; with 50 strided steps 17-20 of 20
    // over seeds 1-6 (the misses 6-14 cm off, between two placements); the residual-MLP denoiser: 52 of 80;
    // before sampling used the model's seed for the observation's subsets: 0/20 (all ~9 cm off)
    QVERIFY2(within >= 19,
             qPrintable(QString("%1 of 20 within 5 cm and 5 deg; misses: %2").arg(within).arg(misses.join("; "))));
  }
};

QTEST_GUILESS_MAIN(TestOverfit)
#include "test_overfit.moc"
