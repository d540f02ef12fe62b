// Scene authoring without rendering (offscreen): edits and their undo/redo restore the exact scene, the
// inspector refuses invalid input with the core's diagnostic, the dirty flag follows the undo stack, and
// the jobs run on a worker (the event loop keeps processing during a long computation) and can be cancelled.
#include <QApplication>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QLineEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QRegularExpression>
#include <QSpinBox>
#include <QThread>
#include <QTimer>
#include <QUndoCommand>
#include <QUndoStack>
#include <QtTest>
#include <atomic>

#include "autosave.h"
#include "body_inspector.h"
#include "edit_actions.h"
#include "file_actions.h"
#include "heatmap_panel.h"
#include "heatmap_scale.h"
#include "jobs/statics_jobs.h"
#include "placement_panel.h"
#include "poise/base/limits.h"
#include "poise/scene/scene_io.h"
#include "recent_files.h"
#include "scene_document.h"
#include "scene_edit_command.h"
#include "scene_edits.h"
#include "scene_view.h"
#include "test_support.h"

using namespace poise;
using namespace poise::gui;

namespace {

QString scenePath(const char* name) { return QString::fromStdString(test::sourcePath(std::string("scenes/") + name)); }

// a job whose run() blocks a worker for a while, recording its thread
class SlowJob : public app::Job {
 public:
  ~SlowJob() override { stopWorker(); }
  std::atomic<QThread*> thread{nullptr};

 protected:
  void run(Progress& progress) override {
    thread = QThread::currentThread();
    for (int i = 0; i < 100; ++i) {
      if (progress.cancelled()) throw Cancelled();
      QThread::msleep(5);
      progress.report(i / 100.0, "working");
    }
  }
};

}  // namespace

class TestWorkbenchEdits : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  void editsUndoRedoRestoreTheExactScene() {
    app::SceneDocument document;
    QVERIFY(document.load(scenePath("table.json")));
    const SceneSpec original = document.scene();
    QUndoStack stack;
    QObject::connect(&document, &app::SceneDocument::saved, &stack, &QUndoStack::setClean);
    QObject::connect(&stack, &QUndoStack::cleanChanged, &document, [&](bool clean) {
      if (clean) document.markClean();
    });

    QVERIFY(pushSceneEdit(&stack, &document,
                          app::withBodyAdded(document.scene(), app::makeDefaultBox(document.scene())), "add"));
    QCOMPARE(document.scene().bodies.size(), original.bodies.size() + 1);
    QCOMPARE(document.scene().bodies.back().name, std::string("box"));
    const SceneSpec added = document.scene();
    QVERIFY(pushSceneEdit(&stack, &document, app::withBodyDuplicated(document.scene(), 1, {0.1, 0, 0}), "dup"));
    QCOMPARE(document.scene().bodies[2].name, document.scene().bodies[1].name + " copy");
    QVERIFY(pushSceneEdit(&stack, &document, app::withBodyRemoved(document.scene(), 0), "delete"));
    QVERIFY(document.isDirty());
    // a no-op edit pushes nothing
    QVERIFY(!pushSceneEdit(&stack, &document, document.scene(), "nothing"));
    QCOMPARE(stack.count(), 3);

