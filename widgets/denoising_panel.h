#pragma once
// DenoisingPanel: the diffusion model in the workbench — load a model file, sample K candidates for the
// scene's object (off the GUI thread, with the full trace), then step through the denoising: the step
// slider and the candidate box put the object at that candidate's pose after that step (one undoable
// edit however far the slider travels), so the placement panel shows the validity of every step; the
// label says t, whether guidance acted and J. Sampling options: count, steps, seed, γ, every n-th step,
// and (beyond the paper) settling along gravity, which adds one last step: the settled pose.
#include <QWidget>
#include <memory>

#include "poise/geometry.h"

class QCheckBox;
class QDoubleSpinBox;
class QLabel;
class QPushButton;
class QSlider;
class QSpinBox;
class QUndoStack;

namespace poise::ml {
class DiffusionModel;
}
namespace poise::app {
class SceneDocument;
class SampleJob;
}

namespace poise::gui {

class DenoisingPanel : public QWidget {
  Q_OBJECT

 public:
  DenoisingPanel(app::SceneDocument* document, QUndoStack* undoStack, QWidget* parent = nullptr);
  ~DenoisingPanel() override;

  /// Load a model file (poise --no-gui train); false and `error` (naming the file) if it cannot be read.
  bool loadModel(const QString& path, QString* error = nullptr);
  bool hasModel() const { return model_ != nullptr; }
  /// true while sampling runs
  bool isBusy() const { return job_ != nullptr; }
  /// Block until sampling is done (tests); false on timeout.
  bool waitIdle(int ms);
  /// after sampling: steps recorded (the slider goes from 0 = x_T to stepCount() = the final poses; with
  /// settling the last step is the settled pose, the one before it the sampled one)
  int stepCount() const;
  int candidateCount() const;
  /// pose of candidate `c` (0-based) after step `s` (0 = the start noise)
  Pose poseAt(int candidate, int step) const;
  /// the step/candidate description and the run summary shown in the panel
  QString stepText() const;
  QString summaryText() const;

 public Q_SLOTS:
  void chooseModel();
  void sample();
  void setStep(int step);
  void setCandidate(int candidate);

 Q_SIGNALS:
  void message(const QString& text);
  /// sampling finished (or failed: `ok` false)
  void sampled(bool ok);

 private:
  /// the slider to the step the object stands at after an edit or undo (or a note that it stands at none)
  void syncStepToObject();
  /// the description of the current step and candidate
  QString describeStep() const;
  void refresh();
  void showStep();
  void clearResult();

  app::SceneDocument* document_;
  QUndoStack* undo_;
  std::shared_ptr<const ml::DiffusionModel> model_;
  app::SampleJob* job_ = nullptr;       // running
  std::unique_ptr<app::SampleJob> result_;  // the last finished run
  bool updating_ = false;

  QPushButton* load_;
  QLabel* modelInfo_;
  QSpinBox* count_;
  QSpinBox* steps_;
  QSpinBox* seed_;
  QDoubleSpinBox* guidance_;
  QSpinBox* every_;
  QCheckBox* settle_;
  QPushButton* sample_;
  QLabel* summary_;
  QSpinBox* candidate_;
  QSlider* step_;
  QLabel* stepInfo_;
};

}  // namespace poise::gui
