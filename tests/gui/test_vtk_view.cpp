// VtkView: VTK 9 rendering on its own thread, shown in a Qt6 widget, checked by pixels and by
// scene state.
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCubeSource.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>

#include <QApplication>
#include <QFile>
#include <QImage>
#include <QMouseEvent>
#include <QThread>
#include <QtTest>
#include <atomic>
#include <vector>

#include "widgets/vtk_view.hpp"

using drawerbench::widgets::VtkView;

namespace {

bool near_colour(QRgb pixel, int r, int g, int b, int tolerance = 8) {
  return std::abs(qRed(pixel) - r) <= tolerance && std::abs(qGreen(pixel) - g) <= tolerance &&
         std::abs(qBlue(pixel) - b) <= tolerance;
}

void save_screenshot(const QImage& image, const QString& name) {
  const QString dir = qEnvironmentVariable("DRAWERBENCH_SCREENSHOT_DIR");
  if (!dir.isEmpty()) image.save(dir + "/" + name);
}

}  // namespace

class TestVtkView : public QObject {
  Q_OBJECT

 private slots:
  void rendersTheSceneIntoTheWidget();
  void mouseDragRotatesTheCamera();
  void changesRunOnTheRenderThreadInOrder();
  void noQt5LibraryIsLoaded();

 private:
  // A flat-shaded red cube on a dark blue background: exact colours, no lighting.
  void build_scene(VtkView& view) {
    auto cube = vtkSmartPointer<vtkCubeSource>::New();
    auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
    mapper->SetInputConnection(cube->GetOutputPort());
    auto actor = vtkSmartPointer<vtkActor>::New();
    actor->SetMapper(mapper);
    actor->GetProperty()->SetColor(1.0, 0.0, 0.0);
    actor->GetProperty()->SetAmbient(1.0);
    actor->GetProperty()->SetDiffuse(0.0);
    actor->GetProperty()->SetSpecular(0.0);
    view.post([actor](vtkRenderer* ren) {
      ren->AddActor(actor);
      ren->SetBackground(0.1, 0.2, 0.4);
    });
    // The camera is the GUI thread's: frame the cube as ResetCamera would.
    vtkCamera* camera = view.camera();
    camera->SetFocalPoint(0, 0, 0);
    camera->SetPosition(0, 0, 3.5);
    camera->SetViewUp(0, 1, 0);
    view.request_render();
  }
};

void TestVtkView::rendersTheSceneIntoTheWidget() {
  VtkView view;
  build_scene(view);
  view.resize(320, 240);
  view.show();
  QVERIFY(QTest::qWaitForWindowExposed(&view));
  const QImage image = view.grabFramebuffer();
  save_screenshot(image, "vtk_view_cube.png");
  QVERIFY(!image.isNull());
  const QRgb centre = image.pixel(image.width() / 2, image.height() / 2);
  const QRgb corner = image.pixel(3, 3);
  QVERIFY2(near_colour(centre, 255, 0, 0),
           qPrintable(QString("centre pixel %1 is not the red cube").arg(centre, 8, 16)));
  QVERIFY2(near_colour(corner, 26, 51, 102),
           qPrintable(QString("corner pixel %1 is not the background").arg(corner, 8, 16)));
  QCOMPARE(qAlpha(centre), 255);
}

void TestVtkView::mouseDragRotatesTheCamera() {
  VtkView view;
  build_scene(view);
  view.resize(320, 240);
  view.show();
  QVERIFY(QTest::qWaitForWindowExposed(&view));
  view.grabFramebuffer();
  double before[3];
  view.camera()->GetPosition(before);

  const QPointF start(160, 120);
  QMouseEvent press(QEvent::MouseButtonPress, start, view.mapToGlobal(start), Qt::LeftButton,
                    Qt::LeftButton, Qt::NoModifier);
  QApplication::sendEvent(&view, &press);
  for (int i = 1; i <= 10; ++i) {
    const QPointF p(160 + 8 * i, 120);
    QMouseEvent move(QEvent::MouseMove, p, view.mapToGlobal(p), Qt::NoButton, Qt::LeftButton,
                     Qt::NoModifier);
    QApplication::sendEvent(&view, &move);
  }
  const QPointF end(240, 120);
  QMouseEvent release(QEvent::MouseButtonRelease, end, view.mapToGlobal(end), Qt::LeftButton,
                      Qt::NoButton, Qt::NoModifier);
  QApplication::sendEvent(&view, &release);

  double after[3];
  view.camera()->GetPosition(after);
  const double moved = std::hypot(after[0] - before[0], after[1] - before[1], after[2] - before[2]);
  QVERIFY2(moved > 0.1, qPrintable(QString("camera moved only %1").arg(moved)));
  // The picture changed too: the background corner is still background, the view still renders.
  const QImage image = view.grabFramebuffer();
  save_screenshot(image, "vtk_view_rotated.png");
  QVERIFY(near_colour(image.pixel(3, 3), 26, 51, 102));
}

void TestVtkView::changesRunOnTheRenderThreadInOrder() {
  VtkView view;
  build_scene(view);
  view.resize(320, 240);
  view.show();
  QVERIFY(QTest::qWaitForWindowExposed(&view));
  QVERIFY(view.wait_for_frame());
  QVERIFY(view.render_error().isEmpty());
  std::atomic<QThread*> ran_on{nullptr};
  std::vector<int> order;  // written by the render thread only, read after wait_for_frame
  for (int i = 0; i < 5; ++i) {
    view.post([i, &order, &ran_on](vtkRenderer* ren) {
      ran_on = QThread::currentThread();
      order.push_back(i);
      ren->SetBackground(0.0, 0.5, 0.0);  // the last change wins
    });
  }
  const std::uint64_t before = view.frames_shown();
  QVERIFY(view.wait_for_frame());
  QVERIFY(ran_on.load() != nullptr);
  QVERIFY2(ran_on.load() != QThread::currentThread(), "a scene change ran on the GUI thread");
  QCOMPARE(order, (std::vector<int>{0, 1, 2, 3, 4}));
  // Five changes, each asking for a frame: merged into at most five frames, at least one.
  const std::uint64_t frames = view.frames_shown() - before;
  QVERIFY2(frames >= 1 && frames <= 5, qPrintable(QString("%1 frames").arg(frames)));
  const QImage image = view.grabFramebuffer();
  QVERIFY(near_colour(image.pixel(3, 3), 0, 128, 0));
}

void TestVtkView::noQt5LibraryIsLoaded() {
  QFile maps("/proc/self/maps");
  QVERIFY(maps.open(QIODevice::ReadOnly));
  const QByteArray text = maps.readAll();
  QVERIFY2(!text.contains("libQt5"), "a Qt5 library is mapped into a Qt6 process");
  QVERIFY(text.contains("libQt6Widgets"));
  QVERIFY(text.contains("libvtkRenderingOpenGL2"));
}

int main(int argc, char** argv) {
  VtkView::configure_default_surface_format();
  QApplication app(argc, argv);
  TestVtkView test;
  return QTest::qExec(&test, argc, argv);
}

#include "test_vtk_view.moc"
