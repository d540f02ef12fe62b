#include "main_window.h"
#include "jobs/sim_jobs.h"
#include "poise/version.h"

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QCloseEvent>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QHeaderView>
#include <QItemSelectionModel>
#include <QLabel>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QScrollArea>
#include <QStatusBar>
#include <QTreeView>
#include <QUndoStack>

#include "autosave.h"
#include "body_inspector.h"
#include "edit_actions.h"
#include "file_actions.h"
#include "heatmap_panel.h"
#include "jobs/statics_jobs.h"
#include "placement_panel.h"
#if POISE_HAVE_ML
#include "denoising_panel.h"
#include "guidance_studio.h"
#include "training_panel.h"
#endif
#include "poise/scene/scene_io.h"
#include "recent_files.h"
#include "scene_document.h"
#include "scene_tree_model.h"
#include "scene_view.h"

namespace poise::gui {

namespace {

QDockWidget* addDock(QMainWindow* window, const QString& title, const char* name, QWidget* content,
                     Qt::DockWidgetArea area, bool scroll = false) {
  auto* dock = new QDockWidget(title, window);
  dock->setObjectName(QString::fromLatin1(name));
  if (scroll) {
    auto* area = new QScrollArea(dock);
    area->setWidgetResizable(true);
    area->setFrameShape(QFrame::NoFrame);
    area->setWidget(content);
    dock->setWidget(area);
  } else {
    dock->setWidget(content);
  }
  window->addDockWidget(area, dock);
  return dock;
}

}  // namespace

MainWindow::MainWindow(QWidget* parent)
    : QMainWindow(parent),
      document_(new app::SceneDocument(this)),
      undo_(new QUndoStack(this)),
      recent_(new RecentFiles(this)),
      fileActions_(new FileActions(document_, recent_, this)),
      editActions_(new EditActions(document_, undo_, this)),
      view_(new SceneView(this)),
      model_(new SceneTreeModel(document_, this)),
      tree_(new QTreeView(this)),
      inspector_(new BodyInspector(document_, undo_, this)),
      heatmap_(new HeatmapPanel(document_, this)),
      placement_(new PlacementPanel(document_, undo_, this)),
#if POISE_HAVE_ML
      denoising_(new DenoisingPanel(document_, undo_, this)),
      training_(new TrainingPanel(this)),
      studio_(new GuidanceStudio(document_, denoising_, this)),
#else
      denoising_(nullptr),
      training_(nullptr),
      studio_(nullptr),
#endif
      stability_(new app::LatestJobRunner(this)),
      autosave_(new app::Autosave(document_, QString(), this)),
      stabilityLabel_(new QLabel(this)) {
  setObjectName(QStringLiteral("mainWindow"));
  undo_->setObjectName(QStringLiteral("undoStack"));
  resize(1280, 800);

  createDocks();
  stabilityLabel_->setObjectName(QStringLiteral("stabilityStatus"));
  stabilityLabel_->setMinimumWidth(260);
  statusBar()->addPermanentWidget(stabilityLabel_);

  connectDocument();
  connectSelection();
  connectMessages();
  createMenus();
  updateTitle();
  checkStability();
  statusBar()->showMessage(tr("Open a scene with File > Open, or drop a scene, object or mesh file on the view"));
}

MainWindow::~MainWindow() = default;

// the view in the centre, the tree and the panels in docks (the ML panels tabbed with Placement)
void MainWindow::createDocks() {
  view_->setObjectName(QStringLiteral("sceneView"));
  setCentralWidget(view_);

  tree_->setObjectName(QStringLiteral("sceneTree"));
  tree_->setModel(model_);
  tree_->setRootIsDecorated(false);
  tree_->setUniformRowHeights(true);
  tree_->setAlternatingRowColors(true);
  tree_->header()->setSectionResizeMode(QHeaderView::ResizeToContents);
  tree_->header()->setStretchLastSection(true);
  QDockWidget* treeDock = addDock(this, tr("Scene"), "sceneTreeDock", tree_, Qt::LeftDockWidgetArea);
  QDockWidget* inspectorDock =
      addDock(this, tr("Inspector"), "inspectorDock", inspector_, Qt::LeftDockWidgetArea, true);
  QDockWidget* heatmapDock =
      addDock(this, tr("Robustness Heatmap"), "heatmapDock", heatmap_, Qt::RightDockWidgetArea, true);
  QDockWidget* placementDock =
      addDock(this, tr("Placement"), "placementDock", placement_, Qt::RightDockWidgetArea, true);
  resizeDocks({treeDock, heatmapDock}, {340, 300}, Qt::Horizontal);
  resizeDocks({treeDock, inspectorDock}, {200, 420}, Qt::Vertical);
#if POISE_HAVE_ML
  QDockWidget* denoisingDock =
      addDock(this, tr("Denoising"), "denoisingDock", denoising_, Qt::RightDockWidgetArea, true);
  QDockWidget* trainingDock = addDock(this, tr("Training"), "trainingDock", training_, Qt::RightDockWidgetArea, true);
  tabifyDockWidget(placementDock, denoisingDock);
  QDockWidget* studioDock = addDock(this, tr("Guidance Studio"), "studioDock", studio_, Qt::RightDockWidgetArea, true);
  tabifyDockWidget(denoisingDock, studioDock);
  tabifyDockWidget(studioDock, trainingDock);
#endif
  placementDock->raise();
  resizeDocks({heatmapDock, placementDock}, {380, 400}, Qt::Vertical);
}

// document → views (edits keep the camera; a load frames the new scene) and the undo stack's clean state
void MainWindow::connectDocument() {
  connect(document_, &app::SceneDocument::changed, this, [this] {
    view_->updateScene(document_->scene());
    selectBody(std::min(selected_, static_cast<int>(document_->scene().bodies.size()) - 1));
    checkStability();
  });
  connect(document_, &app::SceneDocument::loaded, this, [this] {
    undo_->clear();
    view_->setScene(document_->scene());
    heatmap_->clearField();
    selectBody(-1);
  });
  connect(document_, &app::SceneDocument::saved, undo_, [this] { undo_->setClean(); });
  connect(undo_, &QUndoStack::cleanChanged, document_, [this](bool clean) {
    if (clean) document_->markClean();
  });
  connect(document_, &app::SceneDocument::fileChanged, this, &MainWindow::updateTitle);
  connect(document_, &app::SceneDocument::dirtyChanged, this, &MainWindow::updateTitle);
}

// selection: tree ↔ view ↔ inspector ↔ edit actions; heatmap ↔ view
void MainWindow::connectSelection() {
  connect(tree_->selectionModel(), &QItemSelectionModel::currentRowChanged, this, [this](const QModelIndex& current) {
    selected_ = current.isValid() ? current.row() : -1;
    view_->setHighlightedBody(selected_);
    inspector_->setBodyIndex(selected_);
    editActions_->setSelectedBody(selected_);
  });
  connect(editActions_, &EditActions::selectBody, this, &MainWindow::selectBody);
  connect(view_, &SceneView::bodyClicked, this, [this](int body) {
    if (body >= 0) selectBody(body);
  });
  connect(view_, &SceneView::bodyDragged, editActions_, &EditActions::dragBody);
  connect(view_, &SceneView::bodyRotated, editActions_, &EditActions::rotateBody);
  connect(view_, &SceneView::bodyPosed, editActions_, &EditActions::poseBody);
  connect(view_, &SceneView::filesDropped, this, &MainWindow::openDroppedFiles);

  // heatmap ↔ view
  connect(heatmap_, &HeatmapPanel::fieldChanged, this, [this] {
    view_->setField(heatmap_->field(), heatmap_->colors(), heatmap_->scale(), heatmap_->legend()->infinite());
  });
  connect(view_, &SceneView::fieldPointHovered, heatmap_, &HeatmapPanel::showPoint);
  connect(view_, &SceneView::fieldPointClicked, heatmap_, &HeatmapPanel::showPoint);
  connect(view_, &SceneView::fieldPointClicked, heatmap_, &HeatmapPanel::togglePin);
  connect(heatmap_, &HeatmapPanel::pinsChanged, this, [this] { view_->setPinnedLabels(heatmap_->pinnedLabels()); });
}

// the panels' messages in the status bar, and the scene's stability beside it
void MainWindow::connectMessages() {
  auto show = [this](const QString& text) { statusBar()->showMessage(text, 8000); };
  connect(view_, &SceneView::problem, this, [this](const QString& text) { statusBar()->showMessage(text, 15000); });
  connect(fileActions_, &FileActions::message, this, show);
  fileActions_->setPendingEdit([this] { return inspector_->inputValid() ? QString() : inspector_->message(); });
  connect(editActions_, &EditActions::message, this, show);
  connect(heatmap_, &HeatmapPanel::message, this, show);
  connect(placement_, &PlacementPanel::message, this, show);
  connect(placement_, &PlacementPanel::posesToShow, view_, &SceneView::showPoses);
#if POISE_HAVE_ML
  connect(denoising_, &DenoisingPanel::message, this, show);
  connect(training_, &TrainingPanel::message, this, show);
  connect(studio_, &GuidanceStudio::message, this, show);
  connect(denoising_, &DenoisingPanel::overlayChanged, view_, &SceneView::setOverlay);
  // a freshly trained model goes straight to the stepper
  connect(training_, &TrainingPanel::modelTrained, this, [this, show](const QString& path) {
    QString error;
    if (!denoising_->loadModel(path, &error)) show(tr("Cannot load the trained model: %1").arg(error));
  });
#endif
  connect(stability_, &app::LatestJobRunner::jobDone, this, [this](app::Job* job) {
    auto* check = static_cast<app::StabilityJob*>(job);
    const bool ok = job->state() == app::Job::State::Finished;
    const QString text = ok ? check->summary() : tr("Stability unknown: %1").arg(job->errorText());
    stabilityLabel_->setText(text);
    stabilityLabel_->setStyleSheet(ok && check->stable() ? QStringLiteral("color: #1b5e20; font-weight: bold;")
                                                         : QStringLiteral("color: #b71c1c; font-weight: bold;"));
  });
}

QString MainWindow::stabilityText() const { return stabilityLabel_->text(); }

bool MainWindow::isCheckingStability() const { return stability_->isBusy(); }

void MainWindow::checkStability() {
  if (document_->scene().bodies.empty()) {
    stabilityLabel_->setText(tr("Empty scene"));
    stabilityLabel_->setStyleSheet(QString());
    return;
  }
  stabilityLabel_->setText(tr("Checking stability…"));
  stabilityLabel_->setStyleSheet(QStringLiteral("color: palette(mid);"));
  const SceneSpec scene = document_->scene();
  stability_->request([scene] { return std::make_unique<app::StabilityJob>(scene); });
}

void MainWindow::selectBody(int index) {
  selected_ = index;
  const QModelIndex row = index >= 0 ? model_->index(index, 0) : QModelIndex();
  if (row.isValid())
    tree_->selectionModel()->setCurrentIndex(row, QItemSelectionModel::ClearAndSelect | QItemSelectionModel::Rows);
  else
    tree_->selectionModel()->clearSelection();
  view_->setHighlightedBody(index);
  inspector_->setBodyIndex(index);
  editActions_->setSelectedBody(index);
}

void MainWindow::createMenus() {
  QAction* exportField = createFileMenu();
  createEditMenu();
  createViewMenu();
  const AnalysisActions analysis = createAnalysisMenu();
  createHelpMenu();
  // actions with nothing to act on are disabled: planning and simulating need an object, the PLY export a
  // heatmap, cancelling a running computation
  const auto updateActions = [this, analysis, exportField] {
    const bool object = document_->scene().object.has_value();
    analysis.plan->setEnabled(object);
    analysis.simulate->setEnabled(object);
    exportField->setEnabled(heatmap_->field() != nullptr);
    analysis.cancel->setEnabled(heatmap_->isRunning());
  };
  connect(document_, &app::SceneDocument::changed, this, updateActions);
  connect(heatmap_, &HeatmapPanel::fieldChanged, this, updateActions);
  connect(heatmap_, &HeatmapPanel::runningChanged, this, updateActions);
  updateActions();
}

// File: new, open, recent, save, the exports, screenshot, quit; returns the heatmap export (enabled with a field)
QAction* MainWindow::createFileMenu() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  file->setObjectName(QStringLiteral("menuFile"));
  file->addAction(fileActions_->newAction());
  file->addAction(fileActions_->openAction());
  QMenu* recentMenu = file->addMenu(tr("Open &Recent"));
  recentMenu->setObjectName(QStringLiteral("menuRecentFiles"));
  recent_->populate(recentMenu);
  connect(recentMenu, &QMenu::aboutToShow, recent_, [this, recentMenu] { recent_->populate(recentMenu); });
  file->addSeparator();
  file->addAction(fileActions_->saveAction());
  file->addAction(fileActions_->saveAsAction());
  file->addSeparator();
  QAction* exportField = file->addAction(tr("Export &Heatmap (PLY)…"), this, &MainWindow::exportField);
  exportField->setObjectName(QStringLiteral("actionExportField"));
  QAction* mjcf = file->addAction(tr("Export for &MuJoCo (MJCF)…"), this, [this] { exportForSimulator(true); });
  mjcf->setObjectName(QStringLiteral("actionExportMjcf"));
  QAction* urdf = file->addAction(tr("Export as &URDF…"), this, [this] { exportForSimulator(false); });
  urdf->setObjectName(QStringLiteral("actionExportUrdf"));
  QAction* screenshot = file->addAction(tr("Save &Screenshot (PNG)…"), this, &MainWindow::saveScreenshot);
  screenshot->setObjectName(QStringLiteral("actionSaveScreenshot"));
  file->addSeparator();
  QAction* quit = file->addAction(tr("&Quit"), this, &QWidget::close);
  quit->setObjectName(QStringLiteral("actionQuit"));
  quit->setShortcut(QKeySequence::Quit);
  return exportField;
}

