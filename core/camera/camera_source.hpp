#pragma once

// Kept to C++17: the ROS 1 sources of this library are compiled as C++17 (ROS 1's generated
// message headers do not compile as C++20) and include this header.

#include <array>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "core/recording/demonstration.hpp"

namespace drawerbench::camera {

// One colour + depth pair from a camera source (docs/formats.md, "Camera sources").
struct CameraFrame {
  // width, height, rgb (RGB8, row-major) and depth (16-bit, units of depth_scale_m, 0 = none);
  // labels stay empty.
  recording::Frame image;
  recording::CameraIntrinsics intrinsics;  // of the image the depth is registered to
  double depth_scale_m = 0.001;
  double timestamp_s = 0.0;  // the source's clock: the colour image's stamp
  // False when the source's depth is in the depth camera's own frame (RealSense recordings);
  // the intrinsics are then the depth stream's.
  bool depth_aligned_to_color = true;
  // The capture pose when the source recorded one (our own demonstrations); otherwise empty and
  // the caller supplies it (record_demonstration's capture_pose, from the robot).
  std::optional<std::array<double, 6>> tcp_pose;
  std::optional<std::array<double, 6>> joints;
};

// Where frames come from: a recording on disk or a live camera. Not thread-safe: one thread
// opens the source and takes its frames.
class CameraSource {
 public:
  virtual ~CameraSource() = default;
  // A short description for logs: the kind and the file or topics ("TUM RGB-D /data/fr1_xyz").
  virtual std::string name() const = 0;
  // What the recording's meta.json calls its source: "demonstration", "tum", "rosbag", "ros".
  virtual std::string kind() const = 0;
  // Checks the input and prepares the frames (reads indexes, pairs colour and depth, waits for
  // camera_info); InputError naming the file, topic or field when something is wrong.
  virtual void open() = 0;
  // How many frames next() will give after open(); nullopt for a live source.
  virtual std::optional<std::size_t> frames() const = 0;
  // The next frame; nullopt at the end of a recording. A live source waits for it (InputError
  // when its streams deliver nothing, or nothing in sync, within its timeout).
  virtual std::optional<CameraFrame> next() = 0;
};

struct CapturePose {
  std::array<double, 6> tcp_pose{};  // UR pose of the TCP, base frame
  std::array<double, 6> joints{};    // rad
};

struct RecordOptions {
  // How many frames to record; 0 = every frame of a recording (a live source needs a count).
  std::size_t frames = 0;
  std::string scenario;  // free text for meta.json (what was recorded)
  // The capture pose of each frame, typically the robot's actual_TCP_pose and joints at the
  // frame's arrival. When empty: the pose the source recorded, else the identity (all zeros:
  // no robot). Every value must be finite.
  std::function<CapturePose(const CameraFrame&)> capture_pose;
};

struct RecordResult {
  std::size_t frames = 0;
  recording::DemonstrationMeta meta;  // as written
};

// Records frames from an opened or unopened source (open() is called when frames() and the
// first next() need it; pass a fresh source) into a demonstration directory with
// DemonstrationWriter. InputError when the source has no frames or its frames change size,
// intrinsics or depth scale mid-way; std::invalid_argument for a non-finite capture pose or a
// live source without a frame count.
RecordResult record_demonstration(CameraSource& source, const std::filesystem::path& out,
                                  const RecordOptions& options = {});

// The same one frame at a time, for a recording the operator starts and stops (the GUI's
// Record while previewing a live source): each add() writes the frame's images and meta.json at
// once, so everything added survives a crash. The demonstration folder is created with the
// first frame (its intrinsics and depth scale); a frame of another camera configuration, or a
// pose that is not finite, is refused (InputError / std::invalid_argument) and nothing of it is
// written.
class DemonstrationRecorder {
 public:
  // source_name: for messages; source_kind: meta.json's source.
  DemonstrationRecorder(std::filesystem::path out, std::string source_name, std::string source_kind,
                        std::string scenario = {});
  ~DemonstrationRecorder();
  void add(const CameraFrame& frame, const CapturePose& pose);
  std::size_t frames() const { return frames_; }
  // meta.json as written (after the first frame).
  const recording::DemonstrationMeta* meta() const;

 private:
  std::filesystem::path out_;
  std::string name_, kind_, scenario_;
  std::unique_ptr<recording::DemonstrationWriter> writer_;
  std::size_t frames_ = 0;
};

// A frame's own capture pose (zeros where the source recorded none).
CapturePose pose_of(const CameraFrame& frame);

}  // namespace drawerbench::camera
