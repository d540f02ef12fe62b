#pragma once
// FileActions: the File menu's reactions (Open, Save, Save As, recent files) on a SceneDocument, with
// the dialogs they need. A file that fails to load shows its diagnostics and leaves the scene untouched.
#include <QObject>
#include <functional>

class QAction;
class QWidget;

namespace poise::app {
class SceneDocument;
}

namespace poise::gui {

class RecentFiles;

class FileActions : public QObject {
  Q_OBJECT

 public:
  /// Creates the actions (objectNames actionNew, actionOpen, actionSave, actionSaveAs) owned by `dialogParent`.
  FileActions(app::SceneDocument* document, RecentFiles* recent, QWidget* dialogParent);

  QAction* newAction() const { return new_; }
  QAction* openAction() const { return open_; }
  QAction* saveAction() const { return save_; }
  QAction* saveAsAction() const { return saveAs_; }

  /// Load `path` into the document. On failure a message box (objectName "loadErrorBox") shows the
  /// diagnostics and the current scene stays. Returns whether the file was loaded.
  bool openFile(const QString& path);
  /// What an editor holds that the document does not (a refused value: "top: mass: must be > 0 kg, got -3"),
  /// asked on every save so that the message says the file was written without it; "" for nothing
  void setPendingEdit(std::function<QString()> pending) { pending_ = std::move(pending); }

 public Q_SLOTS:
  void newScene();  ///< an untitled scene with the fixed ground only (after confirming unsaved changes)
  void open();      ///< ask for a file (after confirming unsaved changes), then openFile()
  bool save();      ///< to the document's file, or Save As when it has none
  bool saveAs();    ///< ask for a file name, then save there
  /// If the document is dirty, ask to save; false when the user cancels.
  bool confirmDiscardChanges();

 Q_SIGNALS:
  /// A one-line outcome for the status bar ("Opened table.json (4 bodies)").
  void message(const QString& text);

 private:
  bool saveTo(const QString& path);

  app::SceneDocument* document_;
  RecentFiles* recent_;
  QWidget* dialogParent_;
  std::function<QString()> pending_;
  QAction* new_;
  QAction* open_;
  QAction* save_;
  QAction* saveAs_;
};

}  // namespace poise::gui
