#pragma once
// MainWindow: wires the document, the 3D view, the scene tree and the menus together. No logic here.
#include <QMainWindow>

class QAction;
class QTreeView;

namespace poise::app {
class SceneDocument;
}

namespace poise::gui {

class FileActions;
class RecentFiles;
class SceneTreeModel;
class SceneView;

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  app::SceneDocument* document() const { return document_; }
  SceneView* sceneView() const { return view_; }
  QTreeView* sceneTree() const { return tree_; }
  SceneTreeModel* sceneTreeModel() const { return model_; }
  FileActions* fileActions() const { return fileActions_; }

 protected:
  void closeEvent(QCloseEvent* event) override;

 private:
  void createMenus();
  void updateTitle();

  app::SceneDocument* document_;
  RecentFiles* recent_;
  FileActions* fileActions_;
  SceneView* view_;
  SceneTreeModel* model_;
  QTreeView* tree_;
};

}  // namespace poise::gui
