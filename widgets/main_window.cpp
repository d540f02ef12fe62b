#include "main_window.h"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QDockWidget>
#include <QHeaderView>
#include <QItemSelectionModel>
#include <QMenu>
#include <QMenuBar>
#include <QStatusBar>
#include <QTreeView>

#include "file_actions.h"
#include "recent_files.h"
#include "scene_document.h"
#include "scene_tree_model.h"
#include "scene_view.h"

namespace poise::gui {

MainWindow::MainWindow(QWidget* parent)
    : QMainWindow(parent),
      document_(new app::SceneDocument(this)),
      recent_(new RecentFiles(this)),
      fileActions_(new FileActions(document_, recent_, this)),
      view_(new SceneView(this)),
      model_(new SceneTreeModel(document_, this)),
      tree_(new QTreeView(this)) {
  setObjectName(QStringLiteral("mainWindow"));
  resize(1280, 800);

  view_->setObjectName(QStringLiteral("sceneView"));
  setCentralWidget(view_);

  tree_->setObjectName(QStringLiteral("sceneTree"));
  tree_->setModel(model_);
  tree_->setRootIsDecorated(false);
  tree_->setUniformRowHeights(true);
  tree_->setAlternatingRowColors(true);
  tree_->header()->setSectionResizeMode(QHeaderView::ResizeToContents);
  tree_->header()->setStretchLastSection(true);
  auto* dock = new QDockWidget(tr("Scene"), this);
  dock->setObjectName(QStringLiteral("sceneTreeDock"));
  dock->setWidget(tree_);
  addDockWidget(Qt::LeftDockWidgetArea, dock);
  resizeDocks({dock}, {360}, Qt::Horizontal);

  connect(document_, &app::SceneDocument::changed, this, [this] { view_->setScene(document_->scene()); });
  connect(document_, &app::SceneDocument::fileChanged, this, &MainWindow::updateTitle);
  connect(document_, &app::SceneDocument::dirtyChanged, this, &MainWindow::updateTitle);
  connect(tree_->selectionModel(), &QItemSelectionModel::currentRowChanged, view_,
          [this](const QModelIndex& current) { view_->setHighlightedBody(current.isValid() ? current.row() : -1); });
  connect(view_, &SceneView::problem, this, [this](const QString& text) { statusBar()->showMessage(text, 15000); });
  connect(fileActions_, &FileActions::message, this, [this](const QString& text) { statusBar()->showMessage(text, 8000); });

  createMenus();
  updateTitle();
  statusBar()->showMessage(tr("Open a scene with File > Open"));
}

MainWindow::~MainWindow() = default;

void MainWindow::createMenus() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  file->setObjectName(QStringLiteral("menuFile"));
  file->addAction(fileActions_->openAction());
  QMenu* recentMenu = file->addMenu(tr("Open &Recent"));
  recentMenu->setObjectName(QStringLiteral("menuRecentFiles"));
  recent_->populate(recentMenu);
  connect(recentMenu, &QMenu::aboutToShow, recent_, [this, recentMenu] { recent_->populate(recentMenu); });
  file->addSeparator();
  file->addAction(fileActions_->saveAction());
  file->addAction(fileActions_->saveAsAction());
  file->addSeparator();
  QAction* quit = file->addAction(tr("&Quit"), this, &QWidget::close);
  quit->setObjectName(QStringLiteral("actionQuit"));
  quit->setShortcut(QKeySequence::Quit);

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
  view->addSeparator();
  QAction* showTree = findChild<QDockWidget*>(QStringLiteral("sceneTreeDock"))->toggleViewAction();
  showTree->setObjectName(QStringLiteral("actionShowSceneTree"));
  view->addAction(showTree);
}

void MainWindow::updateTitle() {
  setWindowTitle(QStringLiteral("%1[*] — Poise").arg(document_->displayName()));
  setWindowModified(document_->isDirty());
}

void MainWindow::closeEvent(QCloseEvent* event) {
  if (fileActions_->confirmDiscardChanges()) event->accept();
  else event->ignore();
}

}  // namespace poise::gui
