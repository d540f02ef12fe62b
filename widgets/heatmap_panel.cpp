#include "heatmap_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFile>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLinearGradient>
#include <QPainter>
#include <QProgressBar>
#include <QPushButton>
#include <QSpinBox>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

#include "jobs/statics_jobs.h"
#include "poise/cloud/cloud_io.h"
#include "poise/statics/robustness.h"
#include "scene_document.h"

namespace poise::gui {

namespace {

QString tickText(double v) {
  if (v == 0) return QStringLiteral("0");
  if (std::abs(v) >= 100 && std::abs(v) < 1e6) return QString::number(v, 'f', 0);
  return QString::number(v, 'g', 3);
}

}  // namespace

HeatmapLegend::HeatmapLegend(QWidget* parent) : QWidget(parent) {
  setObjectName(QStringLiteral("heatmapLegend"));
  setSizePolicy(QSizePolicy::Preferred, QSizePolicy::Fixed);
}

QSize HeatmapLegend::sizeHint() const { return {280, 84}; }

void HeatmapLegend::setScale(const HeatmapScale& scale, std::size_t infinite, bool visible) {
  scale_ = scale;
  infinite_ = infinite;
  have_ = visible;
  update();
}

QStringList HeatmapLegend::labels() const {
  if (!have_) return {};
  QStringList out{scale_.isLog() ? tr("Robustness (N, log scale)") : tr("Robustness (N)")};
  for (int i = 0; i <= 4; ++i) out << tickText(scale_.valueAt(i / 4.0));
  out << tr("+∞ (%1): %n point(s)", nullptr, static_cast<int>(infinite_)).arg(HeatmapScale::infinityColorName());
  return out;
}

HeatmapHistogram::HeatmapHistogram(QWidget* parent) : QWidget(parent) {
  setObjectName(QStringLiteral("heatmapHistogram"));
  setSizePolicy(QSizePolicy::Preferred, QSizePolicy::Fixed);
  setToolTip(tr("how many field points have each robustness: bins along the colour scale, +∞ on the right"));
}

void HeatmapHistogram::setValues(const std::vector<double>& values, const HeatmapScale& scale) {
  scale_ = scale;
  counts_.assign(values.empty() ? 0 : kBins, 0);
  infinite_ = 0;
  for (double v : values) {
    if (std::isinf(v) && v > 0) {
      ++infinite_;
      continue;
    }
    if (!std::isfinite(v)) continue;
    const int bin = std::clamp(static_cast<int>(scale.position(v) * kBins), 0, kBins - 1);
    ++counts_[static_cast<std::size_t>(bin)];
  }
  update();
}

void HeatmapHistogram::paintEvent(QPaintEvent*) {
  QPainter p(this);
  if (counts_.empty()) return;
  int highest = std::max(infinite_, 1);
  for (int c : counts_) highest = std::max(highest, c);
  const int bars = kBins + (infinite_ > 0 ? 2 : 0);  // a gap, then the +∞ bar
  const double w = double(width() - 2) / bars, h = height() - 14;
  p.setPen(Qt::NoPen);
  for (int b = 0; b < kBins; ++b) {
    const double bh = h * counts_[static_cast<std::size_t>(b)] / highest;
    p.setBrush(HeatmapScale::viridis((b + 0.5) / kBins));
    p.drawRect(QRectF(1 + b * w, h - bh, std::max(1.0, w - 1), bh));
  }
  if (infinite_ > 0) {
    const double bh = h * infinite_ / highest;
    p.setBrush(HeatmapScale::infinityColor());
    p.drawRect(QRectF(1 + (kBins + 1) * w, h - bh, std::max(1.0, w - 1), bh));
  }
  p.setPen(palette().color(QPalette::WindowText));
  p.drawLine(QPointF(0, h + 0.5), QPointF(width(), h + 0.5));
  QFont f = font();
  f.setPointSizeF(f.pointSizeF() * 0.8);
  p.setFont(f);
  p.drawText(QRectF(0, h + 1, width(), 13), Qt::AlignLeft | Qt::AlignVCenter, tr("peak %1 points").arg(highest));
}

void HeatmapLegend::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.setRenderHint(QPainter::Antialiasing);
  const QStringList text = labels();
  if (text.isEmpty()) {
    p.setPen(palette().color(QPalette::PlaceholderText));
    p.drawText(rect(), Qt::AlignCenter, tr("No heatmap: Compute robustness"));
    return;
  }
  const QFontMetrics fm = fontMetrics();
  const int margin = 6, barH = 14;
  const int swatch = 14;
  const QRect bar(margin, margin + fm.height(), width() - 2 * margin, barH);
  p.setPen(palette().color(QPalette::WindowText));
  p.drawText(QRect(margin, margin, bar.width(), fm.height()), Qt::AlignLeft | Qt::AlignVCenter, text[0]);
  QLinearGradient gradient(bar.topLeft(), bar.topRight());
  for (int i = 0; i <= 16; ++i) gradient.setColorAt(i / 16.0, HeatmapScale::viridis(i / 16.0));
  p.fillRect(bar, gradient);
  p.drawRect(bar);
  for (int i = 0; i <= 4; ++i) {
    const int x = bar.left() + static_cast<int>(std::lround(i / 4.0 * bar.width()));
    p.drawLine(x, bar.bottom(), x, bar.bottom() + 3);
    if (i % 2 == 1 && bar.width() < 8 * fm.horizontalAdvance(text[5])) continue;  // room for three labels only
    const QString t = text[1 + i];
    const int w = fm.horizontalAdvance(t);
    const int left = std::clamp(x - w / 2, 0, width() - w);
    p.drawText(left, bar.bottom() + 4 + fm.ascent(), t);
  }
  const int y = bar.bottom() + 8 + fm.height();
  const QRect sw(margin, y, swatch, swatch);
  p.fillRect(sw, HeatmapScale::infinityColor());
  p.drawRect(sw);
  p.drawText(QRect(sw.right() + 6, y - 2, width(), swatch + 4), Qt::AlignLeft | Qt::AlignVCenter, text.last());
}

