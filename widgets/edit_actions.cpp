#include "edit_actions.h"

#include <Eigen/Geometry>
#include <QAbstractSpinBox>
#include <QAction>
#include <QApplication>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QKeyEvent>
#include <QUndoStack>
#include <QWidget>
#include <cmath>

#include "poise/scene/body_geometry.h"
#include "scene_document.h"
#include "scene_edit_command.h"
#include "scene_edits.h"
#include "scene_view.h"

namespace poise::gui {

bool EditActions::eventFilter(QObject* watched, QEvent* event) {
  if (event->type() != QEvent::ShortcutOverride) return false;
  auto* key = static_cast<QKeyEvent*>(event);
  const QKeySequence pressed(key->keyCombination());
  bool undoKey = false;
  for (const QAction* a : {undo_, redo_}) {
    for (const QKeySequence& k : a->shortcuts()) undoKey = undoKey || k == pressed;
  }
  if (!undoKey) return false;
  auto* widget = qobject_cast<QWidget*>(watched);
  const bool inSpinBox =
      widget && (qobject_cast<QAbstractSpinBox*>(widget) || qobject_cast<QAbstractSpinBox*>(widget->parentWidget()));
  // not claimed by the spin box: the undo/redo action's shortcut fires
  return inSpinBox;
}

EditActions::EditActions(app::SceneDocument* document, QUndoStack* undoStack, QWidget* dialogParent)
    : QObject(dialogParent), document_(document), stack_(undoStack), dialogParent_(dialogParent) {
  undo_ = stack_->createUndoAction(dialogParent, tr("&Undo"));
  undo_->setObjectName(QStringLiteral("actionUndo"));
  undo_->setShortcut(QKeySequence::Undo);
  redo_ = stack_->createRedoAction(dialogParent, tr("&Redo"));
  redo_->setObjectName(QStringLiteral("actionRedo"));
  redo_->setShortcuts({QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z), QKeySequence::Redo});
  qApp->installEventFilter(this);

  auto make = [this, dialogParent](const QString& text, const char* name, auto slot) {
    auto* action = new QAction(text, dialogParent);
    action->setObjectName(QString::fromLatin1(name));
    connect(action, &QAction::triggered, this, slot);
    return action;
  };
  addBox_ = make(tr("Add &Box"), "actionAddBox", &EditActions::addBox);
  addBox_->setShortcut(Qt::CTRL | Qt::Key_B);
  importMesh_ = make(tr("&Import Mesh…"), "actionImportMesh", &EditActions::importMesh);
  importMesh_->setShortcut(Qt::CTRL | Qt::Key_I);
  duplicate_ = make(tr("D&uplicate"), "actionDuplicate", &EditActions::duplicateSelected);
  duplicate_->setShortcut(Qt::CTRL | Qt::Key_D);
  delete_ = make(tr("&Delete"), "actionDelete", &EditActions::deleteSelected);
  delete_->setShortcut(QKeySequence::Delete);
  snapGrid_ = new QAction(tr("Snap to &Grid (5 cm)"), dialogParent);
  snapGrid_->setObjectName(QStringLiteral("actionSnapGrid"));
  snapGrid_->setCheckable(true);
  snapDrop_ = new QAction(tr("&Drop onto Surface Below"), dialogParent);
  snapDrop_->setObjectName(QStringLiteral("actionSnapDrop"));
  snapDrop_->setCheckable(true);
  snapDrop_->setStatusTip(tr("After a horizontal drag, lower the body onto the surface under it"));
  connect(document_, &app::SceneDocument::changed, this, &EditActions::updateEnabled);
  updateEnabled();
}

void EditActions::updateEnabled() {
  const bool have = selected_ >= 0 && selected_ < static_cast<int>(document_->scene().bodies.size());
  duplicate_->setEnabled(have);
  delete_->setEnabled(have);
}

void EditActions::setSelectedBody(int index) {
  selected_ = index;
  updateEnabled();
}

void EditActions::addBox() {
  const SceneSpec& scene = document_->scene();
  const BodySpec box = app::makeDefaultBox(scene);
  pushSceneEdit(stack_, document_, app::withBodyAdded(scene, box), tr("Add %1").arg(QString::fromStdString(box.name)));
  Q_EMIT selectBody(static_cast<int>(document_->scene().bodies.size()) - 1);
}

void EditActions::importMesh() {
  const QString path = QFileDialog::getOpenFileName(
      dialogParent_, tr("Import Mesh"), QFileInfo(document_->filePath()).absolutePath(),
      tr("Meshes (*.obj *.stl *.ply *.gltf *.glb *.dae *.off *.3ds *.fbx);;All files (*)"));
  if (!path.isEmpty()) importMeshFile(path);
}

bool EditActions::importMeshFile(const QString& path) {
  const SceneSpec& scene = document_->scene();
  BodySpec body = app::makeMeshBody(scene, QFile::encodeName(QFileInfo(path).absoluteFilePath()).toStdString());
  Diagnostics diag;
  if (!makeBodyGeometry(body, scene.baseDirectory, diag, QFileInfo(path).fileName().toStdString())) {
    Q_EMIT message(tr("Cannot import %1: %2").arg(QFileInfo(path).fileName(), QString::fromStdString(diag.format())));
    return false;
  }
  SceneSpec after = app::withBodyAdded(scene, body);
  after = app::withBodyDropped(after, static_cast<int>(after.bodies.size()) - 1);
  pushSceneEdit(stack_, document_, std::move(after), tr("Import %1").arg(QFileInfo(path).fileName()));
  Q_EMIT selectBody(static_cast<int>(document_->scene().bodies.size()) - 1);
  Q_EMIT message(tr("Imported %1").arg(QFileInfo(path).fileName()));
  return true;
}

