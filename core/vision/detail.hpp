#pragma once

// Helpers shared by the detector, the state estimator and the PLY export (not a public API).
#include <Eigen/Core>
#include <cmath>
#include <optional>
#include <random>
#include <vector>

#include "core/vision/detector.hpp"

namespace drawerbench::vision::detail {

// A plane n.p = d with |n| = 1.
struct Plane {
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  double d = 0.0;
  double distance(const Eigen::Vector3d& p) const { return n.dot(p) - d; }
};

// The 3D point of pixel (u, v) in frame k, or nullopt without depth.
inline std::optional<Eigen::Vector3d> point_at(const DepthSequence& s, int k, int u, int v) {
  const float z =
      s.depth_m[static_cast<std::size_t>(k)][static_cast<std::size_t>(v) * s.width() + u];
  if (!std::isfinite(z)) return std::nullopt;
  const auto& in = s.intrinsics;
  return Eigen::Vector3d((u - in.cx) / in.fx * z, (v - in.cy) / in.fy * z, z);
}

// Least-squares plane through points (the smallest eigenvector of their covariance).
Plane fit_plane(const std::vector<Eigen::Vector3d>& points);

// RANSAC: the plane with the most points within `inlier_m`, refined by least squares on its
// inliers. Empty when fewer than 3 points.
std::optional<Plane> ransac_plane(const std::vector<Eigen::Vector3d>& points, double inlier_m,
                                  int iterations, std::mt19937& rng);

// The value with the most support among `values` (bins of `bin` wide between lo and hi, then
// the mean within one bin of the peak); nullopt with fewer than min_support values in the peak.
std::optional<double> vote(const std::vector<double>& values, double lo, double hi, double bin,
                           int min_support, int* support = nullptr);

// Angle of point p about the hinge (point h, unit axis a), measured from the closed door's
// in-plane direction `closed_dir` (unit, orthogonal to a), positive towards `open_side`.
double door_angle(const Eigen::Vector3d& p, const Eigen::Vector3d& h, const Eigen::Vector3d& a,
                  const Eigen::Vector3d& closed_dir, const Eigen::Vector3d& open_side);

}  // namespace drawerbench::vision::detail