// Edit: undo/redo and the scene edits
void MainWindow::createEditMenu() {
  QMenu* edit = menuBar()->addMenu(tr("&Edit"));
  edit->setObjectName(QStringLiteral("menuEdit"));
  edit->addAction(editActions_->undoAction());
  edit->addAction(editActions_->redoAction());
  edit->addSeparator();
  edit->addAction(editActions_->addBoxAction());
  edit->addAction(editActions_->importMeshAction());
  edit->addAction(editActions_->duplicateAction());
  edit->addAction(editActions_->deleteAction());
  edit->addSeparator();
  edit->addAction(editActions_->snapGridAction());
  edit->addAction(editActions_->snapDropAction());
}

// View: the view's modes, preset views, the gizmo, the docks
void MainWindow::createViewMenu() {
  QMenu* view = menuBar()->addMenu(tr("&View"));
  view->setObjectName(QStringLiteral("menuView"));
  QAction* cloud = view->addAction(tr("Show Surface &Cloud"));
  cloud->setObjectName(QStringLiteral("actionShowCloud"));
  cloud->setCheckable(true);
  cloud->setStatusTip(tr("Sample 1,024 points on the movable bodies (seed 0) and draw them"));
  connect(cloud, &QAction::toggled, view_, &SceneView::setCloudVisible);
  QAction* normals = view->addAction(tr("Show Cloud &Normals"));
  normals->setObjectName(QStringLiteral("actionShowCloudNormals"));
  normals->setCheckable(true);
  normals->setEnabled(false);
  connect(normals, &QAction::toggled, view_, &SceneView::setCloudNormalsVisible);
  connect(cloud, &QAction::toggled, normals, &QAction::setEnabled);
  view->addSeparator();
  QAction* reset = view->addAction(tr("&Reset Camera"), view_, &SceneView::resetCamera);
  reset->setObjectName(QStringLiteral("actionResetCamera"));
  reset->setShortcut(Qt::Key_Home);
  const auto preset = [this, view](const QString& text, const char* name, ViewPreset which, QKeySequence key) {
    QAction* a = view->addAction(text, view_, [this, which] { view_->setViewPreset(which); });
    a->setObjectName(QString::fromLatin1(name));
    a->setShortcut(key);
  };
  preset(tr("&Top View"), "actionViewTop", ViewPreset::Top, QKeySequence(Qt::CTRL | Qt::Key_7));
  preset(tr("&Front View"), "actionViewFront", ViewPreset::Front, QKeySequence(Qt::CTRL | Qt::Key_1));
  preset(tr("&Side View"), "actionViewSide", ViewPreset::Side, QKeySequence(Qt::CTRL | Qt::Key_3));
  QAction* ortho = view->addAction(tr("&Orthographic"));
  ortho->setObjectName(QStringLiteral("actionOrthographic"));
  ortho->setCheckable(true);
  ortho->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_5));
  connect(ortho, &QAction::toggled, view_, &SceneView::setOrthographic);
  QAction* gizmo = view->addAction(tr("Transform &Gizmo"));
  gizmo->setObjectName(QStringLiteral("actionGizmo"));
  gizmo->setCheckable(true);
  gizmo->setShortcut(QKeySequence(Qt::Key_G));
  gizmo->setToolTip(
      tr("a box on the selected body (or the object): drag its centre handle (or the box with the "
         "middle button) to move it, a face to turn it; one undo step per drag"));
  connect(gizmo, &QAction::toggled, view_, &SceneView::setGizmoEnabled);
  QAction* fit = view->addAction(tr("Fit to &Selection"), view_, &SceneView::fitToSelection);
  fit->setObjectName(QStringLiteral("actionFitSelection"));
  fit->setShortcut(QKeySequence(Qt::Key_F));
  view->addSeparator();
  for (const char* name : {"sceneTreeDock", "inspectorDock", "heatmapDock", "placementDock", "denoisingDock",
                           "studioDock", "trainingDock"}) {
    const auto* dock = findChild<QDockWidget*>(QString::fromLatin1(name));
    if (!dock) continue;  // the model's docks, in a build without the model
    QAction* toggle = dock->toggleViewAction();
    toggle->setObjectName(QStringLiteral("actionShow") + QString::fromLatin1(name).replace("Dock", ""));
    view->addAction(toggle);
  }
  findChild<QDockWidget*>(QStringLiteral("sceneTreeDock"))
      ->toggleViewAction()
      ->setObjectName(QStringLiteral("actionShowSceneTree"));
}

