#include "widgets/vtk_view.hpp"

#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkOpenGLState.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>

#include <QElapsedTimer>
#include <QEventLoop>
#include <QMouseEvent>
#include <QOffscreenSurface>
#include <QOpenGLContext>
#include <QOpenGLFramebufferObject>
#include <QOpenGLFunctions>
#include <QPainter>
#include <QSurfaceFormat>
#include <QThread>
#include <QTimer>
#include <QWheelEvent>
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <vector>

namespace drawerbench::widgets {

template <class T>
using Ptr = vtkSmartPointer<T>;

struct VtkView::Impl {
  // --- GUI thread: the camera the mouse moves, with a renderer and a window that never draw
  // (the interactor style needs both for sizes and picking rays).
  Ptr<vtkGenericOpenGLRenderWindow> gui_window = Ptr<vtkGenericOpenGLRenderWindow>::New();
  Ptr<vtkRenderer> gui_renderer = Ptr<vtkRenderer>::New();
  Ptr<vtkGenericRenderWindowInteractor> interactor = Ptr<vtkGenericRenderWindowInteractor>::New();
  Ptr<vtkCallbackCommand> render_request = Ptr<vtkCallbackCommand>::New();
  int wheel_accumulator = 0;
  QImage frame;  // the last picture from the render thread, at the device pixel ratio
  std::uint64_t requested = 0;  // generations asked for (GUI thread's count)
  std::uint64_t shown = 0;      // the newest generation shown
  std::uint64_t frames = 0;
  double frame_ms = 0.0;

  // --- shared with the render thread (under mutex)
  std::mutex mutex;
  std::condition_variable wake;
  std::vector<std::function<void(vtkRenderer*)>> changes;
  Ptr<vtkCamera> camera_snapshot;
  std::uint64_t pending = 0;  // the newest generation asked for
  int width_px = 0, height_px = 0, dpi = 72;
  bool stop = false;
  QString error;

  // --- render thread
  QOffscreenSurface* surface = nullptr;  // created and destroyed on the GUI thread
  QOpenGLContext* context = nullptr;     // lives on the render thread while it runs
  QThread* thread = nullptr;
  Ptr<vtkGenericOpenGLRenderWindow> window = Ptr<vtkGenericOpenGLRenderWindow>::New();
  Ptr<vtkRenderer> renderer = Ptr<vtkRenderer>::New();
  Ptr<vtkCallbackCommand> window_events = Ptr<vtkCallbackCommand>::New();
  std::unique_ptr<QOpenGLFramebufferObject> fbo;

  void render_loop(VtkView* view);
  QImage draw_frame(int width_px, int height_px);
  static void on_window_event(vtkObject*, unsigned long event_id, void* client_data,
                              void* call_data);
};

// VTK asks its host window (on the render thread) to make the context current / whether it is.
void VtkView::Impl::on_window_event(vtkObject*, unsigned long event_id, void* client_data,
                                    void* call_data) {
  auto* d = static_cast<VtkView::Impl*>(client_data);
  switch (event_id) {
    case vtkCommand::WindowMakeCurrentEvent:
      if (d->context) d->context->makeCurrent(d->surface);
      break;
    case vtkCommand::WindowIsCurrentEvent:
      *static_cast<bool*>(call_data) = d->context && QOpenGLContext::currentContext() == d->context;
      break;
    case vtkCommand::WindowSupportsOpenGLEvent:
    case vtkCommand::WindowIsDirectEvent:
      *static_cast<int*>(call_data) = 1;
      break;
    default:
      break;
  }
}

namespace {

void on_render_request(vtkObject*, unsigned long, void* client_data, void*) {
  static_cast<VtkView*>(client_data)->request_render();
}

}  // namespace

QImage VtkView::Impl::draw_frame(int w, int h) {
  if (!fbo || fbo->width() != w || fbo->height() != h) {
    fbo = std::make_unique<QOpenGLFramebufferObject>(w, h);
  }
  vtkOpenGLState* state = window->GetState();
  state->Reset();  // Qt's framebuffer object changed the bindings since VTK's last frame
  state->Push();
  state->vtkglDepthFunc(GL_LEQUAL);
  window->Render();
  state->Pop();
  context->makeCurrent(surface);
  QOpenGLFunctions* gl = context->functions();
  gl->glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo->handle());
  window->BlitDisplayFramebuffer();
  // Opaque alpha (translucent props leave alpha below 1 where they are).
  gl->glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_TRUE);
  gl->glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
  gl->glClear(GL_COLOR_BUFFER_BIT);
  gl->glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  QImage image = fbo->toImage();
  state->Reset();
  return image;
}