HeatmapPanel::HeatmapPanel(app::SceneDocument* document, QWidget* parent) : QWidget(parent), document_(document) {
  setObjectName(QStringLiteral("heatmapPanel"));
  auto* layout = new QVBoxLayout(this);
  layout->addLayout(createFieldForm());
  createRunControls(layout);
  createColourControls(layout);
  connectControls();
}

// the field's settings: points, engine, check, pyramid, push
QFormLayout* HeatmapPanel::createFieldForm() {
  auto* form = new QFormLayout;
  points_ = new QSpinBox(this);
  points_->setObjectName(QStringLiteral("heatmapPoints"));
  points_->setRange(16, 200000);
  points_->setValue(1024);
  points_->setSingleStep(256);
  form->addRow(tr("Points"), points_);
  engine_ = new QComboBox(this);
  engine_->setObjectName(QStringLiteral("heatmapEngine"));
  for (const std::string& name : robustnessEngineNames()) engine_->addItem(QString::fromStdString(name));
  engine_->setToolTip(
      tr("lp: the limit-analysis LP, the reference\n"
         "decoupled: Nadeau & Kelly's decoupled slip/topple method with four-bar linkages and rotational\n"
         "slip, 10-20x faster; it may be above the LP for oblique pushes (docs/robustness-engines.md)\n"
         "decoupled-paper: the same with the paper's candidates only"));
  form->addRow(tr("Engine"), engine_);
  check_ = new QComboBox(this);
  check_->setObjectName(QStringLiteral("heatmapCheck"));
  check_->addItems({tr("Off"), tr("Flag"), tr("Fall back to LP")});
  check_->setToolTip(
      tr("Decoupled engines: check each value against loads the LP proves the scene carries (calibrated once\n"
         "per body; slower than the LP itself). Certified values are at most 2 % above the LP. Flag: the others\n"
         "are flagged in the point readout. Fall back to LP: the others are solved by the LP"));
  form->addRow(tr("Check"), check_);
  const auto enableCheck = [this] { check_->setEnabled(engine_->currentText() != QStringLiteral("lp")); };
  connect(engine_, &QComboBox::currentIndexChanged, this, enableCheck);
  enableCheck();
  sides_ = new QSpinBox(this);
  sides_->setObjectName(QStringLiteral("heatmapSides"));
  sides_->setRange(3, 64);
  sides_->setValue(8);
  sides_->setToolTip(tr("Edges of the linearised friction cone (inscribed pyramid)"));
  form->addRow(tr("Pyramid sides"), sides_);
  push_ = new QComboBox(this);
  push_->setObjectName(QStringLiteral("heatmapPush"));
  push_->addItems({tr("Into the surface (−n)"), tr("Fixed direction"), tr("−n tilted at random")});
  push_->setToolTip(tr("The direction each point is pushed in: the paper's heatmap pushes into the surface"));
  form->addRow(tr("Push"), push_);
  auto* axisRow = new QHBoxLayout;
  static const char* const axisNames[3] = {"heatmapPushX", "heatmapPushY", "heatmapPushZ"};
  for (int k = 0; k < 3; ++k) {
    pushAxis_[k] = new QDoubleSpinBox(this);
    pushAxis_[k]->setObjectName(QString::fromLatin1(axisNames[k]));
    pushAxis_[k]->setRange(-1, 1);
    pushAxis_[k]->setDecimals(3);
    pushAxis_[k]->setSingleStep(0.1);
    pushAxis_[k]->setValue(k == 2 ? -1 : 0);
    // three to a row in a narrow dock: no arrows, and let the row decide the width
    pushAxis_[k]->setButtonSymbols(QAbstractSpinBox::NoButtons);
    pushAxis_[k]->setMinimumWidth(0);
    pushAxis_[k]->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Fixed);
    pushAxis_[k]->setToolTip(tr("%1 component of the push direction (normalised on use)").arg(QChar('x' + k)));
    axisRow->addWidget(pushAxis_[k]);
  }
  form->addRow(tr("Direction"), axisRow);
  tilt_ = new QDoubleSpinBox(this);
  tilt_->setObjectName(QStringLiteral("heatmapTilt"));
  tilt_->setRange(0, 180);
  tilt_->setValue(30);
  tilt_->setSuffix(QStringLiteral(" °"));
  tilt_->setToolTip(tr("Largest turn away from −n; each point's turn and axis are drawn from the cloud's seed"));
  form->addRow(tr("Tilt up to"), tilt_);
  const auto enablePush = [this] {
    for (QDoubleSpinBox* box : pushAxis_) box->setEnabled(push_->currentIndex() == 1);
    tilt_->setEnabled(push_->currentIndex() == 2);
  };
  connect(push_, &QComboBox::currentIndexChanged, this, enablePush);
  enablePush();
  return form;
}

