// The diffusion model end to end on a tiny problem: training on 8 planner placements of one scene lowers
// the loss, sampling is seeded and valid-shaped, and the file round-trips exactly and rejects a truncated
// copy; a model with the robustness input channel (beyond the paper) reads it and refuses to run without
// it. (The overfit acceptance — samples within 5 cm and 5° of a training placement — is test_overfit.)
#include <QtTest>
#include <cmath>
#include <limits>

#include "poise/base/file_io.h"
#include "table_placements.h"

using namespace poise;
using namespace poise::ml;

namespace {

// the small models of the option tests: the fixture's position scale, weight seed 7
ModelConfig smallConfig(double robustnessFeatureCap = 0) {
  ModelConfig config;
  config.positionScale = 2.0;
  config.seed = 7;
  config.robustnessFeatureCap = robustnessFeatureCap;
  return config;
}

TrainOptions fewEpochs(int epochs) {
  TrainOptions options;
  options.epochs = epochs;
  options.batch = 8;
  return options;
}

}  // namespace

class TestDiffusionModel : public QObject {
  Q_OBJECT
  std::unique_ptr<test::TablePlacements> table_;
  std::unique_ptr<DiffusionModel> model_;
  std::vector<EpochLog> log_;

  SceneInput scene() const { return table_->scene(); }
  const PointCloud& object() const { return table_->planner.objectCloud(); }
  // a model and its reloaded file give the same candidates for `so`, pose for pose, bit for bit
  bool sameSamples(const DiffusionModel& a, const DiffusionModel& b, const SampleOptions& so) const {
    const auto pa = a.sample(scene(), object().points, object().normals, so);
    const auto pb = b.sample(scene(), object().points, object().normals, so);
    if (pa.size() != pb.size()) return false;
    for (std::size_t i = 0; i < pa.size(); ++i) {
      if (pa[i].position != pb[i].position || pa[i].orientation.coeffs() != pb[i].orientation.coeffs()) return false;
    }
    return true;
  }

 private Q_SLOTS:
  void initTestCase() {
    table_ = std::make_unique<test::TablePlacements>();
    ModelConfig config = smallConfig();
    config.queryPoints = 0;  // every object point queries its neighbours
    model_ = std::make_unique<DiffusionModel>(config);
    TrainOptions options = fewEpochs(300);
    options.augment = false;
    options.learningRate = 2e-3;
    options.seed = 3;
    NullProgress quiet;
    log_ = model_->train(table_->examples, options, quiet);
  }

  void trainingLowersTheLoss() {
    QCOMPARE(int(log_.size()), 300);
    // one batch per epoch with random timesteps: compare averages, not single epochs
    double first = 0, last = 0;
    for (int i = 0; i < 5; ++i) first += log_[static_cast<std::size_t>(i)].loss / 5;
    for (int i = 280; i < 300; ++i) last += log_[static_cast<std::size_t>(i)].loss / 20;
    QVERIFY2(last * 4 <= first, qPrintable(QString("mean loss %1 -> %2").arg(first).arg(last)));
    QCOMPARE(model_->metadata().epochs, 300);
    QVERIFY(model_->metadata().finalLoss > 0);
    // cosine schedule with warm-up: rises for 5 epochs, ends near zero
    QVERIFY(log_[4].learningRate > log_[0].learningRate);
    QVERIFY(log_.back().learningRate < 0.01 * log_[5].learningRate);
  }

  void minSnrWeighting() {
    // γ → 0 makes every weight min(SNR, γ)/γ exactly 1: the weighted path must reproduce the plain MSE;
    // γ = 5 down-weights the high-noise steps, so the same first epoch reports a smaller loss
    auto firstLosses = [&](double gamma) {
      DiffusionModel m(smallConfig());
      TrainOptions options = fewEpochs(3);
      options.augment = false;
      options.minSnrGamma = gamma;
      NullProgress quiet;
      std::vector<double> out;
      for (const auto& e : m.train(table_->examples, options, quiet)) out.push_back(e.loss);
      return out;
    };
    const auto plain = firstLosses(0), unit = firstLosses(1e-30), weighted = firstLosses(5);
    for (int i = 0; i < 3; ++i) {
      QVERIFY2(std::abs(plain[i] - unit[i]) <= 1e-6 * plain[i],
               qPrintable(QString("%1 vs %2").arg(plain[i]).arg(unit[i])));
    }
    QVERIFY2(weighted[0] < 0.9 * plain[0], qPrintable(QString("%1 vs %2").arg(weighted[0]).arg(plain[0])));
  }

