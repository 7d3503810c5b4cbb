#pragma once

#include <QImage>
#include <QWidget>
#include <functional>
#include <memory>

class vtkCamera;
class vtkRenderer;

namespace drawerbench::widgets {

// A VTK scene drawn by a render thread of its own, shown in a plain QWidget: the GUI thread
// never waits for OpenGL (on a software renderer one frame of a large cloud costs 50-300 ms).
//
// - The render thread owns an offscreen OpenGL context (QOffscreenSurface + QOpenGLContext, the
//   surface format of configure_default_surface_format()), the vtkGenericOpenGLRenderWindow and
//   its renderer. It renders when asked, reads the picture back and hands it to the widget,
//   which paints it (and paintOverlay() over it) with QPainter. Requests made while a frame is
//   drawn are merged into the next frame.
// - The scene's VTK objects belong to the render thread once the view exists: change them only
//   inside post(), whose closures run on the render thread, in order, before its next frame.
// - The camera: camera() is a GUI-thread camera (with a renderer and an interactor of its own,
//   no OpenGL) that the mouse turns, pans and zooms (trackball) and callers may set; each frame
//   copies it into the render thread's camera and resets the clipping range to the scene.
//   world_to_display() and display_to_world() answer with it at once.
class VtkView : public QWidget {
  Q_OBJECT

 public:
  explicit VtkView(QWidget* parent = nullptr);
  ~VtkView() override;

  // OpenGL 3.2 core, 24-bit depth, no multisampling: what VTK 9's OpenGL2 backend needs. Call it
  // before the QApplication is created.
  static void configure_default_surface_format();

  // Runs `change` on the render thread before its next frame (and asks for that frame).
  void post(std::function<void(vtkRenderer*)> change);
  // The GUI thread's camera; call request_render() after changing it.
  vtkCamera* camera() const;
  // Asks for a frame (never renders on the calling thread).
  void request_render();

  // Display coordinates (physical pixels, y up, z 0..1 depth) of a world point with camera(),
  // and back: what vtkRenderer::WorldToDisplay / DisplayToWorld answer for this view.
  void world_to_display(const double world[3], double display[3]) const;
  void display_to_world(const double display[3], double world[3]) const;

  // Waits (processing events) until every frame asked for so far is shown; false on timeout or
  // when the render thread failed (render_error()).
  bool wait_for_frame(int timeout_ms = 20000);
  // The picture as shown (scene and overlay) once every requested frame is in; for tests.
  QImage grabFramebuffer();
  // Wall time of the render thread's last frame (VTK's render and the read-back), ms.
  double last_frame_ms() const;
  std::uint64_t frames_shown() const;
  // The OpenGL error that stopped the render thread, or "".
  QString render_error() const;

 Q_SIGNALS:
  // A new frame is shown; `render_ms` as last_frame_ms().
  void frameShown(double render_ms);

 protected:
  // Drawn over the scene in widget coordinates (logical pixels).
  virtual void paintOverlay(QPainter& painter);
  // Stops the render thread and releases its OpenGL resources; later posts are dropped.
  // Subclasses whose closures reference their own members call it first in their destructor.
  void stop_rendering();

  void paintEvent(QPaintEvent* event) override;
  void showEvent(QShowEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace drawerbench::widgets