// Analysis: robustness, the object and the planner, simulation, the model's actions
MainWindow::AnalysisActions MainWindow::createAnalysisMenu() {
  QMenu* analysis = menuBar()->addMenu(tr("&Analysis"));
  analysis->setObjectName(QStringLiteral("menuAnalysis"));
  QAction* compute = analysis->addAction(tr("&Compute Robustness"), heatmap_, &HeatmapPanel::compute);
  compute->setObjectName(QStringLiteral("actionComputeRobustness"));
  compute->setShortcut(Qt::Key_F5);
  QAction* cancel = analysis->addAction(tr("C&ancel Robustness"), heatmap_, &HeatmapPanel::cancel);
  cancel->setObjectName(QStringLiteral("actionCancelRobustness"));
  QAction* log = analysis->addAction(tr("&Log Scale"));
  log->setObjectName(QStringLiteral("actionLogScale"));
  log->setCheckable(true);
  log->setChecked(true);  // the panel starts on the log scale
  connect(log, &QAction::toggled, heatmap_, &HeatmapPanel::setLogScale);
  connect(heatmap_->findChild<QCheckBox*>(QStringLiteral("heatmapLog")), &QCheckBox::toggled, log,
          &QAction::setChecked);
  analysis->addSeparator();
  QAction* loadObject = analysis->addAction(tr("Load &Object to Place…"), placement_, &PlacementPanel::chooseObject);
  loadObject->setObjectName(QStringLiteral("actionLoadObject"));
  QAction* plan = analysis->addAction(tr("&Plan Placement"), placement_, &PlacementPanel::plan);
  QAction* simulate = analysis->addAction(tr("Check in Si&mulation"), placement_, &PlacementPanel::checkInSimulation);
  simulate->setObjectName(QStringLiteral("actionCheckInSimulation"));
  plan->setObjectName(QStringLiteral("actionPlan"));
#if POISE_HAVE_ML
  analysis->addSeparator();
  QAction* loadModel = analysis->addAction(tr("Load Diffusion &Model…"), denoising_, &DenoisingPanel::chooseModel);
  loadModel->setObjectName(QStringLiteral("actionLoadModel"));
  QAction* sample = analysis->addAction(tr("&Sample Placements"), this, [this] {
    findChild<QDockWidget*>(QStringLiteral("denoisingDock"))->raise();
    denoising_->sample();
  });
  sample->setObjectName(QStringLiteral("actionSample"));
  QAction* trainModel = analysis->addAction(tr("&Train Diffusion Model…"), this, [this] {
    findChild<QDockWidget*>(QStringLiteral("trainingDock"))->raise();
    training_->chooseDataset();
  });
  trainModel->setObjectName(QStringLiteral("actionTrainModel"));
#endif
  return {plan, simulate, cancel};
}

