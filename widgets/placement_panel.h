#pragma once
// PlacementPanel: the object to place (SceneSpec::object) — load it from an object file, enter its pose
// (position in m, roll/pitch/yaw in degrees; or Shift/Ctrl+drag it in the view), and read its validity
// report (penetration / contact / stable, min/median robustness after placing), recomputed off the GUI
// thread after every change: green when valid, red with the reasons. "Plan" runs the expert planner.
#include <QWidget>
#include <memory>
#include <vector>

#include "poise/geometry/geometry.h"

class QDoubleSpinBox;
class QFormLayout;
class QLabel;
class QPushButton;
class QSlider;
class QUndoStack;

namespace poise::app {
class SceneDocument;
class Job;
class LatestJobRunner;
class PlanJob;
class SimulationJob;
}  // namespace poise::app

namespace poise::gui {

class PlacementPanel : public QWidget {
  Q_OBJECT

 public:
  PlacementPanel(app::SceneDocument* document, QUndoStack* undoStack, QWidget* parent = nullptr);
  ~PlacementPanel() override;

  /// Load `path` (a poise-object file) as the object to place, at its pose in the file; undoable.
  bool loadObject(const QString& path, QString* error = nullptr);
  /// the report text and whether it says valid (after the check has run)
  QString reportText() const;
  bool reportValid() const { return valid_; }
  /// true while a validity check or the planner runs
  bool isBusy() const;
  /// Block until the checks are done (tests).
  bool waitIdle(int ms);
  /// MuJoCo's verdict on the current placement ("" before a check in simulation, or after an edit)
  QString simulationText() const;
  bool isSimulating() const { return simulateJob_ != nullptr; }
  /// Block until the simulation is done (tests).
  bool waitSimulated(int ms);
  /// Show frame `frame` of the finished simulation (the time slider does this).
  void showFrame(int frame);
  int frameCount() const;

 public Q_SLOTS:
  void chooseObject();
  void removeObject();
  void plan();
  /// Run the scene with the object in MuJoCo on a worker; the verdict appears below the statics verdict
  /// and the time slider plays the bodies' motion back.
  void checkInSimulation();

 Q_SIGNALS:
  /// poses to draw the bodies at (scene order, then the object); empty: back to the scene's poses
  void posesToShow(const std::vector<poise::Pose>& X_WB);
  void message(const QString& text);
  /// a validity report arrived (valid or not)
  void reportChanged(bool valid);

 private:
  QFormLayout* createPoseForm();
  void showCheck(app::Job* job);
  void refresh();
  void poseEdited();
  void check();

  app::SceneDocument* document_;
  QUndoStack* undo_;
  app::LatestJobRunner* runner_;
  app::PlanJob* planJob_ = nullptr;
  app::SimulationJob* simulateJob_ = nullptr;
  std::unique_ptr<app::SimulationJob> simulated_;  // the last finished run, until the scene changes
  bool valid_ = false;
  bool refreshing_ = false;

  QLabel* objectName_;
  QDoubleSpinBox* pose_[6];
  QLabel* report_;
  QPushButton* load_;
  QPushButton* remove_;
  QPushButton* plan_;
  QPushButton* simulate_;
  QLabel* simulation_;
  QSlider* time_;
  QLabel* timeLabel_;
};

}  // namespace poise::gui
