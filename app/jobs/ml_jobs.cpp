#include "jobs/ml_jobs.h"

#include <QFile>
#include <stdexcept>

#include "cli/ml_options.h"
#include "poise/base/file_io.h"
#include "poise/placement/dataset.h"

namespace poise::app {

namespace {

// a Progress reporting the part [from, to] of another one
class SubProgress final : public Progress {
 public:
  SubProgress(Progress& whole, double from, double to) : whole_(whole), from_(from), to_(to) {}
  void report(double fraction, const std::string& stage) override {
    whole_.report(from_ + (to_ - from_) * fraction, stage);
  }
  bool cancelled() const override { return whole_.cancelled(); }

 private:
  Progress& whole_;
  double from_, to_;
};

ObjectSpec objectOf(const SceneSpec& scene) {
  if (!scene.object) throw std::runtime_error("no object to place: load one first");
  ObjectSpec object;
  object.body = *scene.object;
  object.baseDirectory = scene.baseDirectory;
  return object;
}

}  // namespace

SampleJob::SampleJob(SceneSpec scene, std::shared_ptr<const ml::DiffusionModel> model, ml::ProposalOptions options,
                     std::vector<GuidanceSetting> settings, PlannerOptions planner, QObject* parent)
    : Job(parent),
      scene_(std::move(scene)),
      model_(std::move(model)),
      options_(std::move(options)),
      settings_(std::move(settings)),
      planner_(planner) {
  options_.trace = true;
  options_.stepClearance = true;
  if (settings_.empty()) settings_.push_back({options_.sampling.guidance, options_.sampling.guidanceEvery, true});
}

ml::ProposalOptions SampleJob::optionsOf(std::size_t k) const {
  ml::ProposalOptions o = options_;
  o.sampling.guidance = settings_.at(k).gamma;
  o.sampling.guidanceEvery = settings_.at(k).every;
  if (!settings_.at(k).corrections) static_cast<ml::SamplerConfig&>(o.sampling) = o.sampling.withoutCorrections();
  return o;
}

void SampleJob::run(Progress& progress) {
  const ObjectSpec object = objectOf(scene_);
  if (!model_) throw std::runtime_error("no model: load a model file first");
  progress.report(0, "scene robustness");
  const PlacementProblem problem(scene_, object, planner_);
  const double start = 0.2, share = (1 - start) / static_cast<double>(settings_.size());
  for (std::size_t k = 0; k < settings_.size(); ++k) {
    SubProgress part(progress, start + share * static_cast<double>(k), start + share * static_cast<double>(k + 1));
    proposals_.push_back(ml::proposePlacements(problem, *model_, optionsOf(k), &part));
  }
  progress.report(1, "done");
}

void writeProposalFile(const std::string& path, const ml::Proposal& proposal, const ml::ProposalOptions& options,
                       const std::string& scene, const std::string& model) {
  const ml::SampleOptions& so = options.sampling;
  cli::Json j;
  j["scene"] = scene;
  j["model"] = model;
  j["seed"] = so.seed;
  j["sampler"] = cli::samplerJson(so);
  j["settle"] = options.settle ? cli::settleJson(*options.settle) : cli::Json(nullptr);
  j["candidates"] = cli::candidatesJson(proposal);
  j["best"] = proposal.best < 0 ? cli::Json(nullptr) : cli::Json(proposal.best);
  j["valid_count"] = proposal.validCount;
  writeFileAtomically(path, j.dump(2) + "\n");
}

TrainJob::TrainJob(QString datasetDir, QString excludedScene, ml::TrainOptions options, QString outPath,
                   double robustnessFeatureCap, bool resume, QObject* parent)
    : Job(parent),
      dataset_(std::move(datasetDir)),
      excluded_(std::move(excludedScene)),
      outPath_(std::move(outPath)),
      options_(std::move(options)),
      robustnessFeatureCap_(robustnessFeatureCap),
      resume_(resume) {}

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
  const std::string out = QFile::encodeName(outPath_).toStdString();
  ml::DiffusionModel model = resume_ ? ml::DiffusionModel::fromCheckpoint(out + ".ckpt") : ml::DiffusionModel(config);
  ml::TrainOptions options = options_;
  options.checkpointPath = out + ".ckpt";
  if (resume_) options.resumeFrom = options.checkpointPath;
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
  metadata.objectName = data.objectName;
  log_ = model.train(set.examples, options, progress, metadata);
  model.save(out);
  progress.report(1, "done");
}

DatasetJob::DatasetJob(DatasetConfig config, QString outDir, QObject* parent)
    : Job(parent), config_(std::move(config)), outDir_(std::move(outDir)) {}

void DatasetJob::run(Progress& progress) {
  summary_ = generateDataset(config_, QFile::encodeName(outDir_).toStdString(), ShardSpec{}, progress);
}

}  // namespace poise::app
