#include "denoising_panel.h"
#include "sampler_form.h"

#include <QCheckBox>
#include <QComboBox>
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
#include <QTimer>
#include <QUndoStack>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>
#include <limits>

#include "heatmap_scale.h"
#include "jobs/ml_jobs.h"
#include "jobs/statics_jobs.h"
#include "poise/base/data_files.h"
#include "poise/base/diagnostics.h"
#include "poise/base/limits.h"
#include "poise/ml/diffusion_model.h"
#include "poise/ml/pose_representation.h"
#include "scene_document.h"
#include "scene_edit_command.h"
#include "scene_edits.h"

namespace poise::gui {
namespace {

constexpr double kArrowLength = 0.15;  // m, the longer step arrow as drawn
constexpr double kArcRadius = 0.12;    // m, the guidance rotation's arc about the centre
constexpr double kArcSweep = 1.5708;   // rad, the arc's sweep as drawn (a quarter turn)

// the largest 1, 2 or 5 × 10^k not above `raw` (≥ 1)
double roundFactor(double raw) {
  if (!(raw > 1) || !std::isfinite(raw)) return 1;
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * decade <= raw) return m * decade;
  return decade;
}

QString millimetres(double metres) { return QObject::tr("%1 mm").arg(metres * 1000, 0, 'g', 3); }

}  // namespace

namespace {

QSpinBox* spinBox(QWidget* parent, const char* name, int lo, int hi, int value, const QString& tip) {
  auto* box = new QSpinBox(parent);
  box->setObjectName(QString::fromLatin1(name));
  box->setRange(lo, hi);
  box->setValue(value);
  box->setToolTip(tip);
  return box;
}

}  // namespace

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
  mismatch_ = new QLabel(this);
  mismatch_->setObjectName(QStringLiteral("denoiseMismatch"));
  mismatch_->setWordWrap(true);
  mismatch_->setStyleSheet(QStringLiteral("color: #b35900"));
  mismatch_->hide();
  layout->addWidget(mismatch_);

  layout->addLayout(createSamplingForm());
  createRunControls(layout);
  createStepControls(layout);
  layout->addStretch(1);
  connectControls();
}

// the batch's settings: count, seed, the sampler's (preset and every field), settling, robustness, the A/B
QFormLayout* DenoisingPanel::createSamplingForm() {
  auto* form = new QFormLayout;
  // the command line's limit, so that a typed 200 is taken as it is
  count_ = spinBox(this, "denoiseCount", 1, static_cast<int>(inputLimits().candidates), 10,
                   tr("candidates denoised in one batch (1 to %1)").arg(inputLimits().candidates));
  seed_ = spinBox(this, "denoiseSeed", 0, 1000000000, 0, tr("the same seed gives the same candidates"));
  form->addRow(tr("candidates"), count_);
  form->addRow(tr("seed"), seed_);
  // every sampler setting, from the one declaration the CLI and serve read
  sampler_ = new SamplerForm(this);
  sampler_->setObjectName(QStringLiteral("denoiseSampler"));
  form->addRow(sampler_);
  settle_ = new QCheckBox(tr("settle along gravity"), this);
  settle_->setObjectName(QStringLiteral("denoiseSettle"));
  settle_->setToolTip(tr("beyond the paper: move each final pose straight up or down (at most %1 cm) to rest "
                         "in contact on the body below, level it onto its face if tilted by at most %2°, "
                         "then validate it there")
                          .arg(SettleOptions{}.maxShift * 100)
                          .arg(SettleOptions{}.maxTiltDegrees));
  form->addRow(QString(), settle_);
  robustness_ = new QCheckBox(tr("robustness after placing"), this);
  robustness_->setObjectName(QStringLiteral("denoiseRobustness"));
  robustness_->setChecked(true);
  robustness_->setToolTip(tr("the minimum and median robustness of the scene with each stable candidate placed "
                             "(%1 points, as `sample`); off: faster")
                              .arg(ValidityOptions{}.robustnessPoints));
  form->addRow(QString(), robustness_);
  auto* compareRow = new QHBoxLayout;
  compare_ = new QCheckBox(tr("compare with γ"), this);
  compare_->setObjectName(QStringLiteral("denoiseCompare"));
  compare_->setToolTip(
      tr("also sample run B from the same seeds with this γ and every other setting the same, "
         "overlaid in the view (A orange, B blue)"));
  guidanceB_ = new QDoubleSpinBox(this);
  guidanceB_->setObjectName(QStringLiteral("denoiseGuidanceB"));
  guidanceB_->setRange(0, 100);
  guidanceB_->setDecimals(3);
  guidanceB_->setSingleStep(0.05);
  guidanceB_->setValue(0);
  guidanceB_->setToolTip(tr("run B's guidance weight (0 = none)"));
  correctionsB_ = new QCheckBox(tr("corrections"), this);
  correctionsB_->setObjectName(QStringLiteral("denoiseCorrectionsB"));
  correctionsB_->setChecked(true);
  correctionsB_->setToolTip(
      tr("run B with the corrections of run A's settings (contact, drop, level, support, load); "
         "off: run B without them, to see what they do apart from γ"));
  compareRow->addWidget(compare_);
  compareRow->addWidget(guidanceB_, 1);
  compareRow->addWidget(correctionsB_);
  form->addRow(compareRow);
  return form;
}

