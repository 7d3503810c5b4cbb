// Google Benchmark: the 3D model view (widgets/ModelView) with a full 640x480 frame: 307 200
// points, every pixel with depth, plus a detection's boxes. Needs a display: run it under
// `xvfb-run -a` as the GUI tests do (Mesa llvmpipe renders there, on the CPU cores). Times are
// wall-clock (UseRealTime): llvmpipe renders on its own threads.
#include <benchmark/benchmark.h>

#include <vtkCamera.h>
#include <vtkRenderer.h>

#include <unistd.h>
#include <QApplication>
#include <QMouseEvent>
#include <QWindow>
#include <cmath>
#include <filesystem>

#include "core/recording/demonstration.hpp"
#include "core/vision/detector.hpp"
#include "widgets/model_view.hpp"

using drawerbench::widgets::ModelView;
using drawerbench::widgets::ViewPreset;
namespace recording = drawerbench::recording;
namespace vision = drawerbench::vision;

namespace {

constexpr int kW = 640, kH = 480;

recording::CameraIntrinsics intrinsics() {
  recording::CameraIntrinsics in;
  in.width = kW;
  in.height = kH;
  in.fx = in.fy = 600.0;
  in.cx = 319.5;
  in.cy = 239.5;
  return in;
}

// A full frame: a wall 1.5-2.1 m away, tilted, with a colour gradient and a "front" patch
// 30 cm nearer; `phase` shifts the pattern (a different frame).
recording::Frame synthetic_frame(int phase) {
  recording::Frame f;
  f.width = kW;
  f.height = kH;
  f.depth.resize(static_cast<std::size_t>(kW) * kH);
  f.rgb.resize(3 * f.depth.size());
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * kW + u;
      double z = 1.5 + 0.6 * u / kW;
      const bool front = u > 200 + phase && u < 440 + phase && v > 180 && v < 300;
      if (front) z -= 0.3;
      f.depth[i] = static_cast<std::uint16_t>(z / 0.00025);
      f.rgb[3 * i] = static_cast<std::uint8_t>(front ? 230 : 60 + 150 * u / kW);
      f.rgb[3 * i + 1] = static_cast<std::uint8_t>(front ? 225 : 80 + 100 * v / kH);
      f.rgb[3 * i + 2] = static_cast<std::uint8_t>(front ? 215 : 120);
    }
  }
  return f;
}

vision::DetectionResult detection() {
  vision::DetectionResult m;
  m.cls = vision::ArticulationClass::kDrawer;
  m.confidence = 0.9;
  m.T_C_A << 0, -1, 0, 0, 0, 0, -1, 0, 1, 0, 0, 1.2, 0, 0, 0, 1;  // facing the camera
  m.width_m = 0.48;
  m.height_m = 0.24;
  m.opening_direction_C = {0, 0, -1};
  m.states_m = {0.0, 0.1};
  for (int k = 0; k < 4; ++k) {
    vision::Hypothesis h;
    h.cls = vision::ArticulationClass::kDrawer;
    h.score = 4.0 - k;
    h.width_m = 0.48 - 0.05 * k;
    h.height_m = 0.24;
    h.centre_C = {0.1 * k, 0, 1.2};
    h.normal_C = {0, 0, 1};
    h.verdict = k == 0 ? "chosen" : "weaker";
    m.hypotheses.push_back(h);
  }
  return m;
}

struct Fixture {
  Fixture() {
    view.resize(1000, 750);
    view.show();
    // Until the window is on screen and the GL context exists (the first grab initialises it).
    while (view.windowHandle() == nullptr || !view.windowHandle()->isExposed()) {
      QApplication::processEvents(QEventLoop::AllEvents, 10);
    }
    view.grabFramebuffer();
    view.setCloud(synthetic_frame(0), intrinsics(), 0.00025);
    view.setDetection(detection());
    view.resetCamera();
    render();
  }
  // One frame: the render thread draws and reads the picture back, the widget paints it with
  // the text over it (grabFramebuffer waits for every frame asked for).
  void render() { benchmark::DoNotOptimize(view.grabFramebuffer()); }
  ModelView view;
};

