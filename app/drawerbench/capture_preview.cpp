#include "app/drawerbench/capture_preview.hpp"

#include <chrono>
#include <deque>
#include <exception>
#include <memory>

#include "app/session/camera_sources.hpp"
#include "core/camera/source_factory.hpp"
#include "core/sim/scenario.hpp"
#include "core/sim/sim_controller.hpp"

namespace drawerbench::app {

namespace {
using Clock = std::chrono::steady_clock;
}

QImage preview_image(int width, int height, const std::vector<std::uint8_t>& rgb, int out_width) {
  if (width <= 0 || height <= 0 ||
      rgb.size() < static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3) {
    return {};
  }
  const QImage view(rgb.data(), width, height, 3 * width, QImage::Format_RGB888);
  return view.scaledToWidth(std::min(out_width, width), Qt::SmoothTransformation);  // a copy
}

CapturePreview::CapturePreview(QObject* parent) : QObject(parent) {}

CapturePreview::~CapturePreview() { stop(); }

void CapturePreview::start(const QString& kind, const QString& path, const QString& camera,
                           const QString& scenario, qint64 seed) {
  stop();
  stop_ = false;
  running_ = true;
  thread_ = std::thread([this, kind, path, camera, scenario, seed] {
    run(kind, path, camera, scenario, seed);
    running_ = false;
  });
}

void CapturePreview::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void CapturePreview::run(QString kind, QString path, QString camera, QString scenario_name,
                         qint64 seed) {
  qint64 count = 0;
  try {
    // The simulated wrist camera needs its cell and controller alive as long as it reads.
    std::unique_ptr<sim::Scenario> scenario;
    std::unique_ptr<sim::SimController> controller;
    std::unique_ptr<camera::CameraSource> source;
    if (kind == "simulator") {
      scenario = std::make_unique<sim::Scenario>(sim::builtin_scenario(
          scenario_name.toStdString(), static_cast<std::uint64_t>(std::max<qint64>(seed, 0))));
      scenario->initial_q = scenario->recording_q;
      controller = std::make_unique<sim::SimController>(*scenario);
      source = std::make_unique<session::SimCameraSource>(*scenario, *controller,
                                                          static_cast<std::uint64_t>(seed));
    } else {
      camera::SourceSpec spec;
      spec.kind = kind.toStdString();
      spec.path = path.toStdString();
      if (camera.endsWith(".json"))
        spec.intrinsics_file = camera.toStdString();
      else
        spec.camera = camera.toStdString();
      source = camera::make_source(spec);
    }
    source->open();
    const auto period = std::chrono::duration<double>(1.0 / kMaxRateHz);
    std::deque<Clock::time_point> recent;  // frame times over the last second
    auto next_due = Clock::now();
    while (!stop_) {
      std::optional<camera::CameraFrame> f = source->next();
      if (!f) break;  // a recording's end
      ++count;
      const auto now = Clock::now();
      recent.push_back(now);
      while (!recent.empty() && now - recent.front() > std::chrono::seconds(1)) recent.pop_front();
      const double rate =
          recent.size() > 1
              ? static_cast<double>(recent.size() - 1) /
                    std::chrono::duration<double>(recent.back() - recent.front()).count()
              : 0.0;
      Q_EMIT frameReady(preview_image(f->image.width, f->image.height, f->image.rgb, kPreviewWidth),
                        count, rate);
      next_due += std::chrono::duration_cast<Clock::duration>(period);
      // Sleep in short slices so that stop() is answered at once.
      while (!stop_ && Clock::now() < next_due) {
        std::this_thread::sleep_for(
            std::min<Clock::duration>(next_due - Clock::now(), std::chrono::milliseconds(20)));
      }
      if (Clock::now() > next_due + std::chrono::seconds(1)) next_due = Clock::now();
    }
  } catch (const std::exception& e) {
    Q_EMIT failed(QString::fromStdString(e.what()));
  }
  Q_EMIT ended(count);
}

}  // namespace drawerbench::app
