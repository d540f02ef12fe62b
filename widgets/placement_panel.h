#pragma once
// PlacementPanel: the object to place (SceneSpec::object) — load it from an object file, enter its pose
// (position in m, roll/pitch/yaw in degrees; or Shift/Ctrl+drag it in the view), and read its validity
// report (penetration / contact / stable, min/median robustness after placing), recomputed off the GUI
// thread after every change: green when valid, red with the reasons. "Plan" runs the expert planner.
#include <QWidget>

class QDoubleSpinBox;
class QLabel;
class QPushButton;
class QUndoStack;

namespace poise::app {
class SceneDocument;
class LatestJobRunner;
class PlanJob;
}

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

 public Q_SLOTS:
  void chooseObject();
  void removeObject();
  void plan();

 Q_SIGNALS:
  void message(const QString& text);
  /// a validity report arrived (valid or not)
  void reportChanged(bool valid);

 private:
  void refresh();
  void poseEdited();
  void check();

  app::SceneDocument* document_;
  QUndoStack* undo_;
  app::LatestJobRunner* runner_;
  app::PlanJob* planJob_ = nullptr;
  bool valid_ = false;
  bool refreshing_ = false;

  QLabel* objectName_;
  QDoubleSpinBox* pose_[6];
  QLabel* report_;
  QPushButton* load_;
  QPushButton* remove_;
  QPushButton* plan_;
};

}  // namespace poise::gui