void EditActions::duplicateSelected() {
  const SceneSpec& scene = document_->scene();
  if (selected_ < 0 || selected_ >= static_cast<int>(scene.bodies.size())) return;
  const int index = selected_;
  pushSceneEdit(stack_, document_, app::withBodyDuplicated(scene, index, Eigen::Vector3d(0.1, 0.1, 0)),
                tr("Duplicate %1").arg(QString::fromStdString(scene.bodies[static_cast<std::size_t>(index)].name)));
  Q_EMIT selectBody(index + 1);
}

void EditActions::deleteSelected() {
  const SceneSpec& scene = document_->scene();
  if (selected_ < 0 || selected_ >= static_cast<int>(scene.bodies.size())) return;
  const int index = selected_;
  pushSceneEdit(stack_, document_, app::withBodyRemoved(scene, index),
                tr("Delete %1").arg(QString::fromStdString(scene.bodies[static_cast<std::size_t>(index)].name)));
  Q_EMIT selectBody(std::min(index, static_cast<int>(document_->scene().bodies.size()) - 1));
}

void EditActions::dragBody(int index, const Eigen::Vector3d& position, bool finished) {
  const SceneSpec& scene = document_->scene();
  Eigen::Vector3d p = snapGrid_->isChecked() ? app::snapToGrid(position, kGridStep) : position;
  SceneSpec after;
  if (index == SceneView::kObjectIndex) {
    if (!scene.object) return;
    Pose X = scene.object->X_WB;
    X.position = p;
    after = app::withObjectPose(scene, X);
    if (finished && snapDrop_->isChecked()) after = app::withObjectDropped(after);
  } else {
    if (index < 0 || index >= static_cast<int>(scene.bodies.size())) return;
    Pose X = scene.bodies[static_cast<std::size_t>(index)].X_WB;
    X.position = p;
    after = app::withBodyPose(scene, index, X);
    if (finished && snapDrop_->isChecked()) after = app::withBodyDropped(after, index);
  }
  // one drag is one undo step: its commands merge under a key of their own
  pushSceneEdit(stack_, document_, std::move(after), tr("Drag"), MergeBodyDrag + 2 * dragSerial_);
  if (finished) ++dragSerial_;
}

void EditActions::rotateBody(int index, const Eigen::Vector3d& pivot_W, double yawDegrees, bool finished) {
  const SceneSpec& scene = document_->scene();
  const bool isObject = index == SceneView::kObjectIndex;
  if (isObject ? !scene.object : (index < 0 || index >= static_cast<int>(scene.bodies.size()))) {
    if (finished) rotating_ = false;
    return;
  }
  const Pose& current = isObject ? scene.object->X_WB : scene.bodies[static_cast<std::size_t>(index)].X_WB;
  if (!rotating_) {
    rotating_ = true;
    rotateStart_ = current;
  }
  double turnDegrees = yawDegrees;
  if (snapGrid_->isChecked()) {  // the resulting yaw snaps, as positions snap to the grid
    const double yaw0 = rpyDegreesFromQuaternion(rotateStart_.orientation).z();
    turnDegrees = std::round((yaw0 + yawDegrees) / kYawStep) * kYawStep - yaw0;
  }
  Pose X = rotateStart_;
  if (turnDegrees != 0) {
    const Eigen::AngleAxisd turn(turnDegrees * 3.14159265358979323846 / 180, Eigen::Vector3d::UnitZ());
    X.orientation = (Eigen::Quaterniond(turn) * rotateStart_.orientation).normalized();
    X.position = pivot_W + turn * (rotateStart_.position - pivot_W);
    X.position.z() = rotateStart_.position.z();
  }
  SceneSpec after = isObject ? app::withObjectPose(scene, X) : app::withBodyPose(scene, index, X);
  pushSceneEdit(stack_, document_, std::move(after), tr("Rotate"), MergeBodyDrag + 2 * dragSerial_);
  if (finished) {
    ++dragSerial_;
    rotating_ = false;
  }
}

void EditActions::poseBody(int index, const Pose& X_WB, bool finished) {
  const SceneSpec& scene = document_->scene();
  Pose X = X_WB;
  if (snapGrid_->isChecked()) X.position = app::snapToGrid(X.position, kGridStep);
  SceneSpec after;
  if (index == SceneView::kObjectIndex) {
    if (!scene.object) return;
    after = app::withObjectPose(scene, X);
  } else {
    if (index < 0 || index >= static_cast<int>(scene.bodies.size())) return;
    after = app::withBodyPose(scene, index, X);
  }
  pushSceneEdit(stack_, document_, std::move(after), tr("Move"), MergeBodyDrag + 2 * dragSerial_);
  if (finished) ++dragSerial_;
}

}  // namespace poise::gui
