#include "jobs/statics_jobs.h"

#include <QCoreApplication>
#include <cmath>

#include "poise/base/random.h"
#include "poise/scene/body_geometry.h"
#include "poise/scene/scene_io.h"
#include "poise/statics/scene_robustness.h"
#include "poise/statics/statics_model.h"

namespace poise::app {

QString formatNewtons(double value) {
  if (std::isinf(value)) return value > 0 ? QStringLiteral("+∞") : QStringLiteral("−∞");
  return QStringLiteral("%1 N").arg(value, 0, 'g', 4);
}

StabilityJob::StabilityJob(SceneSpec scene, FrictionPyramid pyramid, QObject* parent)
    : Job(parent), scene_(std::move(scene)), pyramid_(pyramid) {}

void StabilityJob::run(Progress& progress) {
  progress.report(0, "compiling");
  const StaticsModel model = compile(scene_);
  if (progress.cancelled()) throw Cancelled();
  for (const Penetration& p : model.penetrations) {
    penetration_ =
        model.bodies[static_cast<std::size_t>(p.a)].name + " and " + model.bodies[static_cast<std::size_t>(p.b)].name;
    summary_ = tr("Unstable: '%1' and '%2' interpenetrate by %3 mm")
                   .arg(QString::fromStdString(model.bodies[static_cast<std::size_t>(p.a)].name),
                        QString::fromStdString(model.bodies[static_cast<std::size_t>(p.b)].name))
                   .arg(p.depth * 1000, 0, 'g', 3);
    return;
  }
  if (model.movableCount() == 0) {
    report_.stable = true;
    summary_ = tr("Stable (no movable body)");
    return;
  }
  progress.report(0.3, "solving");
  report_ = checkStability(model, pyramid_);
  progress.report(1, "done");
  if (report_.stable)
    summary_ = tr("Stable (%n movable bodies, ", nullptr, static_cast<int>(model.movableCount())) +
               tr("%n point contacts)", nullptr, static_cast<int>(model.pointContactCount()));
  else
    summary_ = report_.unstableBody.empty()
                   ? tr("Unstable")
                   : tr("Unstable: '%1' cannot be balanced").arg(QString::fromStdString(report_.unstableBody));
}

RobustnessJob::RobustnessJob(SceneSpec scene, RobustnessJobOptions options, QObject* parent)
    : Job(parent), scene_(std::move(scene)), options_(std::move(options)) {}

void RobustnessJob::run(Progress& progress) {
  progress.report(0, "sampling");
  const std::vector<BodyGeometry> geometry = makeSceneGeometry(scene_);
  CloudOptions co;
  co.points = options_.points;
  co.seed = options_.seed;
  co.movableOnly = true;
  PointCloud cloud = sampleSurfaceCloud(geometry, co);
  if (progress.cancelled()) throw Cancelled();
  progress.report(0.02, "compiling");
  const StaticsModel model = compile(scene_);
  SceneFieldOptions fo;
  fo.engine = options_.engine;
  fo.pyramid.sides = options_.pyramidSides;
  fo.check = options_.check;
  fo.push = options_.push;
  fo.threads = options_.threads;
  // the field reports 0..1 of its own work: map it into 0.05..1
  struct Scaled final : Progress {
    Progress& outer;
    explicit Scaled(Progress& o) : outer(o) {}
    void report(double f, const std::string& stage) override { outer.report(0.05 + 0.95 * f, stage); }
    bool cancelled() const override { return outer.cancelled(); }
  } scaled(progress);
  const std::vector<RobustnessResult> results = sceneRobustnessField(model, cloud, fo, &scaled).results;
  auto& values = cloud.addScalar("robustness").values;
  modes_.resize(results.size());
  certainties_.resize(results.size());
  for (std::size_t i = 0; i < results.size(); ++i) {
    values[i] = results[i].value;
    modes_[i] = results[i].mode;
    certainties_[i] = results[i].certainty;
  }
  cloud_ = std::move(cloud);
  progress.report(1, "done");
}

ValidityJob::ValidityJob(SceneSpec scene, ValidityOptions options, QObject* parent)
    : Job(parent), scene_(std::move(scene)), options_(options) {}

void ValidityJob::run(Progress& progress) {
  if (!scene_.object) throw std::runtime_error("no object to place: load one first");
  progress.report(0, "validating");
  PlacementEvaluator evaluator(scene_, *scene_.object, scene_.baseDirectory);
  if (progress.cancelled()) throw Cancelled();
  report_ = evaluator.evaluate(scene_.object->X_WB, options_);
  progress.report(1, "done");
}

QString ValidityJob::summary() const {
  if (report_.valid) {
    QString text = tr("Valid placement");
    if (report_.robustnessComputed)
      text += tr(" — robustness min %1, median %2")
                  .arg(formatNewtons(report_.minRobustness), formatNewtons(report_.medianRobustness));
    return text;
  }
  QStringList reasons;
  for (const std::string& r : report_.reasons) reasons << QString::fromStdString(r);
  return tr("Invalid: %1").arg(reasons.isEmpty() ? tr("not valid") : reasons.join(QStringLiteral("; ")));
}

PlanJob::PlanJob(SceneSpec scene, PlannerOptions options, std::uint64_t seed, QObject* parent)
    : Job(parent), scene_(std::move(scene)), options_(std::move(options)), seed_(seed) {}

void PlanJob::run(Progress& progress) {
  if (!scene_.object) throw std::runtime_error("no object to place: load one first");
  progress.report(0, "scene robustness");
  ObjectSpec object;
  object.body = *scene_.object;
  object.baseDirectory = scene_.baseDirectory;
  Planner planner(scene_, object, options_);
  if (progress.cancelled()) throw Cancelled();
  progress.report(0.5, "planning");
  Rng rng(seed_);
  result_ = planner.plan(rng);
  progress.report(1, "done");
}

}  // namespace poise::app
