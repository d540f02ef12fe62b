#pragma once
// SceneDocument: the scene being edited in the workbench, with its file and dirty flag. QtCore only.
// Loading validates everything (poise/scene/scene_io.h); a file with errors leaves the document untouched.
#include <QObject>
#include <QString>

#include "poise/base/diagnostics.h"
#include "poise/scene/scene_spec.h"

namespace poise::app {

class SceneDocument : public QObject {
  Q_OBJECT

 public:
  explicit SceneDocument(QObject* parent = nullptr);

  const SceneSpec& scene() const { return scene_; }
  /// Absolute path of the file the scene was loaded from or last saved to; empty for a new scene.
  QString filePath() const { return filePath_; }
  /// The file name without folder, or "untitled".
  QString displayName() const;
  /// True when the scene has changes that are not saved.
  bool isDirty() const { return dirty_; }

  /// Read `path`. On success the document holds the scene, clean, and `diagnostics` (optional) gets
  /// the warnings; on failure (any error) the document is unchanged and `diagnostics` lists the errors.
  bool load(const QString& path, Diagnostics* diagnostics = nullptr);
  /// Save to filePath(); false (and `error`) if there is none or writing failed.
  bool save(QString* error = nullptr);
  /// Save to `path` (atomically) and make it the document's file; false and `error` on failure,
  /// in which case the file path and dirty flag stay as they were.
  bool saveAs(const QString& path, QString* error = nullptr);

  /// Replace the scene content (an edit): the document becomes dirty.
  void setScene(SceneSpec scene);
  /// An empty untitled scene, clean.
  void clear();
  /// Declare the current content saved (undo back to the saved state): the document becomes clean.
  void markClean() { setDirty(false); }

 Q_SIGNALS:
  /// The scene is about to be replaced (item models begin a reset here).
  void aboutToChange();
  /// The scene content changed (load, edit, clear).
  void changed();
  /// filePath() changed (load, save as, clear).
  void fileChanged();
  /// isDirty() changed.
  void dirtyChanged(bool dirty);
  /// A file was loaded (or the scene cleared): edit history before it no longer applies.
  void loaded();
  /// The scene was written to filePath().
  void saved();

 private:
  void replace(SceneSpec scene, const QString& path, bool dirty);
  void setDirty(bool dirty);
  void setFilePath(const QString& path);

  SceneSpec scene_;
  QString filePath_;
  bool dirty_ = false;
};

}  // namespace poise::app
