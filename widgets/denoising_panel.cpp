#include "denoising_panel.h"

#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSlider>
#include <QSpinBox>
#include <QUndoStack>
#include <QVBoxLayout>
#include <cmath>

#include "jobs/ml_jobs.h"
#include "poise/limits.h"
#include "poise/data_files.h"
#include "poise/diagnostics.h"
#include "poise/ml/diffusion_model.h"
#include "scene_document.h"
#include "scene_edit_command.h"
#include "scene_edits.h"

namespace poise::gui {

DenoisingPanel::DenoisingPanel(app::SceneDocument* document, QUndoStack* undoStack, QWidget* parent)
    : QWidget(parent), document_(document), undo_(undoStack) {
  setObjectName(QStringLiteral("denoisingPanel"));
  auto* layout = new QVBoxLayout(this);
  load_ = new QPushButton(tr("Load Model…"), this);
  load_->setObjectName(QStringLiteral("denoiseLoadModel"));
  layout->addWidget(load_);
  modelInfo_ = new QLabel(tr("No model: load one (e.g. models/all.pt)."), this);
  modelInfo_->setObjectName(QStringLiteral("denoiseModel"));
  modelInfo_->setWordWrap(true);
  layout->addWidget(modelInfo_);

  auto* form = new QFormLayout;
  auto spin = [this](const char* name, int lo, int hi, int value, const QString& tip) {
    auto* box = new QSpinBox(this);
    box->setObjectName(QString::fromLatin1(name));
    box->setRange(lo, hi);
    box->setValue(value);
    box->setToolTip(tip);
    return box;
  };
  // the command line's limit, so that a typed 200 is taken as it is
  count_ = spin("denoiseCount", 1, static_cast<int>(inputLimits().candidates), 10,
                tr("candidates denoised in one batch (1 to %1)").arg(inputLimits().candidates));
  steps_ = spin("denoiseSteps", 1, 100, 50, tr("strided DDPM steps (the paper: 50)"));
  seed_ = spin("denoiseSeed", 0, 1000000000, 0, tr("the same seed gives the same candidates"));
  guidance_ = new QDoubleSpinBox(this);
  guidance_->setObjectName(QStringLiteral("denoiseGuidance"));
  guidance_->setRange(0, 100);
  guidance_->setDecimals(3);
  guidance_->setSingleStep(0.05);
  guidance_->setValue(0.1);
  guidance_->setToolTip(tr("robustness guidance weight γ (0 = none; the paper: 0.1)"));
  every_ = spin("denoiseEvery", 1, 100, 2, tr("guide every n-th step (the paper: 2)"));
  form->addRow(tr("candidates"), count_);
  form->addRow(tr("steps"), steps_);
  form->addRow(tr("seed"), seed_);
  form->addRow(tr("guidance γ"), guidance_);
  form->addRow(tr("guide every"), every_);
  settle_ = new QCheckBox(tr("settle along gravity"), this);
  settle_->setObjectName(QStringLiteral("denoiseSettle"));
  settle_->setToolTip(tr("beyond the paper: move each final pose straight up or down (at most %1 cm) to rest "
                         "in contact on the body below, level it onto its face if tilted by at most %2°, "
                         "then validate it there")
                          .arg(SettleOptions{}.maxShift * 100)
                          .arg(SettleOptions{}.maxTiltDegrees));
  form->addRow(QString(), settle_);
  layout->addLayout(form);
  sample_ = new QPushButton(tr("Sample"), this);
  sample_->setObjectName(QStringLiteral("denoiseSample"));
  layout->addWidget(sample_);
  summary_ = new QLabel(this);
  summary_->setObjectName(QStringLiteral("denoiseSummary"));
  summary_->setWordWrap(true);
  layout->addWidget(summary_);

  auto* row = new QHBoxLayout;
  row->addWidget(new QLabel(tr("candidate"), this));
  candidate_ = spin("denoiseCandidate", 1, 1, 1, tr("which candidate the object shows"));
  row->addWidget(candidate_, 1);
  layout->addLayout(row);
  step_ = new QSlider(Qt::Horizontal, this);
  step_->setObjectName(QStringLiteral("denoiseStep"));
  step_->setToolTip(tr("denoising step: 0 = the start noise x_T, the right end = the final pose"));
  step_->setPageStep(5);
  layout->addWidget(step_);
  stepInfo_ = new QLabel(this);
  stepInfo_->setObjectName(QStringLiteral("denoiseStepInfo"));
  stepInfo_->setWordWrap(true);
  stepInfo_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(stepInfo_);
  layout->addStretch(1);

  connect(load_, &QPushButton::clicked, this, &DenoisingPanel::chooseModel);
  connect(sample_, &QPushButton::clicked, this, &DenoisingPanel::sample);
  connect(step_, &QSlider::valueChanged, this, [this] { showStep(); });
  connect(candidate_, &QSpinBox::valueChanged, this, [this] { showStep(); });
  connect(document_, &app::SceneDocument::changed, this, &DenoisingPanel::refresh);
  connect(document_, &app::SceneDocument::loaded, this, &DenoisingPanel::clearResult);
  clearResult();
}

DenoisingPanel::~DenoisingPanel() {
  if (job_) {
    job_->cancel();
    job_->wait();
  }
}

bool DenoisingPanel::loadModel(const QString& path, QString* error) {
  try {
    auto model = std::make_shared<ml::DiffusionModel>(ml::DiffusionModel::load(QFile::encodeName(path).toStdString()));
    const ml::ModelMetadata& md = model->metadata();
    const double cap = model->config().robustnessFeatureCap;
    modelInfo_->setText(tr("%1: %2 denoiser, %3 context%4, %5 epochs, final loss %6, %7")
                            .arg(QFileInfo(path).fileName(), QString::fromStdString(model->config().denoiser),
                                 QString::fromStdString(model->config().context),
                                 cap > 0 ? tr(" with robustness input (cap %1 N)").arg(cap) : QString())
                            .arg(md.epochs)
                            .arg(md.finalLoss, 0, 'g', 4)
                            .arg(md.excludedScene.empty() ? tr("trained on every scene of its data")
                                                          : tr("scene %1 left out").arg(QString::fromStdString(md.excludedScene))));
    model_ = std::move(model);
    clearResult();
    Q_EMIT message(tr("Model %1 loaded").arg(QFileInfo(path).fileName()));
    return true;
  } catch (const std::exception& e) {
    if (error) *error = QString::fromStdString(e.what());
    return false;
  }
}

void DenoisingPanel::chooseModel() {
  const std::string data = dataDirectory();  // the shipped models
  const QString path = QFileDialog::getOpenFileName(this, tr("Load Diffusion Model"),
                                                    data.empty() ? QString() : QString::fromStdString(data + "/models"),
                                                    tr("Poise models (*.pt);;All files (*)"));
  if (path.isEmpty()) return;
  QString error;
  if (!loadModel(path, &error)) Q_EMIT message(tr("Cannot load the model: %1").arg(error));
}

void DenoisingPanel::sample() {
  if (job_ || !model_ || !document_->scene().object) return;
  ml::SampleOptions options;
  options.count = count_->value();
  options.steps = steps_->value();
  options.seed = static_cast<std::uint64_t>(seed_->value());
  options.guidance = guidance_->value();
  options.guidanceEvery = every_->value();
  job_ = new app::SampleJob(document_->scene(), model_, options, {},
                            settle_->isChecked() ? std::optional<SettleOptions>(SettleOptions{}) : std::nullopt, this);
  summary_->setText(tr("Sampling…"));
  connect(job_, &app::Job::done, this, [this] {
    app::SampleJob* job = job_;
    job_ = nullptr;
    const bool ok = job->state() == app::Job::State::Finished;
    if (ok) {
      result_.reset(job);
      job->setParent(nullptr);
      int valid = 0;
      for (const auto& r : result_->reports()) valid += r.valid ? 1 : 0;
      const ml::SampleTiming& t = result_->timing();
      summary_->setText(tr("%1 of %2 candidates valid — %3 s (network %4, guidance %5, observation %6)")
                            .arg(valid)
                            .arg(result_->poses().size())
                            .arg(t.total, 0, 'f', 2)
                            .arg(t.network, 0, 'f', 2)
                            .arg(t.guidance, 0, 'f', 2)
                            .arg(t.observation, 0, 'f', 2));
      updating_ = true;
      candidate_->setRange(1, static_cast<int>(result_->poses().size()));
      candidate_->setValue(1);
      step_->setRange(0, stepCount());
      step_->setValue(stepCount());
      updating_ = false;
      showStep();
    } else {
      summary_->setText(job->state() == app::Job::State::Failed ? tr("Sampling failed: %1").arg(job->errorText())
                                                                : tr("Sampling cancelled"));
      job->deleteLater();
    }
    refresh();
    Q_EMIT sampled(ok);
  });
  refresh();
  job_->start();
}

bool DenoisingPanel::waitIdle(int ms) {
  return app::processEventsUntil([this] { return job_ == nullptr; }, ms);
}

int DenoisingPanel::stepCount() const {
  return result_ ? static_cast<int>(result_->trace().poses.size() + (result_->settled().empty() ? 0 : 1)) : 0;
}
int DenoisingPanel::candidateCount() const { return result_ ? static_cast<int>(result_->poses().size()) : 0; }

Pose DenoisingPanel::poseAt(int candidate, int step) const {
  const ml::SampleTrace& trace = result_->trace();
  const auto c = static_cast<std::size_t>(candidate);
  if (static_cast<std::size_t>(step) > trace.poses.size()) return result_->settled().at(c).X_WO;
  return ml::fromVector9(step == 0 ? trace.start.at(c) : trace.poses.at(static_cast<std::size_t>(step) - 1).at(c));
}

void DenoisingPanel::setStep(int step) { step_->setValue(step); }
void DenoisingPanel::setCandidate(int candidate) { candidate_->setValue(candidate + 1); }
QString DenoisingPanel::stepText() const { return stepInfo_->text(); }
QString DenoisingPanel::summaryText() const { return summary_->text(); }

void DenoisingPanel::showStep() {
  if (updating_ || !result_) return;
  const int s = step_->value(), c = candidate_->value() - 1;
  stepInfo_->setText(describeStep());
  if (document_->scene().object) {
    pushSceneEdit(undo_, document_, app::withObjectPose(document_->scene(), poseAt(c, s)), tr("Denoising step"),
                  MergeDenoisingStep);
  }
}

QString DenoisingPanel::describeStep() const {
  const int s = step_->value(), c = candidate_->value() - 1;
  const ml::SampleTrace& trace = result_->trace();
  QString text;
  if (s == 0) {
    text = tr("Start: x_T, pure noise (t = %1).").arg(trace.timesteps.empty() ? 0 : trace.timesteps.front());
  } else if (static_cast<std::size_t>(s) > trace.poses.size()) {
    const SettleResult& settled = result_->settled()[static_cast<std::size_t>(c)];
    const QString levelled = settled.levelledDegrees > 0
                                 ? tr(" and levelled by %1°").arg(settled.levelledDegrees, 0, 'f', 1)
                                 : QString();
    text = settled.settled ? tr("Settled: moved %1 cm %2%3 to rest on %4.")
                                 .arg(std::abs(settled.shift) * 100, 0, 'f', 1)
                                 .arg(settled.shift >= 0 ? tr("up") : tr("down"), levelled,
                                      QString::fromStdString(settled.restingOn))
                           : tr("Not settled: resting contact is more than %1 cm away; the sampled pose is kept.")
                                 .arg(SettleOptions{}.maxShift * 100);
  } else {
    const auto su = static_cast<std::size_t>(s - 1);
    const int t = trace.timesteps[su];
    const int next = su + 1 < trace.timesteps.size() ? trace.timesteps[su + 1] : 0;
    text = tr("Step %1 of %2: t = %3 → %4, ").arg(s).arg(trace.poses.size()).arg(t).arg(next);
    text += trace.guided[su] ? tr("guided, J = %1").arg(trace.J[su][static_cast<std::size_t>(c)], 0, 'g', 4)
                             : tr("not guided");
    text += QLatin1Char('.');
  }
  const ValidityReport& r = result_->reports()[static_cast<std::size_t>(c)];
  QStringList reasons;
  for (const auto& why : r.reasons) reasons << QString::fromStdString(why);
  text += tr("\nCandidate %1 of %2, final pose: %3").arg(c + 1).arg(candidateCount())
              .arg(r.valid ? tr("valid") : tr("invalid (%1)").arg(reasons.join(QStringLiteral("; "))));
  return text;
}

void DenoisingPanel::clearResult() {
  result_.reset();
  updating_ = true;
  candidate_->setRange(1, 1);
  step_->setRange(0, 0);
  updating_ = false;
  stepInfo_->setText(tr("Sample to step through the denoising of each candidate."));
  summary_->clear();
  refresh();
}

void DenoisingPanel::syncStepToObject() {
  // after an undo (or any edit) of the object's pose, the slider shows the step the object is at, or says
  // that it is at none
  if (updating_ || !result_ || !document_->scene().object) return;
  const Pose& X = document_->scene().object->X_WB;
  const int c = candidate_->value() - 1;
  if (poseAt(c, step_->value()) == X) {
    stepInfo_->setText(describeStep());
    return;
  }
  for (int s = step_->minimum(); s <= step_->maximum(); ++s) {
    if (poseAt(c, s) == X) {
      updating_ = true;
      step_->setValue(s);
      updating_ = false;
      stepInfo_->setText(describeStep());  // no edit: the object is there already, and the redo stack stays
      return;
    }
  }
  stepInfo_->setText(tr("The object has been moved off the denoising path (an edit or an undo); choose a step "
                        "to put it back on it."));
}

void DenoisingPanel::refresh() {
  syncStepToObject();
  const bool haveObject = document_->scene().object.has_value();
  sample_->setEnabled(model_ && haveObject && !job_);
  sample_->setToolTip(!model_ ? tr("Load a model first") : !haveObject ? tr("Load an object to place first") : QString());
  sample_->setText(job_ ? tr("Sampling…") : tr("Sample"));
  settle_->setEnabled(!job_);
  candidate_->setEnabled(result_ != nullptr);
  step_->setEnabled(result_ != nullptr);
}

}  // namespace poise::gui