// sample, cancel, the batch's summary
void DenoisingPanel::createRunControls(QVBoxLayout* layout) {
  auto* buttons = new QHBoxLayout;
  sample_ = new QPushButton(tr("Sample"), this);
  sample_->setObjectName(QStringLiteral("denoiseSample"));
  cancel_ = new QPushButton(tr("Cancel"), this);
  cancel_->setObjectName(QStringLiteral("denoiseCancel"));
  buttons->addWidget(sample_, 1);
  buttons->addWidget(cancel_);
  layout->addLayout(buttons);
  summary_ = new QLabel(this);
  summary_->setObjectName(QStringLiteral("denoiseSummary"));
  summary_->setWordWrap(true);
  layout->addWidget(summary_);
}

// the candidate and the step: spin box, slider, step buttons, play, what the view shows, the step's text
void DenoisingPanel::createStepControls(QVBoxLayout* layout) {
  auto* row = new QHBoxLayout;
  row->addWidget(new QLabel(tr("candidate"), this));
  candidate_ = spinBox(this, "denoiseCandidate", 1, 1, 1, tr("which candidate the object shows"));
  row->addWidget(candidate_, 1);
  layout->addLayout(row);
  step_ = new QSlider(Qt::Horizontal, this);
  step_->setObjectName(QStringLiteral("denoiseStep"));
  step_->setToolTip(tr("denoising step: 0 = the start noise x_T, the right end = the final pose"));
  step_->setPageStep(5);
  auto* stepRow = new QHBoxLayout;
  play_ = new QPushButton(tr("Play"), this);
  play_->setObjectName(QStringLiteral("denoisePlay"));
  play_->setCheckable(true);
  play_->setToolTip(tr("step through the denoising (all candidates move)"));
  stepRow->addWidget(play_);
  stepRow->addWidget(step_, 1);
  layout->addLayout(stepRow);
  timer_ = new QTimer(this);
  timer_->setInterval(120);
  auto* showRow = new QHBoxLayout;
  ghosts_ = new QCheckBox(tr("all candidates"), this);
  ghosts_->setObjectName(QStringLiteral("denoiseGhosts"));
  ghosts_->setChecked(true);
  ghosts_->setToolTip(
      tr("the other candidates as ghosts in their final verdict's colour: green valid, red "
         "penetrating, blue not in contact, orange unstable; the selected one's path as a line"));
  arrows_ = new QCheckBox(tr("step arrows"), this);
  arrows_->setObjectName(QStringLiteral("denoiseArrows"));
  arrows_->setChecked(true);
  arrows_->setToolTip(
      tr("the selected candidate's step from the previous pose (blue) and its guidance part γ∇J "
         "(red), magnified by the factor the step text gives"));
  showRow->addWidget(ghosts_);
  showRow->addWidget(arrows_);
  layout->addLayout(showRow);
  stepInfo_ = new QLabel(this);
  stepInfo_->setObjectName(QStringLiteral("denoiseStepInfo"));
  stepInfo_->setWordWrap(true);
  stepInfo_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(stepInfo_);
}

