#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace drawerbench::recording {

// A recorded demonstration (docs/formats.md, "Demonstration"): a directory with meta.json,
// color/NNNNNN.png (8-bit RGB), depth/NNNNNN.png (16-bit, depth_scale_m per unit, aligned to
// colour) and, from the simulator, labels/NNNNNN.png (16-bit part ids) and ground_truth.json.

struct CameraIntrinsics {
  int width = 640, height = 480;
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

struct FrameInfo {
  int index = 0;
  double timestamp_s = 0.0;
  std::string color;  // paths relative to the directory
  std::string depth;
  std::string labels;                // empty when not recorded
  std::array<double, 6> tcp_pose{};  // UR pose of the TCP at capture (base frame)
  std::array<double, 6> joints{};    // rad
};

struct DemonstrationMeta {
  std::string source = "simulator";  // or "camera", "rosbag", ...
  std::string scenario;              // simulator: the scenario's name
  CameraIntrinsics intrinsics;
  double depth_scale_m = 0.00025;
  bool depth_aligned_to_color = true;
  std::vector<FrameInfo> frames;
};

struct Frame {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;      // RGB8, row-major
  std::vector<std::uint16_t> depth;   // units of depth_scale_m, 0 = none
  std::vector<std::uint16_t> labels;  // optional (empty)
};

// Writes frames as they come: every frame's images first, then meta.json is replaced
// atomically (write to a temporary file, rename), so a crash leaves a valid recording of the
// frames written so far. Refuses a directory that already holds a demonstration.
class DemonstrationWriter {
 public:
  DemonstrationWriter(const std::filesystem::path& dir, DemonstrationMeta meta);
  void add(const Frame& frame, double timestamp_s, const std::array<double, 6>& tcp_pose,
           const std::array<double, 6>& joints);
  // Any extra JSON document next to meta.json (ground_truth.json), written atomically.
  void write_json(const std::string& name, const std::string& json_text);
  const DemonstrationMeta& meta() const { return meta_; }

 private:
  void write_meta();
  std::filesystem::path dir_;
  DemonstrationMeta meta_;
};

// Reads meta.json (InputError with the file and field for anything malformed).
DemonstrationMeta read_demonstration_meta(const std::filesystem::path& dir);
// Reads one frame's images; InputError names the file when it is missing or of the wrong size
// or type.
Frame read_frame(const std::filesystem::path& dir, const DemonstrationMeta& meta, int index);
// Only the depth image of a frame (what the detector needs; the same checks as read_frame).
std::vector<std::uint16_t> read_depth(const std::filesystem::path& dir,
                                      const DemonstrationMeta& meta, int index);
// Only the colour image of a frame, as 8-bit grey (row-major; the same checks as read_frame).
std::vector<std::uint8_t> read_grey(const std::filesystem::path& dir, const DemonstrationMeta& meta,
                                    int index);

}  // namespace drawerbench::recording