// One render of the cloud and the boxes while the camera turns (what a mouse drag costs per
// frame): 1 degree of azimuth, paint, finish.
void BM_ModelViewRender(benchmark::State& state) {
  Fixture f;
  if (state.range(0) != 0) f.view.setViewPreset(ViewPreset::kTop);
  vtkCamera* camera = f.view.camera();
  for (auto _ : state) {
    camera->Azimuth(1.0);
    f.view.request_render();
    f.render();
  }
  state.counters["points"] = static_cast<double>(f.view.pointCount());
}
BENCHMARK(BM_ModelViewRender)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("top_view")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The same while the left button is held (a drag): the view draws its interactive subset
// (ModelView::kInteractivePoints, forced on here; by default only where full frames are slow).
void BM_ModelViewRenderWhileDragging(benchmark::State& state) {
  Fixture f;
  f.view.setInteractiveDecimation(ModelView::Decimation::kAlways);
  const QPointF centre(500, 375);
  QMouseEvent press(QEvent::MouseButtonPress, centre, f.view.mapToGlobal(centre), Qt::LeftButton,
                    Qt::LeftButton, Qt::NoModifier);
  QApplication::sendEvent(&f.view, &press);
  vtkCamera* camera = f.view.camera();
  for (auto _ : state) {
    camera->Azimuth(1.0);
    f.view.request_render();
    f.render();
  }
  state.counters["points"] = static_cast<double>(f.view.renderedPointCount());
  QMouseEvent release(QEvent::MouseButtonRelease, centre, f.view.mapToGlobal(centre),
                      Qt::LeftButton, Qt::NoButton, Qt::NoModifier);
  QApplication::sendEvent(&f.view, &release);
}
BENCHMARK(BM_ModelViewRenderWhileDragging)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same scene without the cloud: what the background, boxes, text, blits and read-back
// cost alone.
void BM_ModelViewRenderNoCloud(benchmark::State& state) {
  Fixture f;
  recording::Frame empty = synthetic_frame(0);
  std::fill(empty.depth.begin(), empty.depth.end(), 0);
  f.view.setCloud(empty, intrinsics(), 0.00025);
  vtkCamera* camera = f.view.camera();
  for (auto _ : state) {
    camera->Azimuth(1.0);
    f.view.request_render();
    f.render();
  }
}
BENCHMARK(BM_ModelViewRenderNoCloud)->Unit(benchmark::kMillisecond)->UseRealTime();

// A bare VtkView of the same size (gradient background only): the bridge's blits and the
// read-back, the floor under every number above.
void BM_VtkViewEmpty(benchmark::State& state) {
  drawerbench::widgets::VtkView view;
  view.resize(1000, 750);
  view.post([](vtkRenderer* ren) { ren->GradientBackgroundOn(); });
  view.show();
  while (view.windowHandle() == nullptr || !view.windowHandle()->isExposed()) {
    QApplication::processEvents(QEventLoop::AllEvents, 10);
  }
  for (auto _ : state) {
    view.request_render();
    benchmark::DoNotOptimize(view.grabFramebuffer());
  }
}
BENCHMARK(BM_VtkViewEmpty)->Unit(benchmark::kMillisecond)->UseRealTime();

// A new frame of 307 200 points handed over and drawn (the frame slider without PNG decoding):
// deprojection, upload to VTK's arrays and the GPU, render.
void BM_ModelViewNewCloud(benchmark::State& state) {
  Fixture f;
  const recording::Frame frames[2] = {synthetic_frame(0), synthetic_frame(40)};
  int k = 0;
  for (auto _ : state) {
    f.view.setCloud(frames[++k % 2], intrinsics(), 0.00025);
    f.render();
  }
}
BENCHMARK(BM_ModelViewNewCloud)->Unit(benchmark::kMillisecond)->UseRealTime();

// Reading one frame of a demonstration (core/recording's read_frame: the colour and depth
// PNGs), what setFrame() adds to the above.
void BM_ReadFrame(benchmark::State& state) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("drawerbench_bench_read_frame_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  {
    recording::DemonstrationMeta meta;
    meta.intrinsics = intrinsics();
    recording::DemonstrationWriter writer(dir, meta);
    writer.add(synthetic_frame(0), 0.0, {}, {});
  }
  const recording::DemonstrationMeta meta = recording::read_demonstration_meta(dir);
  for (auto _ : state) benchmark::DoNotOptimize(recording::read_frame(dir, meta, 0));
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_ReadFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

// setFrame() on a recorded demonstration: both PNGs decoded (core/recording), then as above.
void BM_ModelViewSetFrame(benchmark::State& state) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("drawerbench_bench_model_view_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  {
    recording::DemonstrationMeta meta;
    meta.intrinsics = intrinsics();
    recording::DemonstrationWriter writer(dir, meta);
    for (int k = 0; k < 2; ++k) writer.add(synthetic_frame(40 * k), 0.1 * k, {}, {});
  }
  Fixture f;
  if (!f.view.setDemonstration(QString::fromStdString(dir.string())).isEmpty()) {
    state.SkipWithError("the demonstration could not be read");
    return;
  }
  f.view.setDetection(detection());
  int k = 0;
  for (auto _ : state) {
    f.view.setFrame(++k % 2);
    f.render();
  }
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_ModelViewSetFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