// Help: keyboard and mouse, about
void MainWindow::createHelpMenu() {
  QMenu* help = menuBar()->addMenu(tr("&Help"));
  help->setObjectName(QStringLiteral("menuHelp"));
  QAction* keys = help->addAction(tr("&Keyboard and Mouse…"), this, [this] {
    QMessageBox box(QMessageBox::Information, tr("Keyboard and Mouse"), keyboardAndMouseHelp(), QMessageBox::Ok, this);
    box.setObjectName(QStringLiteral("helpBox"));
    box.setTextFormat(Qt::PlainText);
    box.exec();
  });
  keys->setObjectName(QStringLiteral("actionKeyboardMouse"));
  QAction* about = help->addAction(tr("&About Poise"), this, [this] {
    QMessageBox::about(this, tr("About Poise"),
                       tr("Poise %1 (%2)\nStable object placement planning with physics-guided diffusion.")
                           .arg(QString::fromLatin1(kVersion), QString::fromLatin1(kGitRevision)));
  });
  about->setObjectName(QStringLiteral("actionAbout"));
}

void MainWindow::updateTitle() {
  setWindowTitle(QStringLiteral("%1[*] — Poise").arg(document_->displayName()));
  setWindowModified(document_->isDirty());
}

void MainWindow::exportField() {
  if (!heatmap_->field()) {
    statusBar()->showMessage(tr("There is no heatmap to export: compute robustness first."), 8000);
    return;
  }
  const QString path =
      QFileDialog::getSaveFileName(this, tr("Export Heatmap"), QString(), tr("PLY point clouds (*.ply)"));
  if (path.isEmpty()) return;
  QString error;
  if (!heatmap_->exportPly(path, &error))
    QMessageBox::critical(this, tr("Cannot export"), error);
  else
    statusBar()->showMessage(tr("Wrote %1").arg(QFileInfo(path).fileName()), 8000);
}

