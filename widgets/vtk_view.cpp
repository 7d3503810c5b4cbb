#include "widgets/vtk_view.hpp"

#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkOpenGLState.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>

#include <QMouseEvent>
#include <QOpenGLContext>
#include <QOpenGLFunctions>
#include <QSurfaceFormat>
#include <QWheelEvent>

namespace drawerbench::widgets {

struct VtkView::Impl {
  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window =
      vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
  vtkSmartPointer<vtkGenericRenderWindowInteractor> interactor =
      vtkSmartPointer<vtkGenericRenderWindowInteractor>::New();
  vtkSmartPointer<vtkRenderer> renderer = vtkSmartPointer<vtkRenderer>::New();
  vtkSmartPointer<vtkCallbackCommand> window_events = vtkSmartPointer<vtkCallbackCommand>::New();
  vtkSmartPointer<vtkCallbackCommand> render_request = vtkSmartPointer<vtkCallbackCommand>::New();
  int wheel_accumulator = 0;
};

namespace {

// VTK asks its host window to make the context current / whether it is current.
void on_window_event(vtkObject*, unsigned long event_id, void* client_data, void* call_data) {
  auto* view = static_cast<VtkView*>(client_data);
  QOpenGLContext* ctx = view->context();
  switch (event_id) {
    case vtkCommand::WindowMakeCurrentEvent:
      // Not QOpenGLWidget::makeCurrent(): that rebinds the widget's framebuffer behind VTK's
      // back (all-black image, GL_INVALID_FRAMEBUFFER_OPERATION).
      if (ctx) ctx->makeCurrent(ctx->surface());
      break;
    case vtkCommand::WindowIsCurrentEvent:
      *static_cast<bool*>(call_data) = ctx && QOpenGLContext::currentContext() == ctx;
      break;
    case vtkCommand::WindowSupportsOpenGLEvent:
    case vtkCommand::WindowIsDirectEvent:
      *static_cast<int*>(call_data) = 1;
      break;
    default:
      break;
  }
}

void on_render_request(vtkObject*, unsigned long, void* client_data, void*) {
  static_cast<VtkView*>(client_data)->update();
}

}  // namespace

VtkView::VtkView(QWidget* parent) : QOpenGLWidget(parent), impl_(std::make_unique<Impl>()) {
  auto& d = *impl_;
  d.window->AddRenderer(d.renderer);
  d.window->SetReadyForRendering(false);  // no GL context until initializeGL
  d.window->SetFrameBlitModeToNoBlit();   // we blit into Qt's framebuffer ourselves
  d.interactor->SetRenderWindow(d.window);
  d.interactor->EnableRenderOff();  // interactor renders through update(), never directly
  auto style = vtkSmartPointer<vtkInteractorStyleTrackballCamera>::New();
  d.interactor->SetInteractorStyle(style);

  d.window_events->SetClientData(this);
  d.window_events->SetCallback(on_window_event);
  for (auto event : {vtkCommand::WindowMakeCurrentEvent, vtkCommand::WindowIsCurrentEvent,
                     vtkCommand::WindowSupportsOpenGLEvent, vtkCommand::WindowIsDirectEvent}) {
    d.window->AddObserver(event, d.window_events);
  }
  d.render_request->SetClientData(this);
  d.render_request->SetCallback(on_render_request);
  d.interactor->AddObserver(vtkCommand::RenderEvent, d.render_request);

  setFocusPolicy(Qt::StrongFocus);
  setMouseTracking(false);
}

VtkView::~VtkView() {
  // Release VTK's GL resources while our context still exists, and stop listening for its
  // destruction: QOpenGLWidget's destructor destroys the context after impl_ is gone.
  if (QOpenGLContext* ctx = context()) {
    disconnect(ctx, &QOpenGLContext::aboutToBeDestroyed, this, nullptr);
    makeCurrent();
    impl_->window->Finalize();
    doneCurrent();
  }
}

void VtkView::configure_default_surface_format() {
  QSurfaceFormat format;
  format.setRenderableType(QSurfaceFormat::OpenGL);
  format.setVersion(3, 2);
  format.setProfile(QSurfaceFormat::CoreProfile);
  format.setDepthBufferSize(24);
  format.setStencilBufferSize(8);
  format.setSamples(0);
  // Not forward-compatible (Qt asks GLX for a forward-compatible core context unless told
  // otherwise): there glLineWidth > 1 fails and every VTK line is 1 px wide.
  format.setOption(QSurfaceFormat::DeprecatedFunctions);
  QSurfaceFormat::setDefaultFormat(format);
}

vtkRenderer* VtkView::renderer() const { return impl_->renderer; }

vtkGenericOpenGLRenderWindow* VtkView::render_window() const { return impl_->window; }

void VtkView::request_render() { update(); }

void VtkView::initializeGL() {
  auto& d = *impl_;
  d.window->SetOwnContext(false);
  d.window->SetReadyForRendering(true);
  d.window->OpenGLInitContext();
  connect(
      context(), &QOpenGLContext::aboutToBeDestroyed, this,
      [this] {
        makeCurrent();
        impl_->window->Finalize();
        impl_->window->SetReadyForRendering(false);
      },
      Qt::DirectConnection);
}

void VtkView::resizeGL(int width, int height) {
  auto& d = *impl_;
  const double ratio = devicePixelRatioF();
  const int w = static_cast<int>(width * ratio + 0.5);
  const int h = static_cast<int>(height * ratio + 0.5);
  d.window->SetSize(w, h);
  d.window->SetDPI(static_cast<int>(72 * ratio));
  d.interactor->UpdateSize(w, h);
}

void VtkView::paintGL() {
  auto& d = *impl_;
  vtkOpenGLState* state = d.window->GetState();
  state->Reset();  // Qt changed GL state since VTK's last frame
  state->Push();
  state->vtkglDepthFunc(GL_LEQUAL);  // Qt's default is GL_LESS
  d.window->Render();
  state->Pop();

  // Copy VTK's display framebuffer into the widget's framebuffer.
  context()->makeCurrent(context()->surface());
  QOpenGLFunctions* gl = context()->functions();
  gl->glBindFramebuffer(GL_DRAW_FRAMEBUFFER, defaultFramebufferObject());
  d.window->BlitDisplayFramebuffer();
  // Opaque alpha: Mesa otherwise blends the widget with what lies behind it.
  gl->glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_TRUE);
  gl->glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
  gl->glClear(GL_COLOR_BUFFER_BIT);
  gl->glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  state->Reset();
}