    stack.undo();
    stack.undo();
    QVERIFY(document.scene() == added);
    stack.undo();
    QVERIFY(document.scene() == original);
    QVERIFY(!document.isDirty());  // back at the saved state
    stack.redo();
    QVERIFY(document.scene() == added);
    QVERIFY(document.isDirty());
    stack.redo();
    stack.redo();
    stack.undo();
    stack.undo();
    stack.undo();
    QVERIFY(document.scene() == original);
  }

  void validationUsesTheCoreDiagnostics() {
    app::SceneDocument document;
    QVERIFY(document.load(scenePath("table.json")));
    QVERIFY(!app::validateScene(document.scene()).hasErrors());
    SceneSpec bad = document.scene();
    const int movable = 1;
    bad.bodies[movable].mass = -1.0;
    bad.bodies[movable].density.reset();
    const Diagnostics d = app::validateScene(bad, "table.json");
    QVERIFY(d.hasErrors());
    QVERIFY2(QString::fromStdString(d.format()).contains(QRegularExpression("/bodies/1/mass.*-1")), d.format().c_str());
  }

  // Save with a value the Inspector refused: the file keeps the document's value, and the message says so
  void saveSaysWhatTheInspectorRefused() {
    QTemporaryDir dir;
    const QString path = dir.filePath("table.json");
    QVERIFY(QFile::copy(scenePath("table.json"), path));
    app::SceneDocument document;
    QVERIFY(document.load(path));
    QUndoStack stack;
    BodyInspector inspector(&document, &stack);
    const int top = document.scene().findBody("top");
    inspector.setBodyIndex(top);
    RecentFiles recent(nullptr, QStringLiteral("recentFilesSaveTest"));
    QWidget parent;
    FileActions actions(&document, &recent, &parent);
    actions.setPendingEdit([&] { return inspector.inputValid() ? QString() : inspector.message(); });
    QSignalSpy said(&actions, &FileActions::message);
    QVERIFY(actions.save());
    QCOMPARE(said.takeLast().at(0).toString(), QString("Saved table.json"));
    auto* mass = inspector.findChild<QLineEdit*>("inspectorMass");
    mass->selectAll();
    QTest::keyClicks(mass, "-3");
    QVERIFY(!inspector.inputValid());
    QVERIFY(actions.save());
    const QString text = said.takeLast().at(0).toString();
    QVERIFY2(
        text.startsWith("Saved table.json without the edit the Inspector refused (top: mass: ") && text.contains("-3"),
        qPrintable(text));
    const auto saved = loadScene(path.toStdString());
    QVERIFY(saved.ok());
    QCOMPARE(*saved.value->bodies[static_cast<std::size_t>(top)].mass, 1.0);
  }

  // parts: "Add" makes the table's top a compound body (its box, then a 0.3 m box on it), the chosen
  // part's size and position are edited, "Remove" goes back to one shape; each one undo step; the mass
  // properties shown are the union's
  void inspectorAddsEditsAndRemovesParts() {
    app::SceneDocument document;
    QVERIFY(document.load(scenePath("table.json")));
    const SceneSpec original = document.scene();
    QUndoStack stack;
    BodyInspector inspector(&document, &stack);
    inspector.show();
    const int top = original.findBody("top");
    inspector.setBodyIndex(top);
    auto* properties = inspector.findChild<QLabel*>("inspectorMassProperties");
    QCOMPARE(properties->text(), QString("1 kg, volume 5.4 m³, centre of mass (0, 0, 0) m in the body frame"));
    QVERIFY(!inspector.findChild<QPushButton*>("inspectorRemovePart")->isEnabled());
    QTest::mouseClick(inspector.findChild<QPushButton*>("inspectorAddPart"), Qt::LeftButton);
    QCOMPARE(stack.count(), 1);
    const ShapeSpec& shape = document.scene().bodies[top].shape;
    QCOMPARE(shape.kind, ShapeSpec::Kind::Compound);
    QCOMPARE(shape.parts.size(), std::size_t(2));
    QCOMPARE(shape.parts[0].size, Eigen::Vector3d(6, 3, 0.3));
    QCOMPARE(shape.parts[0].X_BP.position, Eigen::Vector3d::Zero());
    QCOMPARE(shape.parts[1].size, Eigen::Vector3d::Constant(0.3));
    QVERIFY((shape.parts[1].X_BP.position - Eigen::Vector3d(0, 0, 0.3)).norm() < 1e-12);  // on the top's face
    // the union: 5.4 + 0.027 m³, still 1 kg, the centre of mass 0.027 · 0.3 / 5.427 m up
    QCOMPARE(properties->text(),
             QString("1 kg, volume 5.427 m³, centre of mass (0, 0, %1) m in the body frame, 2 parts")
                 .arg(QString::number(0.027 * 0.3 / 5.427, 'g', 6)));
    // the new part is the chosen one: its size and position fields edit it
    auto* part = inspector.findChild<QComboBox*>("inspectorPart");
    QCOMPARE(part->count(), 2);
    QCOMPARE(part->currentIndex(), 1);
    auto* sizeX = inspector.findChild<QLineEdit*>("inspectorSizeX");
    QCOMPARE(sizeX->text(), QString("0.3"));
    sizeX->selectAll();
    QTest::keyClicks(sizeX, "0.5");
    QTest::keyClick(sizeX, Qt::Key_Return);
    QCOMPARE(document.scene().bodies[top].shape.parts[1].size, Eigen::Vector3d(0.5, 0.3, 0.3));
    auto* partX = inspector.findChild<QLineEdit*>("inspectorPartX");
    partX->selectAll();
    QTest::keyClicks(partX, "2");
    QTest::keyClick(partX, Qt::Key_Return);
    QCOMPARE(document.scene().bodies[top].shape.parts[1].X_BP.position.x(), 2.0);
    QCOMPARE(stack.count(), 3);
    // a part moved into the other is refused with the core's overlap error, nothing applied
    auto* partZ = inspector.findChild<QLineEdit*>("inspectorPartZ");
    partZ->selectAll();
    QTest::keyClicks(partZ, "0");
    QVERIFY(!inspector.inputValid());
    QVERIFY2(inspector.message().contains("overlap"), qPrintable(inspector.message()));
    QTest::keyClick(partZ, Qt::Key_Return);
    QCOMPARE(stack.count(), 3);
    inspector.refresh();
    // removing the first part leaves the 0.5 x 0.3 x 0.3 box, its pose folded into the body's
    part->setCurrentIndex(0);
    QMetaObject::invokeMethod(part, "activated", Q_ARG(int, 0));
    QCOMPARE(inspector.findChild<QLineEdit*>("inspectorSizeX")->text(), QString("6"));
    QTest::mouseClick(inspector.findChild<QPushButton*>("inspectorRemovePart"), Qt::LeftButton);
    const BodySpec& left = document.scene().bodies[top];
    QCOMPARE(left.shape.kind, ShapeSpec::Kind::Box);
    QCOMPARE(left.shape.size, Eigen::Vector3d(0.5, 0.3, 0.3));
    QVERIFY((left.X_WB.position - (original.bodies[top].X_WB.position + Eigen::Vector3d(2, 0, 0.3))).norm() < 1e-12);
    QCOMPARE(stack.count(), 4);
    // every step undoes
    while (stack.canUndo()) stack.undo();
    QVERIFY(document.scene() == original);
  }

  void inspectorRefusesInvalidInputWithTheDiagnostic() {
    app::SceneDocument document;
    QVERIFY(document.load(scenePath("table.json")));
    const SceneSpec original = document.scene();
    QUndoStack stack;
    BodyInspector inspector(&document, &stack);
    inspector.show();
    int body = -1;
    for (std::size_t i = 0; i < original.bodies.size(); ++i)
      if (!original.bodies[i].fixed && original.bodies[i].mass) body = static_cast<int>(i);
    QVERIFY(body >= 0);
    inspector.setBodyIndex(body);
    auto* mass = inspector.findChild<QLineEdit*>("inspectorMass");
    QVERIFY(mass);
    QCOMPARE(mass->text(), QString::number(*original.bodies[body].mass, 'g', 10));

    // a negative mass: the loader's message about the body by its name (not the file's JSON path), nothing
    // applied, even on Return
    mass->selectAll();
    QTest::keyClicks(mass, "-3");
    QVERIFY(!inspector.inputValid());
    const QString message = inspector.findChild<QLabel*>("inspectorMessage")->text();
    QVERIFY2(message.startsWith(QString::fromStdString(original.bodies[body].name) + ": mass: ") &&
                 message.contains("-3") && !message.contains("/bodies/") && !message.contains(".json"),
             qPrintable(message));
    QTest::keyClick(mass, Qt::Key_Return);
    QVERIFY(document.scene() == original);
    QCOMPARE(stack.count(), 0);

    // not a number
    mass->selectAll();
    QTest::keyClicks(mass, "abc");
    QVERIFY(!inspector.inputValid());
    QVERIFY(inspector.message().contains("not a number"));
    QTest::keyClick(mass, Qt::Key_Return);
    QVERIFY(document.scene() == original);

    // a valid value is applied as one undoable edit; untouched values stay bit-exact
    mass->selectAll();
    QTest::keyClicks(mass, "2.5");
    QVERIFY(inspector.inputValid());
    QTest::keyClick(mass, Qt::Key_Return);
    QCOMPARE(stack.count(), 1);
    QCOMPARE(*document.scene().bodies[body].mass, 2.5);
    SceneSpec expected = original;
    expected.bodies[body].mass = 2.5;
    QVERIFY(document.scene() == expected);
    stack.undo();
    QVERIFY(document.scene() == original);

    // yaw in degrees
    auto* yaw = inspector.findChild<QLineEdit*>("inspectorYaw");
    yaw->selectAll();
    QTest::keyClicks(yaw, "90");
    QTest::keyClick(yaw, Qt::Key_Return);
    const Eigen::Vector3d rpy = rpyDegreesFromQuaternion(document.scene().bodies[body].X_WB.orientation);
    QVERIFY(std::abs(rpy.z() - 90) < 1e-9);
    stack.undo();
    QVERIFY(document.scene() == original);

    // an empty name is refused by the loader too
    auto* name = inspector.findChild<QLineEdit*>("inspectorName");
    name->selectAll();
    QTest::keyClick(name, Qt::Key_Delete);
    QVERIFY(!inspector.inputValid());
    QVERIFY(!inspector.message().isEmpty());
  }

  void jobsRunOnAWorkerWhileTheEventLoopRuns() {
    SlowJob job;
    int ticks = 0, progressReports = 0;
    QTimer timer;
    QObject::connect(&timer, &QTimer::timeout, [&] { ++ticks; });
    QObject::connect(&job, &app::Job::progress, [&] { ++progressReports; });
    timer.start(10);
    QSignalSpy finished(&job, &app::Job::finished);
    job.start();
    QVERIFY(finished.wait(10000));
    QVERIFY(job.thread.load() != QThread::currentThread());
    QVERIFY2(ticks >= 10, qPrintable(QString::number(ticks)));  // ~500 ms of work: the GUI thread kept ticking
    QVERIFY(progressReports > 0);
  }

  void robustnessJobCompletesAndCancels() {
    app::SceneDocument document;
    QVERIFY(document.load(scenePath("table.json")));
    app::RobustnessJobOptions options;
    options.points = 256;
    app::RobustnessJob job(document.scene(), options);
    QSignalSpy finished(&job, &app::Job::finished);
    int ticks = 0;
    QTimer timer;
    QObject::connect(&timer, &QTimer::timeout, [&] { ++ticks; });
    timer.start(1);
    job.start();
    QVERIFY(finished.wait(60000));
    QCOMPARE(job.cloud().size(), std::size_t(256));
    const auto* r = job.cloud().scalar("robustness");
    QVERIFY(r);
    for (double v : r->values) QVERIFY(v >= 0);
    QVERIFY(ticks > 0);

    // a big field, cancelled right away
    options.points = 400000;
    app::RobustnessJob big(document.scene(), options);
    QSignalSpy cancelled(&big, &app::Job::cancelled);
    big.start();
    QTimer::singleShot(50, &big, [&] { big.cancel(); });
    QVERIFY(cancelled.wait(60000));
    QCOMPARE(big.state(), app::Job::State::Cancelled);
  }

  // the heatmap panel's push choice reaches the job: a fixed direction, and −n tilted at random
  void heatmapPanelPushesAsChosen() {
    app::SceneDocument document;
    QVERIFY(document.load(scenePath("table.json")));
    gui::HeatmapPanel panel(&document);
    panel.findChild<QSpinBox*>("heatmapPoints")->setValue(64);
    auto* push = panel.findChild<QComboBox*>("heatmapPush");
    auto* tilt = panel.findChild<QDoubleSpinBox*>("heatmapTilt");
    QVERIFY(!tilt->isEnabled());
    push->setCurrentIndex(1);
    QVERIFY(!tilt->isEnabled() && panel.findChild<QDoubleSpinBox*>("heatmapPushX")->isEnabled());
    panel.findChild<QDoubleSpinBox*>("heatmapPushX")->setValue(1);
    panel.findChild<QDoubleSpinBox*>("heatmapPushZ")->setValue(0);
    auto* summary = panel.findChild<QLabel*>("heatmapSummary");
    panel.compute();
    QVERIFY(app::processEventsUntil([&] { return !panel.isRunning(); }, 60000));
    QVERIFY2(summary->text().endsWith("; pushed along (1, 0, 0)"), qPrintable(summary->text()));
    push->setCurrentIndex(2);
    tilt->setValue(20);
    panel.compute();
    QVERIFY(app::processEventsUntil([&] { return !panel.isRunning(); }, 60000));
    QVERIFY2(summary->text().endsWith("; pushed -n turned by up to 20 deg (seed 0)"), qPrintable(summary->text()));
    // a zero direction is refused with a message, nothing runs
    push->setCurrentIndex(1);
    panel.findChild<QDoubleSpinBox*>("heatmapPushX")->setValue(0);
    panel.compute();
    QVERIFY(!panel.isRunning());
    QCOMPARE(summary->text(), QString("The push direction is zero: give it a non-zero x, y or z."));
  }

  // the check is for the decoupled engines only; chosen, it reaches the job, the summary counts the verdicts
  // and the point readout says each one; solving the uncertified points leaves none flagged
  void heatmapPanelChecksTheDecoupledEngine() {
    app::SceneDocument document;
    QVERIFY(document.load(scenePath("table.json")));
    gui::HeatmapPanel panel(&document);
    panel.findChild<QSpinBox*>("heatmapPoints")->setValue(64);
    auto* engine = panel.findChild<QComboBox*>("heatmapEngine");
    auto* check = panel.findChild<QComboBox*>("heatmapCheck");
    QVERIFY(!check->isEnabled());  // the LP is exact
    engine->setCurrentText("decoupled");
    QVERIFY(check->isEnabled());
    check->setCurrentIndex(1);
    panel.findChild<QComboBox*>("heatmapPush")->setCurrentIndex(2);
    panel.findChild<QDoubleSpinBox*>("heatmapTilt")->setValue(60);
    auto* summary = panel.findChild<QLabel*>("heatmapSummary");
    panel.compute();
    QCOMPARE(panel.job()->options().check, DecoupledOptions::Check::Flag);
    QVERIFY(app::processEventsUntil([&] { return !panel.isRunning(); }, 120000));
    const auto& verdicts = panel.certainties();
    QCOMPARE(verdicts.size(), std::size_t{64});
    const auto certified = std::count(verdicts.begin(), verdicts.end(), RobustnessResult::Certainty::Certified);
    const auto flagged = std::count(verdicts.begin(), verdicts.end(), RobustnessResult::Certainty::Uncertified);
    QVERIFY2(certified > 0 && flagged > 0 && certified + flagged == 64, qPrintable(summary->text()));
    QVERIFY2(summary->text().contains(
                 QString("; %1 certified, %2 not certified (may be above the LP)").arg(certified).arg(flagged)),
             qPrintable(summary->text()));
    const int first = static_cast<int>(
        std::find(verdicts.begin(), verdicts.end(), RobustnessResult::Certainty::Uncertified) - verdicts.begin());
    panel.showPoint(first);
    QVERIFY2(panel.findChild<QLabel*>("heatmapPointInfo")->text().endsWith("; not certified: may be above the LP"),
             qPrintable(panel.findChild<QLabel*>("heatmapPointInfo")->text()));
    if (qEnvironmentVariableIsSet("POISE_SCREENSHOT_DIR")) {
      panel.resize(360, 720);
      panel.grab().save(QDir(qEnvironmentVariable("POISE_SCREENSHOT_DIR")).filePath("heatmap-check.png"));
    }
    check->setCurrentIndex(2);
    panel.compute();
    QVERIFY(app::processEventsUntil([&] { return !panel.isRunning(); }, 120000));
    QCOMPARE(
        std::count(panel.certainties().begin(), panel.certainties().end(), RobustnessResult::Certainty::Uncertified),
        0);
    QVERIFY2(summary->text().contains(QString("; %1 certified, %2 solved by the LP").arg(certified).arg(flagged)),
             qPrintable(summary->text()));
    panel.showPoint(first);
    QVERIFY(panel.findChild<QLabel*>("heatmapPointInfo")->text().endsWith("; solved by the LP"));
    // back to the LP: no check, no verdicts
    engine->setCurrentText("lp");
    QVERIFY(!check->isEnabled());
    panel.compute();
    QCOMPARE(panel.job()->options().check, DecoupledOptions::Check::Off);
    QVERIFY(app::processEventsUntil([&] { return !panel.isRunning(); }, 120000));
    QVERIFY(!summary->text().contains("certified"));
  }

  // a loaded object appears above the scene (the middle of its movable bodies, a tenth of its height above
  // the highest point), not buried at the origin; one undo removes it again
  void loadedObjectAppearsAboveTheScene() {
    app::SceneDocument document;
    QVERIFY(document.load(scenePath("table.json")));
    QUndoStack undo;
    gui::PlacementPanel panel(&document, &undo);
    QVERIFY(panel.loadObject(scenePath("objects/cube.json")));
    const Pose& X = document.scene().object->X_WB;
    const double edge = std::cbrt(2.0);  // the 2 m^3 cube
    QVERIFY(std::abs(X.position.x()) < 1e-12 && std::abs(X.position.y()) < 1e-12);
    QVERIFY(std::abs(X.position.z() - (2.3 + 0.1 * edge + 0.5 * edge)) < 1e-9);
    QCOMPARE(panel.findChild<QDoubleSpinBox*>("placementZ")->value(), std::round((2.3 + 0.6 * edge) * 1e4) / 1e4);
    QVERIFY(panel.waitIdle(60000));
    QVERIFY2(panel.reportText().contains("not in contact"), qPrintable(panel.reportText()));
    undo.undo();
    QVERIFY(!document.scene().object);
  }

  // Ctrl+Z and Ctrl+Shift+Z undo and redo scene edits also while a spin box has the keyboard focus
  void undoShortcutsWorkInSpinBoxes() {
    app::SceneDocument document;
    QVERIFY(document.load(scenePath("table.json")));
    QUndoStack undo;
    QWidget window;
    gui::EditActions actions(&document, &undo, &window);
    window.addAction(actions.undoAction());
    window.addAction(actions.redoAction());
    auto* spin = new QDoubleSpinBox(&window);
    undo.push(new QUndoCommand(QStringLiteral("an edit")));
    QCOMPARE(undo.index(), 1);
    window.show();
    QVERIFY(QTest::qWaitForWindowActive(&window));
    spin->setFocus();
    QVERIFY(spin->hasFocus());
    QTest::keyClick(spin, Qt::Key_Z, Qt::ControlModifier);
    QCOMPARE(undo.index(), 0);
    QTest::keyClick(spin, Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
    QCOMPARE(undo.index(), 1);
  }

  // with Drop onto Surface Below, a drag of the object ends with it resting on the body below (the table's
  // top at z = 2.3), not floating where the drag left it
  void draggedObjectDropsOntoTheSurfaceBelow() {
    app::SceneDocument document;
    QVERIFY(document.load(scenePath("table.json")));
    QUndoStack undo;
    QWidget window;
    gui::EditActions actions(&document, &undo, &window);
    const auto cube = loadObject(test::sourcePath("scenes/objects/cube.json"));
    QVERIFY(cube.ok());
    document.setScene(app::withObject(document.scene(), cube.value->body));
    actions.snapDropAction()->setChecked(true);
    actions.dragBody(gui::SceneView::kObjectIndex, {1, 0.2, 3.35}, false);
    QCOMPARE(document.scene().object->X_WB.position.z(), 3.35);  // while dragging it follows the mouse
    actions.dragBody(gui::SceneView::kObjectIndex, {1, 0.2, 3.35}, true);
    const Eigen::Vector3d p = document.scene().object->X_WB.position;
    QVERIFY2(std::abs(p.z() - (2.3 + 0.5 * std::cbrt(2.0))) < 2e-4, qPrintable(QString::number(p.z(), 'g', 10)));
    QCOMPARE(p.x(), 1.0);
    QCOMPARE(p.y(), 0.2);
    undo.undo();  // the drag and its drop are one step
    QVERIFY(document.scene().object->X_WB.position.isZero());
  }

  // no stale heatmap state: nothing said before the first heatmap; an edit drops it, says so and resets
  // the progress bar
  void heatmapPanelSaysChangedOnlyWhenAHeatmapWasDropped() {
    app::SceneDocument document;
    QVERIFY(document.load(scenePath("table.json")));
    gui::HeatmapPanel panel(&document);
    auto* summary = panel.findChild<QLabel*>("heatmapSummary");
    auto* progress = panel.findChild<QProgressBar*>("heatmapProgress");
    document.setScene(app::withBodyPose(document.scene(), 3, document.scene().bodies[3].X_WB));
    QCOMPARE(summary->text(), QString());
    panel.findChild<QSpinBox*>("heatmapPoints")->setValue(64);
    panel.compute();
    QVERIFY(app::processEventsUntil([&] { return !panel.isRunning(); }, 60000));
    QCOMPARE(progress->value(), 1000);
    Pose moved = document.scene().bodies[3].X_WB;
    moved.position.x() += 0.01;
    document.setScene(app::withBodyPose(document.scene(), 3, moved));
    QVERIFY(!panel.field());
    QCOMPARE(summary->text(), QString("The scene changed: compute the heatmap again."));
    QCOMPARE(progress->value(), 0);
  }

  // with nothing selected the inspector's colour swatch is empty, as its fields are
  void inspectorSwatchEmptiesWithTheSelection() {
    app::SceneDocument document;
    QVERIFY(document.load(scenePath("table.json")));
    QUndoStack stack;
    BodyInspector inspector(&document, &stack);
    auto* colour = inspector.findChild<QPushButton*>("inspectorColor");
    inspector.setBodyIndex(3);
    QVERIFY(!colour->text().isEmpty() && !colour->styleSheet().isEmpty());
    inspector.setBodyIndex(-1);
    QVERIFY(colour->text().isEmpty());
    QVERIFY(colour->styleSheet().isEmpty());
    QVERIFY(!colour->isEnabled());
  }

  void stabilityJobNamesTheBody() {
    app::SceneDocument document;
    QVERIFY(document.load(scenePath("table.json")));
    app::StabilityJob ok(document.scene());
    QSignalSpy done(&ok, &app::Job::done);
    ok.start();
    QVERIFY(done.wait(30000));
    QVERIFY(ok.stable());
    QVERIFY(ok.summary().startsWith("Stable"));
    // lift a movable body into the air: unstable, named
    SceneSpec floating = document.scene();
    int movable = -1;
    for (std::size_t i = 0; i < floating.bodies.size(); ++i)
      if (!floating.bodies[i].fixed) movable = static_cast<int>(i);
    floating.bodies[movable].X_WB.position.z() += 5;
    app::StabilityJob bad(floating);
    QSignalSpy badDone(&bad, &app::Job::done);
    bad.start();
    QVERIFY(badDone.wait(30000));
    QVERIFY(!bad.stable());
    QVERIFY2(bad.summary().startsWith("Unstable"), qPrintable(bad.summary()));
  }

  void heatmapScaleIsPerceptualWithADistinctInfinity() {
    HeatmapScale linear({1, 2, 4, std::numeric_limits<double>::infinity()}, false);
    QCOMPARE(linear.min(), 0.0);
    QCOMPARE(linear.max(), 4.0);
    QCOMPARE(linear.position(2), 0.5);
    QCOMPARE(linear.color(std::numeric_limits<double>::infinity()), HeatmapScale::infinityColor());
    QVERIFY(HeatmapScale::viridis(0).lightness() < HeatmapScale::viridis(1).lightness());
    for (int i = 0; i <= 32; ++i) QVERIFY(HeatmapScale::viridis(i / 32.0) != HeatmapScale::infinityColor());
    HeatmapScale log({0.1, 10}, true);
    QVERIFY(std::abs(log.position(1) - 0.5) < 1e-12);
    QVERIFY(std::abs(log.valueAt(1) - 10) < 1e-9);
  }

  // a mesh whose import outlives its limit (here 0 s: stopped at once) is a message, not a hung workbench,
  // and no edit; within the limit the same file is imported
  void aStoppedMeshImportIsAMessage() {
    app::SceneDocument document;
    QVERIFY(document.load(scenePath("table.json")));
    QUndoStack stack;
    EditActions actions(&document, &stack, nullptr);
    QStringList messages;
    QObject::connect(&actions, &EditActions::message, [&](const QString& m) { messages << m; });
    const QString mesh = scenePath("meshes/bracket.obj");
    const InputLimits before = inputLimits();
    InputLimits limits = before;
    limits.meshImportSeconds = 0;
    setInputLimits(limits);
    const bool imported = actions.importMeshFile(mesh);
    setInputLimits(before);
    QVERIFY(!imported);
    QCOMPARE(stack.count(), 0);
    QCOMPARE(messages,
             QStringList{"Cannot import bracket.obj: bracket.obj: /shape/file: cannot import mesh file \"" + mesh +
                         "\": the importer ran longer than 0 s and was stopped; the file is "
                         "malformed or too large (--raise-limits allows 6000 s)\n"});
    QVERIFY(actions.importMeshFile(mesh));
    QCOMPARE(stack.count(), 1);
  }

  void autosaveRecoversUnsavedWork() {
    QTemporaryDir dir;
    app::SceneDocument document;
    QVERIFY(document.load(scenePath("table.json")));
    app::Autosave autosave(&document, dir.path());
    QVERIFY(!autosave.hasRecovery());
    SceneSpec edited = app::withBodyAdded(document.scene(), app::makeDefaultBox(document.scene()));
    document.setScene(edited);
    autosave.writeNow();
    QVERIFY(autosave.hasRecovery());

    // "next start": a fresh document restores the work, dirty, with the original file
    app::SceneDocument next;
    app::Autosave again(&next, dir.path());
    QVERIFY(again.restore());
    QVERIFY(next.isDirty());
    QCOMPARE(QFileInfo(next.filePath()).fileName(), QString("table.json"));
    QVERIFY(next.scene() == edited);
    QVERIFY(next.saveAs(dir.filePath("saved.json")));
    QVERIFY(!again.hasRecovery());  // saving removes it
  }
};

int main(int argc, char** argv) {
  QApplication app(argc, argv);
  TestWorkbenchEdits test;
  return QTest::qExec(&test, argc, argv);
}

#include "test_workbench_edits.moc"