// compute, cancel, progress
void HeatmapPanel::createRunControls(QVBoxLayout* layout) {
  auto* buttons = new QHBoxLayout;
  compute_ = new QPushButton(tr("Compute robustness"), this);
  compute_->setObjectName(QStringLiteral("heatmapCompute"));
  cancel_ = new QPushButton(tr("Cancel"), this);
  cancel_->setObjectName(QStringLiteral("heatmapCancel"));
  cancel_->setEnabled(false);
  buttons->addWidget(compute_, 1);
  buttons->addWidget(cancel_);
  layout->addLayout(buttons);
  progress_ = new QProgressBar(this);
  progress_->setObjectName(QStringLiteral("heatmapProgress"));
  progress_->setRange(0, 1000);
  progress_->setValue(0);
  progress_->setFormat(QStringLiteral("%p%"));
  layout->addWidget(progress_);
}

// the colour scale (log, range), the legend and histogram, the readouts and the pins
void HeatmapPanel::createColourControls(QVBoxLayout* layout) {
  log_ = new QCheckBox(tr("Log scale"), this);
  log_->setObjectName(QStringLiteral("heatmapLog"));
  log_->setChecked(true);  // robustness spans decades: linear colours would hide all but the outliers
  auto* rangeRow = new QHBoxLayout;
  autoRange_ = new QCheckBox(tr("Auto range"), this);
  autoRange_->setObjectName(QStringLiteral("heatmapAutoRange"));
  autoRange_->setChecked(true);
  autoRange_->setToolTip(
      tr("colours from the field's smallest to its largest finite value; unchecked: the range "
         "typed beside it (values outside take the end colours)"));
  const auto rangeBox = [this](const char* name, double value) {
    auto* box = new QDoubleSpinBox(this);
    box->setObjectName(QString::fromLatin1(name));
    box->setRange(0, 1e5);
    box->setDecimals(2);
    box->setValue(value);
    box->setSuffix(QStringLiteral(" N"));
    box->setEnabled(false);
    return box;
  };
  rangeMin_ = rangeBox("heatmapRangeMin", 0.1);
  rangeMax_ = rangeBox("heatmapRangeMax", 100);
  rangeRow->addWidget(log_);
  rangeRow->addWidget(autoRange_);
  layout->addLayout(rangeRow);
  auto* fixedRow = new QHBoxLayout;
  fixedRow->addWidget(rangeMin_, 1);
  fixedRow->addWidget(new QLabel(QStringLiteral("–"), this));
  fixedRow->addWidget(rangeMax_, 1);
  layout->addLayout(fixedRow);
  legend_ = new HeatmapLegend(this);
  layout->addWidget(legend_);
  histogram_ = new HeatmapHistogram(this);
  layout->addWidget(histogram_);
  summary_ = new QLabel(this);
  summary_->setObjectName(QStringLiteral("heatmapSummary"));
  summary_->setWordWrap(true);
  layout->addWidget(summary_);
  pointInfo_ = new QLabel(tr("Hover over a point to see its robustness."), this);
  pointInfo_->setObjectName(QStringLiteral("heatmapPointInfo"));
  pointInfo_->setWordWrap(true);
  pointInfo_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(pointInfo_);
  clearPins_ = new QPushButton(tr("Clear Pinned Labels"), this);
  clearPins_->setObjectName(QStringLiteral("heatmapClearPins"));
  clearPins_->setToolTip(
      tr("a click on a heatmap point pins its value as a label in the view; a second click unpins it"));
  clearPins_->setEnabled(false);
  layout->addWidget(clearPins_);
  layout->addStretch(1);
}

