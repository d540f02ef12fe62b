#include "vtk/vtk_render_widget.h"

#include <vtkCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkNew.h>
#include <vtkObjectFactory.h>
#include <vtkOpenGLState.h>

#include <QMouseEvent>
#include <QOpenGLContext>
#include <QOpenGLExtraFunctions>
#include <QScreen>
#include <QWheelEvent>

namespace poise::gui {

namespace {

// trackball camera without the keyboard shortcuts of vtkInteractorStyle (no 'q' to quit, 'w' wireframe…)
class TrackballCameraStyle : public vtkInteractorStyleTrackballCamera {
 public:
  static TrackballCameraStyle* New();
  vtkTypeMacro(TrackballCameraStyle, vtkInteractorStyleTrackballCamera);
  void OnChar() override {}
  void OnKeyPress() override {}
};
vtkStandardNewMacro(TrackballCameraStyle);

}  // namespace

struct VtkRenderWidget::Impl {
  explicit Impl(VtkRenderWidget* w) : self(w) {}

  // the render window asks for the widget's context instead of owning one
  // (QOpenGLContext::makeCurrent, not QOpenGLWidget::makeCurrent: the latter rebinds the widget's
  // framebuffer behind VTK's back, and VTK would then attach its buffers to it)
  void makeCurrent(vtkObject*, unsigned long, void*) {
    if (QOpenGLContext* context = self->context(); context && QOpenGLContext::currentContext() != context)
      context->makeCurrent(context->surface());
  }
  void isCurrent(vtkObject*, unsigned long, void* callData) {
    *static_cast<bool*>(callData) = self->context() != nullptr && QOpenGLContext::currentContext() == self->context();
  }
  // a frame finished outside paintGL (someone called Render()), or the interactor wants a render
  void frameDone(vtkObject*, unsigned long, void*) {
    if (!inPaint) self->update();
  }

