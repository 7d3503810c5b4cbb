#include "core/camera/registration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace drawerbench::camera {

RigidTransform rigid_from_quaternion(double qx, double qy, double qz, double qw, double tx,
                                     double ty, double tz) {
  const double n = std::sqrt(qx * qx + qy * qy + qz * qz + qw * qw);
  if (!(n > 1e-9) || !std::isfinite(n)) {
    throw std::invalid_argument("rigid_from_quaternion: the quaternion has no length");
  }
  qx /= n;
  qy /= n;
  qz /= n;
  qw /= n;
  RigidTransform T;
  T.R = {1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw),     2 * (qx * qz + qy * qw),
         2 * (qx * qy + qz * qw),     1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw),
         2 * (qx * qz - qy * qw),     2 * (qy * qz + qx * qw),     1 - 2 * (qx * qx + qy * qy)};
  T.t = {tx, ty, tz};
  return T;
}

RigidTransform compose(const RigidTransform& a, const RigidTransform& b) {
  RigidTransform c;
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) {
      double s = 0.0;
      for (int j = 0; j < 3; ++j) s += a.R[r * 3 + j] * b.R[j * 3 + k];
      c.R[r * 3 + k] = s;
    }
    double s = a.t[r];
    for (int j = 0; j < 3; ++j) s += a.R[r * 3 + j] * b.t[j];
    c.t[r] = s;
  }
  return c;
}

RigidTransform inverse(const RigidTransform& a) {
  RigidTransform c;
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) c.R[r * 3 + k] = a.R[k * 3 + r];
  }
  for (int r = 0; r < 3; ++r) {
    double s = 0.0;
    for (int j = 0; j < 3; ++j) s += c.R[r * 3 + j] * a.t[j];
    c.t[r] = -s;
  }
  return c;
}

namespace {

void check(const recording::CameraIntrinsics& k, const char* which) {
  if (k.width <= 0 || k.height <= 0 || !(k.fx > 0) || !(k.fy > 0) || !std::isfinite(k.cx) ||
      !std::isfinite(k.cy)) {
    throw std::invalid_argument(std::string("register_depth: the ") + which +
                                " camera's size or focal lengths are not positive");
  }
}

}  // namespace

std::vector<std::uint16_t> register_depth(const std::vector<std::uint16_t>& depth,
                                          const recording::CameraIntrinsics& from,
                                          const RigidTransform& to_from,
                                          const recording::CameraIntrinsics& to,
                                          double depth_scale_m) {
  check(from, "depth");
  check(to, "target");
  if (depth.size() !=
      static_cast<std::size_t>(from.width) * static_cast<std::size_t>(from.height)) {
    throw std::invalid_argument(
        "register_depth: the depth image does not have the depth "
        "camera's size");
  }
  if (!(depth_scale_m > 0)) throw std::invalid_argument("register_depth: depth scale <= 0");
  constexpr double kNone = std::numeric_limits<double>::infinity();
  std::vector<double> best(static_cast<std::size_t>(to.width) * static_cast<std::size_t>(to.height),
                           kNone);
  const auto& R = to_from.R;
  const auto& t = to_from.t;
  for (int v = 0; v < from.height; ++v) {
    for (int u = 0; u < from.width; ++u) {
      const std::uint16_t d = depth[static_cast<std::size_t>(v) * from.width + u];
      if (d == 0) continue;
      const double z = d * depth_scale_m;
      // The footprint: the pixel's corners at its depth, in the target image.
      double u0 = kNone, v0 = kNone, u1 = -kNone, v1 = -kNone, zt = 0.0;
      bool behind = false;
      for (const double du : {-0.5, 0.5}) {
        for (const double dv : {-0.5, 0.5}) {
          const double x = (u + du - from.cx) / from.fx * z, y = (v + dv - from.cy) / from.fy * z;
          const double X = R[0] * x + R[1] * y + R[2] * z + t[0];
          const double Y = R[3] * x + R[4] * y + R[5] * z + t[1];
          const double Z = R[6] * x + R[7] * y + R[8] * z + t[2];
          if (Z <= 1e-6) {
            behind = true;
            continue;
          }
          const double pu = to.fx * X / Z + to.cx, pv = to.fy * Y / Z + to.cy;
          u0 = std::min(u0, pu);
          u1 = std::max(u1, pu);
          v0 = std::min(v0, pv);
          v1 = std::max(v1, pv);
          zt += 0.25 * Z;
        }
      }
      if (behind) continue;
      // Target pixel (a, b) has its centre at (a, b): filled when u0 <= a < u1, v0 <= b < v1.
      const int a0 = std::max(0, static_cast<int>(std::ceil(u0)));
      const int a1 = std::min(to.width - 1, static_cast<int>(std::ceil(u1)) - 1);
      const int b0 = std::max(0, static_cast<int>(std::ceil(v0)));
      const int b1 = std::min(to.height - 1, static_cast<int>(std::ceil(v1)) - 1);
      for (int b = b0; b <= b1; ++b) {
        for (int a = a0; a <= a1; ++a) {
          double& cell = best[static_cast<std::size_t>(b) * to.width + a];
          cell = std::min(cell, zt);
        }
      }
    }
  }
  std::vector<std::uint16_t> out(best.size(), 0);
  for (std::size_t i = 0; i < best.size(); ++i) {
    if (!std::isfinite(best[i])) continue;
    const double units = std::round(best[i] / depth_scale_m);
    out[i] = units >= 1 && units <= 65535 ? static_cast<std::uint16_t>(units) : 0;
  }
  return out;
}

}  // namespace drawerbench::camera
