// The workbench in a real window (GL, Xvfb): the Table heatmap computes with progress and colours the view,
// the legend names +∞, hovering shows a value, the field exports as PLY, a computation can be cancelled;
// placing the cube turns invalid past |x| = 1.8, undo restores it, save and reopen keep it. With
// POISE_SCREENSHOT_DIR set, the README screenshots are written there. Alt+drag in the view turns a body
// about its vertical axis (snapped to 15° with Snap to Grid) in one undo step.
#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QProgressBar>
#include <QPushButton>
#include <QSlider>
#include <QSpinBox>
#include <QSurfaceFormat>
#include <QTemporaryDir>
#include <QToolButton>
#include <QTreeView>
#include <QUndoStack>
#include <QWindow>
#include <QtTest>
#include "gl_test_main.h"

#include <QDockWidget>

#include "baseline_images.h"
#include "body_inspector.h"
#if POISE_HAVE_ML
#include "denoising_panel.h"
#include "tiny_dataset.h"
#include "training_panel.h"
#endif
#include "file_actions.h"
#include "heatmap_panel.h"
#include "jobs/sim_jobs.h"
#include "jobs/statics_jobs.h"
#include "main_window.h"
#include "placement_panel.h"
#include "poise/cloud/cloud_io.h"
#include "poise/geometry/geometry.h"
#include "poise/scene/scene_io.h"
#include "scene_document.h"
#include "scene_view.h"
#include "test_support.h"
#include "vtk/vtk_render_widget.h"

using namespace poise;
using namespace poise::gui;

namespace {

QString scenePath(const char* name) { return QString::fromStdString(test::sourcePath(std::string("scenes/") + name)); }

using test::saveShot;

bool computeHeatmap(MainWindow& window, int points) {
  window.heatmapPanel()->findChild<QSpinBox*>("heatmapPoints")->setValue(points);
  QSignalSpy changed(window.heatmapPanel(), &HeatmapPanel::fieldChanged);
  QTest::mouseClick(window.heatmapPanel()->findChild<QPushButton*>("heatmapCompute"), Qt::LeftButton);
  if (!window.heatmapPanel()->isRunning()) return false;
  return changed.wait(120000) && window.heatmapPanel()->field();
}

}  // namespace