namespace {

void forward_position(vtkGenericRenderWindowInteractor* interactor, const QWidget* w,
                      const QPointF& pos, Qt::KeyboardModifiers mods) {
  const double ratio = w->devicePixelRatioF();
  interactor->SetEventInformationFlipY(
      static_cast<int>(pos.x() * ratio), static_cast<int>(pos.y() * ratio),
      (mods & Qt::ControlModifier) ? 1 : 0, (mods & Qt::ShiftModifier) ? 1 : 0);
}

}  // namespace

namespace {

// The VTK event for pressing or releasing a Qt mouse button (0 for buttons VTK does not use).
unsigned long vtk_button_event(Qt::MouseButton button, bool press) {
  switch (button) {
    case Qt::LeftButton:
      return press ? vtkCommand::LeftButtonPressEvent : vtkCommand::LeftButtonReleaseEvent;
    case Qt::MiddleButton:
      return press ? vtkCommand::MiddleButtonPressEvent : vtkCommand::MiddleButtonReleaseEvent;
    case Qt::RightButton:
      return press ? vtkCommand::RightButtonPressEvent : vtkCommand::RightButtonReleaseEvent;
    default:
      return 0;
  }
}

}  // namespace

void VtkView::mousePressEvent(QMouseEvent* event) {
  forward_position(impl_->interactor, this, event->position(), event->modifiers());
  if (const unsigned long id = vtk_button_event(event->button(), true)) {
    impl_->interactor->InvokeEvent(id);
  }
}

void VtkView::mouseReleaseEvent(QMouseEvent* event) {
  forward_position(impl_->interactor, this, event->position(), event->modifiers());
  if (const unsigned long id = vtk_button_event(event->button(), false)) {
    impl_->interactor->InvokeEvent(id);
  }
}

void VtkView::mouseMoveEvent(QMouseEvent* event) {
  auto& d = *impl_;
  forward_position(d.interactor, this, event->position(), event->modifiers());
  d.interactor->InvokeEvent(vtkCommand::MouseMoveEvent);
}

void VtkView::wheelEvent(QWheelEvent* event) {
  auto& d = *impl_;
  forward_position(d.interactor, this, event->position(), event->modifiers());
  // High-resolution wheels send small deltas: VTK wants whole 120-unit notches.
  d.wheel_accumulator += event->angleDelta().y();
  while (d.wheel_accumulator >= 120) {
    d.interactor->InvokeEvent(vtkCommand::MouseWheelForwardEvent);
    d.wheel_accumulator -= 120;
  }
  while (d.wheel_accumulator <= -120) {
    d.interactor->InvokeEvent(vtkCommand::MouseWheelBackwardEvent);
    d.wheel_accumulator += 120;
  }
  event->accept();
}

}  // namespace drawerbench::widgets