  VtkRenderWidget* self;
  vtkNew<vtkGenericOpenGLRenderWindow> window;
  vtkNew<vtkGenericRenderWindowInteractor> interactor;
  bool inPaint = false;
  bool contextReady = false;
};

VtkRenderWidget::VtkRenderWidget(QWidget* parent) : QOpenGLWidget(parent), impl_(std::make_unique<Impl>(this)) {
  setFocusPolicy(Qt::StrongFocus);
  setMouseTracking(true);
  setUpdateBehavior(QOpenGLWidget::NoPartialUpdate);

  vtkGenericOpenGLRenderWindow* window = impl_->window;
  // VTK renders into its own framebuffer; paintGL() copies it into the widget's (no blit by VTK itself)
  window->SetReadyForRendering(false);
  window->SetFrameBlitModeToNoBlit();
  window->SetMultiSamples(4);

  window->AddObserver(vtkCommand::WindowMakeCurrentEvent, impl_.get(), &Impl::makeCurrent);
  window->AddObserver(vtkCommand::WindowIsCurrentEvent, impl_.get(), &Impl::isCurrent);
  window->AddObserver(vtkCommand::WindowFrameEvent, impl_.get(), &Impl::frameDone);

  // the interactor never renders itself: it asks for a repaint and paintGL() renders
  vtkGenericRenderWindowInteractor* interactor = impl_->interactor;
  interactor->SetRenderWindow(window);
  interactor->EnableRenderOff();
  interactor->AddObserver(vtkCommand::RenderEvent, impl_.get(), &Impl::frameDone);
  vtkNew<TrackballCameraStyle> style;
  interactor->SetInteractorStyle(style);
  interactor->Initialize();
}

VtkRenderWidget::~VtkRenderWidget() {
  // ~QOpenGLWidget destroys the context after this object is gone: drop the connection first
  if (QOpenGLContext* c = context()) disconnect(c, &QOpenGLContext::aboutToBeDestroyed, this, nullptr);
  makeCurrent();
  releaseGraphics();
  doneCurrent();
  impl_->window->RemoveAllObservers();  // they point at this widget
  impl_->interactor->RemoveAllObservers();
}

QSurfaceFormat VtkRenderWidget::defaultFormat() {
  QSurfaceFormat format;
  format.setRenderableType(QSurfaceFormat::OpenGL);
  format.setVersion(3, 2);
  format.setProfile(QSurfaceFormat::CoreProfile);
  format.setSwapBehavior(QSurfaceFormat::DoubleBuffer);
  format.setRedBufferSize(8);
  format.setGreenBufferSize(8);
  format.setBlueBufferSize(8);
  format.setAlphaBufferSize(8);
  format.setDepthBufferSize(24);
  format.setStencilBufferSize(0);
  format.setSamples(0);  // VTK multisamples in its own framebuffer
  return format;
}

vtkGenericOpenGLRenderWindow* VtkRenderWidget::renderWindow() const { return impl_->window; }

vtkRenderWindowInteractor* VtkRenderWidget::interactor() const { return impl_->interactor; }

void VtkRenderWidget::initializeGL() {
  // Qt leaves its own GL state behind: VTK's state cache starts from what is really set
  vtkOpenGLState* state = impl_->window->GetState();
  state->Reset();
  state->vtkglDepthFunc(GL_LEQUAL);  // Qt defaults to GL_LESS, VTK expects GL_LEQUAL

  impl_->window->SetForceMaximumHardwareLineWidth(1);  // wide lines by shader (core profile)
  impl_->window->SetReadyForRendering(true);
  impl_->window->SetOwnContext(false);
  impl_->window->OpenGLInitContext();
  impl_->contextReady = true;

  connect(context(), &QOpenGLContext::aboutToBeDestroyed, this, &VtkRenderWidget::releaseGraphics,
          static_cast<Qt::ConnectionType>(Qt::DirectConnection | Qt::UniqueConnection));
  resizeGL(width(), height());
}

void VtkRenderWidget::resizeGL(int width, int height) {
  const double dpr = devicePixelRatioF();
  impl_->interactor->UpdateSize(qRound(width * dpr), qRound(height * dpr));  // also sizes the window
  impl_->window->SetDPI(qRound(72 * dpr));
  if (QScreen* s = screen()) {
    const QSize screenSize = s->size() * dpr;
    impl_->window->SetScreenSize(screenSize.width(), screenSize.height());
  }
}

void VtkRenderWidget::paintGL() {
  if (!impl_->contextReady) return;
  vtkGenericOpenGLRenderWindow* window = impl_->window;
  vtkOpenGLState* state = window->GetState();
  state->Reset();
  state->Push();
  state->vtkglDepthFunc(GL_LEQUAL);
  impl_->inPaint = true;
  window->Render();
  impl_->inPaint = false;
  makeCurrent();  // context and the widget's framebuffer, whatever the render left current

  // copy VTK's (multisample-resolved) display framebuffer into the widget's framebuffer
  QOpenGLExtraFunctions* f = context()->extraFunctions();
  f->glBindFramebuffer(GL_DRAW_FRAMEBUFFER, defaultFramebufferObject());
  const GLenum drawBuffer = GL_COLOR_ATTACHMENT0;
  f->glDrawBuffers(1, &drawBuffer);
  const bool scissor = f->glIsEnabled(GL_SCISSOR_TEST);
  if (scissor) {
    state->vtkglDisable(GL_SCISSOR_TEST);
    f->glDisable(GL_SCISSOR_TEST);
  }
  const int* size = window->GetSize();
  window->BlitDisplayFramebuffer(0, 0, 0, size[0], size[1], 0, 0, size[0], size[1], GL_COLOR_BUFFER_BIT, GL_NEAREST);

  // opaque alpha, otherwise Mesa composes the widget with whatever lies behind it
  GLboolean mask[4];
  f->glGetBooleanv(GL_COLOR_WRITEMASK, mask);
  GLfloat clear[4];
  f->glGetFloatv(GL_COLOR_CLEAR_VALUE, clear);
  f->glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_TRUE);
  f->glClearColor(0, 0, 0, 1);
  f->glViewport(0, 0, size[0], size[1]);
  f->glClear(GL_COLOR_BUFFER_BIT);
  f->glColorMask(mask[0], mask[1], mask[2], mask[3]);
  f->glClearColor(clear[0], clear[1], clear[2], clear[3]);

  if (scissor) {
    state->vtkglEnable(GL_SCISSOR_TEST);
    f->glEnable(GL_SCISSOR_TEST);
  }
  state->Pop();
}

