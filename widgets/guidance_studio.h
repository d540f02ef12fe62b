#pragma once
// GuidanceStudio: what the denoising panel's runs say about guidance, for tuning γ and n — a sortable table
// of the candidates (verdict, penetration, gap, min/median robustness after placing, settle shift; double-
// click selects one), charts over the steps for the selected candidate (its gap and penetration; the size of
// the guidance step against the denoising step and the noise; J), and a γ sweep: the same seeds sampled for a
// list of γ values (and of n, guide every n-th step) on a worker, validity and min/median robustness after
// placing plotted against γ (a line per n), a click on a point loading that run into the panel. Runs export as `sample
// --out` JSON.
#include <QWidget>
#include <memory>
#include <vector>

#include "denoising_run.h"

class QChart;
class QChartView;
class QComboBox;
class QLabel;
class QLineEdit;
class QPushButton;
class QTableWidget;
class QValueAxis;

namespace poise::app {
class SceneDocument;
class SampleJob;
}  // namespace poise::app

namespace poise::gui {

class DenoisingPanel;

class GuidanceStudio : public QWidget {
  Q_OBJECT

 public:
  GuidanceStudio(app::SceneDocument* document, DenoisingPanel* panel, QWidget* parent = nullptr);
  ~GuidanceStudio() override;

  /// which chart the Steps tab shows
  enum class StepChart { Distances, StepSizes, Objective };
  void setStepChart(StepChart chart);
  /// the series of the Steps chart now: name and (step, value) points
  struct Series {
    QString name;
    std::vector<std::pair<double, double>> points;
  };
  std::vector<Series> stepSeries() const;

  /// "0, 0.03, 0.1": the γ values of the sweep; false and `error` when the text is not such a list
  static bool parseGammas(const QString& text, std::vector<double>& gammas, QString* error);
  /// "1, 2, 4": the guide-every-n values of the sweep (whole numbers 1 to 100); false and `error` otherwise
  static bool parseEvery(const QString& text, std::vector<int>& every, QString* error);
  /// Sweep every γ of the γ field with every n of the n field (at most 40 runs), the panel's other options
  /// as they are (off the GUI thread).
  void runSweep();
  bool isSweeping() const { return job_ != nullptr; }
  bool waitIdle(int ms);
  /// the finished sweep: one run per γ (empty before)
  const std::vector<std::shared_ptr<const DenoisingRun>>& sweepRuns() const { return sweep_; }
  /// load the k-th point of the sweep into the denoising panel (as a click on it does)
  void loadSweepPoint(int k);
  /// Write the table's run as `sample --out` JSON; false and `error` naming the file.
  bool exportRun(const QString& path, QString* error = nullptr) const;
  /// the run the table shows (0 = A, 1 = B)
  int tableRun() const;
  void setTableRun(int which);

 Q_SIGNALS:
  void message(const QString& text);
  void sweepDone(bool ok);

 private:
  QWidget* createCandidatesTab(QWidget* tabs);
  QWidget* createStepsTab(QWidget* tabs);
  QWidget* createSweepTab(QWidget* tabs);
  void connectControls();
  void fillTable();
  void fillStepChart();
  void fillSweepChart();
  int nearestSweepRun(int n, double gamma) const;
  static void addSweepAxes(QChart* chart, double gMax, QValueAxis*& x, QValueAxis*& left, QValueAxis*& right);
  void chooseExport();
  void refresh();

  app::SceneDocument* document_;
  DenoisingPanel* panel_;
  app::SampleJob* job_ = nullptr;
  std::vector<std::shared_ptr<const DenoisingRun>> sweep_;

  QComboBox* runBox_;
  QTableWidget* table_;
  QPushButton* export_;
  QComboBox* chartBox_;
  QChartView* stepView_;
  QLineEdit* gammas_;
  QLineEdit* every_;
  QPushButton* sweepButton_;
  QPushButton* sweepCancel_;
  QLabel* sweepInfo_;
  QChartView* sweepView_;
};

}  // namespace poise::gui
