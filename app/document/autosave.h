#pragma once
// Autosave: unsaved work written to a recovery file a few seconds after each edit, removed when the
// document is saved, reloaded or closed cleanly. A recovery file found at start means the last session
// ended without saving (a crash): the workbench offers to restore it. QtCore only.
#include <QObject>
#include <QString>
#include <QTimer>

namespace poise::app {

class SceneDocument;

class Autosave : public QObject {
  Q_OBJECT

 public:
  /// `folder`: where the recovery file lives (default: the app's local data folder).
  explicit Autosave(SceneDocument* document, QString folder = {}, QObject* parent = nullptr);

  QString recoveryPath() const;
  /// the scene file the recovered work belongs to ("" for untitled), from the recovery file's side note
  QString recoveredSource() const;
  bool hasRecovery() const;
  /// Write the recovery file now if the document is dirty (else remove it).
  void writeNow();
  /// Load the recovery file into the document (dirty, with the original file path); false on failure.
  bool restore(QString* error = nullptr);
  /// Remove the recovery file (clean exit, discarded work).
  void discard();
  void setDelay(int ms) { timer_.setInterval(ms); }

 private:
  SceneDocument* document_;
  QString folder_;
  QTimer timer_;
};

}  // namespace poise::app