  void samplesAreSeededRotations() {
    SampleOptions so(SamplerConfig::preset("paper"));  // the paper's sampler, which these tests measure
    so.count = 4;
    so.guidance = 0;
    so.seed = 1;
    const auto a = model_->sample(scene(), object().points, object().normals, so);
    const auto b = model_->sample(scene(), object().points, object().normals, so);
    QCOMPARE(int(a.size()), 4);
    for (std::size_t i = 0; i < a.size(); ++i) {
      QVERIFY(a[i].position == b[i].position && a[i].orientation.coeffs() == b[i].orientation.coeffs());
      QVERIFY(std::abs(a[i].orientation.norm() - 1) < 1e-12);
      QVERIFY(a[i].position.allFinite());
    }
  }

  void traceMeasuresEachPartOfTheStep() {
    // the last step adds no noise: the position moves by exactly the recorded denoising update (with the
    // guidance on the estimate, the update of the guided estimate); the noise's σ falls to 0 there
    for (const bool onEstimate : {false, true}) {
      for (const double gamma : {0.0, 0.1}) {
        SampleOptions so(SamplerConfig::preset("paper"));  // the paper's sampler, which these tests measure
        so.count = 3;
        so.steps = 10;
        so.guidance = gamma;
        so.guidanceEvery = 1;
        so.guideCleanEstimate = onEstimate;
        so.seed = 2;
        SampleTrace trace;
        const auto poses = model_->sample(scene(), object().points, object().normals, so, &trace);
        const std::size_t last = trace.timesteps.size() - 1;
        QCOMPARE(int(trace.noiseSigma.size()), 10);
        QCOMPARE(trace.noiseSigma[last], 0.0);
        for (std::size_t s = 0; s + 1 < last; ++s) QVERIFY(trace.noiseSigma[s] > trace.noiseSigma[s + 1]);
        double guided = 0;
        for (std::size_t i = 0; i < poses.size(); ++i) {
          const Eigen::Vector3d before = trace.poses[last - 1][i].head<3>(), after = trace.poses[last][i].head<3>();
          if (!onEstimate && gamma > 0) continue;  // the sample's guidance step adds to the update
          QVERIFY2(std::abs((after - before).norm() - trace.denoiseMoves[last][i]) < 1e-9,
                   qPrintable(QString("%1 vs %2").arg((after - before).norm()).arg(trace.denoiseMoves[last][i])));
          QCOMPARE(poses[i].position, after);
        }
        for (const auto& step : trace.guidanceMoves) {
          for (const double g : step) guided += g;
        }
        QVERIFY(gamma > 0 ? guided > 0 : guided == 0);
      }
    }
    // without guidance the estimate switch changes nothing, bit for bit
    SampleOptions a(SamplerConfig::preset("paper"));  // the paper's sampler, which these tests measure
    a.count = 3;
    a.steps = 10;
    a.guidance = 0;
    SampleOptions b = a;
    b.guideCleanEstimate = true;
    const auto pa = model_->sample(scene(), object().points, object().normals, a);
    const auto pb = model_->sample(scene(), object().points, object().normals, b);
    for (std::size_t i = 0; i < pa.size(); ++i) QCOMPARE(pa[i].position, pb[i].position);
    // with it, the two guidance targets give different candidates
    a.guidance = b.guidance = 0.1;
    a.guidanceEvery = b.guidanceEvery = 1;
    const auto ga = model_->sample(scene(), object().points, object().normals, a);
    const auto gb = model_->sample(scene(), object().points, object().normals, b);
    double differ = 0;
    for (std::size_t i = 0; i < ga.size(); ++i) differ += (ga[i].position - gb[i].position).norm();
    QVERIFY(differ > 1e-6);
  }

  void fileRoundTripAndTruncation() {
    QTemporaryDir dir;
    const std::string path = dir.path().toStdString() + "/m.pt";
    model_->save(path);
    const DiffusionModel loaded = DiffusionModel::load(path);
    QCOMPARE(loaded.metadata().epochs, 300);
    QCOMPARE(loaded.config().positionScale, 2.0);
    SampleOptions so(SamplerConfig::preset("paper"));  // the paper's sampler, which these tests measure
    so.count = 3;
    so.seed = 5;
    so.guidance = 0.1;
    QVERIFY(sameSamples(*model_, loaded, so));
    const std::string bytes = readFile(path);
    const std::string cut = dir.path().toStdString() + "/cut.pt";
    writeFileAtomically(cut, bytes.substr(0, bytes.size() / 2));
    bool threw = false;
    try {
      DiffusionModel::load(cut);
    } catch (const InputError& e) {
      threw = std::string(e.what()) ==
              cut + ": is truncated or corrupted (not a readable model archive); re-train or copy it again";
    }
    QVERIFY(threw);
    QFileInfo info(QString::fromStdString(path));
    QVERIFY2(info.size() < 10 * 1024 * 1024, qPrintable(QString::number(info.size())));
  }

