// Rendered baselines (GL, Xvfb): each example scene with its robustness heatmap, rendered through the batch
// screenshot path (`poise scene.json --screenshot out.png --size 480x300 --heatmap`: 1,024 points, seed 0,
// engine lp, the GUI's colours), is compared with tests/widgets/baselines/<scene>-heatmap.png. A scene fails
// when more than 2% of its pixels differ by more than 48 in some channel, or the mean absolute difference
// (over all pixels and channels) exceeds 4; both numbers are printed.
//
// To regenerate the baselines after an intended change of the rendering, run the test with
//   POISE_UPDATE_BASELINES=1 xvfb-run -a -s "-screen 0 1280x800x24" ctest --test-dir <build> -R test_render_baselines
// which writes the PNGs into the source tree instead of comparing; look at them before committing.
#include <QDir>
#include <QImage>
#include <QTemporaryDir>
#include <QTextStream>
#include <QtTest>
#include <cstdlib>
#include "gl_test_main.h"

#include "baseline_images.h"
#include "screenshot.h"
#include "test_support.h"

using namespace poise;
using namespace poise::gui;

namespace {

constexpr int kWidth = 480, kHeight = 300;

}  // namespace

class TestRenderBaselines : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  void initTestCase() { POISE_GL_INIT_TEST_CASE(); }

  void heatmapMatchesBaseline_data() {
    QTest::addColumn<QString>("scene");
    for (const char* name : {"table", "cantilever", "balance", "shelf"}) QTest::newRow(name) << QString(name);
  }

  void heatmapMatchesBaseline() {
    QFETCH(QString, scene);
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    ScreenshotRequest request;
    request.scene = QString::fromStdString(test::sourcePath("scenes/" + scene.toStdString() + ".json"));
    request.output = dir.filePath("shot.png");
    request.size = QSize(kWidth, kHeight);
    request.heatmap = true;
    QString errorText;
    QTextStream errors(&errorText);
    QCOMPARE(takeScreenshot(request, errors), 0);
    const QImage image = QImage(request.output).convertToFormat(QImage::Format_RGB32);
    QVERIFY(!image.isNull());
    if (image.size() != QSize(kWidth, kHeight)) QSKIP("the display scales the view (device pixel ratio != 1)");

    QString report;
    if (!test::matchesBaseline(image, scene + "-heatmap", report)) QFAIL(qPrintable(report));
    qInfo("%s", qPrintable(report));
  }
};

POISE_GL_TEST_MAIN(TestRenderBaselines)

#include "test_render_baselines.moc"
