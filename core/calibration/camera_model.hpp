#pragma once

#include <Eigen/Geometry>
#include <array>
#include <nlohmann/json.hpp>
#include <string>

namespace drawerbench::calibration {

// A pinhole camera with Brown-Conrady distortion (OpenCV's k1 k2 p1 p2 k3); pixel (0, 0) is the
// centre of the top-left pixel, as in OpenCV.
struct CameraIntrinsics {
  int width = 0, height = 0;
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  std::array<double, 5> distortion{};  // k1, k2, p1, p2, k3
  std::string source;                  // "factory", "calibrated", "simulator", a file...

  // Image point of a point in the camera frame (z forward); z must be > 0.
  Eigen::Vector2d project(const Eigen::Vector3d& p_C) const;
};

// JSON: {"width": 640, "height": 480, "fx": .., "fy": .., "cx": .., "cy": ..,
//        "distortion": [k1, k2, p1, p2, k3] (optional, zeros), "source": ".." (optional)}.
// Throws InputError naming source and field (sizes, positive focal lengths, centre inside).
CameraIntrinsics intrinsics_from_json(const nlohmann::json& value, const std::string& source,
                                      const std::string& path = {});
nlohmann::json intrinsics_to_json(const CameraIntrinsics& k);

}  // namespace drawerbench::calibration
