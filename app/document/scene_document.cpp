#include "scene_document.h"

#include <QFile>
#include <QFileInfo>
#include <exception>

#include "poise/scene/scene_io.h"

namespace poise::app {

namespace {

std::string localPath(const QString& path) { return QFile::encodeName(path).toStdString(); }

}  // namespace

SceneDocument::SceneDocument(QObject* parent) : QObject(parent) {}

QString SceneDocument::displayName() const {
  return filePath_.isEmpty() ? QStringLiteral("untitled") : QFileInfo(filePath_).fileName();
}

bool SceneDocument::load(const QString& path, Diagnostics* diagnostics) {
  LoadResult<SceneSpec> result;
  try {
    result = loadScene(localPath(path));
  } catch (const std::exception& e) {  // loadScene reports through diagnostics; be safe anyway
    result.value.reset();
    result.diagnostics.error(localPath(path), "", e.what());
  }
  if (diagnostics) *diagnostics = result.diagnostics;
  if (!result.ok()) return false;
  replace(std::move(*result.value), QFileInfo(path).absoluteFilePath(), false);
  Q_EMIT loaded();
  return true;
}

bool SceneDocument::save(QString* error) {
  if (filePath_.isEmpty()) {
    if (error) *error = tr("The scene has no file yet: use Save As.");
    return false;
  }
  return saveAs(filePath_, error);
}

bool SceneDocument::saveAs(const QString& path, QString* error) {
  try {
    saveScene(scene_, localPath(path));
  } catch (const std::exception& e) {
    if (error) *error = QString::fromStdString(e.what());
    return false;
  }
  setFilePath(QFileInfo(path).absoluteFilePath());
  setDirty(false);
  Q_EMIT saved();
  return true;
}

void SceneDocument::setScene(SceneSpec scene) { replace(std::move(scene), filePath_, true); }

void SceneDocument::clear() {
  replace(SceneSpec{}, QString(), false);
  Q_EMIT loaded();
}

void SceneDocument::replace(SceneSpec scene, const QString& path, bool dirty) {
  Q_EMIT aboutToChange();
  scene_ = std::move(scene);
  Q_EMIT changed();
  setFilePath(path);
  setDirty(dirty);
}

void SceneDocument::setDirty(bool dirty) {
  if (dirty_ == dirty) return;
  dirty_ = dirty;
  Q_EMIT dirtyChanged(dirty_);
}

void SceneDocument::setFilePath(const QString& path) {
  if (filePath_ == path) return;
  filePath_ = path;
  Q_EMIT fileChanged();
}

}  // namespace poise::app
