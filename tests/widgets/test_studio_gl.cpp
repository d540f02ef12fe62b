// The guidance studio rendered (GL, Xvfb), for a fixed seed (the Table, the cube, the shipped all.pt, 6
// candidates, 50 steps, seed 3), against stored baselines (tests/widgets/baselines, compared as in
// test_render_baselines; POISE_UPDATE_BASELINES=1 rewrites them — look at them before committing):
//   studio-ghosts: the final step, every other candidate a ghost in its verdict's colour, the selected one's
//     path and its last step's arrow;
//   studio-arrows: a late guided step, the step (blue) and its guidance part (red);
//   studio-ab: γ 1 (A, orange) against γ 0 (B, blue) from the same seeds, overlaid;
//   studio-steps / studio-sweep: the Steps chart (guidance step vs denoising step) and a 3-value γ sweep.
// With POISE_SCREENSHOT_DIR the whole workbench is saved with the studio (docs/screenshots).
#include "gl_test_main.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QLineEdit>
#include <QPushButton>
#include <QSpinBox>
#include <QTabWidget>
#include <QUndoStack>
#include <QtCharts/QChartView>
#include <QtTest>

#include "baseline_images.h"
#include "denoising_panel.h"
#include "file_actions.h"
#include "guidance_studio.h"
#include "main_window.h"
#include "placement_panel.h"
#include "poise/ml/sampler_config.h"
#include "poise/scene/scene_io.h"
#include "scene_document.h"
#include "scene_edits.h"
#include "scene_view.h"
#include "test_support.h"

using namespace poise;
using namespace poise::gui;

namespace {

constexpr int kWidth = 480, kHeight = 300;

using test::saveShot;

// the Table with the cube, the panel (all.pt) and the studio, and a 480×300 view following the panel
struct Bench {
  app::SceneDocument document;
  QUndoStack undo;
  DenoisingPanel panel{&document, &undo};
  GuidanceStudio studio{&document, &panel};
  SceneView view;
  bool ready = false;
  Bench() {
    view.resize(kWidth, kHeight);
    QObject::connect(&document, &app::SceneDocument::changed, &view, [this] { view.updateScene(document.scene()); });
    QObject::connect(&panel, &DenoisingPanel::overlayChanged, &view, &SceneView::setOverlay);
    const auto cube = loadObject(test::sourcePath("scenes/objects/cube.json"));
    if (!document.load(QString::fromStdString(test::sourcePath("scenes/table.json"))) || !cube.ok()) return;
    document.setScene(app::withObject(document.scene(), cube.value->body));
    view.setScene(document.scene());
    ready = panel.loadModel(QString::fromStdString(test::sourcePath("models/all.pt")));
    // the paper's sampler: the baseline images are of its guidance steps
    panel.findChild<QComboBox*>(QStringLiteral("samplerPreset"))->setCurrentIndex(1);
  }
  bool sample(double gamma, double compareWith = -1) {
    panel.findChild<QSpinBox*>(QStringLiteral("denoiseCount"))->setValue(6);
    panel.findChild<QSpinBox*>(QStringLiteral("denoiseSeed"))->setValue(3);
    panel.findChild<QDoubleSpinBox*>(QStringLiteral("sampler_guidance"))->setValue(gamma);
    panel.findChild<QCheckBox*>(QStringLiteral("denoiseCompare"))->setChecked(compareWith >= 0);
    if (compareWith >= 0) panel.findChild<QDoubleSpinBox*>(QStringLiteral("denoiseGuidanceB"))->setValue(compareWith);
    panel.sample();
    return panel.waitIdle(180000) && panel.run(0) != nullptr;
  }
};

}  // namespace

