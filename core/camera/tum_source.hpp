#pragma once

// Kept to C++17 (see camera_source.hpp).

#include <filesystem>
#include <string>
#include <vector>

#include "core/camera/camera_source.hpp"

namespace drawerbench::camera {

// TUM RGB-D's published intrinsics (https://cvg.cit.tum.de/data/datasets/rgbd-dataset, "file
// formats"): "fr1", "fr2", "fr3" (640x480) and "ros" (the ROS default, 525 / 319.5 / 239.5).
// InputError for another name.
recording::CameraIntrinsics tum_intrinsics(const std::string& camera);

// Intrinsics from a JSON file: {"width", "height", "fx", "fy", "cx", "cy"} at the top level, or
// the same members under "intrinsics" (a demonstration's meta.json) or "camera" (a calibration
// file). InputError with the field path otherwise.
recording::CameraIntrinsics read_intrinsics_file(const std::filesystem::path& path);

struct TumOptions {
  // Colour/depth pairs from this file ("t_rgb rgb/x.png t_depth depth/y.png", associate.py's
  // output, either order) instead of pairing rgb.txt with depth.txt by nearest timestamp.
  std::filesystem::path associations;
  double tolerance_s = 0.02;  // nearest-timestamp pairing: the largest |t_rgb - t_depth|
  // Intrinsics: this file when given, else the named TUM camera, else the camera named in the
  // sequence's directory ("rgbd_dataset_freiburg1_xyz" is fr1).
  std::filesystem::path intrinsics_file;
  std::string camera;
};

// A sequence in the TUM RGB-D layout: rgb/ and depth/ PNGs listed in rgb.txt and depth.txt
// ("timestamp filename" lines, '#' comments), depth 16-bit at 5000 units per metre (depth scale
// 0.0002 m), registered to colour.
class TumSource : public CameraSource {
 public:
  explicit TumSource(std::filesystem::path dir, TumOptions options = {});
  std::string name() const override;
  std::string kind() const override { return "tum"; }
  void open() override;
  std::optional<std::size_t> frames() const override;
  std::optional<CameraFrame> next() override;

  struct Pair {
    double timestamp_s;        // the colour image's
    std::string color, depth;  // relative to the sequence's directory
  };
  // The associated pairs after open(), in time order.
  const std::vector<Pair>& pairs() const { return pairs_; }

 private:
  std::filesystem::path dir_;
  TumOptions options_;
  bool opened_ = false;
  recording::CameraIntrinsics intrinsics_;
  std::vector<Pair> pairs_;
  std::size_t next_ = 0;
};

}  // namespace drawerbench::camera
