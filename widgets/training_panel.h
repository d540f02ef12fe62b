#pragma once
// TrainingPanel: trains a diffusion model from the workbench — a dataset folder (poise --no-gui dataset),
// the scene to leave out, epochs, seed, the robustness input, the loss weighting and the model file; Train
// runs on a worker with a progress bar and a live loss curve, Cancel stops after the current epoch (a
// checkpoint is kept; `poise --no-gui train --resume` continues it). When training ends, modelTrained()
// hands the file to the denoising stepper.
#include <QWidget>
#include <vector>

class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QProgressBar;
class QPushButton;
class QSpinBox;

namespace poise::app {
class TrainJob;
}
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
  bool isBusy() const { return job_ != nullptr; }
  bool waitIdle(int ms);
  QString statusText() const;
  const LossPlot* lossPlot() const { return plot_; }
  /// the training options the form gives (epochs, seed, min-SNR weighting)
  ml::TrainOptions trainOptions() const;

 public Q_SLOTS:
  void chooseDataset();
  void chooseOutput();
  void train();
  void cancel();

 Q_SIGNALS:
  void message(const QString& text);
  /// a model file was written
  void modelTrained(const QString& path);

 private:
  void refresh();

  QString dataset_;
  app::TrainJob* job_ = nullptr;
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
