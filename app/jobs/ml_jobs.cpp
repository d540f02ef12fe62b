#include "jobs/ml_jobs.h"

#include <QFile>
#include <stdexcept>

#include "poise/dataset.h"

namespace poise::app {

SampleJob::SampleJob(SceneSpec scene, std::shared_ptr<const ml::DiffusionModel> model, ml::SampleOptions options,
                     PlannerOptions planner, std::optional<SettleOptions> settle, QObject* parent)
    : Job(parent), scene_(std::move(scene)), model_(std::move(model)), options_(options), planner_(planner), settle_(settle) {}

void SampleJob::run(Progress& progress) {
  if (!scene_.object) throw std::runtime_error("no object to place: load one first");
  if (!model_) throw std::runtime_error("no model: load a model file first");
  progress.report(0, "scene robustness");
  ObjectSpec object;
  object.body = *scene_.object;
  object.baseDirectory = scene_.baseDirectory;
  const Planner clouds(scene_, object, planner_);
  if (progress.cancelled()) throw Cancelled();
  progress.report(0.3, "denoising");
  poses_ = model_->sample(ml::sceneInputFrom(clouds), clouds.objectCloud().points, clouds.objectCloud().normals,
                          options_, &trace_, &timing_);
  if (progress.cancelled()) throw Cancelled();
  progress.report(0.9, "validity");
  ValidityOptions quick;
  quick.pyramid = planner_.pyramid;
  quick.computeRobustness = false;
  for (const Pose& X : poses_) {
    if (settle_) settled_.push_back(settleAlongGravity(clouds.evaluator(), X, *settle_));
    reports_.push_back(clouds.evaluator().evaluate(settle_ ? settled_.back().X_WO : X, quick));
  }
  progress.report(1, "done");
}

TrainJob::TrainJob(QString datasetDir, QString excludedScene, ml::TrainOptions options, QString outPath,
                   double robustnessFeatureCap, QObject* parent)
    : Job(parent),
      dataset_(std::move(datasetDir)),
      excluded_(std::move(excludedScene)),
      outPath_(std::move(outPath)),
      options_(std::move(options)),
      robustnessFeatureCap_(robustnessFeatureCap) {}

void TrainJob::run(Progress& progress) {
  progress.report(0, "reading the dataset");
  const Dataset data = readDataset(QFile::encodeName(dataset_).toStdString());
  const std::string excluded = excluded_.toStdString();
  const ml::TrainingSet set = ml::trainingSet(data, excluded);
  if (set.examples.empty()) throw std::runtime_error("no placements left to train on");
  ml::ModelConfig config;
  config.positionScale = set.positionScale;
  config.seed = options_.seed;
  config.robustnessFeatureCap = robustnessFeatureCap_;
  ml::DiffusionModel model(config);
  const std::string out = QFile::encodeName(outPath_).toStdString();
  ml::TrainOptions options = options_;
  options.checkpointPath = out + ".ckpt";
  if (options.checkpointEvery <= 0) options.checkpointEvery = 10;
  if (options.checkpointMinutes < 0) options.checkpointMinutes = 5;  // as the CLI: a killed run can resume
  options.onEpoch = [this](const std::vector<ml::EpochLog>& rows) {
    log_ = rows;
    const ml::EpochLog& r = rows.back();
    Q_EMIT epochDone(r.epoch, r.loss, r.learningRate, r.seconds);
  };
  ml::ModelMetadata metadata;
  metadata.datasetManifestHash = data.identity;
  metadata.excludedScene = excluded;
  log_ = model.train(set.examples, options, progress, metadata);
  model.save(out);
  progress.report(1, "done");
}

}  // namespace poise::app
