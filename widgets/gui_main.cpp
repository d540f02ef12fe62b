#include "gui_main.h"

#include <QAction>
#include <QApplication>
#include <QCommandLineParser>
#include <QSurfaceFormat>
#include <QTextStream>
#include <cstdio>
#include <cstdlib>

#include "file_actions.h"
#include "main_window.h"
#include "poise/version.h"
#include "screenshot.h"
#include "vtk/vtk_render_widget.h"

namespace poise::gui {

namespace {

// QApplication aborts without a display; say what to do instead
bool haveDisplay() {
  const auto set = [](const char* name) { return std::getenv(name) && *std::getenv(name); };
  return set("QT_QPA_PLATFORM") || set("DISPLAY") || set("WAYLAND_DISPLAY");
}

}  // namespace

int run(int argc, char** argv) {
  QTextStream errors(stderr);
  if (!haveDisplay()) {
    errors << "poise: no display (DISPLAY is not set). Run under a display or `xvfb-run -a poise ...`;\n"
              "       for headless commands use `poise --no-gui <command>`.\n";
    return 1;
  }

  // VTK needs an OpenGL 3.2 core context: the default format must be set before QApplication exists
  QSurfaceFormat::setDefaultFormat(VtkRenderWidget::defaultFormat());
  QApplication app(argc, argv);
  QCoreApplication::setOrganizationName(QStringLiteral("Poise"));
  QCoreApplication::setApplicationName(QStringLiteral("poise"));
  QCoreApplication::setApplicationVersion(QString::fromLatin1(kVersion));
  QGuiApplication::setApplicationDisplayName(QStringLiteral("Poise"));
  QGuiApplication::setDesktopFileName(QStringLiteral("poise"));

  QCommandLineParser parser;
  parser.setApplicationDescription(QStringLiteral("Poise workbench: stable object placement planning."));
  parser.addPositionalArgument(QStringLiteral("scene"), QStringLiteral("Scene file to open (.json)."),
                               QStringLiteral("[scene.json]"));
  const QCommandLineOption screenshot(QStringLiteral("screenshot"),
                                      QStringLiteral("Render the scene, write the 3D view to <png> and exit."),
                                      QStringLiteral("png"));
  const QCommandLineOption size(QStringLiteral("size"),
                                QStringLiteral("Size of the 3D view (screenshot) or of the window, e.g. 1280x800."),
                                QStringLiteral("WxH"));
  const QCommandLineOption cloud(QStringLiteral("cloud"), QStringLiteral("Show the surface cloud."));
  const QCommandLineOption heatmap(
      QStringLiteral("heatmap"),
      QStringLiteral("With --screenshot: compute the robustness heatmap (1,024 points, seed 0, "
                     "engine lp) and colour the view with it, as Compute robustness does."));
  parser.addOptions({screenshot, size, cloud, heatmap});
  const QCommandLineOption help = parser.addHelpOption();

  auto usageError = [&](const QString& message) {
    errors << "poise: " << message << "\n\n" << parser.helpText();
    return 2;
  };
  if (!parser.parse(QCoreApplication::arguments())) return usageError(parser.errorText());
  if (parser.isSet(help)) {
    QTextStream(stdout) << parser.helpText();
    return 0;
  }
  const QStringList positional = parser.positionalArguments();
  if (positional.size() > 1)
    return usageError(QStringLiteral("expected at most one scene file, got %1").arg(positional.size()));
  const QString scene = positional.value(0);
  QSize requestedSize;
  if (parser.isSet(size)) {
    requestedSize = parseSize(parser.value(size));
    if (!requestedSize.isValid())
      return usageError(
          QStringLiteral("--size expects WIDTHxHEIGHT in pixels (16 to 16384 each), got '%1'").arg(parser.value(size)));
  }
  if (QGuiApplication::platformName() == QLatin1String("offscreen")) {
    errors << "poise: the 3D view needs a real display; the 'offscreen' Qt platform cannot host OpenGL widgets.\n"
              "       Unset QT_QPA_PLATFORM or run under `xvfb-run -a`.\n";
    return 1;
  }

  if (parser.isSet(screenshot)) {
    if (scene.isEmpty()) return usageError(QStringLiteral("--screenshot needs a scene file"));
    ScreenshotRequest request;
    request.scene = scene;
    request.output = parser.value(screenshot);
    if (requestedSize.isValid()) request.size = requestedSize;
    request.cloud = parser.isSet(cloud);
    request.heatmap = parser.isSet(heatmap);
    return takeScreenshot(request, errors);
  }

  MainWindow window;
  if (requestedSize.isValid()) window.resize(requestedSize);
  window.show();
  if (parser.isSet(cloud)) window.findChild<QAction*>(QStringLiteral("actionShowCloud"))->setChecked(true);
  if (!scene.isEmpty()) window.fileActions()->openFile(scene);
  window.offerRecovery();  // unsaved work of a session that did not close normally
  return app.exec();
}

}  // namespace poise::gui
