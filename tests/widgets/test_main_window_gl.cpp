// The main window with VTK rendering in a QOpenGLWidget: a benchmark scene renders (not blank, body
// colours present), the surface cloud and the tree selection show up, the mouse moves the camera, a
// malformed file shows its diagnostics and keeps the scene, and the batch screenshot mode writes a PNG.
// GL: needs an X server (xvfb-run); skipped on the offscreen platform, which cannot host QOpenGLWidget.
#include <QAction>
#include <QApplication>
#include <QMessageBox>
#include <QProcess>
#include <QSet>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QTemporaryDir>
#include <QTimer>
#include <QTreeView>
#include <QtTest>
#include <cmath>
#include "gl_test_main.h"

#include "file_actions.h"
#include "main_window.h"
#include "poise/cloud/point_cloud.h"
#include "poise/scene/scene_io.h"
#include "scene_document.h"
#include "scene_tree_model.h"
#include "scene_view.h"
#include "screenshot.h"
#include "test_support.h"
#include "vtk/vtk_render_widget.h"

using namespace poise::gui;

namespace {

QString scenePath(const char* name) {
  return QString::fromStdString(poise::test::sourcePath(std::string("scenes/") + name));
}

int distinctColours(const QImage& image) {
  QSet<QRgb> colours;
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x) colours.insert(image.pixel(x, y) & 0xffffff);
  return colours.size();
}

// fraction of pixels showing `colour` under some lighting: p ≈ s·c with s in [0.3, 1.3], per channel
// within 0.04 (so a lit or shaded face of a body counts, the background and other hues do not)
double fractionOfShades(const QImage& image, const QColor& colour) {
  const double c[3] = {colour.redF(), colour.greenF(), colour.blueF()};
  const double cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
  long count = 0;
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      const QRgb rgb = image.pixel(x, y);
      const double p[3] = {qRed(rgb) / 255.0, qGreen(rgb) / 255.0, qBlue(rgb) / 255.0};
      const double s = (p[0] * c[0] + p[1] * c[1] + p[2] * c[2]) / cc;
      if (s < 0.3 || s > 1.3) continue;
      if (std::abs(p[0] - s * c[0]) < 0.04 && std::abs(p[1] - s * c[1]) < 0.04 && std::abs(p[2] - s * c[2]) < 0.04)
        ++count;
    }
  }
  return double(count) / (double(image.width()) * image.height());
}

// fraction of pixels close to `colour` itself (unlit props: highlight edges)
double fractionNear(const QImage& image, const QColor& colour, int tolerance) {
  long count = 0;
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x) {
      const QRgb p = image.pixel(x, y);
      if (std::abs(qRed(p) - colour.red()) <= tolerance && std::abs(qGreen(p) - colour.green()) <= tolerance &&
          std::abs(qBlue(p) - colour.blue()) <= tolerance)
        ++count;
    }
  return double(count) / (double(image.width()) * image.height());
}

void sendMouse(QWidget* widget, QEvent::Type type, QPoint at, Qt::MouseButton button, Qt::MouseButtons buttons) {
  QMouseEvent event(type, QPointF(at), widget->mapToGlobal(QPointF(at)), button, buttons, Qt::NoModifier);
  QCoreApplication::sendEvent(widget, &event);
}

}  // namespace

class TestMainWindowGl : public QObject {
  Q_OBJECT

 private:
  std::unique_ptr<MainWindow> window_;
  SceneView* view_ = nullptr;

 private Q_SLOTS:
  void initTestCase() {
    if (QGuiApplication::platformName() == QLatin1String("offscreen"))
      QSKIP("the offscreen platform cannot host a QOpenGLWidget: run under xvfb-run");
    QStandardPaths::setTestModeEnabled(true);  // recent files go to a test settings file
    QCoreApplication::setOrganizationName(QStringLiteral("PoiseTest"));
    QCoreApplication::setApplicationName(QStringLiteral("test_main_window_gl"));
  }

  void init() {
    window_ = std::make_unique<MainWindow>();
    window_->resize(1100, 700);
    window_->show();
    QVERIFY(QTest::qWaitForWindowExposed(window_.get()));
    view_ = window_->findChild<SceneView*>(QStringLiteral("sceneView"));
    QVERIFY(view_);
    QVERIFY(window_->fileActions()->openFile(scenePath("table.json")));
  }

  void cleanup() {
    view_ = nullptr;
    window_.reset();
  }

  void rendersTheScene() {
    QCOMPARE(view_->bodyCount(), 4);
    const QImage image = view_->grabImage();
    QCOMPARE(image.size(), view_->size() * view_->devicePixelRatioF());
    QVERIFY2(distinctColours(image) > 200, qPrintable(QString::number(distinctColours(image))));

    // the table top (body 3) is drawn in its colour over a good part of the view, and so is the ground
    const double top = fractionOfShades(image, view_->bodyColor(3));
    QVERIFY2(top > 0.08, qPrintable(QString("top covers %1").arg(top)));
    const double ground = fractionOfShades(image, view_->bodyColor(0));
    QVERIFY2(ground > 0.1, qPrintable(QString("ground covers %1").arg(ground)));
    // the ground is drawn darker than its file colour (fixed bodies are shaded down)
    const Eigen::Vector3d& groundRgb = window_->document()->scene().bodies[0].color;
    QVERIFY(window_->document()->scene().bodies[0].fixed);
    QVERIFY(view_->bodyColor(0).lightnessF() <
            QColor::fromRgbF(float(groundRgb.x()), float(groundRgb.y()), float(groundRgb.z())).lightnessF());
    // the top rows are background, not a body
    const QImage sky = image.copy(0, 0, image.width(), image.height() / 20);
    QVERIFY(fractionOfShades(sky, view_->bodyColor(3)) < 0.01);
  }

