// Rendered baselines (GL, Xvfb): each example scene with its robustness heatmap, rendered through the batch
// screenshot path (`poise scene.json --screenshot out.png --size 480x300 --heatmap`: 1,024 points, seed 0,
// engine lp, the GUI's colours), is compared with tests/widgets/baselines/<scene>-heatmap.png. A scene fails
// when more than 2% of its pixels differ by more than 48 in some channel, or the mean absolute difference
// (over all pixels and channels) exceeds 4; both numbers are printed.
//
// To regenerate the baselines after an intended change of the rendering, run the test with
//   POISE_UPDATE_BASELINES=1 xvfb-run -a -s "-screen 0 1280x800x24" ctest --test-dir <build> -R test_render_baselines
// which writes the PNGs into the source tree instead of comparing; look at them before committing.
#include "gl_test_main.h"
#include <QDir>
#include <QImage>
#include <QTemporaryDir>
#include <QTextStream>
#include <QtTest>
#include <cstdlib>

#include "screenshot.h"
#include "test_support.h"

using namespace poise;
using namespace poise::gui;

namespace {

constexpr int kWidth = 480, kHeight = 300;
constexpr int kChannelTolerance = 48;     // a pixel "differs" when some channel differs by more than this
constexpr double kMaxDifferingFraction = 0.02;
constexpr double kMaxMeanAbsDifference = 4.0;

QString baselinePath(const QString& scene) {
  return QString::fromStdString(test::sourcePath("tests/widgets/baselines/")) + scene + "-heatmap.png";
}

}  // namespace

class TestRenderBaselines : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  void initTestCase() {
    if (QGuiApplication::platformName() == QLatin1String("offscreen"))
      QSKIP("the offscreen platform cannot host QOpenGLWidget; run under xvfb-run");
    QStandardPaths::setTestModeEnabled(true);
  }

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

    if (qEnvironmentVariable("POISE_UPDATE_BASELINES") == QLatin1String("1")) {
      QDir().mkpath(QFileInfo(baselinePath(scene)).absolutePath());
      QVERIFY(image.save(baselinePath(scene), "PNG"));
      qInfo("wrote %s", qPrintable(baselinePath(scene)));
      return;
    }

    const QImage baseline = QImage(baselinePath(scene)).convertToFormat(QImage::Format_RGB32);
    QVERIFY2(!baseline.isNull(), qPrintable("no baseline " + baselinePath(scene) +
                                            " (generate it with POISE_UPDATE_BASELINES=1)"));
    QCOMPARE(baseline.size(), image.size());
    long long differing = 0;
    double sumAbs = 0;
    for (int y = 0; y < image.height(); ++y) {
      const auto* a = reinterpret_cast<const QRgb*>(image.constScanLine(y));
      const auto* b = reinterpret_cast<const QRgb*>(baseline.constScanLine(y));
      for (int x = 0; x < image.width(); ++x) {
        const int dr = std::abs(qRed(a[x]) - qRed(b[x])), dg = std::abs(qGreen(a[x]) - qGreen(b[x])),
                  db = std::abs(qBlue(a[x]) - qBlue(b[x]));
        sumAbs += dr + dg + db;
        if (std::max({dr, dg, db}) > kChannelTolerance) ++differing;
      }
    }
    const double pixels = double(image.width()) * image.height();
    const double fraction = differing / pixels, mean = sumAbs / (3 * pixels);
    const QString report = QString("%1: %2% of pixels differ by more than %3 (limit %4%), mean absolute difference %5 (limit %6)")
                               .arg(scene)
                               .arg(100 * fraction, 0, 'f', 3)
                               .arg(kChannelTolerance)
                               .arg(100 * kMaxDifferingFraction)
                               .arg(mean, 0, 'f', 3)
                               .arg(kMaxMeanAbsDifference);
    if (fraction > kMaxDifferingFraction || mean > kMaxMeanAbsDifference) {
      image.save(QDir::temp().filePath(scene + "-heatmap-actual.png"), "PNG");
      QFAIL(qPrintable(report + "; the rendering is in " + QDir::temp().filePath(scene + "-heatmap-actual.png")));
    }
    qInfo("%s", qPrintable(report));
  }
};

POISE_GL_TEST_MAIN(TestRenderBaselines)

#include "test_render_baselines.moc"
