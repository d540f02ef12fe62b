#include "guidance_studio.h"

#include <QComboBox>
#include <QFile>
#include <QFileDialog>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QTabWidget>
#include <QTableWidget>
#include <QVBoxLayout>
#include <QtCharts/QChart>
#include <QtCharts/QChartView>
#include <QtCharts/QLegend>
#include <QtCharts/QLegendMarker>
#include <QtCharts/QLineSeries>
#include <QtCharts/QLogValueAxis>
#include <QtCharts/QScatterSeries>
#include <QtCharts/QValueAxis>
#include <algorithm>
#include <cmath>
#include <limits>

#include "denoising_panel.h"
#include "jobs/ml_jobs.h"
#include "scene_document.h"

namespace poise::gui {
namespace {

// a table cell shown as text and sorted by a number (+inf sorts last, NaN first)
class NumberItem : public QTableWidgetItem {
 public:
  NumberItem(const QString& text, double key) : QTableWidgetItem(text), key_(key) {
    setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
  }
  bool operator<(const QTableWidgetItem& other) const override {
    const auto* o = dynamic_cast<const NumberItem*>(&other);
    if (!o) return QTableWidgetItem::operator<(other);
    if (std::isnan(key_)) return !std::isnan(o->key_);
    return !std::isnan(o->key_) && key_ < o->key_;
  }