void VtkView::Impl::render_loop(VtkView* view) {
  const auto fail = [&](const QString& message) {
    {
      std::lock_guard lock(mutex);
      error = message;
    }
    QMetaObject::invokeMethod(
        view, [view] { view->update(); }, Qt::QueuedConnection);
  };
  if (!context->makeCurrent(surface)) {
    fail("the 3D view's OpenGL context could not be made current");
    context->moveToThread(view->thread());
    return;
  }
  window->SetOwnContext(false);
  window->SetReadyForRendering(true);
  window->OpenGLInitContext();
  int current_w = 0, current_h = 0, current_dpi = 0;
  std::uint64_t done = 0;
  for (;;) {
    std::vector<std::function<void(vtkRenderer*)>> todo;
    Ptr<vtkCamera> camera;
    std::uint64_t generation = 0;
    int w = 0, h = 0, dots = 72;
    {
      std::unique_lock lock(mutex);
      wake.wait(lock, [&] { return stop || !changes.empty() || pending > done; });
      if (stop) break;
      todo.swap(changes);
      generation = pending;
      camera = camera_snapshot;
      w = width_px;
      h = height_px;
      dots = dpi;
    }
    for (auto& change : todo) change(renderer);
    todo.clear();
    if (generation <= done) continue;  // changes only; nobody asked for a frame yet
    done = generation;
    if (w != current_w || h != current_h || dots != current_dpi) {
      window->SetSize(w, h);
      window->SetDPI(dots);
      current_w = w;
      current_h = h;
      current_dpi = dots;
    }
    QImage image;
    QElapsedTimer timer;
    timer.start();
    if (w > 0 && h > 0) {
      if (camera) renderer->GetActiveCamera()->DeepCopy(camera);
      renderer->ResetCameraClippingRange();
      image = draw_frame(w, h);
    }
    const double ms = static_cast<double>(timer.nsecsElapsed()) / 1e6;
    QMetaObject::invokeMethod(
        view,
        [view, image = std::move(image), generation, ms]() mutable {
          auto& d = *view->impl_;
          if (!image.isNull()) d.frame = std::move(image);
          d.shown = std::max(d.shown, generation);
          d.frame_ms = ms;
          ++d.frames;
          view->update();
          Q_EMIT view->frameShown(ms);
        },
        Qt::QueuedConnection);
  }
  window->Finalize();
  window->SetReadyForRendering(false);
  fbo.reset();
  context->doneCurrent();
  context->moveToThread(view->thread());
}

VtkView::VtkView(QWidget* parent) : QWidget(parent), impl_(std::make_unique<Impl>()) {
  auto& d = *impl_;
  setAttribute(Qt::WA_OpaquePaintEvent);
  setFocusPolicy(Qt::StrongFocus);
  setMouseTracking(false);

  // The GUI thread's camera and interaction.
  d.gui_window->AddRenderer(d.gui_renderer);
  d.gui_window->SetReadyForRendering(false);  // it never draws
  d.interactor->SetRenderWindow(d.gui_window);
  d.interactor->EnableRenderOff();  // its RenderEvent asks the render thread for a frame
  d.interactor->SetInteractorStyle(Ptr<vtkInteractorStyleTrackballCamera>::New());
  d.render_request->SetClientData(this);
  d.render_request->SetCallback(on_render_request);
  d.interactor->AddObserver(vtkCommand::RenderEvent, d.render_request);

  // The render thread's window: our offscreen context, VTK's own framebuffers, read back by us.
  d.window->AddRenderer(d.renderer);
  d.window->SetReadyForRendering(false);
  d.window->SetFrameBlitModeToNoBlit();
  d.window_events->SetClientData(&d);
  d.window_events->SetCallback(Impl::on_window_event);
  for (auto event : {vtkCommand::WindowMakeCurrentEvent, vtkCommand::WindowIsCurrentEvent,
                     vtkCommand::WindowSupportsOpenGLEvent, vtkCommand::WindowIsDirectEvent}) {
    d.window->AddObserver(event, d.window_events);
  }

  d.surface = new QOffscreenSurface(nullptr, this);
  d.surface->setFormat(QSurfaceFormat::defaultFormat());
  d.surface->create();
  d.context = new QOpenGLContext;
  d.context->setFormat(QSurfaceFormat::defaultFormat());
  if (!d.context->create()) {
    d.error = "no OpenGL context for the 3D view (OpenGL 3.2 core is needed)";
    return;
  }
  d.thread = QThread::create([this] { impl_->render_loop(this); });
  d.thread->setObjectName("vtk render");
  d.context->moveToThread(d.thread);
  d.thread->start();
}

VtkView::~VtkView() {
  stop_rendering();
  delete impl_->context;
}