  void treeListsTheBodies() {
    auto* tree = window_->findChild<QTreeView*>(QStringLiteral("sceneTree"));
    QVERIFY(tree);
    QAbstractItemModel* model = tree->model();
    QCOMPARE(model->rowCount(), 4);
    QCOMPARE(model->index(0, 0).data().toString(), QStringLiteral("ground"));
    QCOMPARE(model->index(3, 0).data().toString(), QStringLiteral("top"));
    QCOMPARE(model->index(1, SceneTreeModel::MassColumn).data().toString(), QStringLiteral("1 kg"));
  }

  void selectingABodyHighlightsIt() {
    auto* tree = window_->findChild<QTreeView*>(QStringLiteral("sceneTree"));
    const QColor highlight = QColor::fromRgbF(1.0f, 0.78f, 0.0f);
    QVERIFY(fractionNear(view_->grabImage(), highlight, 10) < 0.0005);
    tree->setCurrentIndex(tree->model()->index(3, 0));
    QVERIFY(fractionNear(view_->grabImage(), highlight, 10) > 0.002);
    tree->setCurrentIndex(QModelIndex());
    QVERIFY(fractionNear(view_->grabImage(), highlight, 10) < 0.0005);
  }

  void cloudActionDrawsTheSurfaceCloud() {
    auto* cloud = window_->findChild<QAction*>(QStringLiteral("actionShowCloud"));
    auto* normals = window_->findChild<QAction*>(QStringLiteral("actionShowCloudNormals"));
    QVERIFY(cloud && normals);
    QVERIFY(cloud->isCheckable() && !cloud->isChecked());
    QVERIFY(!normals->isEnabled());
    QVERIFY(!view_->cloud());
    const double before = fractionOfShades(view_->grabImage(), SceneView::cloudColor());

    cloud->trigger();
    QVERIFY(view_->isCloudVisible());
    QVERIFY(normals->isEnabled());
    const poise::PointCloud* shown = view_->cloud();
    QVERIFY(shown);
    QCOMPARE(shown->size(), std::size_t(1024));
    for (int body : shown->bodyIds) QVERIFY(body >= 1 && body <= 3);  // movable bodies only
    // same sampling as the core call with 1,024 points and seed 0
    const auto expected = poise::sampleSurfaceCloud(poise::makeSceneGeometry(window_->document()->scene()),
                                                    poise::CloudOptions{1024, 0, true});
    QVERIFY(*shown == expected);
    const QImage withCloud = view_->grabImage();
    const double after = fractionOfShades(withCloud, SceneView::cloudColor());
    QVERIFY2(after > before + 0.003, qPrintable(QString("cloud pixels %1 -> %2").arg(before).arg(after)));

    normals->trigger();
    QVERIFY(view_->areCloudNormalsVisible());
    QVERIFY(view_->grabImage() != withCloud);

    cloud->trigger();
    QVERIFY(!view_->cloud());
    QVERIFY(fractionOfShades(view_->grabImage(), SceneView::cloudColor()) < before + 0.001);
  }

  void mouseMovesTheCamera() {
    QWidget* gl = view_->renderWidget();
    const QImage before = view_->grabImage();
    const QPoint centre = gl->rect().center();
    sendMouse(gl, QEvent::MouseButtonPress, centre, Qt::LeftButton, Qt::LeftButton);
    for (int step = 1; step <= 10; ++step)
      sendMouse(gl, QEvent::MouseMove, centre + QPoint(12 * step, 3 * step), Qt::NoButton, Qt::LeftButton);
    sendMouse(gl, QEvent::MouseButtonRelease, centre + QPoint(120, 30), Qt::LeftButton, Qt::NoButton);
    const QImage rotated = view_->grabImage();
    QVERIFY(rotated != before);

    QWheelEvent wheel(QPointF(centre), gl->mapToGlobal(QPointF(centre)), QPoint(), QPoint(0, 120), Qt::NoButton,
                      Qt::NoModifier, Qt::NoScrollPhase, false);
    QCoreApplication::sendEvent(gl, &wheel);
    QVERIFY(view_->grabImage() != rotated);

    // Reset Camera brings back the initial framing
    window_->findChild<QAction*>(QStringLiteral("actionResetCamera"))->trigger();
    QCOMPARE(view_->grabImage(), before);
  }

