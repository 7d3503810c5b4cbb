#include "app/drawerbench/capture_preview.hpp"

#include <chrono>
#include <deque>
#include <exception>
#include <functional>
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

camera::SourceSpec picker_source_spec(const QString& kind, const QString& path,
                                      const QString& camera) {
  camera::SourceSpec spec;
  spec.kind = kind.toStdString();
  spec.path = path.toStdString();
  if (camera.endsWith(".json"))
    spec.intrinsics_file = camera.toStdString();
  else
    spec.camera = camera.toStdString();
  return spec;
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

void CapturePreview::startRecording(const QString& out_dir, const QString& robot_host,
                                    int rtde_port) {
  std::lock_guard lock(request_mutex_);
  start_dir_ = out_dir;
  robot_host_ = robot_host;
  rtde_port_ = rtde_port;
  stop_recording_ = false;
}

void CapturePreview::stopRecording() {
  std::lock_guard lock(request_mutex_);
  start_dir_.reset();
  stop_recording_ = true;
}

void CapturePreview::run(QString kind, QString path, QString camera, QString scenario_name,
                         qint64 seed) {
  qint64 count = 0;
  // Recording (startRecording): the recorder, its folder and where poses come from.
  std::unique_ptr<camera::DemonstrationRecorder> recorder;
  std::function<camera::CapturePose(const camera::CameraFrame&)> robot_pose;
  QString recording_dir;
  const auto finish_recording = [&] {
    if (!recorder) return;
    Q_EMIT recordingFinished(recording_dir, static_cast<qint64>(recorder->frames()));
    recorder.reset();
    robot_pose = nullptr;
    recording_ = false;
  };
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
      source = camera::make_source(picker_source_spec(kind, path, camera));
    }
    source->open();
    const auto period = std::chrono::duration<double>(1.0 / kMaxRateHz);
    std::deque<Clock::time_point> recent;  // frame times over the last second
    auto next_due = Clock::now();
    while (!stop_) {
      std::optional<camera::CameraFrame> f = source->next();
      if (!f) break;  // a recording's end
      ++count;
      std::optional<QString> start;
      bool stop_request = false;
      QString host;
      int port = 30004;
      {
        std::lock_guard lock(request_mutex_);
        start.swap(start_dir_);
        stop_request = stop_recording_;
        stop_recording_ = false;
        host = robot_host_;
        port = rtde_port_;
      }
      if (stop_request) finish_recording();
      if (start) {
        finish_recording();
        try {
          if (!host.isEmpty()) {
            robot_pose =
                session::robot_capture_pose(host.toStdString(), static_cast<std::uint16_t>(port));
          }
          recorder = std::make_unique<camera::DemonstrationRecorder>(
              start->toStdString(), source->name(), source->kind(),
              "recorded from the live preview");
          recording_dir = *start;
          recording_ = true;
          Q_EMIT recordingStarted(recording_dir);
        } catch (const std::exception& e) {
          Q_EMIT recordingFailed(QString::fromStdString(e.what()));
        }
      }
      if (recorder) {
        try {
          recorder->add(*f, robot_pose ? robot_pose(*f) : camera::pose_of(*f));
        } catch (const std::exception& e) {
          Q_EMIT recordingFailed(QString::fromStdString(e.what()));
          finish_recording();
        }
      }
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
  finish_recording();  // what was recorded stays, and is reported
  Q_EMIT ended(count);
}

}  // namespace drawerbench::app
