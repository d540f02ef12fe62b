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
#include "poise/point_cloud.h"
#include "poise/robustness.h"
#include "poise/scene_spec.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QProgressBar;
class QPushButton;
class QSpinBox;

namespace poise::app {
class SceneDocument;
class RobustnessJob;
}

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
  /// Write the field as PLY (binary, "robustness" property); false with `error` when there is none or it fails.
  bool exportPly(const QString& path, QString* error) const;

 public Q_SLOTS:
  void compute();
  void cancel();
  void setLogScale(bool log);
  /// Show the value of field point `index` (-1: none) in "heatmapPointInfo".
  void showPoint(int index);
  void clearField();

 Q_SIGNALS:
  /// the field or its colours changed (new field, cleared, log toggled)
  void fieldChanged();
  /// a one-line outcome for the status bar
  void message(const QString& text);
  /// a computation started or ended (isRunning() says which)
  void runningChanged();

 private:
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
  // what the field was computed for
  std::vector<BodySpec> fieldBodies_;
  SceneSettings fieldSettings_;

  QSpinBox* points_;
  QComboBox* engine_;
  QComboBox* check_;  // decoupled engines: off / flag / solve uncertified points by the LP
  QSpinBox* sides_;
  QComboBox* push_;             // into the surface / fixed direction / tilted
  QDoubleSpinBox* pushAxis_[3]; // the fixed direction
  QDoubleSpinBox* tilt_;        // the tilt's largest angle (degrees)
  QPushButton* compute_;
  QPushButton* cancel_;
  QProgressBar* progress_;
  QCheckBox* log_;
  HeatmapLegend* legend_;
  QLabel* summary_;
  QLabel* pointInfo_;
};

}  // namespace poise::gui