void HeatmapPanel::connectControls() {
  connect(clearPins_, &QPushButton::clicked, this, &HeatmapPanel::clearPins);

  connect(compute_, &QPushButton::clicked, this, &HeatmapPanel::compute);
  connect(cancel_, &QPushButton::clicked, this, &HeatmapPanel::cancel);
  connect(log_, &QCheckBox::toggled, this, &HeatmapPanel::setLogScale);
  connect(autoRange_, &QCheckBox::toggled, this, [this](bool on) {
    rangeMin_->setEnabled(!on);
    rangeMax_->setEnabled(!on);
    if (!on && field_) {  // start from the range on display
      const QSignalBlocker a(rangeMin_), b(rangeMax_);
      rangeMin_->setValue(scale_.min());
      rangeMax_->setValue(scale_.max());
    }
    updateScale();
  });
  for (QDoubleSpinBox* box : {rangeMin_, rangeMax_})
    connect(box, &QDoubleSpinBox::valueChanged, this, [this] { updateScale(); });
  connect(document_, &app::SceneDocument::changed, this, [this] {
    if (!field_) return;
    const SceneSpec& scene = document_->scene();
    if (scene.bodies != fieldBodies_ || !(scene.settings == fieldSettings_)) clearField();
  });
  legend_->setScale(scale_, 0, false);
}

HeatmapPanel::~HeatmapPanel() = default;

const PointCloud* HeatmapPanel::field() const { return field_ ? &*field_ : nullptr; }

bool HeatmapPanel::isRunning() const { return job_ && job_->isRunning(); }

std::vector<QColor> HeatmapPanel::colors() const {
  std::vector<QColor> out;
  if (!field_) return out;
  const ScalarField* values = field_->scalar("robustness");
  for (double v : values->values) out.push_back(scale_.color(v));
  return out;
}

void HeatmapPanel::compute() {
  if (isRunning()) return;
  app::RobustnessJobOptions options;
  options.points = static_cast<std::size_t>(points_->value());
  options.engine = engine_->currentText().toStdString();
  if (check_->isEnabled()) options.check = static_cast<DecoupledOptions::Check>(check_->currentIndex());
  options.pyramidSides = sides_->value();
  if (push_->currentIndex() == 1) {
    const Eigen::Vector3d d(pushAxis_[0]->value(), pushAxis_[1]->value(), pushAxis_[2]->value());
    if (d.norm() < 1e-9) {
      summary_->setText(tr("The push direction is zero: give it a non-zero x, y or z."));
      return;
    }
    options.push.kind = PushField::Kind::Fixed;
    options.push.direction = d.normalized();
  } else if (push_->currentIndex() == 2) {
    options.push.kind = PushField::Kind::Tilted;
    options.push.tiltDegrees = tilt_->value();
    options.push.seed = options.seed;
  }
  fieldBodies_ = document_->scene().bodies;
  fieldSettings_ = document_->scene().settings;
  job_ = std::make_unique<app::RobustnessJob>(document_->scene(), options);
  connect(job_.get(), &app::Job::progress, this, [this](double fraction, const QString& stage) {
    progress_->setValue(static_cast<int>(std::lround(fraction * 1000)));
    progress_->setFormat(QStringLiteral("%1 %p%").arg(stage));
  });
  connect(job_.get(), &app::Job::done, this, &HeatmapPanel::jobEnded);
  compute_->setEnabled(false);
  cancel_->setEnabled(true);
  Q_EMIT runningChanged();
  progress_->setValue(0);
  progress_->setFormat(tr("starting %p%"));
  job_->start();
}