void DenoisingPanel::connectControls() {
  connect(load_, &QPushButton::clicked, this, &DenoisingPanel::chooseModel);
  connect(sample_, &QPushButton::clicked, this, &DenoisingPanel::sample);
  connect(cancel_, &QPushButton::clicked, this, &DenoisingPanel::cancel);
  connect(play_, &QPushButton::toggled, this, &DenoisingPanel::setPlaying);
  connect(timer_, &QTimer::timeout, this, [this] {
    if (step_->value() >= step_->maximum()) {
      setPlaying(false);
      return;
    }
    step_->setValue(step_->value() + 1);
  });
  connect(ghosts_, &QCheckBox::toggled, this, [this] { emitOverlay(); });
  connect(arrows_, &QCheckBox::toggled, this, [this] { emitOverlay(); });
  connect(compare_, &QCheckBox::toggled, this, [this] { refresh(); });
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
                            .arg(md.excludedScene.empty()
                                     ? tr("trained on every scene of its data")
                                     : tr("scene %1 left out").arg(QString::fromStdString(md.excludedScene))));
    model_ = std::move(model);
    modelPath_ = path;
    clearResult();
    Q_EMIT message(tr("Model %1 loaded").arg(QFileInfo(path).fileName()));
    Q_EMIT modelChanged();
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

ml::ProposalOptions DenoisingPanel::proposalOptions() const {
  ml::ProposalOptions options;
  options.sampling.count = count_->value();
  static_cast<ml::SamplerConfig&>(options.sampling) = sampler_->config();
  options.sampling.seed = static_cast<std::uint64_t>(seed_->value());
  if (settle_->isChecked()) options.settle = SettleOptions{};
  options.validity.computeRobustness = robustness_->isChecked();
  return options;
}

void DenoisingPanel::sample() {
  if (job_ || !model_ || !document_->scene().object) return;
  setPlaying(false);
  const QString problem = sampler_->problem();
  if (!problem.isEmpty()) {
    summary_->setText(tr("Cannot sample: %1").arg(problem));
    return;
  }
  const ml::ProposalOptions options = proposalOptions();
  std::vector<app::GuidanceSetting> settings{{options.sampling.guidance, options.sampling.guidanceEvery, true}};
  if (compare_->isChecked()) {
    settings.push_back({guidanceB_->value(), options.sampling.guidanceEvery, correctionsB_->isChecked()});
  }
  job_ = new app::SampleJob(document_->scene(), model_, options, settings, {}, this);
  summary_->setText(tr("Sampling…"));
  connect(job_, &app::Job::done, this, [this] {
    app::SampleJob* job = job_;
    job_ = nullptr;
    const bool ok = job->state() == app::Job::State::Finished;
    if (ok) {
      const auto runs = takeRuns(*job);  // A, and B when comparing
      setRuns(runs.at(0), runs.size() > 1 ? runs[1] : nullptr);
    } else {
      summary_->setText(job->state() == app::Job::State::Failed ? tr("Sampling failed: %1").arg(job->errorText())
                                                                : tr("Sampling cancelled"));
      refresh();
    }
    job->deleteLater();
    Q_EMIT sampled(ok);
  });
  refresh();
  job_->start();
}

void DenoisingPanel::cancel() {
  if (job_) job_->cancel();
}

bool DenoisingPanel::showRun(std::shared_ptr<const DenoisingRun> run) {
  if (job_ || !run) return false;
  setPlaying(false);
  setRuns(std::move(run), nullptr);
  return true;
}

