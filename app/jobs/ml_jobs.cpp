#include "jobs/ml_jobs.h"

#include <stdexcept>

namespace poise::app {

SampleJob::SampleJob(SceneSpec scene, std::shared_ptr<const ml::DiffusionModel> model, ml::SampleOptions options,
                     PlannerOptions planner, QObject* parent)
    : Job(parent), scene_(std::move(scene)), model_(std::move(model)), options_(options), planner_(planner) {}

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
  for (const Pose& X : poses_) reports_.push_back(clouds.evaluator().evaluate(X, quick));
  progress.report(1, "done");
}

}  // namespace poise::app