  void malformedFileShowsDiagnosticsAndKeepsTheScene() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    QFile table(scenePath("table.json"));
    QVERIFY(table.open(QIODevice::ReadOnly));
    QByteArray text = table.readAll();
    text.replace("\"mass\": 1,", "\"mass\": -1,");
    const std::string bad = poise::test::writeText(dir, "bad.json", text.toStdString());

    QString shown;
    QTimer closer;
    connect(&closer, &QTimer::timeout, this, [&] {
      if (auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget());
          box && box->objectName() == QLatin1String("loadErrorBox")) {
        shown = box->text() + '\n' + box->informativeText();
        box->accept();
      }
    });
    closer.start(20);
    QVERIFY(!window_->fileActions()->openFile(QString::fromStdString(bad)));
    closer.stop();

    QVERIFY2(shown.contains("bad.json: /bodies/1/mass"), qPrintable(shown));
    QCOMPARE(QString::fromStdString(window_->document()->scene().name), QStringLiteral("table"));
    QCOMPARE(window_->document()->displayName(), QStringLiteral("table.json"));
    QCOMPARE(window_->sceneTree()->model()->rowCount(), 4);
    QCOMPARE(view_->bodyCount(), 4);
  }

  void screenshotModeWritesThePng() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    QString errorText;
    QTextStream errors(&errorText);
    ScreenshotRequest request;
    request.scene = scenePath("cantilever.json");
    request.output = dir.filePath("cantilever.png");
    request.size = QSize(640, 400);
    QCOMPARE(takeScreenshot(request, errors), 0);
    const QImage image(request.output);
    QCOMPARE(image.size(), QSize(640, 400));
    QVERIFY(distinctColours(image) > 200);
    const auto cantilever = poise::loadScene(request.scene.toStdString());
    QVERIFY(cantilever.ok());
    const int beam = cantilever.value->findBody("beam");
    QVERIFY(beam >= 0);
    const Eigen::Vector3d& rgb = cantilever.value->bodies[std::size_t(beam)].color;
    QVERIFY(fractionOfShades(image, QColor::fromRgbF(float(rgb.x()), float(rgb.y()), float(rgb.z()))) > 0.03);
    QCOMPARE(QDir(dir.path()).entryList(QDir::Files), QStringList{"cantilever.png"});  // no temporary left

    request.cloud = true;
    request.output = dir.filePath("cantilever-cloud.png");
    QCOMPARE(takeScreenshot(request, errors), 0);
    QVERIFY(fractionOfShades(QImage(request.output), SceneView::cloudColor()) > 0.003);
  }

  void screenshotOfABadSceneExitsWithTwo() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const std::string bad = poise::test::writeText(dir, "bad.json", "{\"format\": \"poise-scene\", \"version\": 1,");
    QString errorText;
    QTextStream errors(&errorText);
    ScreenshotRequest request;
    request.scene = QString::fromStdString(bad);
    request.output = dir.filePath("out.png");
    QCOMPARE(takeScreenshot(request, errors), 2);
    errors.flush();
    QVERIFY2(errorText.contains("bad.json"), qPrintable(errorText));
    QVERIFY(!QFileInfo::exists(request.output));

    request.scene = scenePath("table.json");
    request.output = "/nonexistent-folder-for-poise-tests/out.png";
    QCOMPARE(takeScreenshot(request, errors), 1);
  }

  void parseSizeAcceptsWidthByHeight() {
    QCOMPARE(parseSize("1280x800"), QSize(1280, 800));
    QCOMPARE(parseSize(" 64X48 "), QSize(64, 48));
    QVERIFY(!parseSize("1280").isValid());
    QVERIFY(!parseSize("8x8").isValid());
    QVERIFY(!parseSize("-5x100").isValid());
  }

  void executableScreenshotExitCodes() {
    const QString binary = qEnvironmentVariable("POISE_BINARY");
    if (binary.isEmpty() || !QFileInfo::exists(binary)) QSKIP("POISE_BINARY not set (run through ctest)");
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    auto run = [&](const QStringList& args, QString* err = nullptr) {
      QProcess p;
      p.start(binary, args);
      if (!p.waitForFinished(120000)) return -1;
      if (err) *err = QString::fromLocal8Bit(p.readAllStandardError());
      return p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1;
    };
    const QString out = dir.filePath("shelf.png");
    QCOMPARE(run({scenePath("shelf.json"), "--screenshot", out, "--size", "320x200"}), 0);
    QCOMPARE(QImage(out).size(), QSize(320, 200));

    QString err;
    QCOMPARE(run({scenePath("shelf.json"), "--screenshot", out, "--size", "huge"}, &err), 2);
    QVERIFY2(err.contains("--size"), qPrintable(err));
    const std::string bad = poise::test::writeText(dir, "bad.json", "[]");
    QCOMPARE(run({QString::fromStdString(bad), "--screenshot", dir.filePath("bad.png")}, &err), 2);
    QVERIFY2(err.contains("bad.json"), qPrintable(err));
    QVERIFY(!QFileInfo::exists(dir.filePath("bad.png")));
    QCOMPARE(run({"--screenshot", dir.filePath("none.png")}, &err), 2);
  }
};

POISE_GL_TEST_MAIN(TestMainWindowGl)

#include "test_main_window_gl.moc"
