#pragma once
// main() of the GL test suites: VTK needs an OpenGL 3.2 core context (set, as poise::gui::run does,
// before the QApplication exists); without any display the suite runs offscreen and skips.
#include <QApplication>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QtTest>

#include "vtk/vtk_render_widget.h"

// in initTestCase(): skip the suite on the offscreen platform (no OpenGL widgets there); test mode on
#define POISE_GL_INIT_TEST_CASE()                                                    \
  do {                                                                               \
    if (QGuiApplication::platformName() == QLatin1String("offscreen"))               \
      QSKIP("the offscreen platform cannot host QOpenGLWidget; run under xvfb-run"); \
    QStandardPaths::setTestModeEnabled(true);                                        \
  } while (false)

#define POISE_GL_TEST_MAIN(TestClass)                                                               \
  int main(int argc, char** argv) {                                                                 \
    if (qEnvironmentVariableIsEmpty("DISPLAY") && qEnvironmentVariableIsEmpty("WAYLAND_DISPLAY") && \
        qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM"))                                             \
      qputenv("QT_QPA_PLATFORM", "offscreen");                                                      \
    QSurfaceFormat::setDefaultFormat(poise::gui::VtkRenderWidget::defaultFormat());                 \
    QApplication app(argc, argv);                                                                   \
    TestClass test;                                                                                 \
    return QTest::qExec(&test, argc, argv);                                                         \
  }
