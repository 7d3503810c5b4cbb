#pragma once
// The Capture panel's live preview: a camera source read on a thread of its own (never the GUI
// thread, never the trial's worker), each frame turned into a small colour image for the panel,
// at most kMaxRateHz. Sources: the panel's picker (core/camera's make_source: recordings play
// through, live ROS topics stream), or "simulator": the simulated wrist camera (session's
// SimCameraSource) looking from the scenario's recording pose at a cell of its own.

#include <QImage>
#include <QObject>
#include <QString>
#include <atomic>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "core/camera/source_factory.hpp"

namespace drawerbench::app {

class CapturePreview : public QObject {
  Q_OBJECT

 public:
  static constexpr double kMaxRateHz = 10.0;
  static constexpr int kPreviewWidth = 320;  // pixels of the image handed to the panel

  explicit CapturePreview(QObject* parent = nullptr);
  ~CapturePreview() override;  // stops and joins

  // Starts reading (a running preview is stopped first). kind: a core/camera source kind, or
  // "simulator" (scenario and seed pick the cell). Errors arrive as failed(); returns at once.
  void start(const QString& kind, const QString& path, const QString& camera,
             const QString& scenario = {}, qint64 seed = 1);
  void stop();  // returns once the thread has ended
  bool running() const { return running_.load(); }
  // While previewing: from the next frame on, every frame shown is also written into out_dir
  // (core/camera's DemonstrationRecorder: incrementally, so a crash keeps what was recorded).
  // Each frame's capture pose is the robot's at robot_host (RTDE) when given, else the source's
  // own (the simulated wrist camera carries the cell's), else zeros.
  void startRecording(const QString& out_dir, const QString& robot_host = {},
                      int rtde_port = 30004);
  void stopRecording();  // recordingFinished follows
  bool recording() const { return recording_.load(); }

 Q_SIGNALS:
  // A frame: the colour image scaled to kPreviewWidth, the frames so far and the rate over the
  // last second.
  void frameReady(const QImage& colour, qint64 count, double rate_hz);
  void failed(const QString& message);
  void ended(qint64 frames);  // the source ran out, or stop()
  void recordingStarted(const QString& dir);
  void recordingFinished(const QString& dir, qint64 frames);  // also when the preview ends
  void recordingFailed(const QString& message);  // nothing more is written; what was, stays

 private:
  void run(QString kind, QString path, QString camera, QString scenario, qint64 seed);
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> running_{false};
  std::atomic<bool> recording_{false};
  std::mutex request_mutex_;  // the requests below, from the GUI thread to the preview's
  std::optional<QString> start_dir_;
  QString robot_host_;
  int rtde_port_ = 30004;
  bool stop_recording_ = false;
};

// The Capture panel's source picker as core/camera's spec: kind, path, and the camera field (an
// intrinsics .json file, else a TUM camera name).
camera::SourceSpec picker_source_spec(const QString& kind, const QString& path,
                                      const QString& camera);

// A frame's RGB8 pixels as an image `width` wide (aspect kept); null for an empty frame.
QImage preview_image(int width, int height, const std::vector<std::uint8_t>& rgb, int out_width);

}  // namespace drawerbench::app
