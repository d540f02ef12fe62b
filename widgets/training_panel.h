#pragma once
// TrainingPanel: trains a diffusion model from the workbench — a dataset folder (poise --no-gui dataset),
// the scene to leave out, epochs, seed, the robustness input, the loss weighting and the model file; Train
// runs on a worker with a progress bar and a live loss curve, Cancel stops after the current epoch (a
// checkpoint is kept; Resume — or `poise --no-gui train --resume` — continues it). When training ends,
// modelTrained() hands the file to the denoising stepper. "New Dataset" makes a dataset folder with the expert
// planner (as `poise --no-gui dataset`: scenes, object, placements per scene, seed), with progress and Cancel
// (finished work units are kept: generating into the same folder again resumes), then uses it.
#include <QWidget>
#include <vector>

class QComboBox;
class QFormLayout;
class QGroupBox;
class QHBoxLayout;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QProgressBar;
class QPushButton;
class QSpinBox;

namespace poise::app {
class TrainJob;
class DatasetJob;
}  // namespace poise::app
namespace poise::ml {
struct TrainOptions;
}

namespace poise::gui {

/// The training loss per epoch on a log scale (a plain painted curve).
class LossPlot : public QWidget {
  Q_OBJECT
 public:
  explicit LossPlot(QWidget* parent = nullptr);
  void setLosses(std::vector<double> losses);
  void append(double loss);
  const std::vector<double>& losses() const { return losses_; }
  QSize sizeHint() const override { return {260, 140}; }

 protected:
  void paintEvent(QPaintEvent* event) override;

 private:
  std::vector<double> losses_;
};

class TrainingPanel : public QWidget {
  Q_OBJECT

 public:
  explicit TrainingPanel(QWidget* parent = nullptr);
  ~TrainingPanel() override;

  /// Use the dataset folder `path`; false and `error` (naming the file) if it cannot be read.
  bool setDataset(const QString& path, QString* error = nullptr);
  void setOutput(const QString& path);
  QString output() const;
  bool isBusy() const { return job_ != nullptr || datasetJob_ != nullptr; }
  /// the New Dataset fields: scene files or shipped names (comma-separated), the object, placements per
  /// scene, seed and the folder to write
  void setNewDataset(const QString& scenes, const QString& object, int perScene, int seed, const QString& folder);
  bool waitIdle(int ms);
  QString statusText() const;
  const LossPlot* lossPlot() const { return plot_; }
  /// the training options the form gives (epochs, seed, min-SNR weighting)
  ml::TrainOptions trainOptions() const;

 public Q_SLOTS:
  void chooseDataset();
  void chooseOutput();
  void train();
  /// continue the checkpoint `<model file>.ckpt` (the form's data and options must be the ones it began with)
  void resume();
  void cancel();
  /// generate the New Dataset fields' dataset, then use it
  void generateDataset();
  void chooseDatasetFolder();

 Q_SIGNALS:
  void message(const QString& text);
  /// a model file was written
  void modelTrained(const QString& path);

 private:
  QGroupBox* createNewDatasetBox();
  QFormLayout* createTrainingForm();
  QHBoxLayout* createButtons();
  void connectControls();
  void refresh();
  void startTraining(bool resume);

  QString dataset_;
  app::TrainJob* job_ = nullptr;
  app::DatasetJob* datasetJob_ = nullptr;
  QLineEdit* newScenes_;
  QLineEdit* newObject_;
  QSpinBox* newPerScene_;
  QSpinBox* newSeed_;
  QLineEdit* newFolder_;
  QPushButton* newFolderButton_;
  QPushButton* generate_;
  QPushButton* resume_;
  QPushButton* datasetButton_;
  QLabel* datasetInfo_;
  QComboBox* exclude_;
  QSpinBox* epochs_;
  QSpinBox* seed_;
  QDoubleSpinBox* robustnessInput_;
  QDoubleSpinBox* minSnr_;
  QLineEdit* output_;
  QPushButton* outputButton_;
  QPushButton* train_;
  QPushButton* cancel_;
  QProgressBar* progress_;
  QLabel* status_;
  LossPlot* plot_;
};

}  // namespace poise::gui
