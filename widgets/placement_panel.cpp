#include "placement_panel.h"

#include <QDoubleSpinBox>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSlider>
#include <QUndoStack>
#include <QVBoxLayout>
#include <algorithm>

#include "jobs/sim_jobs.h"
#include "jobs/statics_jobs.h"
#include "poise/base/data_files.h"
#include "poise/scene/scene_io.h"
#include "scene_document.h"
#include "scene_edit_command.h"
#include "scene_edits.h"

namespace poise::gui {

namespace {

const char* const kValidStyle =
    "QLabel { background: #e8f5e9; color: #1b5e20; border: 1px solid #2e7d32; padding: 6px; }";
const char* const kInvalidStyle =
    "QLabel { background: #ffebee; color: #b71c1c; border: 1px solid #c62828; padding: 6px; }";
const char* const kPendingStyle = "QLabel { color: palette(mid); padding: 6px; }";

}  // namespace

PlacementPanel::PlacementPanel(app::SceneDocument* document, QUndoStack* undoStack, QWidget* parent)
    : QWidget(parent), document_(document), undo_(undoStack), runner_(new app::LatestJobRunner(this)) {
  setObjectName(QStringLiteral("placementPanel"));
  auto* layout = new QVBoxLayout(this);
  auto* buttons = new QHBoxLayout;
  load_ = new QPushButton(tr("Load Object…"), this);
  load_->setObjectName(QStringLiteral("placementLoad"));
  remove_ = new QPushButton(tr("Remove"), this);
  remove_->setObjectName(QStringLiteral("placementRemove"));
  plan_ = new QPushButton(tr("Plan"), this);
  plan_->setObjectName(QStringLiteral("placementPlan"));
  plan_->setToolTip(tr("Run the expert planner (robust variant, seed 0) and place the object at the pose found"));
  buttons->addWidget(load_);
  buttons->addWidget(remove_);
  buttons->addWidget(plan_);
  layout->addLayout(buttons);
  objectName_ = new QLabel(this);
  objectName_->setObjectName(QStringLiteral("placementObject"));
  objectName_->setWordWrap(true);
  layout->addWidget(objectName_);

  layout->addLayout(createPoseForm());
  report_ = new QLabel(this);
  report_->setObjectName(QStringLiteral("placementReport"));
  report_->setWordWrap(true);
  report_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(report_);
  simulate_ = new QPushButton(tr("Check in Simulation"), this);
  simulate_->setObjectName(QStringLiteral("placementSimulate"));
  simulate_->setToolTip(tr("Run the scene with the object in MuJoCo for 2 s from rest and play the motion back"));
  layout->addWidget(simulate_);
  simulation_ = new QLabel(this);
  simulation_->setObjectName(QStringLiteral("placementSimulation"));
  simulation_->setWordWrap(true);
  simulation_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(simulation_);
  auto* timeRow = new QHBoxLayout;
  time_ = new QSlider(Qt::Horizontal, this);
  time_->setObjectName(QStringLiteral("placementTime"));
  time_->setEnabled(false);
  time_->setMinimumWidth(40);
  time_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Fixed);
  timeLabel_ = new QLabel(this);
  timeLabel_->setObjectName(QStringLiteral("placementTimeLabel"));
  timeRow->addWidget(time_, 1);
  timeRow->addWidget(timeLabel_);
  layout->addLayout(timeRow);
  layout->addStretch(1);
  connect(simulate_, &QPushButton::clicked, this, &PlacementPanel::checkInSimulation);
  connect(time_, &QSlider::valueChanged, this, &PlacementPanel::showFrame);

  connect(load_, &QPushButton::clicked, this, &PlacementPanel::chooseObject);
  connect(remove_, &QPushButton::clicked, this, &PlacementPanel::removeObject);
  connect(plan_, &QPushButton::clicked, this, &PlacementPanel::plan);
  connect(document_, &app::SceneDocument::changed, this, &PlacementPanel::refresh);
  connect(runner_, &app::LatestJobRunner::jobDone, this, &PlacementPanel::showCheck);
  refresh();
}

// the object's pose: position (m) and roll, pitch, yaw (°)
QFormLayout* PlacementPanel::createPoseForm() {
  auto* form = new QFormLayout;
  static const char* const names[6] = {"placementX",    "placementY",     "placementZ",
                                       "placementRoll", "placementPitch", "placementYaw"};
  const QString labels[6] = {tr("x (m)"), tr("y (m)"), tr("z (m)"), tr("roll (°)"), tr("pitch (°)"), tr("yaw (°)")};
  for (int i = 0; i < 6; ++i) {
    pose_[i] = new QDoubleSpinBox(this);
    pose_[i]->setObjectName(QString::fromLatin1(names[i]));
    pose_[i]->setDecimals(i < 3 ? 4 : 2);
    pose_[i]->setRange(i < 3 ? -1000 : -180, i < 3 ? 1000 : 180);
    pose_[i]->setSingleStep(i < 3 ? 0.05 : 5);
    pose_[i]->setKeyboardTracking(false);
    form->addRow(labels[i], pose_[i]);
    connect(pose_[i], &QDoubleSpinBox::valueChanged, this, &PlacementPanel::poseEdited);
  }
  return form;
}

