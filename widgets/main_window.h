#pragma once
// MainWindow: wires the document, the undo stack, the 3D view, the scene tree, the inspector, the heatmap
// and placement panels, the live stability status and the menus together. No logic here.
#include <QMainWindow>

class QAction;
class QLabel;
class QTreeView;
class QUndoStack;

namespace poise::app {
class SceneDocument;
class LatestJobRunner;
class Autosave;
}  // namespace poise::app

namespace poise::gui {

class BodyInspector;
class EditActions;
class FileActions;
class HeatmapPanel;
class PlacementPanel;
class DenoisingPanel;
class TrainingPanel;
class GuidanceStudio;
class RecentFiles;
class SceneTreeModel;
class SceneView;

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  app::SceneDocument* document() const { return document_; }
  QUndoStack* undoStack() const { return undo_; }
  SceneView* sceneView() const { return view_; }
  QTreeView* sceneTree() const { return tree_; }
  SceneTreeModel* sceneTreeModel() const { return model_; }
  FileActions* fileActions() const { return fileActions_; }
  EditActions* editActions() const { return editActions_; }
  BodyInspector* inspector() const { return inspector_; }
  HeatmapPanel* heatmapPanel() const { return heatmap_; }
  PlacementPanel* placementPanel() const { return placement_; }
  /// the model's panels: nullptr in a build without the model (POISE_HAVE_ML 0)
  DenoisingPanel* denoisingPanel() const { return denoising_; }
  TrainingPanel* trainingPanel() const { return training_; }
  GuidanceStudio* guidanceStudio() const { return studio_; }
  app::Autosave* autosave() const { return autosave_; }
  /// the live stability text ("Stable (…)", "Unstable: …", "Checking stability…")
  QString stabilityText() const;
  /// Help > Keyboard and Mouse: the view's mouse bindings and every menu shortcut
  QString keyboardAndMouseHelp() const;
  /// true while the stability check of the last edit runs
  bool isCheckingStability() const;
  /// Select body `index` in the tree (and inspector), -1 for none.
  void selectBody(int index);
  /// If a recovery file of unsaved work exists, ask to restore it ("recoveryBox"); true if restored.
  bool offerRecovery();

 public Q_SLOTS:
  void exportField();
  void saveScreenshot();
  void exportForSimulator(bool mjcf);
  /// open scenes, load objects, import meshes (what the view's drop delivers)
  void openDroppedFiles(const QStringList& paths);

 protected:
  void closeEvent(QCloseEvent* event) override;

 private:
  // the menus, one function each; createMenus also enables the actions that need an object, a field or a run
  struct AnalysisActions {
    QAction* plan;
    QAction* simulate;
    QAction* cancel;
  };
  // the docks and the wiring between document, views and panels, one function each
  void createDocks();
  void connectDocument();
  void connectSelection();
  void connectMessages();
  void createMenus();
  QAction* createFileMenu();
  void createEditMenu();
  void createViewMenu();
  AnalysisActions createAnalysisMenu();
  void createHelpMenu();
  void updateTitle();
  void checkStability();

  app::SceneDocument* document_;
  QUndoStack* undo_;
  RecentFiles* recent_;
  FileActions* fileActions_;
  EditActions* editActions_;
  SceneView* view_;
  SceneTreeModel* model_;
  QTreeView* tree_;
  BodyInspector* inspector_;
  HeatmapPanel* heatmap_;
  PlacementPanel* placement_;
  DenoisingPanel* denoising_;
  TrainingPanel* training_;
  GuidanceStudio* studio_;
  app::LatestJobRunner* stability_;
  app::Autosave* autosave_;
  QLabel* stabilityLabel_;
  int selected_ = -1;
};

}  // namespace poise::gui