class TestWorkbenchGl : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  void initTestCase() { POISE_GL_INIT_TEST_CASE(); }

  void heatmapComputesShowsLegendAndExports() {
    MainWindow window;
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QVERIFY(window.fileActions()->openFile(scenePath("table.json")));
    QTRY_VERIFY_WITH_TIMEOUT(window.stabilityText().startsWith("Stable"), 30000);
    saveShot(window, "workbench-authoring.png");
    // the view's right margin, where the colour bar goes: viridis' yellow end (253, 231, 37) counted
    const auto yellowAtRight = [&] {
      const QImage shot = window.sceneView()->grabImage();
      int n = 0;
      for (int y = 0; y < shot.height(); ++y)
        for (int x = shot.width() * 80 / 100; x < shot.width(); ++x) {
          const QColor c = shot.pixelColor(x, y);
          if (c.red() > 200 && c.green() > 180 && c.blue() < 100) ++n;
        }
      return n;
    };
    QVERIFY(!window.sceneView()->isColorBarVisible());
    const int yellowBefore = yellowAtRight();

    QVERIFY(computeHeatmap(window, 2048));
    // the colour bar is in the view (and so in its screenshots), its top in viridis' yellow
    QVERIFY(window.sceneView()->isColorBarVisible());
    QVERIFY2(yellowAtRight() > yellowBefore + 20,
             qPrintable(QString("%1 -> %2").arg(yellowBefore).arg(yellowAtRight())));
    const PointCloud* field = window.heatmapPanel()->field();
    QCOMPARE(field->size(), std::size_t(2048));
    QCOMPARE(window.heatmapPanel()->findChild<QProgressBar*>("heatmapProgress")->value(), 1000);
    const QStringList legend = window.heatmapPanel()->legend()->labels();
    QVERIFY2(legend.first().contains("(N"), qPrintable(legend.join('|')));
    QVERIFY2(legend.last().contains("+∞ (magenta)"), qPrintable(legend.join('|')));

    // the view shows the heatmap colours
    const QImage image = window.sceneView()->grabImage();
    int viridisLike = 0;
    for (int y = 0; y < image.height(); y += 2)
      for (int x = 0; x < image.width(); x += 2) {
        const QColor c = image.pixelColor(x, y);
        if (c.green() > 150 && c.red() < 120 && c.blue() < 150) ++viridisLike;  // the green part of viridis
      }
    QVERIFY2(viridisLike > 20, qPrintable(QString::number(viridisLike)));

    // hover over a point: its value in the panel
    int index = -1;
    QPoint where;
    for (std::size_t i = 0; i < field->size() && index < 0; i += 37) {
      const QPointF p = window.sceneView()->project(field->points[i]);
      if (p.x() > 5 && p.y() > 5 && p.x() < window.sceneView()->width() - 5 &&
          p.y() < window.sceneView()->height() - 5) {
        where = p.toPoint();
        index = window.sceneView()->fieldPointAt(where);
      }
    }
    QVERIFY(index >= 0);
    // the mouse over it: the view draws that point enlarged. The move is sent straight to the view and checked
    // at once: the X pointer is shared with the other GL suites that ctest may run beside this one
    QWidget* gl = window.sceneView()->renderWidget();
    QMouseEvent move(QEvent::MouseMove, QPointF(where), gl->mapToGlobal(QPointF(where)), Qt::NoButton, Qt::NoButton,
                     Qt::NoModifier);
    QCoreApplication::sendEvent(gl, &move);
    QCOMPARE(window.sceneView()->highlightedFieldPoint(), index);
    // a point on the top's underside (normal −z) seen through the top: never the one named under the cursor
    int hidden = -1;
    for (std::size_t i = 0; i < field->size() && hidden < 0; ++i) {
      if (field->normals[i].z() < -0.99 && std::abs(field->points[i].z() - 2.0) < 1e-6 &&
          std::abs(field->points[i].x()) > 1.0) {
        hidden = static_cast<int>(i);
      }
    }
    QVERIFY(hidden >= 0);
    const int named = window.sceneView()->fieldPointAt(
        window.sceneView()->project(field->points[static_cast<std::size_t>(hidden)]).toPoint());
    QVERIFY2(named != hidden, qPrintable(QString::number(named)));
    window.heatmapPanel()->showPoint(index);
    const QString info = window.heatmapPanel()->findChild<QLabel*>("heatmapPointInfo")->text();
    QVERIFY2(info.contains("R = ") && (info.contains(" N") || info.contains("∞")), qPrintable(info));

    // log (the default) ↔ linear recolours
    QVERIFY(window.heatmapPanel()->scale().isLog());
    QVERIFY(window.heatmapPanel()->legend()->labels().first().contains("log"));
    saveShot(window, "workbench-heatmap.png");
    QSignalSpy recoloured(window.heatmapPanel(), &HeatmapPanel::fieldChanged);
    window.heatmapPanel()->findChild<QCheckBox*>("heatmapLog")->setChecked(false);
    QCOMPARE(recoloured.count(), 1);
    QVERIFY(!window.heatmapPanel()->scale().isLog());
    QVERIFY(!window.heatmapPanel()->legend()->labels().first().contains("log"));

    // a click pins the point's value as a label in the view; a second click unpins it
    QCOMPARE(window.sceneView()->pinnedLabelCount(), 0);
    Q_EMIT window.sceneView()->fieldPointClicked(index);
    QCOMPARE(window.heatmapPanel()->pins(), std::vector<int>{index});
    QCOMPARE(window.sceneView()->pinnedLabelCount(), 1);
    const auto pinned = window.heatmapPanel()->pinnedLabels();
    QCOMPARE(pinned.front().second,
             "R = " + app::formatNewtons(field->scalar("robustness")->values[static_cast<std::size_t>(index)]));
    QVERIFY((pinned.front().first - field->points[static_cast<std::size_t>(index)]).norm() < 1e-12);
    Q_EMIT window.sceneView()->fieldPointClicked(index);
    QCOMPARE(window.sceneView()->pinnedLabelCount(), 0);
    Q_EMIT window.sceneView()->fieldPointClicked(index);
    for (std::size_t i = 11; i < field->size(); i += 401)
      Q_EMIT window.sceneView()->fieldPointClicked(static_cast<int>(i));
    saveShot(window, "workbench-heatmap-pinned.png");
    window.heatmapPanel()->findChild<QPushButton*>("heatmapClearPins")->click();
    QCOMPARE(window.sceneView()->pinnedLabelCount(), 0);

    // the histogram counts every point: finite ones in bins along the scale, +∞ apart
    const auto& values = field->scalar("robustness")->values;
    const HeatmapHistogram* histogram = window.heatmapPanel()->histogram();
    int binned = 0;
    for (int c : histogram->counts()) binned += c;
    std::size_t infinite = 0;
    for (double v : values) infinite += std::isinf(v) ? 1 : 0;
    QCOMPARE(histogram->counts().size(), std::size_t(HeatmapHistogram::kBins));
    QCOMPARE(static_cast<std::size_t>(binned + histogram->infinite()), values.size());
    QCOMPARE(static_cast<std::size_t>(histogram->infinite()), infinite);
    // a fixed colour range: values above it take the top colour, the legend and the bar say the range
    window.heatmapPanel()->setColorRange(false, 1, 5);
    QCOMPARE(window.heatmapPanel()->scale().min(), 1.0);
    QCOMPARE(window.heatmapPanel()->scale().max(), 5.0);
    const auto colors = window.heatmapPanel()->colors();
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (std::isfinite(values[i]) && values[i] >= 5) QCOMPARE(colors[i], HeatmapScale::viridis(1));
      if (std::isfinite(values[i]) && values[i] <= 1) QCOMPARE(colors[i], HeatmapScale::viridis(0));
    }
    QCOMPARE(window.heatmapPanel()->legend()->labels()[1], QStringLiteral("1"));
    QCOMPARE(window.heatmapPanel()->legend()->labels()[5], QStringLiteral("5"));
    window.heatmapPanel()->setColorRange(true);
    QVERIFY(window.heatmapPanel()->scale().max() > 5);

    // PLY export round trip
    QTemporaryDir dir;
    QString error;
    QVERIFY2(window.heatmapPanel()->exportPly(dir.filePath("field.ply"), &error), qPrintable(error));
    const PointCloud back = readPly(dir.filePath("field.ply").toStdString());
    QCOMPARE(back.size(), field->size());
    QVERIFY(back.scalar("robustness"));
    QVERIFY(window.sceneView()->grabImage().save(dir.filePath("shot.png")));

    // cancel a big computation; the scene edit afterwards drops the field
    window.heatmapPanel()->findChild<QSpinBox*>("heatmapPoints")->setValue(200000);
    QTest::mouseClick(window.heatmapPanel()->findChild<QPushButton*>("heatmapCompute"), Qt::LeftButton);
    QVERIFY(window.heatmapPanel()->isRunning());
    QTest::qWait(100);
    QTest::mouseClick(window.heatmapPanel()->findChild<QPushButton*>("heatmapCancel"), Qt::LeftButton);
    QTRY_VERIFY_WITH_TIMEOUT(!window.heatmapPanel()->isRunning(), 60000);
    QCOMPARE(window.heatmapPanel()->findChild<QProgressBar*>("heatmapProgress")->format(), QString("cancelled"));
    QVERIFY(window.heatmapPanel()->field());  // the previous field stays
  }

  // Analysis > Check in Simulation: MuJoCo on a worker, the verdict beside the statics verdict, the time
  // slider plays the motion back in the view; an edit clears it. File > Export writes MJCF.
  void checkInSimulationPlaysTheMotionBack() {
    MainWindow window;
    window.resize(1280, 800);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QVERIFY(window.fileActions()->openFile(scenePath("table.json")));
    PlacementPanel* panel = window.placementPanel();
    // with no object there is nothing to plan or simulate, with no heatmap nothing to export
    QAction* check = window.findChild<QAction*>(QStringLiteral("actionCheckInSimulation"));
    QVERIFY(!check->isEnabled() && !window.findChild<QAction*>(QStringLiteral("actionPlan"))->isEnabled());
    QVERIFY(!window.findChild<QAction*>(QStringLiteral("actionExportField"))->isEnabled());
    QVERIFY(!window.findChild<QAction*>(QStringLiteral("actionCancelRobustness"))->isEnabled());
    QVERIFY(panel->loadObject(scenePath("objects/cube.json")));
    QVERIFY(check->isEnabled() && window.findChild<QAction*>(QStringLiteral("actionPlan"))->isEnabled());
    auto* x = panel->findChild<QDoubleSpinBox*>("placementX");
    // floating above the top: a drop line from the cube's bottom (z − edge/2) down to the top at 2.3 m
    const double half = std::cbrt(2.0) / 2;
    panel->findChild<QDoubleSpinBox*>("placementZ")->setValue(3.5);
    x->setValue(0.4);
    Eigen::Vector3d from, to;
    QVERIFY(window.sceneView()->dropLine(from, to));
    QVERIFY2(
        (from - Eigen::Vector3d(0.4, 0, 3.5 - half)).norm() < 1e-4 && (to - Eigen::Vector3d(0.4, 0, 2.3)).norm() < 1e-9,
        qPrintable(QString("(%1 %2 %3) -> (%4 %5 %6)")
                       .arg(from.x())
                       .arg(from.y())
                       .arg(from.z())
                       .arg(to.x())
                       .arg(to.y())
                       .arg(to.z())));
    // its height beside it: 3.5 − half − 2.3 above the top
    QCOMPARE(window.sceneView()->dropHeightText(), QString::asprintf("%.1f cm above top", (3.5 - half - 2.3) * 100));
    saveShot(window, "workbench-drop-line.png");
    // resting on it: no line
    panel->findChild<QDoubleSpinBox*>("placementZ")->setValue(2.3 + half);
    QVERIFY(!window.sceneView()->dropLine(from, to));
    QCOMPARE(window.sceneView()->dropHeightText(), QString());
    // sunk 5 cm into the top: no line (to the top's underside) either
    panel->findChild<QDoubleSpinBox*>("placementZ")->setValue(2.3 + half - 0.05);
    QVERIFY(!window.sceneView()->dropLine(from, to));
    panel->findChild<QDoubleSpinBox*>("placementZ")->setValue(2.93);
    x->setValue(2.1);  // past |x| = 1.8: the table tips
    QVERIFY(panel->waitIdle(60000));
    QVERIFY(!panel->reportValid());
    const QImage before = window.sceneView()->grabImage();
    window.findChild<QAction*>(QStringLiteral("actionCheckInSimulation"))->trigger();
    QVERIFY(panel->isSimulating());
    QVERIFY(panel->waitSimulated(120000));
    QVERIFY2(panel->simulationText().startsWith("MuJoCo: moved: "), qPrintable(panel->simulationText()));
    QCOMPARE(panel->frameCount(), 61);  // 2 s at 30 frames a second, and t = 0
    auto* slider = panel->findChild<QSlider*>(QStringLiteral("placementTime"));
    QVERIFY(slider->isEnabled());
    QCOMPARE(slider->value(), 60);
    QCOMPARE(panel->findChild<QLabel*>(QStringLiteral("placementTimeLabel"))->text(), QString("t = 2.00 s"));
    const QImage after = window.sceneView()->grabImage();
    QVERIFY(after != before);  // the bodies are drawn where the run left them
    // room for the verdicts and the time slider in the screenshot
    window.resizeDocks({window.findChild<QDockWidget*>(QStringLiteral("heatmapDock")),
                        window.findChild<QDockWidget*>(QStringLiteral("placementDock"))},
                       {120, 680}, Qt::Vertical);
    saveShot(window, "workbench-simulation.png");
    slider->setValue(0);
    QCOMPARE(panel->findChild<QLabel*>(QStringLiteral("placementTimeLabel"))->text(), QString("t = 0.00 s"));
    QCOMPARE(window.sceneView()->grabImage(), before);  // t = 0: the scene as placed

    x->setValue(1.5);  // an edit: the old run says nothing about the new pose
    QVERIFY(panel->simulationText().isEmpty());
    QVERIFY(!slider->isEnabled());
    window.findChild<QAction*>(QStringLiteral("actionCheckInSimulation"))->trigger();
    QVERIFY(panel->waitSimulated(120000));
    QVERIFY2(panel->simulationText().startsWith("MuJoCo: settled: "), qPrintable(panel->simulationText()));

    QTemporaryDir dir;
    const std::string path = dir.filePath("table.xml").toStdString();
    app::exportForSimulator(window.document()->scene(), sim::ExportFormat::Mjcf, path);
    QFile xml(QString::fromStdString(path));
    QVERIFY(xml.open(QIODevice::ReadOnly));
    QVERIFY(xml.readAll().contains("<body name=\"cube\""));
  }

  // File > New: an untitled, clean scene with the fixed ground; Help > Keyboard and Mouse lists the view's
  // bindings and every menu shortcut
  // a compound body in the real window: the inspector lists its parts and the union's mass properties, and
  // a part added there is drawn (the view's image changes) and undone
  void compoundBodysPartsInTheInspector() {
    MainWindow window;
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QVERIFY(window.fileActions()->openFile(scenePath("cradle.json")));
    QTRY_VERIFY_WITH_TIMEOUT(window.stabilityText().startsWith("Stable"), 30000);
    window.selectBody(1);
    auto* parts = window.inspector()->findChild<QComboBox*>("inspectorPart");
    QCOMPARE(parts->count(), 3);
    QCOMPARE(parts->itemText(0), QString("1: box"));
    // 10 kg over the base's 1.056 m³ and the walls' 2 x 0.48 m³; centre of mass 0.4595 m up (by hand)
    const QString properties = window.inspector()->findChild<QLabel*>("inspectorMassProperties")->text();
    QVERIFY2(properties.startsWith(QString("10 kg, volume 2.016 m³, centre of mass (0, 0, %1) m")
                                       .arg(QString::number((1.056 * 0.15 + 0.96 * 0.8) / 2.016, 'g', 6))),
             qPrintable(properties));
    saveShot(window, "workbench-cradle.png");
    const QImage before = window.sceneView()->grabImage();
    QTest::mouseClick(window.inspector()->findChild<QPushButton*>("inspectorAddPart"), Qt::LeftButton);
    QCOMPARE(window.document()->scene().bodies[1].shape.parts.size(), std::size_t(4));
    QTRY_VERIFY_WITH_TIMEOUT(window.sceneView()->grabImage() != before, 10000);
    window.undoStack()->undo();
    QCOMPARE(window.document()->scene().bodies[1].shape.parts.size(), std::size_t(3));
  }

  void newSceneAndTheKeyboardHelp() {
    MainWindow window;
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QVERIFY(window.fileActions()->openFile(scenePath("table.json")));
    QAction* fresh = window.findChild<QAction*>(QStringLiteral("actionNew"));
    QCOMPARE(fresh->shortcut(), QKeySequence(QKeySequence::New));
    fresh->trigger();
    QCOMPARE(window.document()->scene().bodies.size(), std::size_t(1));
    QCOMPARE(window.document()->scene().bodies.front().name, std::string("ground"));
    QVERIFY(window.document()->scene().bodies.front().fixed);
    QVERIFY(!window.document()->isDirty());
    QVERIFY(window.document()->filePath().isEmpty());
    QVERIFY(!window.undoStack()->canUndo());
    const QString help = window.keyboardAndMouseHelp();
    for (const char* line : {"  Alt + drag: turn a body about the vertical", "  Ctrl+O: Open\n", "  Ctrl+Z: Undo\n",
                             "  F5: Compute Robustness\n", "  Ctrl+N: New\n", "  Ctrl+Shift+Z: Redo\n"}) {
      QVERIFY2(help.contains(QString::fromUtf8(line)), qPrintable(help));
    }
    QVERIFY(window.findChild<QAction*>(QStringLiteral("actionKeyboardMouse")));
    QVERIFY(window.findChild<QAction*>(QStringLiteral("actionAbout")));
  }

  void placeTheCubeUndoSaveReopen() {
    MainWindow window;
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QVERIFY(window.fileActions()->openFile(scenePath("table.json")));
    QVERIFY(computeHeatmap(window, 1024));
    PlacementPanel* panel = window.placementPanel();
    QVERIFY(panel->loadObject(scenePath("objects/cube.json")));
    QVERIFY(window.document()->scene().object);
    QVERIFY(window.document()->isDirty());
    auto* x = panel->findChild<QDoubleSpinBox*>("placementX");
    auto* z = panel->findChild<QDoubleSpinBox*>("placementZ");
    z->setValue(2.93);
    x->setValue(1.7);
    QVERIFY(panel->waitIdle(60000));
    QVERIFY2(panel->reportValid(), qPrintable(panel->reportText()));
    QVERIFY(panel->reportText().startsWith("Valid"));
    QVERIFY(window.heatmapPanel()->field());  // placing keeps the scene's heatmap
    saveShot(window, "workbench-placement-valid.png");

    x->setValue(1.9);
    QVERIFY(panel->waitIdle(60000));
    QVERIFY(!panel->reportValid());
    QVERIFY2(panel->reportText().startsWith("Invalid: "), qPrintable(panel->reportText()));
    saveShot(window, "workbench-placement-invalid.png");

    // the spin box edits merged into one step: undo goes back to x = 0 (where the object appeared) and z as set
    window.undoStack()->undo();
    QVERIFY(panel->waitIdle(60000));
    QCOMPARE(window.document()->scene().object->X_WB.position.x(), 0.0);
    window.undoStack()->redo();
    QCOMPARE(window.document()->scene().object->X_WB.position.x(), 1.9);
    x->setValue(1.7);
    QVERIFY(panel->waitIdle(60000));
    QVERIFY(panel->reportValid());

    QTemporaryDir dir;
    QVERIFY(window.document()->saveAs(dir.filePath("placed.json")));
    QVERIFY(!window.document()->isDirty());
    QVERIFY(!window.windowTitle().contains("*") || !window.isWindowModified());
    MainWindow reopened;
    QVERIFY(reopened.fileActions()->openFile(dir.filePath("placed.json")));
    QVERIFY(reopened.document()->scene() == window.document()->scene());
    QVERIFY(reopened.placementPanel()->waitIdle(60000));
    QVERIFY(reopened.placementPanel()->reportValid());
  }

  void denoisingStepperMovesTheObject() {
#if POISE_HAVE_ML
    MainWindow window;
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QVERIFY(window.fileActions()->openFile(scenePath("table.json")));
    QVERIFY(window.placementPanel()->loadObject(scenePath("objects/cube.json")));
    DenoisingPanel* panel = window.denoisingPanel();
    QVERIFY(panel->loadModel(QString::fromStdString(test::sourcePath("models/all.pt"))));
    // Analysis ▸ Sample Placements raises the dock and samples (10 candidates, 50 steps, the poise preset)
    auto* dock = window.findChild<QDockWidget*>(QStringLiteral("denoisingDock"));
    QVERIFY(dock);
    QAction* sample = window.findChild<QAction*>(QStringLiteral("actionSample"));
    QVERIFY(sample);
    sample->trigger();
    QVERIFY(panel->waitIdle(180000));
    QCOMPARE(panel->stepCount(), 50);
    QCOMPARE(panel->candidateCount(), 10);
    // the view and the placement panel follow the stepped pose
    panel->setCandidate(3);
    panel->setStep(50);
    QVERIFY(window.placementPanel()->waitIdle(60000));
    const Pose X = window.document()->scene().object->X_WB;
    QVERIFY((X.position - panel->poseAt(3, 50).position).norm() < 1e-12);
    QVERIFY(!window.placementPanel()->reportText().isEmpty());
    // room for the whole panel in the screenshots
    window.resizeDocks({window.findChild<QDockWidget*>(QStringLiteral("heatmapDock")), dock}, {120, 680}, Qt::Vertical);
    saveShot(window, "workbench-denoising.png");
    panel->setStep(25);
    QVERIFY(window.placementPanel()->waitIdle(60000));
    QVERIFY((window.document()->scene().object->X_WB.position - panel->poseAt(3, 25).position).norm() < 1e-12);
    saveShot(window, "workbench-denoising-midway.png");
    // with settling: one more step, the settled pose, which the view and the placement panel show
    panel->findChild<QCheckBox*>(QStringLiteral("denoiseSettle"))->setChecked(true);
    sample->trigger();
    QVERIFY(panel->waitIdle(180000));
    QCOMPARE(panel->stepCount(), 51);
    panel->setCandidate(3);
    panel->setStep(51);
    QVERIFY(window.placementPanel()->waitIdle(60000));
    QVERIFY((window.document()->scene().object->X_WB.position - panel->poseAt(3, 51).position).norm() < 1e-12);
    QVERIFY2(panel->stepText().startsWith(QStringLiteral("Settled: moved ")), qPrintable(panel->stepText()));
    saveShot(window, "workbench-denoising-settled.png");
    // the paper's method, as sampled (no settling), its settings shown
    panel->findChild<QCheckBox*>(QStringLiteral("denoiseSettle"))->setChecked(false);
    panel->findChild<QComboBox*>(QStringLiteral("samplerPreset"))->setCurrentIndex(1);
    panel->findChild<QToolButton*>(QStringLiteral("samplerDetails"))->setChecked(true);
    QCOMPARE(panel->findChild<QDoubleSpinBox*>(QStringLiteral("sampler_guidance"))->value(), 0.1);
    sample->trigger();
    QVERIFY(panel->waitIdle(180000));
    QCOMPARE(panel->stepCount(), 50);
    panel->setCandidate(3);
    panel->setStep(50);
    QVERIFY(window.placementPanel()->waitIdle(60000));
    saveShot(window, "workbench-denoising-paper.png");
#else
    QSKIP("the diffusion model's panels: this build has none (-DPOISE_BUILD_ML=OFF)");
#endif
  }

  void trainedModelGoesToTheStepper() {
#if POISE_HAVE_ML
    QTemporaryDir dir;
    const QString data = dir.filePath(QStringLiteral("data"));
    QVERIFY(test::writeTinyDataset(data.toStdString(), {"table", "shelf"}, 8));
    MainWindow window;
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QVERIFY(window.fileActions()->openFile(scenePath("table.json")));
    TrainingPanel* panel = window.trainingPanel();
    window.findChild<QDockWidget*>(QStringLiteral("trainingDock"))->raise();
    QVERIFY(panel->setDataset(data));
    panel->findChild<QSpinBox*>(QStringLiteral("trainingEpochs"))->setValue(40);
    QVERIFY(!window.denoisingPanel()->hasModel());
    panel->train();
    QVERIFY(panel->waitIdle(300000));
    QCOMPARE(int(panel->lossPlot()->losses().size()), 40);
    QVERIFY(window.denoisingPanel()->hasModel());  // modelTrained → the stepper loaded it
    window.resizeDocks({window.findChild<QDockWidget*>(QStringLiteral("heatmapDock")),
                        window.findChild<QDockWidget*>(QStringLiteral("trainingDock"))},
                       {120, 680}, Qt::Vertical);
    saveShot(window, "workbench-training.png");
#else
    QSKIP("the diffusion model's panels: this build has none (-DPOISE_BUILD_ML=OFF)");
#endif
  }

  void dirtyMarkerAndUndoFromTheEditMenu() {
    MainWindow window;
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QVERIFY(window.fileActions()->openFile(scenePath("cantilever.json")));
    const SceneSpec original = window.document()->scene();
    QVERIFY(!window.isWindowModified());
    window.findChild<QAction*>("actionAddBox")->trigger();
    QVERIFY(window.isWindowModified());
    QCOMPARE(window.document()->scene().bodies.size(), original.bodies.size() + 1);
    window.selectBody(1);
    window.findChild<QAction*>("actionDuplicate")->trigger();
    window.findChild<QAction*>("actionDelete")->trigger();
    QCOMPARE(window.undoStack()->count(), 3);
    QAction* undo = window.findChild<QAction*>("actionUndo");
    QCOMPARE(undo->shortcut(), QKeySequence(QKeySequence::Undo));
    QVERIFY(
        window.findChild<QAction*>("actionRedo")->shortcuts().contains(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z)));
    for (int i = 0; i < 3; ++i) undo->trigger();
    QVERIFY(window.document()->scene() == original);
    QVERIFY(!window.isWindowModified());
    // a drag in the view (as the view reports it) with grid snapping: one undo step
    window.findChild<QAction*>("actionSnapGrid")->setChecked(true);
    int movable = -1;
    for (std::size_t i = 0; i < original.bodies.size(); ++i)
      if (!original.bodies[i].fixed) movable = static_cast<int>(i);
    const Eigen::Vector3d p = original.bodies[movable].X_WB.position;
    Q_EMIT window.sceneView()->bodyDragged(movable, p + Eigen::Vector3d(0.123, 0, 0), false);
    Q_EMIT window.sceneView()->bodyDragged(movable, p + Eigen::Vector3d(0.261, 0.02, 0), true);
    QCOMPARE(window.undoStack()->count(), 1);
    const double snappedX = window.document()->scene().bodies[movable].X_WB.position.x();
    QVERIFY(std::abs(snappedX / 0.05 - std::round(snappedX / 0.05)) < 1e-9);
    undo->trigger();
    QVERIFY(window.document()->scene() == original);
  }

  void presetViewsOrthographicAndFit() {
    MainWindow window;
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QVERIFY(window.fileActions()->openFile(scenePath("table.json")));
    SceneView* view = window.sceneView();
    const auto near = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return (a - b).norm() < 1e-9; };
    window.findChild<QAction*>("actionViewTop")->trigger();
    QVERIFY(near(view->cameraDirection(), Eigen::Vector3d::UnitZ()));
    window.findChild<QAction*>("actionViewFront")->trigger();
    QVERIFY(near(view->cameraDirection(), -Eigen::Vector3d::UnitY()));
    window.findChild<QAction*>("actionViewSide")->trigger();
    QVERIFY(near(view->cameraDirection(), Eigen::Vector3d::UnitX()));
    // the default direction again: front right, above
    window.findChild<QAction*>("actionResetCamera")->trigger();
    QVERIFY(view->cameraDirection().z() > 0.3 && view->cameraDirection().y() < 0 && view->cameraDirection().x() > 0);
    const QImage perspective = view->grabImage();
    auto* ortho = window.findChild<QAction*>("actionOrthographic");
    ortho->trigger();
    QVERIFY(view->isOrthographic());
    QVERIFY(view->grabImage() != perspective);
    ortho->trigger();
    QVERIFY(!view->isOrthographic());
    // fit to the selected body: the camera looks at its centre
    int top = -1;
    for (std::size_t i = 0; i < window.document()->scene().bodies.size(); ++i)
      if (window.document()->scene().bodies[i].name == "top") top = static_cast<int>(i);
    view->setHighlightedBody(top);
    window.findChild<QAction*>("actionFitSelection")->trigger();
    QVERIFY2(near(view->cameraFocus(), window.document()->scene().bodies[static_cast<std::size_t>(top)].X_WB.position),
             qPrintable(QString("%1 %2 %3")
                            .arg(view->cameraFocus().x())
                            .arg(view->cameraFocus().y())
                            .arg(view->cameraFocus().z())));
  }

  // Ctrl+drag of a scene body: its own drop line and height while it moves, the object's again on release
  void draggedBodyShowsItsHeight() {
    MainWindow window;
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QVERIFY(window.fileActions()->openFile(scenePath("table.json")));
    window.findChild<QAction*>("actionSnapGrid")->setChecked(false);
    const SceneSpec& scene = window.document()->scene();
    int top = -1;
    for (std::size_t i = 0; i < scene.bodies.size(); ++i)
      if (scene.bodies[i].name == "top") top = static_cast<int>(i);
    QWidget* gl = window.sceneView()->renderWidget();
    const QPoint grab =
        window.sceneView()
            ->project(scene.bodies[static_cast<std::size_t>(top)].X_WB.position + Eigen::Vector3d(0, 0, 0.15))
            .toPoint();
    QCOMPARE(window.sceneView()->bodyAt(grab), top);
    QCOMPARE(window.sceneView()->dropHeightText(), QString());  // it rests on the legs
    // Ctrl+drag lifts it: while the button is down its height above the legs is shown
    QTest::mousePress(gl, Qt::LeftButton, Qt::ControlModifier, grab);
    for (int step = 1; step <= 4; ++step) QTest::mouseMove(gl, grab - QPoint(0, 10 * step));
    const double lifted = window.document()->scene().bodies[static_cast<std::size_t>(top)].X_WB.position.z() - 2.15;
    QVERIFY2(lifted > 0.01, qPrintable(QString::number(lifted)));
    // under its centre, between the legs, is the ground: the top's underside (z = 2) lifted by that much
    QCOMPARE(window.sceneView()->dropHeightText(), QString::asprintf("%.3f m above ground", 2.0 + lifted));
    QTest::mouseRelease(gl, Qt::LeftButton, Qt::ControlModifier, grab - QPoint(0, 40));
    QCOMPARE(window.sceneView()->dropHeightText(), QString());  // no object: no line after the drag
  }

  // View > Transform Gizmo: on the selected body; a drag of its centre handle moves the body in one undo
  // step, and its pose (turned too) is what the gizmo says
  void gizmoMovesAndTurnsTheSelectedBody() {
    MainWindow window;
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QVERIFY(window.fileActions()->openFile(scenePath("table.json")));
    window.findChild<QAction*>("actionSnapGrid")->setChecked(false);
    SceneView* view = window.sceneView();
    int top = -1;
    for (std::size_t i = 0; i < window.document()->scene().bodies.size(); ++i)
      if (window.document()->scene().bodies[i].name == "top") top = static_cast<int>(i);
    // select the top by clicking it (the selection survives edits)
    const QPoint onTop = view->project(window.document()->scene().bodies[static_cast<std::size_t>(top)].X_WB.position +
                                       Eigen::Vector3d(0.8, 0, 0.15))
                             .toPoint();
    QCOMPARE(view->bodyAt(onTop), top);
    QTest::mouseClick(view->renderWidget(), Qt::LeftButton, Qt::NoModifier, onTop);
    QCOMPARE(window.sceneTree()->currentIndex().row(), top);
    QCOMPARE(view->gizmoBody(), -1);  // off by default
    window.findChild<QAction*>("actionGizmo")->trigger();
    QCOMPARE(view->gizmoBody(), top);
    const Pose start = window.document()->scene().bodies[static_cast<std::size_t>(top)].X_WB;
    QVERIFY((view->gizmoCenter() - start.position).norm() < 1e-9);
    saveShot(window, "workbench-gizmo.png");
    // its centre handle dragged 40 px to the right: the top moves in the view plane, unturned
    QWidget* gl = view->renderWidget();
    const QPoint grab = view->project(view->gizmoCenter()).toPoint();
    QTest::mousePress(gl, Qt::LeftButton, Qt::NoModifier, grab);
    for (int step = 1; step <= 4; ++step) QTest::mouseMove(gl, grab + QPoint(10 * step, 0));
    QTest::mouseRelease(gl, Qt::LeftButton, Qt::NoModifier, grab + QPoint(40, 0));
    const Pose moved = window.document()->scene().bodies[static_cast<std::size_t>(top)].X_WB;
    QVERIFY2((moved.position - start.position).norm() > 0.05,
             qPrintable(QString::number((moved.position - start.position).norm())));
    QVERIFY(moved.orientation.angularDistance(start.orientation) < 1e-6);
    QCOMPARE(window.undoStack()->count(), 1);
    QVERIFY2((view->gizmoCenter() - moved.position).norm() < 1e-9,
             qPrintable(QString("%1 %2 %3 vs %4 %5 %6")
                            .arg(view->gizmoCenter().x())
                            .arg(view->gizmoCenter().y())
                            .arg(view->gizmoCenter().z())
                            .arg(moved.position.x())
                            .arg(moved.position.y())
                            .arg(moved.position.z())));  // the gizmo follows the edit
    // a pose set through the gizmo, turned 10° about x: the document has it, one more undo step
    Pose turned = start;
    turned.position += Eigen::Vector3d(0.1, -0.2, 0.3);
    turned.orientation =
        Eigen::Quaterniond(Eigen::AngleAxisd(10 * M_PI / 180, Eigen::Vector3d::UnitX())) * start.orientation;
    view->moveGizmo(turned);
    const Pose got = window.document()->scene().bodies[static_cast<std::size_t>(top)].X_WB;
    QVERIFY2(
        (got.position - turned.position).norm() < 1e-9 && got.orientation.angularDistance(turned.orientation) < 1e-9,
        qPrintable(QString("%1 %2 %3").arg(got.position.x()).arg(got.position.y()).arg(got.position.z())));
    QCOMPARE(window.undoStack()->count(), 2);
    window.undoStack()->undo();
    window.undoStack()->undo();
    QVERIFY(window.document()->scene().bodies[static_cast<std::size_t>(top)].X_WB == start);
    // a fixed body takes no gizmo (and there is no object to fall back on)
    view->setHighlightedBody(0);  // the ground
    QCOMPARE(view->gizmoBody(), -1);
  }

  void altDragRotatesABodyInOneUndoStep() {
    MainWindow window;
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QVERIFY(window.fileActions()->openFile(scenePath("table.json")));
    window.findChild<QAction*>("actionSnapGrid")->setChecked(true);
    const SceneSpec original = window.document()->scene();
    int top = -1;
    for (std::size_t i = 0; i < original.bodies.size(); ++i)
      if (original.bodies[i].name == "top") top = static_cast<int>(i);
    QVERIFY(top >= 0);
    const Pose start = original.bodies[static_cast<std::size_t>(top)].X_WB;
    const Eigen::Vector3d rpy0 = rpyDegreesFromQuaternion(start.orientation);

    // grab the table top at its centre and drag 50 px to the right: 25° proposed, 30° after snapping
    QWidget* gl = window.sceneView()->renderWidget();
    const QPoint grab = window.sceneView()->project(start.position).toPoint();
    QCOMPARE(window.sceneView()->bodyAt(grab), top);
    QSignalSpy rotated(window.sceneView(), &SceneView::bodyRotated);
    QTest::mousePress(gl, Qt::LeftButton, Qt::AltModifier, grab);
    for (int step = 1; step <= 5; ++step) QTest::mouseMove(gl, grab + QPoint(10 * step, 2 * step));
    QTest::mouseRelease(gl, Qt::LeftButton, Qt::AltModifier, grab + QPoint(50, 10));
    QVERIFY(rotated.count() >= 2);
    QCOMPARE(rotated.last().at(2).toDouble(), 50 * SceneView::kRotateDegreesPerPixel);
    QCOMPARE(window.undoStack()->count(), 1);

    const Pose turned = window.document()->scene().bodies[static_cast<std::size_t>(top)].X_WB;
    const Eigen::Vector3d rpy1 = rpyDegreesFromQuaternion(turned.orientation);
    const double expected = std::round((rpy0.z() + 25) / 15) * 15;  // dragging right: counter-clockwise from above
    QVERIFY2(std::abs(rpy1.z() - expected) < 1e-6, qPrintable(QString("yaw %1 -> %2").arg(rpy0.z()).arg(rpy1.z())));
    QVERIFY(std::abs(rpy1.x() - rpy0.x()) < 1e-6 && std::abs(rpy1.y() - rpy0.y()) < 1e-6);
    QCOMPARE(turned.position.z(), start.position.z());
    QVERIFY((turned.position - start.position).norm() < 1e-6);  // the top turns about its own centre
    // the other bodies and the camera did not move
    for (std::size_t i = 0; i < original.bodies.size(); ++i)
      if (static_cast<int>(i) != top) QVERIFY(window.document()->scene().bodies[i] == original.bodies[i]);

    // without snapping the turn follows the mouse: 0.5° per pixel, left is clockwise
    window.undoStack()->undo();
    QVERIFY(window.document()->scene() == original);
    QCOMPARE(window.document()->scene().bodies[static_cast<std::size_t>(top)].X_WB.orientation.coeffs(),
             start.orientation.coeffs());
    window.findChild<QAction*>("actionSnapGrid")->setChecked(false);
    QTest::mousePress(gl, Qt::LeftButton, Qt::AltModifier, grab);
    QTest::mouseMove(gl, grab - QPoint(20, 0));
    QTest::mouseMove(gl, grab - QPoint(37, 0));
    QTest::mouseRelease(gl, Qt::LeftButton, Qt::AltModifier, grab - QPoint(37, 0));
    QCOMPARE(window.undoStack()->count(), 1);
    const double yaw2 =
        rpyDegreesFromQuaternion(window.document()->scene().bodies[static_cast<std::size_t>(top)].X_WB.orientation).z();
    QVERIFY2(std::abs(yaw2 - (rpy0.z() - 18.5)) < 1e-6, qPrintable(QString::number(yaw2)));
    window.findChild<QAction*>("actionUndo")->trigger();
    QVERIFY(window.document()->scene() == original);
  }
};

POISE_GL_TEST_MAIN(TestWorkbenchGl)

#include "test_workbench_gl.moc"