QString MainWindow::keyboardAndMouseHelp() const {
  QString text =
      tr("In the 3D view\n"
         "  left drag: turn the camera; middle drag: pan; wheel or right drag: zoom\n"
         "  click a body: select it (the scene tree and the inspector follow)\n"
         "  Shift + drag a body: move it on its horizontal plane\n"
         "  Ctrl + drag a body: move it up or down\n"
         "  Alt + drag: turn a body about the vertical (right: counter-clockwise seen from above)\n"
         "  with View > Transform Gizmo (G), on the selected body (or the object): drag the box's centre\n"
         "  handle (or the box with the middle button) to move it, a face of the box to turn it\n"
         "  hover the heatmap: the robustness at that point; click a point: pin its value as a label\n"
         "  Snap to Grid and Drop onto Surface Below (Edit menu) apply to the drags\n"
         "  drop scene or object files onto the view to open them\n\n"
         "Keys\n");
  // from the menus themselves, so the list is never out of date
  for (QAction* menu : menuBar()->actions()) {
    if (!menu->menu()) continue;
    for (QAction* a : menu->menu()->actions()) {
      if (a->shortcut().isEmpty()) continue;
      QStringList keys;
      for (const QKeySequence& k : a->shortcuts()) {
        const QString key = k.toString(QKeySequence::NativeText);
        if (!key.isEmpty() && !keys.contains(key)) keys << key;
      }
      text += QStringLiteral("  %1: %2\n")
                  .arg(keys.join(tr(" or ")), a->text().remove(QLatin1Char('&')).remove(QStringLiteral("…")));
    }
  }
  text += tr("  Ctrl+Z / Ctrl+Shift+Z undo and redo scene edits also while a number field has the focus\n");
  return text;
}