void HeatmapPanel::cancel() {
  if (job_) job_->cancel();
}

void HeatmapPanel::jobEnded() {
  compute_->setEnabled(true);
  cancel_->setEnabled(false);
  Q_EMIT runningChanged();
  app::RobustnessJob* job = job_.get();
  switch (job->state()) {
    case app::Job::State::Finished: {
      clearPins();  // they were points of the old field
      field_ = job->cloud();
      modes_ = job->modes();
      certainties_ = job->certainties();
      progress_->setValue(1000);
      progress_->setFormat(tr("done"));
      const RobustnessSummary s = summarise(field_->scalar("robustness")->values);
      summary_->setText(
          tr("%1 points: min %2, median %3, max finite %4, %5 at +∞")
              .arg(field_->size())
              .arg(app::formatNewtons(s.min), app::formatNewtons(s.median), app::formatNewtons(s.maxFinite))
              .arg(s.infinite) +
          (job->options().push.kind == PushField::Kind::Inward
               ? QString()
               : tr("; pushed %1").arg(QString::fromStdString(job->options().push.describe()))) +
          checkSummary());
      updateScale();
      Q_EMIT message(tr("Robustness heatmap computed (%1 points)").arg(field_->size()));
      break;
    }
    case app::Job::State::Cancelled:
      progress_->setValue(0);
      progress_->setFormat(tr("cancelled"));
      Q_EMIT message(tr("Robustness computation cancelled"));
      break;
    default:
      progress_->setValue(0);
      progress_->setFormat(tr("failed"));
      summary_->setText(tr("Cannot compute robustness: %1").arg(job->errorText()));
      Q_EMIT message(tr("Cannot compute robustness: %1").arg(job->errorText()));
      break;
  }
  job_.release()->deleteLater();
}

QString HeatmapPanel::checkSummary() const {
  std::size_t certified = 0, uncertified = 0, solved = 0;
  for (std::size_t i = 0; i < certainties_.size(); ++i) {
    certified += certainties_[i] == RobustnessResult::Certainty::Certified ? 1 : 0;
    uncertified += certainties_[i] == RobustnessResult::Certainty::Uncertified ? 1 : 0;
    solved += certainties_[i] == RobustnessResult::Certainty::Exact && modes_[i] == "lp" ? 1 : 0;
  }
  if (certified + uncertified + solved == 0) return {};
  return uncertified > 0 ? tr("; %1 certified, %2 not certified (may be above the LP)").arg(certified).arg(uncertified)
                         : tr("; %1 certified, %2 solved by the LP").arg(certified).arg(solved);
}

void HeatmapPanel::setColorRange(bool automatic, double min, double max) {
  {
    const QSignalBlocker a(rangeMin_), b(rangeMax_), c(autoRange_);
    autoRange_->setChecked(automatic);
    rangeMin_->setEnabled(!automatic);
    rangeMax_->setEnabled(!automatic);
    if (!automatic) {
      rangeMin_->setValue(min);
      rangeMax_->setValue(max);
    }
  }
  updateScale();
}

void HeatmapPanel::setLogScale(bool log) {
  if (log_->isChecked() != log) return log_->setChecked(log);  // re-enters through toggled
  if (field_ && scale_.isLog() == log) return;                 // already shown so
  updateScale();
}