// the validity check's verdict (or why it could not run) under the pose
void PlacementPanel::showCheck(app::Job* job) {
  auto* validity = static_cast<app::ValidityJob*>(job);
  if (job->state() == app::Job::State::Finished) {
    valid_ = validity->report().valid;
    report_->setText(validity->summary());
    report_->setStyleSheet(QString::fromLatin1(valid_ ? kValidStyle : kInvalidStyle));
  } else if (job->state() == app::Job::State::Failed) {
    valid_ = false;
    report_->setText(tr("Cannot check the placement: %1").arg(job->errorText()));
    report_->setStyleSheet(QString::fromLatin1(kInvalidStyle));
  }
  Q_EMIT reportChanged(valid_);
}

PlacementPanel::~PlacementPanel() {
  if (planJob_) {
    planJob_->cancel();
    planJob_->wait();
  }
  if (simulateJob_) {
    simulateJob_->cancel();
    simulateJob_->wait();
  }
}

QString PlacementPanel::simulationText() const { return simulation_->text(); }

bool PlacementPanel::waitSimulated(int ms) {
  return app::processEventsUntil([this] { return simulateJob_ == nullptr; }, ms);
}

int PlacementPanel::frameCount() const { return simulated_ ? static_cast<int>(simulated_->report().frames.size()) : 0; }

void PlacementPanel::showFrame(int frame) {
  if (!simulated_ || simulated_->report().frames.empty()) return;
  const auto& frames = simulated_->report().frames;
  const std::size_t f = static_cast<std::size_t>(std::clamp(frame, 0, static_cast<int>(frames.size()) - 1));
  timeLabel_->setText(tr("t = %1 s").arg(frames[f].time, 0, 'f', 2));
  Q_EMIT posesToShow(simulated_->framePoses(f));
}

void PlacementPanel::checkInSimulation() {
  if (simulateJob_ || !document_->scene().object) return;
  simulateJob_ = new app::SimulationJob(document_->scene(), {}, this);
  simulate_->setEnabled(false);
  simulate_->setText(tr("Simulating…"));
  simulation_->setText(tr("MuJoCo is running the scene…"));
  simulation_->setStyleSheet(QString::fromLatin1(kPendingStyle));
  connect(simulateJob_, &app::Job::done, this, [this] {
    app::SimulationJob* job = simulateJob_;
    simulateJob_ = nullptr;
    simulate_->setText(tr("Check in Simulation"));
    simulate_->setEnabled(document_->scene().object.has_value());
    if (job->state() == app::Job::State::Finished) {
      const sim::SimulationReport& r = job->report();
      const bool settled = r.verdict == sim::SimulationVerdict::Settled;
      simulation_->setText(tr("MuJoCo: %1").arg(QString::fromStdString(r.summary(job->options()))));
      simulation_->setStyleSheet(QString::fromLatin1(settled ? kValidStyle : kInvalidStyle));
      simulated_.reset(job);
      time_->setRange(0, std::max(0, frameCount() - 1));
      time_->setEnabled(frameCount() > 1);
      time_->setValue(time_->maximum());
      showFrame(time_->value());
      Q_EMIT message(tr("Simulation: %1").arg(QString::fromStdString(r.summary(job->options()))));
      return;
    }
    if (job->state() == app::Job::State::Failed) {
      simulation_->setText(tr("Cannot simulate: %1").arg(job->errorText()));
      simulation_->setStyleSheet(QString::fromLatin1(kInvalidStyle));
    } else {
      simulation_->clear();
    }
    job->deleteLater();
  });
  simulateJob_->start();
}

QString PlacementPanel::reportText() const { return report_->text(); }

bool PlacementPanel::isBusy() const { return runner_->isBusy() || planJob_ != nullptr; }

bool PlacementPanel::waitIdle(int ms) { return runner_->waitIdle(ms); }

void PlacementPanel::refresh() {
  refreshing_ = true;
  const SceneSpec& scene = document_->scene();
  const bool have = scene.object.has_value();
  for (QDoubleSpinBox* box : pose_) box->setEnabled(have);
  remove_->setEnabled(have);
  plan_->setEnabled(have && !planJob_);
  simulate_->setEnabled(have && !simulateJob_);
  // a simulation of the scene as it was says nothing about the edited one
  if (simulated_) {
    simulated_.reset();
    simulation_->clear();
    simulation_->setStyleSheet(QString());
    time_->setEnabled(false);
    timeLabel_->clear();
    Q_EMIT posesToShow({});
  }
  if (have) {
    const Pose& X = scene.object->X_WB;
    const Eigen::Vector3d rpy = rpyDegreesFromQuaternion(X.orientation);
    for (int i = 0; i < 3; ++i) {
      pose_[i]->setValue(X.position[i]);
      pose_[3 + i]->setValue(rpy[i]);
    }
    objectName_->setText(tr("Object: %1").arg(QString::fromStdString(scene.object->name)));
  } else {
    objectName_->setText(tr("No object: load one (e.g. scenes/objects/cube.json)."));
  }
  refreshing_ = false;
  check();
}