void MainWindow::exportForSimulator(bool mjcf) {
  const QString path =
      QFileDialog::getSaveFileName(this, mjcf ? tr("Export for MuJoCo") : tr("Export as URDF"), QString(),
                                   mjcf ? tr("MuJoCo models (*.xml)") : tr("URDF robots (*.urdf)"));
  if (path.isEmpty()) return;
  try {
    app::exportForSimulator(document_->scene(), mjcf ? sim::ExportFormat::Mjcf : sim::ExportFormat::Urdf,
                            QFile::encodeName(path).toStdString());
    statusBar()->showMessage(tr("Wrote %1").arg(QFileInfo(path).fileName()), 8000);
  } catch (const std::exception& e) {
    QMessageBox::critical(this, tr("Cannot export"), QString::fromStdString(e.what()));
  }
}

void MainWindow::saveScreenshot() {
  const QString path = QFileDialog::getSaveFileName(this, tr("Save Screenshot"), QString(), tr("PNG images (*.png)"));
  if (path.isEmpty()) return;
  if (!view_->grabImage().save(path, "PNG"))
    QMessageBox::critical(this, tr("Cannot save"), tr("Cannot write %1.").arg(path));
  else
    statusBar()->showMessage(tr("Wrote %1").arg(QFileInfo(path).fileName()), 8000);
}