void HeatmapPanel::updateScale() {
  std::size_t infinite = 0;
  if (field_) {
    const auto& values = field_->scalar("robustness")->values;
    scale_ = autoRange_->isChecked() ? HeatmapScale(values, log_->isChecked())
                                     : HeatmapScale(rangeMin_->value(), rangeMax_->value(), log_->isChecked());
    for (double v : values) infinite += std::isinf(v) ? 1 : 0;
    histogram_->setValues(values, scale_);
  } else {
    histogram_->setValues({}, scale_);
  }
  legend_->setScale(scale_, infinite, field_.has_value());
  Q_EMIT fieldChanged();
}

void HeatmapPanel::clearField() {
  // "changed" only when there was a heatmap to drop; the progress of the dropped one goes with it
  const bool had = field_.has_value();
  field_.reset();
  modes_.clear();
  certainties_.clear();
  clearPins();
  summary_->setText(had ? tr("The scene changed: compute the heatmap again.") : QString());
  if (!isRunning()) {
    progress_->setValue(0);
    progress_->setFormat(QStringLiteral("%p%"));
  }
  showPoint(-1);
  updateScale();
}

void HeatmapPanel::togglePin(int index) {
  if (!field_ || index < 0 || index >= static_cast<int>(field_->size())) return;
  const auto it = std::find(pins_.begin(), pins_.end(), index);
  if (it != pins_.end())
    pins_.erase(it);
  else
    pins_.push_back(index);
  clearPins_->setEnabled(!pins_.empty());
  Q_EMIT pinsChanged();
}

void HeatmapPanel::clearPins() {
  if (pins_.empty()) return;
  pins_.clear();
  clearPins_->setEnabled(false);
  Q_EMIT pinsChanged();
}

std::vector<std::pair<Eigen::Vector3d, QString>> HeatmapPanel::pinnedLabels() const {
  std::vector<std::pair<Eigen::Vector3d, QString>> out;
  if (!field_) return out;
  const auto& values = field_->scalar("robustness")->values;
  for (int i : pins_) {
    const auto u = static_cast<std::size_t>(i);
    out.emplace_back(field_->points[u], tr("R = %1").arg(app::formatNewtons(values[u])));
  }
  return out;
}

void HeatmapPanel::showPoint(int index) {
  if (!field_ || index < 0 || index >= static_cast<int>(field_->size())) {
    pointInfo_->setText(field_ ? tr("Hover over a point to see its robustness.") : QString());
    return;
  }
  const std::size_t i = static_cast<std::size_t>(index);
  const double v = field_->scalar("robustness")->values[i];
  const Eigen::Vector3d& p = field_->points[i];
  const int body = field_->bodyIds[i];
  const SceneSpec& scene = document_->scene();
  const QString bodyName = body >= 0 && body < static_cast<int>(scene.bodies.size())
                               ? QString::fromStdString(scene.bodies[static_cast<std::size_t>(body)].name)
                               : tr("?");
  QString text = tr("Point %1 on '%2' at (%3, %4, %5) m: R = %6")
                     .arg(index)
                     .arg(bodyName)
                     .arg(p.x(), 0, 'f', 3)
                     .arg(p.y(), 0, 'f', 3)
                     .arg(p.z(), 0, 'f', 3)
                     .arg(app::formatNewtons(v));
  if (i < modes_.size() && !modes_[i].empty())
    text += tr(" (governing mode: %1)").arg(QString::fromStdString(modes_[i]));
  if (i < certainties_.size()) {
    switch (certainties_[i]) {
      case RobustnessResult::Certainty::Certified:
        text += tr("; certified (at most 2 % above the LP)");
        break;
      case RobustnessResult::Certainty::Uncertified:
        text += tr("; not certified: may be above the LP");
        break;
      case RobustnessResult::Certainty::Exact:
        if (check_->isEnabled() && modes_[i] == "lp") text += tr("; solved by the LP");
        break;
      case RobustnessResult::Certainty::Unchecked:
        break;
    }
  }
  pointInfo_->setText(text);
}

bool HeatmapPanel::exportPly(const QString& path, QString* error) const {
  if (!field_) {
    if (error) *error = tr("There is no heatmap to export: compute robustness first.");
    return false;
  }
  try {
    writePly(*field_, QFile::encodeName(path).toStdString());
  } catch (const std::exception& e) {
    if (error) *error = QString::fromStdString(e.what());
    return false;
  }
  return true;
}

}  // namespace poise::gui