  // sampling's CPU kernels and packed weights against the modules' own forward pass (training's): the same
  // candidates to float rounding, for the U-Net (convolutions of 90 rows on the kernels, of 180 on torch)
  // and the residual MLP, guided, across all 50 steps
  void cpuKernelsMatchTheModules() {
    ModelConfig mlpConfig = smallConfig();
    mlpConfig.denoiser = "mlp";
    const DiffusionModel mlp(mlpConfig);
    for (const DiffusionModel* m : std::vector<const DiffusionModel*>{model_.get(), &mlp}) {
      for (int count : {10, 20}) {
        SampleOptions so(SamplerConfig::preset("paper"));  // the paper's sampler, which these tests measure
        so.count = count;
        so.threads = 1;
        const auto fast = m->sample(scene(), object().points, object().normals, so);
        so.cpuKernels = false;
        const auto reference = m->sample(scene(), object().points, object().normals, so);
        QCOMPARE(fast.size(), reference.size());
        double worst = 0, worstDeg = 0;
        for (std::size_t i = 0; i < fast.size(); ++i) {
          worst = std::max(worst, (fast[i].position - reference[i].position).norm());
          worstDeg = std::max(worstDeg, fast[i].orientation.angularDistance(reference[i].orientation) * 180 / M_PI);
        }
        QVERIFY2(worst < 1e-4 && worstDeg < 1e-2, qPrintable(QString("%1, %2 candidates: %3 m, %4 deg")
                                                                 .arg(m->config().denoiser.c_str())
                                                                 .arg(count)
                                                                 .arg(worst)
                                                                 .arg(worstDeg)));
        QVERIFY(worst > 0);  // the two paths really differ (rounding), so both were run
      }
    }
  }

  void residualMlpRoundTrips() {
    // the ablation denoiser's file loads too (TorchScript's reader rejects keyword module names like "in")
    ModelConfig config;
    config.denoiser = "mlp";
    config.positionScale = 2.0;
    const DiffusionModel mlp(config);
    QTemporaryDir dir;
    const std::string path = dir.path().toStdString() + "/mlp.pt";
    mlp.save(path);
    const DiffusionModel loaded = DiffusionModel::load(path);
    QCOMPARE(loaded.config().denoiser, std::string("mlp"));
    SampleOptions so(SamplerConfig::preset("paper"));  // the paper's sampler, which these tests measure
    so.count = 2;
    so.steps = 5;
    so.guidance = 0;
    QVERIFY(sameSamples(mlp, loaded, so));
  }

  void robustnessFeatureChannel() {
    DiffusionModel m(smallConfig(50));
    const TrainOptions options = fewEpochs(2);
    NullProgress quiet;
    // training needs each example's robustness
    std::vector<TrainingExample> bare = table_->examples;
    for (auto& e : bare) e.sceneRobustness = nullptr;
    QString error;
    try {
      m.train(bare, options, quiet);
    } catch (const std::invalid_argument& e) {
      error = QString::fromStdString(e.what());
    }
    QCOMPARE(error, QString("training: this model takes the scene's robustness as input (robustness_feature_cap 50 N): "
                            "one value per scene point is needed"));
    QCOMPARE(int(m.train(table_->examples, options, quiet).size()), 2);
    // the file keeps the channel; the same samples after loading
    QTemporaryDir dir;
    const std::string path = dir.path().toStdString() + "/r.pt";
    m.save(path);
    const DiffusionModel loaded = DiffusionModel::load(path);
    QCOMPARE(loaded.config().robustnessFeatureCap, 50.0);
    SampleOptions so(SamplerConfig::preset("paper"));  // the paper's sampler, which these tests measure
    so.count = 3;
    so.steps = 10;
    so.guidance = 0;
    so.seed = 2;
    QVERIFY(sameSamples(m, loaded, so));
    // the channel is read: another robustness field gives other candidates (unguided, same seed)
    SceneInput flat = scene();
    for (auto& r : flat.robustness) r = std::numeric_limits<double>::infinity();
    const auto a = m.sample(scene(), object().points, object().normals, so);
    const auto c = m.sample(flat, object().points, object().normals, so);
    QVERIFY(a[0].position != c[0].position);
    // and sampling without it is refused
    SceneInput none = scene();
    none.robustness.clear();
    error.clear();
    try {
      m.sample(none, object().points, object().normals, so);
    } catch (const std::invalid_argument& e) {
      error = QString::fromStdString(e.what());
    }
    QVERIFY2(error.startsWith("sampling: this model takes the scene's robustness as input"), qPrintable(error));
    // the paper's input (cap 0) samples without robustness, unguided
    QCOMPARE(model_->config().robustnessFeatureCap, 0.0);
    QCOMPARE(int(model_->sample(none, object().points, object().normals, so).size()), 3);
  }
};

QTEST_GUILESS_MAIN(TestDiffusionModel)
#include "test_diffusion_model.moc"