void MainWindow::openDroppedFiles(const QStringList& paths) {
  for (const QString& path : paths) {
    const std::string format = detectFormat(QFile::encodeName(path).toStdString());
    if (format == "poise-scene") {
      if (fileActions_->confirmDiscardChanges()) fileActions_->openFile(path);
    } else if (format == "poise-object") {
      QString error;
      if (!placement_->loadObject(path, &error))
        statusBar()->showMessage(tr("Cannot load %1: %2").arg(QFileInfo(path).fileName(), error), 15000);
    } else {
      editActions_->importMeshFile(path);
    }
  }
}

bool MainWindow::offerRecovery() {
  if (!autosave_->hasRecovery()) return false;
  const QString source = autosave_->recoveredSource();
  QMessageBox box(QMessageBox::Question, tr("Recover unsaved work"),
                  tr("Poise did not close normally. Restore the unsaved changes to %1?")
                      .arg(source.isEmpty() ? tr("an untitled scene") : QFileInfo(source).fileName()),
                  QMessageBox::Yes | QMessageBox::Discard, this);
  box.setObjectName(QStringLiteral("recoveryBox"));
  if (box.exec() != QMessageBox::Yes) {
    autosave_->discard();
    return false;
  }
  QString error;
  if (!autosave_->restore(&error)) {
    statusBar()->showMessage(tr("Cannot restore: %1").arg(error), 15000);
    return false;
  }
  statusBar()->showMessage(tr("Restored unsaved work"), 8000);
  return true;
}

void MainWindow::closeEvent(QCloseEvent* event) {
  if (fileActions_->confirmDiscardChanges()) {
    autosave_->discard();
    event->accept();
  } else {
    event->ignore();
  }
}

}  // namespace poise::gui