void VtkView::stop_rendering() {
  auto& d = *impl_;
  if (!d.thread) return;
  {
    std::lock_guard lock(d.mutex);
    d.stop = true;
    d.changes.clear();
  }
  d.wake.notify_all();
  d.thread->wait();
  delete d.thread;
  d.thread = nullptr;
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

void VtkView::post(std::function<void(vtkRenderer*)> change) {
  auto& d = *impl_;
  {
    std::lock_guard lock(d.mutex);
    if (d.stop || !d.thread) {
      // Not running (yet, or any more): nothing draws, so the change can happen here.
      if (!d.thread && !d.stop) change(d.renderer);
      return;
    }
    d.changes.push_back(std::move(change));
  }
  d.wake.notify_one();
  request_render();
}

vtkCamera* VtkView::camera() const { return impl_->gui_renderer->GetActiveCamera(); }

void VtkView::request_render() {
  auto& d = *impl_;
  if (!d.thread || !isVisible()) {
    update();  // the next show asks again
    return;
  }
  auto snapshot = Ptr<vtkCamera>::New();
  snapshot->DeepCopy(camera());
  {
    std::lock_guard lock(d.mutex);
    d.camera_snapshot = snapshot;
    d.pending = ++d.requested;
  }
  d.wake.notify_one();
}

void VtkView::world_to_display(const double world[3], double display[3]) const {
  vtkRenderer* ren = impl_->gui_renderer;
  ren->SetWorldPoint(world[0], world[1], world[2], 1.0);
  ren->WorldToDisplay();
  ren->GetDisplayPoint(display);
}

void VtkView::display_to_world(const double display[3], double world[3]) const {
  vtkRenderer* ren = impl_->gui_renderer;
  ren->SetDisplayPoint(display[0], display[1], display[2]);
  ren->DisplayToWorld();
  double w[4];
  ren->GetWorldPoint(w);
  for (int i = 0; i < 3; ++i) world[i] = w[3] != 0.0 ? w[i] / w[3] : w[i];
}

bool VtkView::wait_for_frame(int timeout_ms) {
  auto& d = *impl_;
  if (!render_error().isEmpty()) return false;  // the render thread stopped: nothing comes
  if (!d.thread || !isVisible()) return d.thread != nullptr;
  const std::uint64_t target = d.requested;
  if (d.shown >= target) return true;
  QEventLoop loop;
  QTimer timer;
  timer.setSingleShot(true);
  connect(&timer, &QTimer::timeout, &loop, &QEventLoop::quit);
  connect(this, &VtkView::frameShown, &loop, [&] {
    if (d.shown >= target) loop.quit();
  });
  timer.start(timeout_ms);
  loop.exec();
  return d.shown >= target;
}

QImage VtkView::grabFramebuffer() {
  wait_for_frame();
  return grab().toImage();
}

double VtkView::last_frame_ms() const { return impl_->frame_ms; }

std::uint64_t VtkView::frames_shown() const { return impl_->frames; }

QString VtkView::render_error() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->error;
}

void VtkView::paintOverlay(QPainter&) {}

void VtkView::paintEvent(QPaintEvent*) {
  auto& d = *impl_;
  QPainter painter(this);
  if (d.frame.isNull()) {
    painter.fillRect(rect(), QColor(12, 13, 17));
  } else {
    // A frame of the previous size (a resize is being drawn) is stretched for that moment.
    painter.drawImage(QRectF(rect()), d.frame, QRectF(d.frame.rect()));
  }
  const QString error = render_error();
  if (!error.isEmpty()) {
    painter.setPen(QColor(240, 120, 110));
    painter.drawText(rect().adjusted(12, 12, -12, -12), Qt::AlignCenter | Qt::TextWordWrap, error);
  }
  paintOverlay(painter);
}

void VtkView::showEvent(QShowEvent* event) {
  QWidget::showEvent(event);
  request_render();
}

void VtkView::resizeEvent(QResizeEvent* event) {
  QWidget::resizeEvent(event);
  auto& d = *impl_;
  const double ratio = devicePixelRatioF();
  const int w = static_cast<int>(width() * ratio + 0.5);
  const int h = static_cast<int>(height() * ratio + 0.5);
  d.interactor->UpdateSize(w, h);  // sizes the GUI thread's window too
  d.gui_window->SetDPI(static_cast<int>(72 * ratio));
  {
    std::lock_guard lock(d.mutex);
    d.width_px = w;
    d.height_px = h;
    d.dpi = static_cast<int>(72 * ratio);
  }
  request_render();
}

namespace {

void forward_position(vtkGenericRenderWindowInteractor* interactor, const QWidget* w,
                      const QPointF& pos, Qt::KeyboardModifiers mods) {
  const double ratio = w->devicePixelRatioF();
  interactor->SetEventInformationFlipY(
      static_cast<int>(pos.x() * ratio), static_cast<int>(pos.y() * ratio),
      (mods & Qt::ControlModifier) ? 1 : 0, (mods & Qt::ShiftModifier) ? 1 : 0);
}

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