QString DenoisingPanel::describeRun(const DenoisingRun& run, const QString& name) const {
  const ml::Proposal& p = run.proposal;
  QString text = tr("%1 of %2 candidates valid").arg(p.validCount).arg(run.candidateCount());
  if (!name.isEmpty()) text = tr("%1 (%2): ").arg(name, run.label()) + text;
  if (p.best >= 0 && p.candidates[static_cast<std::size_t>(p.best)].report.robustnessComputed) {
    text += tr(", best #%1 with min R %2 N after placing")
                .arg(p.best + 1)
                .arg(p.candidates[static_cast<std::size_t>(p.best)].report.minRobustness, 0, 'g', 4);
  }
  const ml::SampleTiming& t = p.timing;
  text += tr(" — %1 s (network %2, guidance %3, observation %4)")
              .arg(t.total, 0, 'f', 2)
              .arg(t.network, 0, 'f', 2)
              .arg(t.guidance, 0, 'f', 2)
              .arg(t.observation, 0, 'f', 2);
  return text;
}

void DenoisingPanel::setRuns(std::shared_ptr<const DenoisingRun> a, std::shared_ptr<const DenoisingRun> b) {
  runA_ = std::move(a);
  runB_ = std::move(b);
  if (!runA_) {
    clearResult();
    return;
  }
  // the single-run summary keeps the sampler's wording: "N of K candidates valid — T s (…)"
  QString text =
      runB_ ? describeRun(*runA_, QStringLiteral("A")) + QLatin1Char('\n') + describeRun(*runB_, QStringLiteral("B"))
            : describeRun(*runA_, QString());
  summary_->setText(text);
  updating_ = true;
  candidate_->setRange(1, runA_->candidateCount());
  candidate_->setValue(1);
  step_->setRange(0, stepCount());
  step_->setValue(stepCount());
  updating_ = false;
  showStep();
  refresh();
  Q_EMIT runsChanged();
}

bool DenoisingPanel::waitIdle(int ms) {
  return app::processEventsUntil([this] { return job_ == nullptr; }, ms);
}

int DenoisingPanel::stepCount() const { return runA_ ? runA_->stepCount() : 0; }
int DenoisingPanel::candidateCount() const { return runA_ ? runA_->candidateCount() : 0; }
int DenoisingPanel::currentStep() const { return step_->value(); }
int DenoisingPanel::currentCandidate() const { return candidate_->value() - 1; }
Pose DenoisingPanel::poseAt(int candidate, int step) const { return runA_->poseAt(candidate, step); }
std::shared_ptr<const DenoisingRun> DenoisingPanel::run(int which) const { return which == 0 ? runA_ : runB_; }
bool DenoisingPanel::isPlaying() const { return timer_->isActive(); }

void DenoisingPanel::setPlaying(bool playing) {
  playing = playing && runA_ != nullptr;
  if (playing && step_->value() >= step_->maximum()) step_->setValue(0);
  if (playing)
    timer_->start();
  else
    timer_->stop();
  const QSignalBlocker block(play_);
  play_->setChecked(playing);
  play_->setText(playing ? tr("Pause") : tr("Play"));
}

void DenoisingPanel::setStep(int step) { step_->setValue(step); }
void DenoisingPanel::setCandidate(int candidate) { candidate_->setValue(candidate + 1); }
QString DenoisingPanel::stepText() const { return stepInfo_->text(); }
QString DenoisingPanel::summaryText() const { return summary_->text(); }

void DenoisingPanel::showStep() {
  if (updating_ || !runA_) return;
  const int s = step_->value(), c = candidate_->value() - 1;
  if (document_->scene().object) {
    pushSceneEdit(undo_, document_, app::withObjectPose(document_->scene(), poseAt(c, s)), tr("Denoising step"),
                  MergeDenoisingStep);
  }
  stepInfo_->setText(describeStep());
  emitOverlay();
  Q_EMIT stepShown(s, c);
}

