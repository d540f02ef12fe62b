#pragma once
// EditActions: the Edit menu's reactions — undo/redo, add box, import mesh (also by drag and drop),
// duplicate, delete, and moving bodies by dragging in the view with snapping (grid, drop onto the surface
// below). Each edit is one SceneEditCommand of a pure function of app/scene_edits.h.
#include <Eigen/Core>
#include <QObject>
#include <QStringList>

#include "poise/geometry/geometry.h"

class QAction;
class QUndoStack;
class QWidget;

namespace poise::app {
class SceneDocument;
}

namespace poise::gui {

class EditActions : public QObject {
  Q_OBJECT

 public:
  EditActions(app::SceneDocument* document, QUndoStack* undoStack, QWidget* dialogParent);

  QAction* undoAction() const { return undo_; }
  QAction* redoAction() const { return redo_; }
  QAction* addBoxAction() const { return addBox_; }
  QAction* importMeshAction() const { return importMesh_; }
  QAction* duplicateAction() const { return duplicate_; }
  QAction* deleteAction() const { return delete_; }
  QAction* snapGridAction() const { return snapGrid_; }
  QAction* snapDropAction() const { return snapDrop_; }

  int selectedBody() const { return selected_; }
  /// Ctrl+Z / Ctrl+Shift+Z reach the scene's undo stack also while a spin box has the focus (its line
  /// edit would otherwise take them for its own text undo)
  bool eventFilter(QObject* watched, QEvent* event) override;
  /// grid spacing of "Snap to Grid", m
  static constexpr double kGridStep = 0.05;
  /// yaw step of "Snap to Grid" for Alt+drag turns, degrees
  static constexpr double kYawStep = 15;

 public Q_SLOTS:
  void setSelectedBody(int index);
  void addBox();
  void importMesh();
  /// Add the mesh file as a new body dropped onto the surface below the origin; false if it cannot be read.
  bool importMeshFile(const QString& path);
  void duplicateSelected();
  void deleteSelected();
  /// A drag in the view proposes `position` for body `index` (SceneView::kObjectIndex: the object).
  void dragBody(int index, const Eigen::Vector3d& position, bool finished);
  /// A turning drag proposes `yawDegrees` (since the drag began) about the vertical axis through `pivot_W`
  /// for body `index`; with "Snap to Grid" the resulting yaw snaps to kYawStep. One drag is one undo step.
  void rotateBody(int index, const Eigen::Vector3d& pivot_W, double yawDegrees, bool finished);
  /// The gizmo's move of a body (or the object: SceneView::kObjectIndex) to X_WB, one undo step per drag;
  /// Snap to Grid snaps its position.
  void poseBody(int index, const poise::Pose& X_WB, bool finished);

 Q_SIGNALS:
  void message(const QString& text);
  /// the edit made body `index` the one to select (added, duplicated; -1 after delete of the last)
  void selectBody(int index);

 private:
  void updateEnabled();

  app::SceneDocument* document_;
  QUndoStack* stack_;
  QWidget* dialogParent_;
  int selected_ = -1;
  int dragSerial_ = 0;
  bool rotating_ = false;  // a turning drag is under way; its pose at the start:
  Pose rotateStart_;
  QAction *undo_, *redo_, *addBox_, *importMesh_, *duplicate_, *delete_, *snapGrid_, *snapDrop_;
};

}  // namespace poise::gui
