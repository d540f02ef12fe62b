#include "screenshot.h"

#include <QAction>
#include <QComboBox>
#include <QCoreApplication>
#include <QElapsedTimer>
#include <QEventLoop>
#include <QFileInfo>
#include <QImage>
#include <QPointer>
#include <QRegularExpression>
#include <QSaveFile>
#include <QSpinBox>
#include <QTextStream>
#include <QTimer>
#include <QWindow>

#include "heatmap_panel.h"
#include "jobs/statics_jobs.h"
#include "main_window.h"
#include "poise/base/diagnostics.h"
#include "scene_document.h"
#include "scene_view.h"

namespace poise::gui {

QSize parseSize(const QString& text) {
  static const QRegularExpression pattern(QStringLiteral("^\\s*(\\d{1,5})\\s*[xX×]\\s*(\\d{1,5})\\s*$"));
  const QRegularExpressionMatch match = pattern.match(text);
  if (!match.hasMatch()) return {};
  const int width = match.captured(1).toInt(), height = match.captured(2).toInt();
  if (width < 16 || height < 16 || width > 16384 || height > 16384) return {};
  return {width, height};
}

namespace {

// process events until the window is on screen (or `ms` have passed)
bool waitForExposure(QWidget& window, int ms) {
  QElapsedTimer timer;
  timer.start();
  while (timer.elapsed() < ms) {
    QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
    if (window.windowHandle() && window.windowHandle()->isExposed()) {
      QCoreApplication::processEvents();  // let pending resizes and layouts settle
      return true;
    }
  }
  return false;
}

// run "Compute robustness" of the heatmap panel with the batch settings and wait for its field
bool computeHeatmap(MainWindow& window, QTextStream& errors) {
  HeatmapPanel* panel = window.heatmapPanel();
  auto* points = panel->findChild<QSpinBox*>(QStringLiteral("heatmapPoints"));
  auto* engine = panel->findChild<QComboBox*>(QStringLiteral("heatmapEngine"));
  const int lp = engine ? engine->findText(QStringLiteral("lp")) : -1;
  if (!points || lp < 0) {
    errors << "poise: the heatmap panel has no 'lp' engine\n";
    return false;
  }
  points->setValue(1024);
  engine->setCurrentIndex(lp);
  panel->compute();
  QPointer<app::RobustnessJob> job = panel->job();
  if (!job) {
    errors << "poise: the robustness computation did not start\n";
    return false;
  }
  // done() is queued from the worker: connecting now cannot miss it
  QEventLoop loop;
  QObject::connect(job.data(), &app::Job::done, &loop, &QEventLoop::quit, Qt::QueuedConnection);
  QTimer::singleShot(600000, &loop, &QEventLoop::quit);
  loop.exec();
  QCoreApplication::processEvents();
  if (!panel->field()) {
    errors << "poise: cannot compute the robustness heatmap"
           << (job && !job->errorText().isEmpty() ? ": " + job->errorText() : QString()) << '\n';
    return false;
  }
  return true;
}

}  // namespace

int takeScreenshot(const ScreenshotRequest& request, QTextStream& errors) {
  MainWindow window;
  QStringList problems;
  QObject::connect(window.sceneView(), &SceneView::problem, &window,
                   [&problems](const QString& text) { problems << text; });

  Diagnostics diagnostics;
  if (!window.document()->load(request.scene, &diagnostics)) {
    errors << "poise: cannot open " << request.scene << ":\n" << QString::fromStdString(diagnostics.format());
    errors.flush();
    return 2;
  }
  if (!diagnostics.empty()) errors << QString::fromStdString(diagnostics.format());
  if (request.cloud) window.findChild<QAction*>(QStringLiteral("actionShowCloud"))->setChecked(true);
  if (request.heatmap && !computeHeatmap(window, errors)) return 1;

  // the image is the 3D view at exactly the requested size; the window grows around it
  window.sceneView()->setFixedSize(request.size);
  window.show();
  if (!waitForExposure(window, 10000)) {
    errors << "poise: the window did not appear on the display within 10 s\n";
    return 1;
  }
  QImage image = window.sceneView()->grabImage();
  const QSize expected = request.size * window.sceneView()->devicePixelRatioF();
  if (image.isNull() || image.size() != expected) {
    errors << "poise: rendering failed (got a " << image.width() << "x" << image.height() << " image, expected "
           << expected.width() << "x" << expected.height() << ")\n";
    return 1;
  }
  if (!problems.isEmpty()) {
    errors << "poise: " << problems.join('\n') << '\n';
    return 1;
  }

  QSaveFile file(request.output);
  if (!file.open(QIODevice::WriteOnly) || !image.convertToFormat(QImage::Format_RGB32).save(&file, "PNG") ||
      !file.commit()) {
    errors << "poise: cannot write " << request.output << ": " << file.errorString() << '\n';
    return 1;
  }
  return 0;
}

}  // namespace poise::gui