void VtkRenderWidget::releaseGraphics() {
  if (!impl_->contextReady) return;
  impl_->contextReady = false;
  impl_->window->Finalize();  // releases VTK's GL resources while the context is current
  impl_->window->SetReadyForRendering(false);
}

namespace {

// set position and modifiers on the interactor (VTK's y axis points up)
void setEventInformation(vtkRenderWindowInteractor* interactor, const QPointF& position, double dpr,
                         Qt::KeyboardModifiers modifiers, int repeat = 0) {
  interactor->SetEventInformationFlipY(qRound(position.x() * dpr), qRound(position.y() * dpr),
                                       (modifiers & Qt::ControlModifier) ? 1 : 0,
                                       (modifiers & Qt::ShiftModifier) ? 1 : 0, 0, repeat);
  interactor->SetAltKey((modifiers & Qt::AltModifier) ? 1 : 0);
}

unsigned long pressEvent(Qt::MouseButton button) {
  switch (button) {
    case Qt::LeftButton:
      return vtkCommand::LeftButtonPressEvent;
    case Qt::MiddleButton:
      return vtkCommand::MiddleButtonPressEvent;
    case Qt::RightButton:
      return vtkCommand::RightButtonPressEvent;
    default:
      return vtkCommand::NoEvent;
  }
}

unsigned long releaseEvent(Qt::MouseButton button) {
  switch (button) {
    case Qt::LeftButton:
      return vtkCommand::LeftButtonReleaseEvent;
    case Qt::MiddleButton:
      return vtkCommand::MiddleButtonReleaseEvent;
    case Qt::RightButton:
      return vtkCommand::RightButtonReleaseEvent;
    default:
      return vtkCommand::NoEvent;
  }
}

}  // namespace

void VtkRenderWidget::mousePressEvent(QMouseEvent* event) {
  const unsigned long id = pressEvent(event->button());
  if (id == vtkCommand::NoEvent) return QOpenGLWidget::mousePressEvent(event);
  setEventInformation(impl_->interactor, event->position(), devicePixelRatioF(), event->modifiers());
  impl_->interactor->InvokeEvent(id, event);
  event->accept();
}

void VtkRenderWidget::mouseDoubleClickEvent(QMouseEvent* event) {
  const unsigned long id = pressEvent(event->button());
  if (id == vtkCommand::NoEvent) return QOpenGLWidget::mouseDoubleClickEvent(event);
  setEventInformation(impl_->interactor, event->position(), devicePixelRatioF(), event->modifiers(), 1);
  impl_->interactor->InvokeEvent(id, event);
  event->accept();
}

void VtkRenderWidget::mouseReleaseEvent(QMouseEvent* event) {
  const unsigned long id = releaseEvent(event->button());
  if (id == vtkCommand::NoEvent) return QOpenGLWidget::mouseReleaseEvent(event);
  setEventInformation(impl_->interactor, event->position(), devicePixelRatioF(), event->modifiers());
  impl_->interactor->InvokeEvent(id, event);
  event->accept();
}

void VtkRenderWidget::mouseMoveEvent(QMouseEvent* event) {
  setEventInformation(impl_->interactor, event->position(), devicePixelRatioF(), event->modifiers());
  impl_->interactor->InvokeEvent(vtkCommand::MouseMoveEvent, event);
  event->accept();
}

void VtkRenderWidget::wheelEvent(QWheelEvent* event) {
  const int delta = event->angleDelta().y();
  if (delta == 0) return QOpenGLWidget::wheelEvent(event);
  setEventInformation(impl_->interactor, event->position(), devicePixelRatioF(), event->modifiers());
  impl_->interactor->InvokeEvent(delta > 0 ? vtkCommand::MouseWheelForwardEvent : vtkCommand::MouseWheelBackwardEvent,
                                 event);
  event->accept();
}

void VtkRenderWidget::enterEvent(QEnterEvent* event) {
  setEventInformation(impl_->interactor, event->position(), devicePixelRatioF(), event->modifiers());
  impl_->interactor->InvokeEvent(vtkCommand::EnterEvent, event);
  QOpenGLWidget::enterEvent(event);
}

void VtkRenderWidget::leaveEvent(QEvent* event) {
  impl_->interactor->InvokeEvent(vtkCommand::LeaveEvent, event);
  QOpenGLWidget::leaveEvent(event);
}

}  // namespace poise::gui
