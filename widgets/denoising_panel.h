#pragma once
// DenoisingPanel: the diffusion model in the workbench — load a model file, sample K candidates for the
// scene's object (off the GUI thread, with the full trace), then step through the denoising: the step
// slider (or Play) and the candidate box put the object at that candidate's pose after that step (one
// undoable edit however far the slider travels), so the placement panel shows the validity of every step.
// The view shows the other candidates as ghosts in their verdict's colour, the selected one's path over the
// steps and, on guided steps, its guidance step (red) beside its whole step (blue) as arrows. With
// "compare with γ" a second run (B) from the same seeds is sampled too and overlaid: A's ghosts orange, B's
// blue. Options: count, steps, seed, γ, every n-th step, on the sample or on the clean estimate, and
// (beyond the paper) settling along gravity, which adds one last step: the settled pose.
#include <Eigen/Geometry>
#include <QWidget>
#include <memory>

#include "denoising_run.h"
#include "poise/geometry/geometry.h"
#include "scene_view.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QFormLayout;
class QLabel;
class QPushButton;
class QSlider;
class QSpinBox;
class QTimer;
class QUndoStack;
class QVBoxLayout;

namespace poise::ml {
class DiffusionModel;
}
namespace poise::app {
class SceneDocument;
class SampleJob;
}  // namespace poise::app

namespace poise::gui {

class SamplerForm;

class DenoisingPanel : public QWidget {
  Q_OBJECT

 public:
  DenoisingPanel(app::SceneDocument* document, QUndoStack* undoStack, QWidget* parent = nullptr);
  ~DenoisingPanel() override;

  /// Load a model file (poise --no-gui train); false and `error` (naming the file) if it cannot be read.
  bool loadModel(const QString& path, QString* error = nullptr);
  bool hasModel() const { return model_ != nullptr; }
  std::shared_ptr<const ml::DiffusionModel> model() const { return model_; }
  QString modelPath() const { return modelPath_; }
  /// true while sampling runs
  bool isBusy() const { return job_ != nullptr; }
  /// Block until sampling is done (tests); false on timeout.
  bool waitIdle(int ms);
  /// after sampling: steps recorded (the slider goes from 0 = x_T to stepCount() = the final poses; with
  /// settling the last step is the settled pose, the one before it the sampled one)
  int stepCount() const;
  int candidateCount() const;
  int currentStep() const;
  int currentCandidate() const;  ///< 0-based
  /// pose of candidate `c` (0-based) after step `s` (0 = the start noise), in run A
  Pose poseAt(int candidate, int step) const;
  /// the step/candidate description and the run summary shown in the panel
  QString stepText() const;
  QString summaryText() const;
  /// the runs shown: 0 = A (the panel's γ), 1 = B (compare with γ); nullptr when there is none
  std::shared_ptr<const DenoisingRun> run(int which = 0) const;
  /// the sampling options of the panel's fields (the guidance studio's sweep uses them)
  ml::ProposalOptions proposalOptions() const;
  /// show a run made elsewhere (a point of the studio's sweep) as run A, without B; false while sampling
  bool showRun(std::shared_ptr<const DenoisingRun> run);
  /// the guidance step's rotation at step s ≥ 1 of candidate c (axis-angle, radians; 0 on unguided steps)
  Eigen::AngleAxisd guidanceRotation(int s, int c) const;
  /// what the view draws for the current step and candidate
  ViewOverlay overlay() const;
  bool isPlaying() const;
  /// the scene points holding most (90 %, at most 48 points) of the guidance pair sum at the current pose of
  /// the selected candidate, with their shares (largest first), and the fraction of the sum they hold
  struct DominantPoints {
    std::vector<std::pair<int, double>> points;
    double fraction = 0;
  };
  DominantPoints dominantScenePoints() const;
  /// how much the guidance rotation's arc is magnified at the current step
  double arcScale() const;
  /// how much the step arrows are magnified at the current step (the guidance step is often millimetres)
  double arrowScale() const;

 public Q_SLOTS:
  void chooseModel();
  void sample();
  void cancel();
  void setStep(int step);
  void setCandidate(int candidate);
  /// Play moves the slider one step per tick to the end (from the start when at the end); Pause stops it.
  void setPlaying(bool playing);

 Q_SIGNALS:
  void message(const QString& text);
  /// sampling finished (or failed: `ok` false)
  void sampled(bool ok);
  /// a model was loaded
  void modelChanged();
  /// the runs changed (sampled, loaded from the sweep, or cleared)
  void runsChanged();
  /// the slider or the candidate moved
  void stepShown(int step, int candidate);
  void overlayChanged(const ViewOverlay& overlay);

 private:
  QFormLayout* createSamplingForm();
  void createRunControls(QVBoxLayout* layout);
  void createStepControls(QVBoxLayout* layout);
  void connectControls();

  /// the slider to the step the object stands at after an edit or undo (or a note that it stands at none)
  void syncStepToObject();
  /// the description of the current step and candidate
  QString describeStep() const;
  QString describeRun(const DenoisingRun& run, const QString& name) const;
  void setRuns(std::shared_ptr<const DenoisingRun> a, std::shared_ptr<const DenoisingRun> b);
  void refresh();
  void showStep();
  void emitOverlay();
  /// run A's candidate c at step s (≥ 1): its whole step and the guidance part of it (m); false at x_T or the
  /// settled step
  bool stepArrows(int s, int c, Eigen::Vector3d& step, Eigen::Vector3d& guidance) const;
  void clearResult();

  app::SceneDocument* document_;
  QUndoStack* undo_;
  std::shared_ptr<const ml::DiffusionModel> model_;
  QString modelPath_;
  app::SampleJob* job_ = nullptr;  // running
  std::shared_ptr<const DenoisingRun> runA_, runB_;
  bool updating_ = false;

  QPushButton* load_;
  QLabel* modelInfo_;
  QLabel* mismatch_;
  QSpinBox* count_;
  QSpinBox* seed_;
  SamplerForm* sampler_;
  QCheckBox* settle_;
  QCheckBox* robustness_;
  QCheckBox* compare_;
  QDoubleSpinBox* guidanceB_;
  QCheckBox* correctionsB_;
  QPushButton* sample_;
  QPushButton* cancel_;
  QLabel* summary_;
  QSpinBox* candidate_;
  QSlider* step_;
  QPushButton* play_;
  QTimer* timer_;
  QCheckBox* ghosts_;
  QCheckBox* arrows_;
  QLabel* stepInfo_;
};

}  // namespace poise::gui
