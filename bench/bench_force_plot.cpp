// Google Benchmark: the live force plot (widgets/ForcePlot) with a full window of 500 Hz data:
// 10 s x 500 Hz x 6 channels = 30 000 points, with the FT 300's noise (about 0.6 N, 0.035 N m
// standard deviation, ../shared/data/real-ft300-logs/README.md) on slow signals. Needs a display:
// run it under `xvfb-run -a` as the GUI tests do.
#include <benchmark/benchmark.h>

#include <qcustomplot.h>

#include <QApplication>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "core/robot/force_log.hpp"
#include "widgets/force_plot.hpp"
#include "widgets/vtk_view.hpp"

using drawerbench::robot::ForceLogSample;
using drawerbench::widgets::ForcePlot;

namespace {

constexpr double kRateHz = 500.0;
constexpr int kWindowSamples = 5000;  // 10 s
constexpr int kFrameSamples = 17;     // 500 Hz / 30 fps
constexpr double kPi = std::numbers::pi;

class Stream {
 public:
  ForceLogSample next() {
    const double t = i_++ / kRateHz;
    ForceLogSample s;
    s.host_time_s = 1714564800.0 + t;
    s.source_time_s = t;
    s.phase = "open";
    s.wrench_sensor = {5.0 * std::sin(2 * kPi * 0.5 * t) + force_(rng_),
                       3.0 * std::cos(2 * kPi * 0.3 * t) + force_(rng_),
                       -12.0 + 2.0 * std::sin(2 * kPi * 1.1 * t) + force_(rng_),
                       0.2 * std::sin(2 * kPi * 0.4 * t) + moment_(rng_),
                       0.1 * std::cos(2 * kPi * 0.7 * t) + moment_(rng_),
                       0.05 * std::sin(2 * kPi * 0.2 * t) + moment_(rng_)};
    const auto& w = s.wrench_sensor;
    s.wrench_task = drawerbench::robot::Wrench{w[2], w[0], w[1], w[5], w[3], w[4]};
    return s;
  }
  std::vector<ForceLogSample> next(int count) {
    std::vector<ForceLogSample> out;
    out.reserve(static_cast<std::size_t>(count));
    for (int k = 0; k < count; ++k) out.push_back(next());
    return out;
  }

 private:
  int i_ = 0;
  std::mt19937 rng_{42};
  std::normal_distribution<double> force_{0.0, 0.6};
  std::normal_distribution<double> moment_{0.0, 0.035};
};

struct Fixture {
  explicit Fixture(ForcePlot::Frame frame) {
    plot.resize(1000, 600);
    plot.setFrame(frame);
    plot.setLimits(40.0, 80.0);
    plot.show();
    QApplication::processEvents();
    plot.append(stream.next(kWindowSamples + 1250));  // a full window plus the margin
    plot.updateNow();
  }
  Stream stream;
  ForcePlot plot;
};

// One redraw of the whole plot (layers drawn, widget repainted), data unchanged. Live curves are
// drawn without antialiasing; paused (a still view, like a loaded log) with it.
void BM_ForcePlotRedraw(benchmark::State& state) {
  Fixture f(static_cast<ForcePlot::Frame>(state.range(0)));
  f.plot.setPaused(state.range(1) != 0);
  for (auto _ : state) f.plot.customPlot()->replot(QCustomPlot::rpImmediateRefresh);
  state.counters["points_drawn"] = static_cast<double>(
      f.plot.graph(ForcePlot::Channel::kFx)->dataCount() * (state.range(0) == 0 ? 6 : 5));
}
BENCHMARK(BM_ForcePlotRedraw)
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({0, 1})
    ->ArgNames({"task_frame", "paused"})
    ->Unit(benchmark::kMillisecond);

// One live frame: a frame's worth of new samples (17 at 500 Hz / 30 fps) appended, old ones
// dropped, the view scrolled and rescaled, then redrawn.
void BM_ForcePlotLiveFrame(benchmark::State& state) {
  Fixture f(static_cast<ForcePlot::Frame>(state.range(0)));
  for (auto _ : state) {
    state.PauseTiming();
    const std::vector<ForceLogSample> batch = f.stream.next(kFrameSamples);
    state.ResumeTiming();
    f.plot.append(batch);
    f.plot.updateNow();
  }
  state.counters["held"] = static_cast<double>(f.plot.heldSamples());
}
BENCHMARK(BM_ForcePlotLiveFrame)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("task_frame")
    ->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  // The model view's benchmarks (bench_model_view.cpp) need VTK's GL format before the app.
  drawerbench::widgets::VtkView::configure_default_surface_format();
  QApplication app(argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