void PlacementPanel::check() {
  const SceneSpec& scene = document_->scene();
  if (!scene.object) {
    valid_ = false;
    report_->clear();
    report_->setStyleSheet(QString());
    return;
  }
  report_->setText(tr("Checking…"));
  report_->setStyleSheet(QString::fromLatin1(kPendingStyle));
  SceneSpec copy = scene;
  copy.object = scene.object;
  ValidityOptions options;
  options.robustnessPoints = 512;
  runner_->request([copy, options] { return std::make_unique<app::ValidityJob>(copy, options); });
}

void PlacementPanel::poseEdited() {
  if (refreshing_ || !document_->scene().object) return;
  Pose X = document_->scene().object->X_WB;
  const Eigen::Vector3d rpyOld = rpyDegreesFromQuaternion(X.orientation);
  Eigen::Vector3d rpy;
  for (int i = 0; i < 3; ++i) {
    // keep the exact stored value when the box shows it unchanged
    if (std::abs(pose_[i]->value() - X.position[i]) > 0.5 * std::pow(10.0, -pose_[i]->decimals()))
      X.position[i] = pose_[i]->value();
    rpy[i] = pose_[3 + i]->value();
  }
  if ((rpy - rpyOld).cwiseAbs().maxCoeff() > 0.005) X.orientation = quaternionFromRpyDegrees(rpy);
  pushSceneEdit(undo_, document_, app::withObjectPose(document_->scene(), X), tr("Move object"), MergeObjectPose);
}

bool PlacementPanel::loadObject(const QString& path, QString* error) {
  const LoadResult<ObjectSpec> result = poise::loadObject(QFile::encodeName(path).toStdString());
  if (!result.ok()) {
    if (error) *error = QString::fromStdString(result.diagnostics.format());
    return false;
  }
  BodySpec body = result.value->body;
  const SceneSpec& scene = document_->scene();
  if (!scene.baseDirectory.empty())
    rebaseMeshPaths({&body}, result.value->baseDirectory, scene.baseDirectory);
  else if (body.shape.kind == ShapeSpec::Kind::Mesh)
    body.shape.meshFile = resolvePath(result.value->baseDirectory, body.shape.meshFile);
  else
    for (ShapePart& part : body.shape.parts)
      if (part.mesh) part.meshFile = resolvePath(result.value->baseDirectory, part.meshFile);
  // above the scene, where it can be seen and moved down, not buried at the origin
  body.X_WB = app::poseAboveScene(scene, body);
  pushSceneEdit(undo_, document_, app::withObject(scene, body), tr("Load object %1").arg(QFileInfo(path).fileName()));
  Q_EMIT message(tr("Object %1 loaded: place it with the pose fields or Shift+drag in the view")
                     .arg(QString::fromStdString(body.name)));
  return true;
}

void PlacementPanel::chooseObject() {
  // beside the scene, or the shipped objects for a scene not saved yet
  const std::string data = dataDirectory();
  const QString start = !document_->filePath().isEmpty() || data.empty()
                            ? QFileInfo(document_->filePath()).absolutePath()
                            : QString::fromStdString(data + "/scenes/objects");
  const QString path = QFileDialog::getOpenFileName(this, tr("Load Object to Place"), start,
                                                    tr("Poise objects (*.json);;All files (*)"));
  if (path.isEmpty()) return;
  QString error;
  if (!loadObject(path, &error)) Q_EMIT message(tr("Cannot load %1: %2").arg(QFileInfo(path).fileName(), error));
}

void PlacementPanel::removeObject() {
  pushSceneEdit(undo_, document_, app::withObject(document_->scene(), std::nullopt), tr("Remove object"));
}

void PlacementPanel::plan() {
  if (planJob_ || !document_->scene().object) return;
  PlannerOptions options;
  planJob_ = new app::PlanJob(document_->scene(), options, 0, this);
  plan_->setEnabled(false);
  plan_->setText(tr("Planning…"));
  connect(planJob_, &app::Job::done, this, [this] {
    app::PlanJob* job = planJob_;
    planJob_ = nullptr;
    plan_->setText(tr("Plan"));
    plan_->setEnabled(document_->scene().object.has_value());
    if (job->state() == app::Job::State::Finished) {
      const PlanResult& r = job->result();
      Q_EMIT message(r.success ? tr("Planner found a valid placement in %1 iterations").arg(r.iterations)
                               : tr("Planner found no valid placement in %1 iterations").arg(r.iterations));
      if (r.success)
        pushSceneEdit(undo_, document_, app::withObjectPose(document_->scene(), r.X_WO), tr("Plan placement"));
    } else if (job->state() == app::Job::State::Failed) {
      Q_EMIT message(tr("Planner failed: %1").arg(job->errorText()));
    }
    job->deleteLater();
  });
  planJob_->start();
}

}  // namespace poise::gui
