#pragma once
// VtkRenderWidget: VTK rendering inside a Qt6 QOpenGLWidget.
// Debian's VTK 9.1 ships its Qt adapter (QVTKOpenGLNativeWidget) for Qt5 only, so this is Poise's own
// small bridge: a vtkGenericOpenGLRenderWindow renders into this widget's GL context, and Qt mouse
// events drive a vtkGenericRenderWindowInteractor (trackball camera by default).
#include <QOpenGLWidget>
#include <QSurfaceFormat>
#include <memory>

class vtkGenericOpenGLRenderWindow;
class vtkRenderWindowInteractor;

namespace poise::gui {

class VtkRenderWidget : public QOpenGLWidget {
  Q_OBJECT

 public:
  explicit VtkRenderWidget(QWidget* parent = nullptr);
  ~VtkRenderWidget() override;

  /// The surface format VTK needs (OpenGL 3.2 core, 24-bit depth buffer, double buffer; VTK multisamples
  /// in its own framebuffer).
  /// Set it with QSurfaceFormat::setDefaultFormat() before the QApplication is created.
  static QSurfaceFormat defaultFormat();

  /// The render window drawn by this widget; add renderers to it. Owned by the widget.
  vtkGenericOpenGLRenderWindow* renderWindow() const;
  /// The interactor receiving this widget's mouse events (style: trackball camera).
  vtkRenderWindowInteractor* interactor() const;

 protected:
  void initializeGL() override;
  void resizeGL(int width, int height) override;
  void paintGL() override;

  void mousePressEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void mouseDoubleClickEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  void enterEvent(QEnterEvent* event) override;
  void leaveEvent(QEvent* event) override;

 private:
  void releaseGraphics();

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace poise::gui