ViewOverlay DenoisingPanel::overlay() const {
  ViewOverlay o;
  if (!runA_) return o;
  const int s = step_->value(), c = candidate_->value() - 1;
  const DenoisingRun& a = *runA_;
  if (ghosts_->isChecked()) {
    const QColor colorA(230, 97, 1), colorB(33, 102, 172);
    for (int k = 0; k < a.candidateCount(); ++k) {
      if (k == c) continue;  // the object itself, drawn solid
      const bool valid = a.proposal.candidates[static_cast<std::size_t>(k)].report.valid;
      o.ghosts.push_back(
          {a.poseAt(k, s),
           runB_ ? colorA : verdictColor(verdictOf(a.proposal.candidates[static_cast<std::size_t>(k)].report)),
           runB_ ? (valid ? 0.45 : 0.15) : 0.3});
    }
    if (runB_) {
      const DenoisingRun& b = *runB_;
      const int sb = std::min(s, b.stepCount());
      for (int k = 0; k < b.candidateCount(); ++k) {
        const bool valid = b.proposal.candidates[static_cast<std::size_t>(k)].report.valid;
        o.ghosts.push_back({b.poseAt(k, sb), colorB, k == c ? 0.75 : (valid ? 0.45 : 0.15)});
      }
    }
    for (int step = 0; step <= a.stepCount(); ++step) o.path_W.push_back(a.poseAt(c, step).position);
    o.pathColor = QColor(90, 30, 120);
  }
  Eigen::Vector3d step, guidance;
  if (arrows_->isChecked() && stepArrows(s, c, step, guidance)) {
    const Eigen::Vector3d from = a.poseAt(c, s - 1).position;
    const double scale = arrowScale();
    o.arrows.push_back({from, from + step * scale, QColor(33, 102, 172)});
    if (guidance.norm() > 0) o.arrows.push_back({from, from + guidance * scale, QColor(214, 39, 40)});
    // the guidance's rotation: an arc about its axis through the centre, magnified like the text says
    const Eigen::AngleAxisd turn = guidanceRotation(s, c);
    if (turn.angle() > 0) {
      const Eigen::Vector3d axis = turn.axis();
      const Eigen::Vector3d helper = std::abs(axis.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
      const Eigen::Vector3d start = axis.cross(helper).normalized() * kArcRadius;
      const double sweep = turn.angle() * arcScale();
      ViewOverlay::Line arc{{}, QColor(214, 39, 40)};
      for (int k = 0; k <= 32; ++k) arc.p_W.push_back(from + Eigen::AngleAxisd(sweep * k / 32, axis) * start);
      o.lines.push_back(std::move(arc));
    }
  }
  // the scene points the pair sum pulls towards, in their robustness colour (log scale over the field)
  const auto dominant = dominantScenePoints();
  if (!dominant.points.empty()) {
    const std::vector<double>& R = a.proposal.scene.robustness;
    const HeatmapScale scale(R, true);
    for (const auto& [i, share] : dominant.points) {
      const auto iu = static_cast<std::size_t>(i);
      o.markers.push_back(
          {a.proposal.scene.points[iu], std::isinf(R[iu]) ? HeatmapScale::infinityColor() : scale.color(R[iu])});
    }
  }
  return o;
}

DenoisingPanel::DominantPoints DenoisingPanel::dominantScenePoints() const {
  DominantPoints result;
  std::vector<std::pair<int, double>>& out = result.points;
  if (!runA_ || !ghosts_->isChecked()) return result;
  const std::vector<double> shares = runA_->sceneShares(candidate_->value() - 1, step_->value());
  double total = 0;
  for (std::size_t i = 0; i < shares.size(); ++i) {
    if (shares[i] > 0) out.emplace_back(static_cast<int>(i), shares[i]);
    total += shares[i];
  }
  if (!(total > 0)) return {};
  std::sort(out.begin(), out.end(), [](const auto& x, const auto& y) {
    return x.second > y.second || (x.second == y.second && x.first < y.first);
  });
  double sum = 0;
  std::size_t n = 0;
  while (n < out.size() && n < 48 && sum < 0.9 * total) sum += out[n++].second;
  out.resize(n);
  result.fraction = sum / total;
  return result;
}

Eigen::AngleAxisd DenoisingPanel::guidanceRotation(int s, int c) const {
  if (!runA_ || s < 1 || static_cast<std::size_t>(s) > runA_->proposal.trace.poses.size())
    return Eigen::AngleAxisd::Identity();
  const ml::SampleTrace& trace = runA_->proposal.trace;
  const auto su = static_cast<std::size_t>(s - 1), cu = static_cast<std::size_t>(c);
  if (!trace.guided[su]) return Eigen::AngleAxisd::Identity();
  // the guidance's change of the rotation columns, added to the pose before the step
  ml::Vector9d x = ml::toVector9(runA_->poseAt(c, s - 1));
  const Pose before = ml::fromVector9(x);
  x.tail<6>() += trace.guidanceSteps[su][cu].tail<6>();
  const Pose after = ml::fromVector9(x);
  return Eigen::AngleAxisd(after.orientation * before.orientation.inverse());
}

double DenoisingPanel::arcScale() const {
  const double angle = guidanceRotation(step_->value(), candidate_->value() - 1).angle();
  // magnified so that the arc sweeps about 90° (at most 180°)
  return angle > 0 && angle < kArcSweep ? roundFactor(kArcSweep / angle) : 1.0;
}

bool DenoisingPanel::stepArrows(int s, int c, Eigen::Vector3d& step, Eigen::Vector3d& guidance) const {
  if (!runA_ || s < 1 || static_cast<std::size_t>(s) > runA_->proposal.trace.poses.size()) return false;
  const DenoisingRun& a = *runA_;
  const auto su = static_cast<std::size_t>(s - 1), cu = static_cast<std::size_t>(c);
  step = a.poseAt(c, s).position - a.poseAt(c, s - 1).position;
  guidance.setZero();
  const ml::SampleTrace& trace = a.proposal.trace;
  if (trace.guided[su]) guidance = trace.guidanceSteps[su][cu].head<3>();
  return true;
}

double DenoisingPanel::arrowScale() const {
  Eigen::Vector3d step, guidance;
  if (!stepArrows(step_->value(), candidate_->value() - 1, step, guidance)) return 1;
  // magnified so that the longer arrow is about 15 cm long, by a round factor the step text names
  const double longest = std::max(step.norm(), guidance.norm());
  return longest > 0 && longest < kArrowLength ? roundFactor(kArrowLength / longest) : 1.0;
}

void DenoisingPanel::emitOverlay() { Q_EMIT overlayChanged(overlay()); }

QString DenoisingPanel::describeStep() const {
  const int s = step_->value(), c = candidate_->value() - 1;
  const DenoisingRun& run = *runA_;
  const ml::SampleTrace& trace = run.proposal.trace;
  const ml::ProposedCandidate& candidate = run.proposal.candidates[static_cast<std::size_t>(c)];
  QString text;
  if (s == 0) {
    text = tr("Start: x_T, pure noise (t = %1).").arg(trace.timesteps.empty() ? 0 : trace.timesteps.front());
  } else if (static_cast<std::size_t>(s) > trace.poses.size()) {
    const SettleResult& settled = *candidate.settle;
    const QString levelled =
        settled.levelledDegrees > 0 ? tr(" and levelled by %1°").arg(settled.levelledDegrees, 0, 'f', 1) : QString();
    text = settled.settled ? tr("Settled: moved %1 cm %2%3 to rest on %4.")
                                 .arg(std::abs(settled.shift) * 100, 0, 'f', 1)
                                 .arg(settled.shift >= 0 ? tr("up") : tr("down"), levelled,
                                      QString::fromStdString(settled.restingOn))
                           : tr("Not settled: resting contact is more than %1 cm away; the sampled pose is kept.")
                                 .arg(SettleOptions{}.maxShift * 100);
  } else {
    const auto su = static_cast<std::size_t>(s - 1), cu = static_cast<std::size_t>(c);
    const int t = trace.timesteps[su];
    const int next = su + 1 < trace.timesteps.size() ? trace.timesteps[su + 1] : 0;
    text = tr("Step %1 of %2: t = %3 → %4, ").arg(s).arg(trace.poses.size()).arg(t).arg(next);
    text += trace.guided[su] ? tr("guided, J = %1").arg(trace.J[su][cu], 0, 'g', 4) : tr("not guided");
    text += QLatin1Char('.');
    text += tr("\nDenoising moves it %1, guidance %2, noise σ %3")
                .arg(millimetres(trace.denoiseMoves[su][cu]), millimetres(trace.guidanceMoves[su][cu]),
                     millimetres(trace.noiseSigma[su]));
    const double scale = arrowScale();
    if (arrows_->isChecked())
      text += scale > 1 ? tr(" (arrows × %1).").arg(scale) : tr(" (arrows to scale).");
    else
      text += QLatin1Char('.');
    const double turn = guidanceRotation(s, c).angle();
    if (turn > 0) {
      text += tr(" Guidance turns it %1°").arg(turn * 180 / M_PI, 0, 'g', 3);
      text += arrows_->isChecked() && arcScale() > 1 ? tr(" (arc × %1).").arg(arcScale()) : QStringLiteral(".");
    }
  }
  const auto dominant = dominantScenePoints();
  if (!dominant.points.empty()) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& [i, share] : dominant.points) {
      const double R = run.proposal.scene.robustness[static_cast<std::size_t>(i)];
      lo = std::min(lo, R);
      hi = std::max(hi, R);
    }
    text += (dominant.points.size() == 1 ? tr("\nJ: 1 scene point (marked) holds %2 % of its pair sum, R %3 to %4.")
                                         : tr("\nJ: %1 scene points (marked) hold %2 % of its pair sum, R %3 to %4."))
                .arg(dominant.points.size())
                .arg(dominant.fraction * 100, 0, 'f', 0)
                .arg(app::formatNewtons(lo), app::formatNewtons(hi));
  }
  if (!run.proposal.clearance.empty()) {
    const PoseClearance& cl = run.clearanceAt(c, s);
    text += cl.penetration > 0
                ? tr("\nPenetrates %1 by %2.").arg(QString::fromStdString(cl.penetrated), millimetres(cl.penetration))
                : tr("\n%1 from %2, no penetration.").arg(millimetres(cl.gap), QString::fromStdString(cl.nearest));
  }
  const ValidityReport& r = candidate.report;
  QStringList reasons;
  for (const auto& why : r.reasons) reasons << QString::fromStdString(why);
  text += tr("\nCandidate %1 of %2, final pose: %3")
              .arg(c + 1)
              .arg(candidateCount())
              .arg(r.valid ? tr("valid") : tr("invalid (%1)").arg(reasons.join(QStringLiteral("; "))));
  return text;
}

