#include "file_actions.h"

#include <QAction>
#include <QFileDialog>
#include <QFileInfo>
#include <QMessageBox>
#include <QWidget>

#include "poise/base/data_files.h"
#include "poise/base/diagnostics.h"
#include "recent_files.h"
#include "scene_document.h"

namespace poise::gui {

namespace {

const char* const kSceneFilter = QT_TRANSLATE_NOOP("poise::gui::FileActions", "Poise scenes (*.json);;All files (*)");

QString startFolder(const app::SceneDocument& document, const RecentFiles& recent) {
  if (!document.filePath().isEmpty()) return QFileInfo(document.filePath()).absolutePath();
  const QStringList files = recent.files();
  if (!files.isEmpty()) return QFileInfo(files.first()).absolutePath();
  // nothing opened yet: the shipped scenes
  const std::string data = dataDirectory();
  return data.empty() ? QString() : QString::fromStdString(data + "/scenes");
}

}  // namespace

FileActions::FileActions(app::SceneDocument* document, RecentFiles* recent, QWidget* dialogParent)
    : QObject(dialogParent), document_(document), recent_(recent), dialogParent_(dialogParent) {
  new_ = new QAction(tr("&New"), dialogParent);
  new_->setObjectName(QStringLiteral("actionNew"));
  new_->setShortcut(QKeySequence::New);
  new_->setStatusTip(tr("Start an untitled scene with a ground to build on"));
  connect(new_, &QAction::triggered, this, &FileActions::newScene);

  open_ = new QAction(tr("&Open…"), dialogParent);
  open_->setObjectName(QStringLiteral("actionOpen"));
  open_->setShortcut(QKeySequence::Open);
  open_->setStatusTip(tr("Open a scene file"));
  connect(open_, &QAction::triggered, this, &FileActions::open);

  save_ = new QAction(tr("&Save"), dialogParent);
  save_->setObjectName(QStringLiteral("actionSave"));
  save_->setShortcut(QKeySequence::Save);
  save_->setStatusTip(tr("Save the scene to its file"));
  connect(save_, &QAction::triggered, this, &FileActions::save);

  saveAs_ = new QAction(tr("Save &As…"), dialogParent);
  saveAs_->setObjectName(QStringLiteral("actionSaveAs"));
  saveAs_->setShortcut(QKeySequence::SaveAs);
  saveAs_->setStatusTip(tr("Save the scene to a new file"));
  connect(saveAs_, &QAction::triggered, this, &FileActions::saveAs);

  connect(recent_, &RecentFiles::fileRequested, this, [this](const QString& path) {
    if (confirmDiscardChanges()) openFile(path);
  });
}

bool FileActions::openFile(const QString& path) {
  Diagnostics diagnostics;
  if (!document_->load(path, &diagnostics)) {
    QMessageBox box(
        QMessageBox::Critical, tr("Cannot open scene"),
        tr("Cannot open %1: the file has errors. The current scene is unchanged.").arg(QFileInfo(path).fileName()),
        QMessageBox::Ok, dialogParent_);
    box.setObjectName(QStringLiteral("loadErrorBox"));
    box.setInformativeText(QString::fromStdString(diagnostics.format()));
    box.setTextInteractionFlags(Qt::TextSelectableByMouse);
    box.exec();
    if (!QFileInfo::exists(path)) recent_->remove(path);
    Q_EMIT message(tr("Could not open %1").arg(QFileInfo(path).fileName()));
    return false;
  }
  recent_->add(document_->filePath());
  QString text = tr("Opened %1 (%n bodies)", nullptr, static_cast<int>(document_->scene().bodies.size()))
                     .arg(document_->displayName());
  if (!diagnostics.empty()) text += tr(", %n warning(s)", nullptr, static_cast<int>(diagnostics.warningCount()));
  Q_EMIT message(text);
  return true;
}

void FileActions::newScene() {
  if (!confirmDiscardChanges()) return;
  document_->clear();
  // the 20 x 20 x 1 m fixed ground of the benchmark scenes, its top face at z = 0
  SceneSpec scene = document_->scene();
  scene.name = "untitled";
  BodySpec ground;
  ground.name = "ground";
  ground.shape.size = Eigen::Vector3d(20, 20, 1);
  ground.X_WB.position = Eigen::Vector3d(0, 0, -0.5);
  ground.fixed = true;
  ground.color = Eigen::Vector3d(0.55, 0.57, 0.6);
  scene.bodies = {ground};
  document_->setScene(scene);
  document_->markClean();
  Q_EMIT message(tr("New scene: add boxes (Edit > Add Box) or import meshes onto the ground"));
}

void FileActions::open() {
  if (!confirmDiscardChanges()) return;
  const QString path = QFileDialog::getOpenFileName(dialogParent_, tr("Open Scene"), startFolder(*document_, *recent_),
                                                    tr(kSceneFilter));
  if (!path.isEmpty()) openFile(path);
}

bool FileActions::save() {
  if (document_->filePath().isEmpty()) return saveAs();
  return saveTo(document_->filePath());
}

bool FileActions::saveAs() {
  QString suggestion = document_->filePath();
  if (suggestion.isEmpty()) {
    const QString name = QString::fromStdString(document_->scene().name);
    suggestion =
        QFileInfo(startFolder(*document_, *recent_), (name.isEmpty() ? tr("scene") : name) + ".json").filePath();
  }
  const QString path = QFileDialog::getSaveFileName(dialogParent_, tr("Save Scene As"), suggestion, tr(kSceneFilter));
  return !path.isEmpty() && saveTo(path);
}

bool FileActions::saveTo(const QString& path) {
  QString error;
  if (!document_->saveAs(path, &error)) {
    QMessageBox box(QMessageBox::Critical, tr("Cannot save scene"), tr("Cannot save %1.").arg(path), QMessageBox::Ok,
                    dialogParent_);
    box.setObjectName(QStringLiteral("saveErrorBox"));
    box.setInformativeText(error);
    box.exec();
    return false;
  }
  recent_->add(document_->filePath());
  const QString pending = pending_ ? pending_() : QString();
  Q_EMIT message(
      pending.isEmpty()
          ? tr("Saved %1").arg(document_->displayName())
          : tr("Saved %1 without the edit the Inspector refused (%2)").arg(document_->displayName(), pending));
  return true;
}

bool FileActions::confirmDiscardChanges() {
  if (!document_->isDirty()) return true;
  const auto answer = QMessageBox::question(
      dialogParent_, tr("Unsaved changes"), tr("Save the changes to %1?").arg(document_->displayName()),
      QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, QMessageBox::Save);
  if (answer == QMessageBox::Save) return save();
  return answer == QMessageBox::Discard;
}

}  // namespace poise::gui
