#pragma once

// Depth registered into another camera's image (RealSense SDK recordings keep depth in the depth
// camera's own frame and size; the detector needs it per colour pixel). No ROS and no Eigen in
// this header: the ROS sources (C++17) use it too.

#include <array>
#include <cstdint>
#include <vector>

#include "core/recording/demonstration.hpp"

namespace drawerbench::camera {

// A rigid transform p_to = R * p_from + t (R row-major, metres).
struct RigidTransform {
  std::array<double, 9> R{1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::array<double, 3> t{0, 0, 0};
};

// From a quaternion (x, y, z, w; normalised here) and a translation.
RigidTransform rigid_from_quaternion(double qx, double qy, double qz, double qw, double tx,
                                     double ty, double tz);
// a * b (apply b first), and the inverse.
RigidTransform compose(const RigidTransform& a, const RigidTransform& b);
RigidTransform inverse(const RigidTransform& a);

// The depth image `depth` (from.width x from.height, units of depth_scale_m, 0 = none) seen by
// the camera `to`, `to_from` moving points from the depth camera's frame into it: each depth
// pixel's footprint (its corners deprojected at its depth, moved, projected) is filled in the
// target image, the nearest depth winning where footprints overlap; target pixels no footprint
// reaches have no depth. Lens distortion is not modelled (pinhole intrinsics on both sides).
// Throws std::invalid_argument when `depth` does not have from's size or a size or focal length
// is not positive.
std::vector<std::uint16_t> register_depth(const std::vector<std::uint16_t>& depth,
                                          const recording::CameraIntrinsics& from,
                                          const RigidTransform& to_from,
                                          const recording::CameraIntrinsics& to,
                                          double depth_scale_m);

}  // namespace drawerbench::camera
