#pragma once
// HeatmapPanel: "Compute robustness" for the document's scene on a worker (app::RobustnessJob) with its
// options (points, engine, pyramid sides), a progress bar and Cancel; the legend (viridis in N, log toggle,
// +∞ named in its colour) and the value of the point under the mouse. The field is dropped when the
// scene's bodies or settings change (placing an object keeps it).
#include <QWidget>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "heatmap_scale.h"
#include "poise/cloud/point_cloud.h"
#include "poise/scene/scene_spec.h"
#include "poise/statics/robustness.h"

class QCheckBox;
class QFormLayout;
class QVBoxLayout;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QProgressBar;
class QPushButton;
class QSpinBox;

namespace poise::app {
class SceneDocument;
class RobustnessJob;
}  // namespace poise::app

namespace poise::gui {

/// The colour bar with ticks in N and the +∞ swatch.
class HeatmapLegend : public QWidget {
  Q_OBJECT
 public:
  explicit HeatmapLegend(QWidget* parent = nullptr);
  void setScale(const HeatmapScale& scale, std::size_t infinite, bool visible);
  /// the number of +∞ points it names
  std::size_t infinite() const { return infinite_; }
  QSize sizeHint() const override;
  QSize minimumSizeHint() const override { return {200, 70}; }
  /// the texts drawn (title, ticks, infinity label), for tests
  QStringList labels() const;

 protected:
  void paintEvent(QPaintEvent* event) override;

 private:
  HeatmapScale scale_;
  std::size_t infinite_ = 0;
  bool have_ = false;
};

/// A histogram of the field's values along the scale: bins equal in the scale's units (log or linear), each
/// bar in the map's colour at its centre, values outside the range counted in the end bins, +∞ as a last
/// bar in its colour.
class HeatmapHistogram : public QWidget {
  Q_OBJECT
 public:
  static constexpr int kBins = 24;
  explicit HeatmapHistogram(QWidget* parent = nullptr);
  void setValues(const std::vector<double>& values, const HeatmapScale& scale);
  /// counts per bin (kBins, empty without values) and of +∞
  const std::vector<int>& counts() const { return counts_; }
  int infinite() const { return infinite_; }
  QSize sizeHint() const override { return {280, 70}; }
  QSize minimumSizeHint() const override { return {160, 50}; }

 protected:
  void paintEvent(QPaintEvent* event) override;

 private:
  HeatmapScale scale_;
  std::vector<int> counts_;
  int infinite_ = 0;
};

class HeatmapPanel : public QWidget {
  Q_OBJECT

 public:
  explicit HeatmapPanel(app::SceneDocument* document, QWidget* parent = nullptr);
  ~HeatmapPanel() override;

  /// The field on display (cloud with "robustness"), or nullptr.
  const PointCloud* field() const;
  const std::vector<std::string>& modes() const { return modes_; }
  /// per point of the field: how far its value can be trusted
  const std::vector<RobustnessResult::Certainty>& certainties() const { return certainties_; }
  const HeatmapScale& scale() const { return scale_; }
  /// Per point display colour (+∞ in HeatmapScale::infinityColor()).
  std::vector<QColor> colors() const;
  bool isRunning() const;
  /// The running job (tests), or nullptr.
  app::RobustnessJob* job() const { return job_.get(); }
  HeatmapLegend* legend() const { return legend_; }
  HeatmapHistogram* histogram() const { return histogram_; }
  /// Field points whose value is pinned as a label in the view (a click on a point pins or unpins it).
  const std::vector<int>& pins() const { return pins_; }
  /// the pinned points' positions and texts ("R = 3.16 N"), for the view
  std::vector<std::pair<Eigen::Vector3d, QString>> pinnedLabels() const;
  /// Colour range: automatic (the field's finite min to max), or fixed to [min, max] N.
  void setColorRange(bool automatic, double min = 0, double max = 1);
  /// Write the field as PLY (binary, "robustness" property); false with `error` when there is none or it fails.
  bool exportPly(const QString& path, QString* error) const;

 public Q_SLOTS:
  void compute();
  void cancel();
  void setLogScale(bool log);
  /// Show the value of field point `index` (-1: none) in "heatmapPointInfo".
  void showPoint(int index);
  /// pin point `index`'s value as a label in the view, or unpin it if it is pinned
  void togglePin(int index);
  void clearPins();
  void clearField();

 Q_SIGNALS:
  /// the field or its colours changed (new field, cleared, log toggled)
  void fieldChanged();
  void pinsChanged();
  /// a one-line outcome for the status bar
  void message(const QString& text);
  /// a computation started or ended (isRunning() says which)
  void runningChanged();

 private:
  QFormLayout* createFieldForm();
  void createRunControls(QVBoxLayout* layout);
  void createColourControls(QVBoxLayout* layout);
  void connectControls();

  void jobEnded();
  void updateScale();
  /// "; 451 of 1024 certified, 573 flagged" for a checked field ("" otherwise)
  QString checkSummary() const;

  app::SceneDocument* document_;
  std::unique_ptr<app::RobustnessJob> job_;
  std::optional<PointCloud> field_;
  std::vector<std::string> modes_;
  std::vector<RobustnessResult::Certainty> certainties_;
  HeatmapScale scale_;
  std::vector<int> pins_;
  QPushButton* clearPins_;
  // what the field was computed for
  std::vector<BodySpec> fieldBodies_;
  SceneSettings fieldSettings_;

  QSpinBox* points_;
  QComboBox* engine_;
  QComboBox* check_;  // decoupled engines: off / flag / solve uncertified points by the LP
  QSpinBox* sides_;
  QComboBox* push_;              // into the surface / fixed direction / tilted
  QDoubleSpinBox* pushAxis_[3];  // the fixed direction
  QDoubleSpinBox* tilt_;         // the tilt's largest angle (degrees)
  QPushButton* compute_;
  QPushButton* cancel_;
  QProgressBar* progress_;
  QCheckBox* log_;
  QCheckBox* autoRange_;
  QDoubleSpinBox* rangeMin_;
  QDoubleSpinBox* rangeMax_;
  HeatmapLegend* legend_;
  HeatmapHistogram* histogram_;
  QLabel* summary_;
  QLabel* pointInfo_;
};

}  // namespace poise::gui