void DenoisingPanel::clearResult() {
  setPlaying(false);
  const bool had = runA_ != nullptr;
  runA_.reset();
  runB_.reset();
  updating_ = true;
  candidate_->setRange(1, 1);
  step_->setRange(0, 0);
  updating_ = false;
  stepInfo_->setText(tr("Sample to step through the denoising of each candidate."));
  summary_->clear();
  refresh();
  emitOverlay();
  if (had) Q_EMIT runsChanged();
}

void DenoisingPanel::syncStepToObject() {
  // after an undo (or any edit) of the object's pose, the slider shows the step the object is at, or says
  // that it is at none
  if (updating_ || !runA_ || !document_->scene().object) return;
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
  stepInfo_->setText(
      tr("The object has been moved off the denoising path (an edit or an undo); choose a step "
         "to put it back on it."));
}

void DenoisingPanel::refresh() {
  syncStepToObject();
  const bool haveObject = document_->scene().object.has_value();
  // a model places the object it was trained with
  const std::string mismatch =
      model_ && haveObject ? ml::objectMismatch(model_->metadata(), document_->scene().object->name) : "";
  mismatch_->setText(tr("Warning: this model %1.").arg(QString::fromStdString(mismatch)));
  mismatch_->setVisible(!mismatch.empty());
  sample_->setEnabled(model_ && haveObject && !job_);
  sample_->setToolTip(!model_       ? tr("Load a model first")
                      : !haveObject ? tr("Load an object to place first")
                                    : QString());
  sample_->setText(job_ ? tr("Sampling…") : tr("Sample"));
  cancel_->setEnabled(job_ != nullptr);
  for (QWidget* w : std::initializer_list<QWidget*>{settle_, robustness_, compare_, sampler_}) w->setEnabled(!job_);
  guidanceB_->setEnabled(!job_ && compare_->isChecked());
  correctionsB_->setEnabled(!job_ && compare_->isChecked());
  const bool have = runA_ != nullptr;
  candidate_->setEnabled(have);
  step_->setEnabled(have);
  play_->setEnabled(have);
}

}  // namespace poise::gui
