#include "autosave.h"

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QSaveFile>
#include <QStandardPaths>

#include "poise/scene/scene_io.h"
#include "scene_document.h"

namespace poise::app {

Autosave::Autosave(SceneDocument* document, QString folder, QObject* parent)
    : QObject(parent), document_(document), folder_(std::move(folder)) {
  if (folder_.isEmpty()) folder_ = QStandardPaths::writableLocation(QStandardPaths::AppLocalDataLocation);
  timer_.setSingleShot(true);
  timer_.setInterval(3000);
  connect(&timer_, &QTimer::timeout, this, &Autosave::writeNow);
  connect(document_, &SceneDocument::changed, this, [this] {
    if (document_->isDirty()) timer_.start();
  });
  connect(document_, &SceneDocument::dirtyChanged, this, [this](bool dirty) {
    if (!dirty) discard();
  });
}

QString Autosave::recoveryPath() const { return QDir(folder_).filePath(QStringLiteral("recovery.json")); }

QString Autosave::recoveredSource() const {
  QFile note(recoveryPath() + QStringLiteral(".source"));
  if (!note.open(QIODevice::ReadOnly)) return {};
  return QString::fromUtf8(note.readAll()).trimmed();
}

bool Autosave::hasRecovery() const { return QFileInfo::exists(recoveryPath()); }

void Autosave::writeNow() {
  timer_.stop();
  if (!document_->isDirty()) return discard();
  QDir().mkpath(folder_);
  SceneSpec scene = document_->scene();
  // mesh paths must still resolve from the recovery folder
  std::vector<BodySpec*> bodies;
  for (BodySpec& b : scene.bodies) bodies.push_back(&b);
  if (scene.object) bodies.push_back(&*scene.object);
  if (!scene.baseDirectory.empty()) rebaseMeshPaths(bodies, scene.baseDirectory, folder_.toStdString());
  QSaveFile file(recoveryPath());
  if (!file.open(QIODevice::WriteOnly)) return;
  file.write(QByteArray::fromStdString(sceneToJson(scene)));
  if (!file.commit()) return;
  QSaveFile note(recoveryPath() + QStringLiteral(".source"));
  if (note.open(QIODevice::WriteOnly)) {
    note.write(document_->filePath().toUtf8());
    note.commit();
  }
}

bool Autosave::restore(QString* error) {
  Diagnostics diagnostics;
  const QString source = recoveredSource();
  SceneDocument scratch;
  if (!scratch.load(recoveryPath(), &diagnostics)) {
    if (error) *error = QString::fromStdString(diagnostics.format());
    return false;
  }
  SceneSpec scene = scratch.scene();
  const std::string base = source.isEmpty() ? folder_.toStdString() : QFileInfo(source).absolutePath().toStdString();
  std::vector<BodySpec*> bodies;
  for (BodySpec& b : scene.bodies) bodies.push_back(&b);
  if (scene.object) bodies.push_back(&*scene.object);
  rebaseMeshPaths(bodies, scene.baseDirectory, base);
  scene.baseDirectory = base;
  if (!source.isEmpty() && QFileInfo::exists(source)) {
    Diagnostics ignored;
    document_->load(source, &ignored);  // take the file path; the recovered content replaces it below
  }
  document_->setScene(std::move(scene));
  return true;
}

void Autosave::discard() {
  timer_.stop();
  QFile::remove(recoveryPath());
  QFile::remove(recoveryPath() + QStringLiteral(".source"));
}

}  // namespace poise::app