class TestStudioGl : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  void initTestCase() { POISE_GL_INIT_TEST_CASE(); }

  void ghostsArrowsAndAbMatchBaselines() {
    Bench b;
    QVERIFY(b.ready);
    b.view.show();
    QVERIFY(QTest::qWaitForWindowExposed(&b.view));
    if (b.view.grabImage().size() != QSize(kWidth, kHeight))
      QSKIP("the display scales the view (device pixel ratio != 1)");
    QVERIFY(b.sample(0.1));
    b.panel.setCandidate(1);
    b.panel.setStep(50);
    QCOMPARE(b.view.ghostsDrawn(), 5);
    QVERIFY(b.view.isPathDrawn());
    QCOMPARE(b.view.arrowsDrawn(), 1);
    QString report;
    QVERIFY2(test::matchesBaseline(b.view.grabImage(), "studio-ghosts", report), qPrintable(report));
    qInfo("%s", qPrintable(report));
    b.panel.setStep(49);
    QCOMPARE(b.view.arrowsDrawn(), 2);
    QVERIFY2(test::matchesBaseline(b.view.grabImage(), "studio-arrows", report), qPrintable(report));
    qInfo("%s", qPrintable(report));
    // hidden with the boxes unchecked
    b.panel.findChild<QCheckBox*>(QStringLiteral("denoiseGhosts"))->setChecked(false);
    b.panel.findChild<QCheckBox*>(QStringLiteral("denoiseArrows"))->setChecked(false);
    QCOMPARE(b.view.ghostsDrawn(), 0);
    QCOMPARE(b.view.arrowsDrawn(), 0);
    QVERIFY(!b.view.isPathDrawn());
    b.panel.findChild<QCheckBox*>(QStringLiteral("denoiseGhosts"))->setChecked(true);
    b.panel.findChild<QCheckBox*>(QStringLiteral("denoiseArrows"))->setChecked(true);

    QVERIFY(b.sample(1, 0));
    b.panel.setCandidate(1);
    b.panel.setStep(50);
    QCOMPARE(b.view.ghostsDrawn(), 5 + 6);
    QVERIFY2(test::matchesBaseline(b.view.grabImage(), "studio-ab", report), qPrintable(report));
    qInfo("%s", qPrintable(report));

    // the charts
    b.studio.resize(kWidth, kHeight);
    b.studio.show();
    QVERIFY(QTest::qWaitForWindowExposed(&b.studio));
    auto* tabs = b.studio.findChild<QTabWidget*>(QStringLiteral("studioTabs"));
    tabs->setCurrentIndex(1);
    b.studio.setStepChart(GuidanceStudio::StepChart::StepSizes);
    QCoreApplication::processEvents();
    auto* steps = b.studio.findChild<QChartView*>(QStringLiteral("studioStepView"));
    QVERIFY2(test::matchesBaseline(steps->grab().toImage(), "studio-steps", report), qPrintable(report));
    qInfo("%s", qPrintable(report));
    tabs->setCurrentIndex(2);
    b.studio.findChild<QLineEdit*>(QStringLiteral("studioGammas"))->setText(QStringLiteral("0, 0.3, 1"));
    b.studio.runSweep();
    QVERIFY(b.studio.waitIdle(180000));
    QCOMPARE(b.studio.sweepRuns().size(), std::size_t(3));
    QCoreApplication::processEvents();
    auto* sweep = b.studio.findChild<QChartView*>(QStringLiteral("studioSweepView"));
    QVERIFY2(test::matchesBaseline(sweep->grab().toImage(), "studio-sweep", report), qPrintable(report));
    qInfo("%s", qPrintable(report));
  }

  void workbenchScreenshots() {
    if (qEnvironmentVariableIsEmpty("POISE_SCREENSHOT_DIR")) QSKIP("screenshots only with POISE_SCREENSHOT_DIR");
    MainWindow window;
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QVERIFY(window.fileActions()->openFile(QString::fromStdString(test::sourcePath("scenes/table.json"))));
    QVERIFY(window.placementPanel()->loadObject(QString::fromStdString(test::sourcePath("scenes/objects/cube.json"))));
    DenoisingPanel* panel = window.denoisingPanel();
    QVERIFY(panel->loadModel(QString::fromStdString(test::sourcePath("models/all.pt"))));
    // the default (poise) preset as A, B the same γ with its corrections off
    panel->findChild<QCheckBox*>(QStringLiteral("denoiseCompare"))->setChecked(true);
    panel->findChild<QDoubleSpinBox*>(QStringLiteral("denoiseGuidanceB"))->setValue(ml::SamplerConfig{}.guidance);
    panel->findChild<QCheckBox*>(QStringLiteral("denoiseCorrectionsB"))->setChecked(false);
    panel->sample();
    QVERIFY(panel->waitIdle(180000));
    panel->setStep(50);
    auto* denoising = window.findChild<QDockWidget*>(QStringLiteral("denoisingDock"));
    denoising->raise();
    window.resizeDocks({window.findChild<QDockWidget*>(QStringLiteral("heatmapDock")), denoising}, {60, 740},
                       Qt::Vertical);
    saveShot(window, "studio-ab.png");
    auto* studioDock = window.findChild<QDockWidget*>(QStringLiteral("studioDock"));
    studioDock->raise();
    auto* tabs = window.guidanceStudio()->findChild<QTabWidget*>(QStringLiteral("studioTabs"));
    tabs->setCurrentIndex(0);
    saveShot(window, "studio-table.png");
    tabs->setCurrentIndex(1);
    window.guidanceStudio()->setStepChart(GuidanceStudio::StepChart::StepSizes);
    panel->setStep(45);
    saveShot(window, "studio-steps.png");
    tabs->setCurrentIndex(2);
    window.guidanceStudio()->runSweep();
    QVERIFY(window.guidanceStudio()->waitIdle(300000));
    saveShot(window, "studio-sweep.png");
  }
};

POISE_GL_TEST_MAIN(TestStudioGl)

#include "test_studio_gl.moc"