 private:
  double key_;
};

// QChartView::setChart does not delete the chart it replaces (later: one of its series may be signalling)
void replaceChart(QChartView* view, QChart* chart) {
  QChart* old = view->chart();
  view->setChart(chart);
  if (old) old->deleteLater();
}

QString number(double v, int digits = 3) {
  if (std::isinf(v)) return v > 0 ? QStringLiteral("+inf") : QStringLiteral("-inf");
  return QString::number(v, 'g', digits);
}

constexpr double kLogFloorMm = 0.01;  // zeros drawn here on the log axes

// mean of the finite values (NaN when none)
double finiteMean(const std::vector<double>& v) {
  double sum = 0;
  int n = 0;
  for (double x : v)
    if (std::isfinite(x)) sum += x, ++n;
  return n ? sum / n : std::numeric_limits<double>::quiet_NaN();
}

// one run of a sweep as the chart shows it: its γ, the valid share and the mean min/median robustness
// after placing of its valid candidates (NaN when none)
struct SweepPoint {
  double gamma, validPercent, meanMinR, meanMedianR;
};

SweepPoint sweepPoint(const DenoisingRun& run) {
  std::vector<double> mins, meds;
  for (const auto& c : run.proposal.candidates) {
    if (c.report.valid && c.report.robustnessComputed) {
      mins.push_back(c.report.minRobustness);
      meds.push_back(c.report.medianRobustness);
    }
  }
  return {run.gamma(), 100.0 * run.proposal.validCount / std::max(1, run.candidateCount()), finiteMean(mins),
          finiteMean(meds)};
}

}  // namespace

// the Candidates tab: the run to show, Export and the table of final poses
QWidget* GuidanceStudio::createCandidatesTab(QWidget* tabs) {
  auto* candidates = new QWidget(tabs);
  auto* cl = new QVBoxLayout(candidates);
  auto* top = new QHBoxLayout;
  runBox_ = new QComboBox(candidates);
  runBox_->setObjectName(QStringLiteral("studioRun"));
  export_ = new QPushButton(tr("Export Run…"), candidates);
  export_->setObjectName(QStringLiteral("studioExport"));
  export_->setToolTip(tr("write the run as `poise --no-gui sample --out` writes it (JSON)"));
  top->addWidget(runBox_, 1);
  top->addWidget(export_);
  cl->addLayout(top);
  table_ = new QTableWidget(candidates);
  table_->setObjectName(QStringLiteral("studioTable"));
  table_->setColumnCount(7);
  table_->setHorizontalHeaderLabels({tr("#"), tr("verdict"), tr("penetration (mm)"), tr("gap (mm)"), tr("min R (N)"),
                                     tr("median R (N)"), tr("settle (cm)")});
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  table_->verticalHeader()->hide();
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  table_->setSelectionMode(QAbstractItemView::SingleSelection);
  table_->setSortingEnabled(true);
  table_->setToolTip(tr("the final pose of each candidate; click a header to sort, double-click a row to show it"));
  cl->addWidget(table_, 1);
  return candidates;
}

// the Steps tab: which per-step chart, and the chart
QWidget* GuidanceStudio::createStepsTab(QWidget* tabs) {
  auto* steps = new QWidget(tabs);
  auto* sl = new QVBoxLayout(steps);
  chartBox_ = new QComboBox(steps);
  chartBox_->setObjectName(QStringLiteral("studioStepChart"));
  chartBox_->addItem(tr("Distance to contact and penetration"));
  chartBox_->addItem(tr("Guidance step vs denoising step"));
  chartBox_->addItem(tr("Guidance objective J"));
  sl->addWidget(chartBox_);
  stepView_ = new QChartView(new QChart, steps);
  stepView_->setObjectName(QStringLiteral("studioStepView"));
  stepView_->setRenderHint(QPainter::Antialiasing);
  stepView_->setMinimumHeight(220);
  sl->addWidget(stepView_, 1);
  return steps;
}

// the γ Sweep tab: the γ and n values, Sweep/Cancel, its summary and chart
QWidget* GuidanceStudio::createSweepTab(QWidget* tabs) {
  auto* sweep = new QWidget(tabs);
  auto* wl = new QVBoxLayout(sweep);
  auto* gammaRow = new QHBoxLayout;
  gammaRow->addWidget(new QLabel(tr("γ values"), sweep));
  gammas_ = new QLineEdit(QStringLiteral("0, 0.03, 0.1, 0.3, 1"), sweep);
  gammas_->setObjectName(QStringLiteral("studioGammas"));
  gammas_->setToolTip(
      tr("comma-separated guidance weights, each sampled with the same seeds and the Denoising "
         "panel's other options"));
  gammaRow->addWidget(gammas_, 1);
  gammaRow->addWidget(new QLabel(tr("n"), sweep));
  every_ = new QLineEdit(QStringLiteral("2"), sweep);
  every_->setObjectName(QStringLiteral("studioEvery"));
  every_->setToolTip(tr("comma-separated values of n (guide every n-th step); each γ is sampled with each n"));
  every_->setMaximumWidth(60);
  gammaRow->addWidget(every_);
  wl->addLayout(gammaRow);
  auto* row = new QHBoxLayout;
  sweepButton_ = new QPushButton(tr("Sweep"), sweep);
  sweepButton_->setObjectName(QStringLiteral("studioSweep"));
  sweepCancel_ = new QPushButton(tr("Cancel"), sweep);
  sweepCancel_->setObjectName(QStringLiteral("studioSweepCancel"));
  row->addWidget(sweepButton_, 1);
  row->addWidget(sweepCancel_);
  wl->addLayout(row);
  sweepInfo_ = new QLabel(tr("Sweep γ to see what guidance does to validity and robustness; click a point to "
                             "step through that run."),
                          sweep);
  sweepInfo_->setObjectName(QStringLiteral("studioSweepInfo"));
  sweepInfo_->setWordWrap(true);
  wl->addWidget(sweepInfo_);
  sweepView_ = new QChartView(new QChart, sweep);
  sweepView_->setObjectName(QStringLiteral("studioSweepView"));
  sweepView_->setRenderHint(QPainter::Antialiasing);
  sweepView_->setMinimumHeight(220);
  wl->addWidget(sweepView_, 1);
  return sweep;
}

void GuidanceStudio::connectControls() {
  connect(panel_, &DenoisingPanel::runsChanged, this, [this] {
    refresh();
    fillTable();
    fillStepChart();
  });
  connect(panel_, &DenoisingPanel::stepShown, this, [this] { fillStepChart(); });
  connect(panel_, &DenoisingPanel::modelChanged, this, &GuidanceStudio::refresh);
  connect(panel_, &DenoisingPanel::sampled, this, &GuidanceStudio::refresh);
  connect(document_, &app::SceneDocument::changed, this, &GuidanceStudio::refresh);
  connect(runBox_, &QComboBox::currentIndexChanged, this, [this] { fillTable(); });
  connect(table_, &QTableWidget::cellDoubleClicked, this, [this](int row, int) {
    const QTableWidgetItem* item = table_->item(row, 0);
    if (item) panel_->setCandidate(item->data(Qt::UserRole).toInt());
  });
  connect(export_, &QPushButton::clicked, this, &GuidanceStudio::chooseExport);
  connect(chartBox_, &QComboBox::currentIndexChanged, this, [this] { fillStepChart(); });
  connect(sweepButton_, &QPushButton::clicked, this, &GuidanceStudio::runSweep);
  connect(sweepCancel_, &QPushButton::clicked, this, [this] {
    if (job_) job_->cancel();
  });
  connect(document_, &app::SceneDocument::loaded, this, [this] {
    sweep_.clear();
    fillSweepChart();
    sweepInfo_->setText(
        tr("Sweep γ to see what guidance does to validity and robustness; click a point to step "
           "through that run."));
  });
}

GuidanceStudio::GuidanceStudio(app::SceneDocument* document, DenoisingPanel* panel, QWidget* parent)
    : QWidget(parent), document_(document), panel_(panel) {
  setObjectName(QStringLiteral("guidanceStudio"));
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(2, 2, 2, 2);
  auto* tabs = new QTabWidget(this);
  tabs->setObjectName(QStringLiteral("studioTabs"));
  layout->addWidget(tabs);
  tabs->addTab(createCandidatesTab(tabs), tr("Candidates"));
  tabs->addTab(createStepsTab(tabs), tr("Steps"));
  tabs->addTab(createSweepTab(tabs), tr("γ Sweep"));
  connectControls();
  refresh();
  fillTable();
  fillStepChart();
  fillSweepChart();
}

GuidanceStudio::~GuidanceStudio() {
  if (job_) {
    job_->cancel();
    job_->wait();
  }
}

void GuidanceStudio::refresh() {
  const bool have = panel_->run(0) != nullptr;
  {
    const QSignalBlocker block(runBox_);
    const int was = runBox_->currentIndex();
    runBox_->clear();
    for (int k = 0; k < 2; ++k) {
      if (auto run = panel_->run(k)) runBox_->addItem((k == 0 ? tr("Run A: ") : tr("Run B: ")) + run->label());
    }
    if (runBox_->count() == 0) runBox_->addItem(tr("No run: sample in the Denoising panel"));
    runBox_->setCurrentIndex(std::clamp(was, 0, runBox_->count() - 1));
  }
  runBox_->setEnabled(have);
  export_->setEnabled(have);
  const bool ready = panel_->hasModel() && document_->scene().object;
  const bool canSweep = !job_ && ready && !panel_->isBusy();
  sweepButton_->setEnabled(canSweep);
  sweepButton_->setToolTip(canSweep ? QString()
                           : !ready ? tr("Load a model and an object to place first")
                                    : tr("Wait for the sampling or the sweep that is running"));
  sweepCancel_->setEnabled(job_ != nullptr);
}

int GuidanceStudio::tableRun() const { return panel_->run(1) ? runBox_->currentIndex() : 0; }
void GuidanceStudio::setTableRun(int which) { runBox_->setCurrentIndex(which); }

void GuidanceStudio::fillTable() {
  table_->setSortingEnabled(false);
  table_->setRowCount(0);
  const auto run = panel_->run(tableRun());
  if (!run) {
    table_->setSortingEnabled(true);
    return;
  }
  const int last = run->stepCount();
  table_->setRowCount(run->candidateCount());
  for (int c = 0; c < run->candidateCount(); ++c) {
    const ml::ProposedCandidate& cand = run->proposal.candidates[static_cast<std::size_t>(c)];
    const ValidityReport& r = cand.report;
    auto* index = new NumberItem(QString::number(c + 1), c + 1);
    index->setData(Qt::UserRole, c);
    table_->setItem(c, 0, index);
    const Verdict v = verdictOf(r);
    auto* verdict = new QTableWidgetItem(verdictName(v));
    verdict->setForeground(verdictColor(v).darker(130));
    verdict->setToolTip(r.reasons.empty() ? tr("valid") : QString::fromStdString(r.reasons.front()));
    table_->setItem(c, 1, verdict);
    table_->setItem(c, 2, new NumberItem(number(r.maxPenetration * 1000), r.maxPenetration));
    const double gap =
        run->proposal.clearance.empty() ? std::numeric_limits<double>::quiet_NaN() : run->clearanceAt(c, last).gap;
    table_->setItem(c, 3, new NumberItem(std::isnan(gap) ? QStringLiteral("–") : number(gap * 1000), gap));
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double minR = r.robustnessComputed ? r.minRobustness : nan,
                 medR = r.robustnessComputed ? r.medianRobustness : nan;
    table_->setItem(c, 4, new NumberItem(std::isnan(minR) ? QStringLiteral("–") : number(minR), minR));
    table_->setItem(c, 5, new NumberItem(std::isnan(medR) ? QStringLiteral("–") : number(medR), medR));
    const double shift = cand.settle && cand.settle->settled ? cand.settle->shift : nan;
    table_->setItem(c, 6, new NumberItem(std::isnan(shift) ? QStringLiteral("–") : number(shift * 100), shift));
  }
  table_->setSortingEnabled(true);
}

std::vector<GuidanceStudio::Series> GuidanceStudio::stepSeries() const {
  std::vector<Series> out;
  const auto run = panel_->run(0);
  if (!run) return out;
  const int c = panel_->currentCandidate();
  const ml::SampleTrace& trace = run->proposal.trace;
  const auto cu = static_cast<std::size_t>(c);
  const auto floorMm = [](double m) { return std::max(m * 1000, kLogFloorMm); };
  switch (static_cast<StepChart>(chartBox_->currentIndex())) {
    case StepChart::Distances: {
      Series gap{tr("gap"), {}}, pen{tr("penetration"), {}};
      for (int s = 0; s < static_cast<int>(run->proposal.clearance.size()); ++s) {
        const PoseClearance& cl = run->clearanceAt(c, s);
        gap.points.emplace_back(s, floorMm(cl.gap));
        pen.points.emplace_back(s, floorMm(cl.penetration));
      }
      out = {gap, pen};
      break;
    }
    case StepChart::StepSizes: {
      Series denoise{tr("denoising"), {}}, guidance{tr("guidance γ∇J"), {}}, noise{tr("noise σ"), {}};
      for (std::size_t s = 0; s < trace.poses.size(); ++s) {
        const double x = static_cast<double>(s + 1);
        denoise.points.emplace_back(x, floorMm(trace.denoiseMoves[s][cu]));
        if (trace.guided[s]) guidance.points.emplace_back(x, floorMm(trace.guidanceMoves[s][cu]));
        if (trace.noiseSigma[s] > 0) noise.points.emplace_back(x, floorMm(trace.noiseSigma[s]));
      }
      out = {denoise, guidance, noise};
      break;
    }
    case StepChart::Objective: {
      Series J{tr("J"), {}};
      for (std::size_t s = 0; s < trace.poses.size(); ++s) {
        if (trace.guided[s] && std::isfinite(trace.J[s][cu]))
          J.points.emplace_back(static_cast<double>(s + 1), trace.J[s][cu]);
      }
      out = {J};
      break;
    }
  }
  return out;
}

void GuidanceStudio::setStepChart(StepChart chart) { chartBox_->setCurrentIndex(static_cast<int>(chart)); }

void GuidanceStudio::fillStepChart() {
  auto* chart = new QChart;
  chart->legend()->setAlignment(Qt::AlignBottom);
  const auto run = panel_->run(0);
  if (!run) {
    chart->setTitle(tr("Sample in the Denoising panel to chart its steps"));
    replaceChart(stepView_, chart);
    return;
  }
  const auto kind = static_cast<StepChart>(chartBox_->currentIndex());
  chart->setTitle(tr("Candidate %1 of %2, %3%4")
                      .arg(panel_->currentCandidate() + 1)
                      .arg(run->candidateCount())
                      .arg(run->label(), kind == StepChart::Objective
                                             ? QString()
                                             : tr("; log scale, 0 drawn at %1 mm").arg(kLogFloorMm)));
  auto* x = new QValueAxis;
  x->setTitleText(tr("step"));
  x->setLabelFormat(QStringLiteral("%d"));
  x->setRange(0, std::max(1, run->stepCount()));
  chart->addAxis(x, Qt::AlignBottom);
  QAbstractAxis* y = nullptr;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  const std::vector<Series> series = stepSeries();
  for (const Series& s : series)
    for (const auto& p : s.points) lo = std::min(lo, p.second), hi = std::max(hi, p.second);
  if (kind == StepChart::Objective) {
    auto* axis = new QValueAxis;
    axis->setTitleText(tr("J"));
    if (std::isfinite(lo)) axis->setRange(lo, hi > lo ? hi : lo + 1);
    y = axis;
  } else {
    auto* axis = new QLogValueAxis;
    axis->setTitleText(tr("mm"));
    axis->setLabelFormat(QStringLiteral("%g"));
    axis->setBase(10);
    if (std::isfinite(lo)) axis->setRange(lo * 0.8, std::max(hi * 1.25, lo * 10));
    y = axis;
  }
  chart->addAxis(y, Qt::AlignLeft);
  const QColor colors[] = {QColor(33, 102, 172), QColor(214, 39, 40), QColor(120, 120, 120)};
  for (std::size_t k = 0; k < series.size(); ++k) {
    QXYSeries* line = kind == StepChart::Objective ? static_cast<QXYSeries*>(new QScatterSeries) : new QLineSeries;
    line->setName(series[k].name);
    line->setColor(colors[k % 3]);
    if (auto* scatter = qobject_cast<QScatterSeries*>(line)) scatter->setMarkerSize(7);
    for (const auto& p : series[k].points) line->append(p.first, p.second);
    chart->addSeries(line);
    line->attachAxis(x);
    line->attachAxis(y);
  }
  if (std::isfinite(lo)) {  // where the slider is
    auto* now = new QLineSeries;
    now->setName(tr("now"));
    now->setColor(QColor(40, 40, 40));
    const double yLo = kind == StepChart::Objective ? lo : lo * 0.8,
                 yHi = kind == StepChart::Objective ? hi : std::max(hi * 1.25, lo * 10);
    now->append(panel_->currentStep(), yLo);
    now->append(panel_->currentStep(), yHi);
    chart->addSeries(now);
    now->attachAxis(x);
    now->attachAxis(y);
  }
  replaceChart(stepView_, chart);
}

namespace {

// a comma-separated list of at most `most` numbers that `read` accepts (it sets `ok`); false and `error`
// ("<what>: expected <expected>, got "x"", or the count) otherwise
template <typename T, typename Read>
bool parseList(const QString& text, const QString& what, const QString& expected, std::size_t most, Read read,
               std::vector<T>& values, QString* error) {
  values.clear();
  for (const QString& part : text.split(QLatin1Char(','), Qt::SkipEmptyParts)) {
    if (part.trimmed().isEmpty()) continue;
    bool ok = false;
    const T v = read(part.trimmed(), ok);
    if (!ok) {
      if (error) *error = QObject::tr("%1: expected %2, got \"%3\"").arg(what, expected, part.trimmed());
      return false;
    }
    values.push_back(v);
  }
  if (values.empty() || values.size() > most) {
    if (error) *error = QObject::tr("%1: expected 1 to %2 numbers, got %3").arg(what).arg(most).arg(values.size());
    return false;
  }
  return true;
}

}  // namespace

bool GuidanceStudio::parseGammas(const QString& text, std::vector<double>& gammas, QString* error) {
  return parseList<double>(
      text, tr("γ values"), tr("comma-separated numbers ≥ 0"), 20,
      [](const QString& t, bool& ok) {
        const double g = t.toDouble(&ok);
        ok = ok && g >= 0 && std::isfinite(g);
        return g;
      },
      gammas, error);
}

bool GuidanceStudio::parseEvery(const QString& text, std::vector<int>& every, QString* error) {
  return parseList<int>(
      text, tr("n values"), tr("comma-separated whole numbers from 1 to 100"), 10,
      [](const QString& t, bool& ok) {
        const int n = t.toInt(&ok);
        ok = ok && n >= 1 && n <= 100;
        return n;
      },
      every, error);
}

void GuidanceStudio::runSweep() {
  if (job_ || !panel_->hasModel() || !document_->scene().object) return;
  std::vector<double> gammas;
  std::vector<int> every;
  QString error;
  if (!parseGammas(gammas_->text(), gammas, &error) || !parseEvery(every_->text(), every, &error) ||
      (gammas.size() * every.size() > 40 &&
       (error = tr("%1 γ values × %2 values of n: at most 40 runs, sweep fewer").arg(gammas.size()).arg(every.size()),
        true))) {
    sweepInfo_->setText(error);
    Q_EMIT message(error);
    return;
  }
  std::vector<app::GuidanceSetting> settings;
  for (int n : every)
    for (double g : gammas) settings.push_back({g, n});
  job_ = new app::SampleJob(document_->scene(), panel_->model(), panel_->proposalOptions(), settings, {}, this);
  sweepInfo_->setText(tr("Sweeping %1 settings of γ and n…").arg(settings.size()));
  connect(job_, &app::Job::progress, this, [this](double fraction, const QString& stage) {
    sweepInfo_->setText(tr("Sweeping: %1 % (%2)").arg(static_cast<int>(fraction * 100)).arg(stage));
  });
  connect(job_, &app::Job::done, this, [this] {
    app::SampleJob* job = job_;
    job_ = nullptr;
    const bool ok = job->state() == app::Job::State::Finished;
    if (ok) {
      sweep_ = takeRuns(*job);
      sweepInfo_->setText(tr("%1 runs of %2 candidates, seed %3; R: the robustness after placing, mean over the valid "
                             "candidates. Click a point to step through that run.")
                              .arg(sweep_.size())
                              .arg(job->options().sampling.count)
                              .arg(job->options().sampling.seed));
    } else {
      sweepInfo_->setText(job->state() == app::Job::State::Failed ? tr("Sweep failed: %1").arg(job->errorText())
                                                                  : tr("Sweep cancelled"));
    }
    job->deleteLater();
    fillSweepChart();
    refresh();
    Q_EMIT sweepDone(ok);
  });
  refresh();
  job_->start();
}

bool GuidanceStudio::waitIdle(int ms) {
  return app::processEventsUntil([this] { return job_ == nullptr; }, ms);
}

void GuidanceStudio::loadSweepPoint(int k) {
  if (k < 0 || k >= static_cast<int>(sweep_.size())) return;
  if (panel_->showRun(sweep_[static_cast<std::size_t>(k)]))
    Q_EMIT message(tr("Loaded the sweep's run with %1").arg(sweep_[static_cast<std::size_t>(k)]->label()));
  else
    Q_EMIT message(tr("Not loaded: the Denoising panel is sampling; load the point when it is done"));
}

// γ along the bottom, the valid share on the left, robustness (range set once known) on the right
void GuidanceStudio::addSweepAxes(QChart* chart, double gMax, QValueAxis*& x, QValueAxis*& left, QValueAxis*& right) {
  x = new QValueAxis;
  x->setTitleText(tr("γ"));
  x->setLabelFormat(QStringLiteral("%.2g"));
  x->setRange(0, gMax > 0 ? gMax * 1.05 : 1);
  chart->addAxis(x, Qt::AlignBottom);
  left = new QValueAxis;
  left->setTitleText(tr("valid %"));
  left->setRange(0, 100);
  left->setLabelFormat(QStringLiteral("%.0f"));
  chart->addAxis(left, Qt::AlignLeft);
  right = new QValueAxis;
  right->setTitleText(tr("R (N)"));
  right->setLabelFormat(QStringLiteral("%.2g"));
  chart->addAxis(right, Qt::AlignRight);
}

// the sweep's run guided every n-th step whose γ is nearest `gamma` (−1 when none)
int GuidanceStudio::nearestSweepRun(int n, double gamma) const {
  int nearest = -1;
  for (std::size_t k = 0; k < sweep_.size(); ++k) {
    if (sweep_[k]->options.sampling.guidanceEvery != n) continue;
    if (nearest < 0 ||
        std::abs(sweep_[k]->gamma() - gamma) < std::abs(sweep_[static_cast<std::size_t>(nearest)]->gamma() - gamma))
      nearest = static_cast<int>(k);
  }
  return nearest;
}

void GuidanceStudio::fillSweepChart() {
  auto* chart = new QChart;
  chart->legend()->setAlignment(Qt::AlignBottom);
  if (sweep_.empty()) {
    chart->setTitle(tr("No sweep yet"));
    replaceChart(sweepView_, chart);
    return;
  }
  chart->setTitle(tr("%1 candidates per γ, same seeds").arg(sweep_.front()->candidateCount()));
  double gMax = 0;
  std::vector<int> everyValues;
  for (const auto& r : sweep_) {
    gMax = std::max(gMax, r->gamma());
    const int n = r->options.sampling.guidanceEvery;
    if (std::find(everyValues.begin(), everyValues.end(), n) == everyValues.end()) everyValues.push_back(n);
  }
  QValueAxis *x = nullptr, *left = nullptr, *right = nullptr;
  addSweepAxes(chart, gMax, x, left, right);
  const bool several = everyValues.size() > 1;
  const QColor validColors[] = {QColor(46, 160, 67), QColor(23, 190, 207), QColor(188, 189, 34), QColor(148, 103, 189)};
  const QColor minColors[] = {QColor(214, 39, 40), QColor(255, 127, 14), QColor(140, 86, 75), QColor(227, 119, 194)};
  double rMax = 0;
  const auto addSeries = [&](QXYSeries* series, QValueAxis* y) {
    chart->addSeries(series);
    series->attachAxis(x);
    series->attachAxis(y);
  };
  for (std::size_t e = 0; e < everyValues.size(); ++e) {
    const int n = everyValues[e];
    const QString suffix = several ? tr(", n = %1").arg(n) : QString();
    auto* validLine = new QLineSeries;
    auto* validDots = new QScatterSeries;
    auto* minLine = new QLineSeries;
    auto* minDots = new QScatterSeries;
    auto* medLine = several ? nullptr : new QLineSeries;
    validLine->setName(tr("valid") + suffix);
    minLine->setName(tr("min R") + suffix);
    for (QXYSeries* v : std::initializer_list<QXYSeries*>{validLine, validDots}) v->setColor(validColors[e % 4]);
    for (QXYSeries* m : std::initializer_list<QXYSeries*>{minLine, minDots}) m->setColor(minColors[e % 4]);
    if (medLine) {
      medLine->setName(tr("median R"));
      medLine->setColor(QColor(33, 102, 172));
    }
    for (const auto& run : sweep_) {
      if (run->options.sampling.guidanceEvery != n) continue;
      const SweepPoint point = sweepPoint(*run);
      const double g = point.gamma, valid = point.validPercent, mn = point.meanMinR, md = point.meanMedianR;
      validLine->append(g, valid);
      validDots->append(g, valid);
      if (std::isfinite(mn)) {
        minLine->append(g, mn);
        minDots->append(g, mn);
        rMax = std::max(rMax, mn);
      }
      if (medLine && std::isfinite(md)) {
        medLine->append(g, md);
        rMax = std::max(rMax, md);
      }
    }
    addSeries(validLine, left);
    addSeries(validDots, left);
    addSeries(minLine, right);
    addSeries(minDots, right);
    if (medLine) addSeries(medLine, right);
    for (QScatterSeries* dots : {validDots, minDots}) {
      dots->setMarkerSize(10);
      chart->legend()->markers(dots).front()->setVisible(false);
      connect(dots, &QScatterSeries::clicked, this,
              [this, n](const QPointF& p) { loadSweepPoint(nearestSweepRun(n, p.x())); });
    }
  }
  right->setRange(0, rMax > 0 ? rMax * 1.15 : 1);
  replaceChart(sweepView_, chart);
}

void GuidanceStudio::chooseExport() {
  const QString path = QFileDialog::getSaveFileName(this, tr("Export Run"), QStringLiteral("placements.json"),
                                                    tr("JSON (*.json);;All files (*)"));
  if (path.isEmpty()) return;
  QString error;
  if (exportRun(path, &error))
    Q_EMIT message(tr("Wrote %1").arg(path));
  else
    Q_EMIT message(tr("Cannot export the run: %1").arg(error));
}

bool GuidanceStudio::exportRun(const QString& path, QString* error) const {
  const auto run = panel_->run(tableRun());
  if (!run) {
    if (error) *error = tr("no run to export: sample first");
    return false;
  }
  try {
    app::writeProposalFile(QFile::encodeName(path).toStdString(), run->proposal, run->options,
                           QFile::encodeName(document_->filePath()).toStdString(),
                           QFile::encodeName(panel_->modelPath()).toStdString());
    return true;
  } catch (const std::exception& e) {
    if (error) *error = QString::fromStdString(e.what());
    return false;
  }
}

}  // namespace poise::gui
