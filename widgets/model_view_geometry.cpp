#include "widgets/model_view_geometry.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace drawerbench::widgets {

std::array<Eigen::Vector3d, 8> box_corners(const Eigen::Matrix4d& T_C_A, double width_m,
                                           double height_m, double depth_m) {
  const Eigen::Matrix3d R = T_C_A.block<3, 3>(0, 0);
  const Eigen::Vector3d t = T_C_A.block<3, 1>(0, 3);
  std::array<Eigen::Vector3d, 8> out;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d local((i & 4 ? 0.5 : -0.5) * depth_m, (i & 1 ? 0.5 : -0.5) * width_m,
                                (i & 2 ? 0.5 : -0.5) * height_m);
    out[static_cast<std::size_t>(i)] = t + R * local;
  }
  return out;
}

const std::array<std::array<int, 2>, 12>& box_edges() {
  static const std::array<std::array<int, 2>, 12> edges{{{0, 1},
                                                         {1, 3},
                                                         {3, 2},
                                                         {2, 0},  // near face (x = -depth/2)
                                                         {4, 5},
                                                         {5, 7},
                                                         {7, 6},
                                                         {6, 4},  // far face
                                                         {0, 4},
                                                         {1, 5},
                                                         {2, 6},
                                                         {3, 7}}};
  return edges;
}

const std::array<std::array<int, 4>, 6>& box_faces() {
  // Outward normals: -x, +x, -y, +y, -z, +z (S_A is right-handed).
  static const std::array<std::array<int, 4>, 6> faces{
      {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}}};
  return faces;
}

std::array<Eigen::Vector3d, 5> frustum_points(const recording::CameraIntrinsics& in,
                                              double depth_m) {
  if (!(in.fx > 0) || !(in.fy > 0)) {
    throw std::invalid_argument("frustum_points: focal lengths must be positive");
  }
  // Pixel u covers [u - 0.5, u + 0.5] in the OpenCV convention.
  const double u0 = -0.5, u1 = in.width - 0.5, v0 = -0.5, v1 = in.height - 0.5;
  auto at = [&](double u, double v) {
    return Eigen::Vector3d((u - in.cx) / in.fx * depth_m, (v - in.cy) / in.fy * depth_m, depth_m);
  };
  return {Eigen::Vector3d::Zero(), at(u0, v0), at(u1, v0), at(u1, v1), at(u0, v1)};
}

Eigen::Matrix4d hypothesis_frame(const vision::Hypothesis& h, const Eigen::Vector3d& up_C) {
  Eigen::Vector3d x = h.normal_C;
  if (!(x.norm() > 1e-9)) x = Eigen::Vector3d::UnitZ();
  x.normalize();
  auto in_plane = [&x](const Eigen::Vector3d& v) { return Eigen::Vector3d(v - x * x.dot(v)); };
  Eigen::Vector3d z = in_plane(up_C);
  if (!(z.norm() > 1e-6)) z = in_plane(-Eigen::Vector3d::UnitY());
  if (!(z.norm() > 1e-6)) z = in_plane(Eigen::Vector3d::UnitX());
  z.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 1>(0, 0) = x;
  T.block<3, 1>(0, 1) = y;
  T.block<3, 1>(0, 2) = z;
  T.block<3, 1>(0, 3) = h.centre_C;
  return T;
}

Eigen::Vector3d detection_up(const vision::DetectionResult& result) {
  if (result.cls != vision::ArticulationClass::kUnknown) {
    const Eigen::Vector3d z = result.T_C_A.block<3, 1>(0, 2);
    if (z.norm() > 1e-9) return z.normalized();
  }
  return -Eigen::Vector3d::UnitY();
}

Eigen::Matrix4d model_pose_at_frame(const vision::DetectionResult& result, int frame) {
  const Eigen::Matrix4d& T = result.T_C_A;
  if (frame < 0) return T;
  const auto k = static_cast<std::size_t>(frame);
  const Eigen::Vector3d x = T.block<3, 1>(0, 0);
  if (result.cls == vision::ArticulationClass::kDrawer) {
    if (k >= result.states_m.size()) return T;
    Eigen::Matrix4d out = T;
    out.block<3, 1>(0, 3) -= x * result.states_m[k];
    return out;
  }
  if (result.cls == vision::ArticulationClass::kDoor) {
    if (k >= result.states_rad.size() || !result.hinge_point_C || !result.hinge_axis_C) return T;
    const Eigen::Vector3d h = *result.hinge_point_C;
    const Eigen::Vector3d a = result.hinge_axis_C->normalized();
    const Eigen::Vector3d c0 = T.block<3, 1>(0, 3);
    Eigen::Vector3d closed_dir = (c0 - h) - a * a.dot(c0 - h);
    if (!(closed_dir.norm() > 1e-9)) return T;
    closed_dir.normalize();
    // The detector's angle runs from closed_dir towards the open side, -x_A.
    Eigen::Vector3d n = closed_dir.cross(-x);
    if (!(n.norm() > 1e-9)) return T;
    n.normalize();
    const Eigen::Matrix3d R = Eigen::AngleAxisd(result.states_rad[k], n).toRotationMatrix();
    Eigen::Matrix4d turn = Eigen::Matrix4d::Identity();
    turn.block<3, 3>(0, 0) = R;
    turn.block<3, 1>(0, 3) = h - R * h;
    return turn * T;
  }
  return T;
}

std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> hinge_segment(
    const vision::DetectionResult& result) {
  if (result.cls != vision::ArticulationClass::kDoor || !result.hinge_point_C ||
      !result.hinge_axis_C || !(result.hinge_axis_C->norm() > 1e-9)) {
    return std::nullopt;
  }
  const Eigen::Vector3d a = result.hinge_axis_C->normalized();
  const Eigen::Vector3d h = *result.hinge_point_C;
  const Eigen::Vector3d c0 = result.T_C_A.block<3, 1>(0, 3);
  const Eigen::Vector3d z = result.T_C_A.block<3, 1>(0, 2);
  const Eigen::Vector3d mid = h + a * a.dot(c0 - h);
  const double extent = std::abs(a.dot(z)) > 0.7 ? result.height_m : result.width_m;
  const double half = 0.5 * extent + 0.05;
  return std::make_pair(Eigen::Vector3d(mid - a * half), Eigen::Vector3d(mid + a * half));
}

std::vector<double> relative_scores(const std::vector<vision::Hypothesis>& hypotheses) {
  double best = 0.0;
  for (const auto& h : hypotheses) {
    if (std::isfinite(h.score)) best = std::max(best, h.score);
  }
  std::vector<double> out;
  out.reserve(hypotheses.size());
  for (const auto& h : hypotheses) {
    out.push_back(best > 0.0 && std::isfinite(h.score) ? std::clamp(h.score / best, 0.0, 1.0)
                                                       : 0.0);
  }
  return out;
}

Rgb confidence_colour(double confidence) {
  const double t = std::isfinite(confidence) ? std::clamp(confidence, 0.0, 1.0) : 0.0;
  static constexpr double kLow[3] = {235, 65, 55}, kMid[3] = {255, 180, 30},
                          kHigh[3] = {80, 230, 90};
  const double* a = t < 0.5 ? kLow : kMid;
  const double* b = t < 0.5 ? kMid : kHigh;
  const double s = t < 0.5 ? t / 0.5 : (t - 0.5) / 0.5;
  Rgb out{};
  for (int c = 0; c < 3; ++c) {
    out[static_cast<std::size_t>(c)] =
        static_cast<std::uint8_t>(std::lround(a[c] + (b[c] - a[c]) * s));
  }
  return out;
}

Eigen::Matrix4d scene_frame_without_model(const Eigen::Vector3d& centre_C) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 1>(0, 0) = Eigen::Vector3d::UnitZ();
  T.block<3, 1>(0, 2) = -Eigen::Vector3d::UnitY();
  T.block<3, 1>(0, 1) = (-Eigen::Vector3d::UnitY()).cross(Eigen::Vector3d::UnitZ());
  T.block<3, 1>(0, 3) = centre_C;
  return T;
}

ViewDirection preset_direction(ViewPreset preset, const Eigen::Matrix4d& T_C_A) {
  const Eigen::Vector3d x = T_C_A.block<3, 1>(0, 0).normalized();
  const Eigen::Vector3d y = T_C_A.block<3, 1>(0, 1).normalized();
  const Eigen::Vector3d z = T_C_A.block<3, 1>(0, 2).normalized();
  switch (preset) {
    case ViewPreset::kCamera:
      return {Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitY()};
    case ViewPreset::kFront:
      return {x, z};
    case ViewPreset::kTop:
      return {-z, x};
    case ViewPreset::kSide:
      return {y, z};
  }
  return {Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitY()};
}

CameraPose fit_view(const ViewDirection& view, const std::vector<Eigen::Vector3d>& points,
                    double view_angle_deg, double aspect, double margin) {
  const Eigen::Vector3d dir = view.direction.normalized();
  const Eigen::Vector3d up = (view.view_up - dir * dir.dot(view.view_up)).normalized();
  const Eigen::Vector3d right = dir.cross(up);
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (const auto& p : points) {
    const double c[3] = {p.dot(right), p.dot(up), p.dot(dir)};
    for (int i = 0; i < 3; ++i) {
      lo[i] = std::min(lo[i], c[i]);
      hi[i] = std::max(hi[i], c[i]);
    }
  }
  if (points.empty()) {
    for (int i = 0; i < 3; ++i) lo[i] = hi[i] = 0.0;
  }
  const double tan_v = std::tan(0.5 * view_angle_deg * std::numbers::pi / 180.0);
  const double tan_h = tan_v * (aspect > 0 ? aspect : 1.0);
  const double half_r = std::max(0.5 * margin * (hi[0] - lo[0]), 1e-3);
  const double half_u = std::max(0.5 * margin * (hi[1] - lo[1]), 1e-3);
  const double distance = std::max(half_r / tan_h, half_u / tan_v);
  const Eigen::Vector3d across = right * 0.5 * (lo[0] + hi[0]) + up * 0.5 * (lo[1] + hi[1]);
  CameraPose out;
  out.position = across + dir * (lo[2] - distance);
  out.focal_point = across + dir * (0.5 * (lo[2] + hi[2]));
  if ((out.focal_point - out.position).dot(dir) < 1e-3) out.focal_point = out.position + dir;
  out.view_up = up;
  return out;
}

double camera_view_angle_deg(const recording::CameraIntrinsics& in) {
  if (!(in.fy > 0) || in.height <= 0) {
    throw std::invalid_argument("camera_view_angle_deg: fy and the height must be positive");
  }
  return 2.0 * std::atan(0.5 * in.height / in.fy) * 180.0 / std::numbers::pi;
}

Eigen::Vector2d camera_window_center(const recording::CameraIntrinsics& in) {
  if (in.width <= 0 || in.height <= 0) {
    throw std::invalid_argument("camera_window_center: the image size must be positive");
  }
  // VTK puts the view axis at normalised device coordinate -window_center; the principal point
  // (cx, cy) lies at display x = cx + 0.5, y = height - (cy + 0.5) (display y runs up).
  return {1.0 - 2.0 * (in.cx + 0.5) / in.width, 2.0 * (in.cy + 0.5) / in.height - 1.0};
}

void frame_to_cloud(const recording::Frame& frame, const recording::CameraIntrinsics& in,
                    double depth_scale_m, Cloud& out) {
  const auto n = static_cast<std::size_t>(in.width) * static_cast<std::size_t>(in.height);
  if (in.width <= 0 || in.height <= 0 || frame.width != in.width || frame.height != in.height ||
      frame.depth.size() != n || frame.rgb.size() != 3 * n) {
    throw std::invalid_argument("frame_to_cloud: the frame is " + std::to_string(frame.width) +
                                "x" + std::to_string(frame.height) + ", the intrinsics " +
                                std::to_string(in.width) + "x" + std::to_string(in.height));
  }
  if (!(in.fx > 0) || !(in.fy > 0) || !(depth_scale_m > 0)) {
    throw std::invalid_argument("frame_to_cloud: focal lengths and depth scale must be positive");
  }
  std::vector<float> xs(static_cast<std::size_t>(in.width));
  for (int u = 0; u < in.width; ++u) {
    xs[static_cast<std::size_t>(u)] = static_cast<float>((u - in.cx) / in.fx);
  }
  out.xyz.resize(3 * n);
  out.rgb.resize(3 * n);
  std::size_t count = 0;
  const auto scale = static_cast<float>(depth_scale_m);
  for (int v = 0; v < in.height; ++v) {
    const auto yv = static_cast<float>((v - in.cy) / in.fy);
    const std::size_t row = static_cast<std::size_t>(v) * static_cast<std::size_t>(in.width);
    for (int u = 0; u < in.width; ++u) {
      const std::size_t i = row + static_cast<std::size_t>(u);
      const std::uint16_t d = frame.depth[i];
      if (d == 0) continue;
      const float z = d * scale;
      float* p = &out.xyz[3 * count];
      p[0] = xs[static_cast<std::size_t>(u)] * z;
      p[1] = yv * z;
      p[2] = z;
      std::uint8_t* c = &out.rgb[3 * count];
      c[0] = frame.rgb[3 * i];
      c[1] = frame.rgb[3 * i + 1];
      c[2] = frame.rgb[3 * i + 2];
      ++count;
    }
  }
  out.xyz.resize(3 * count);
  out.rgb.resize(3 * count);
}

PreparedDemonstration prepare_demonstration(const std::filesystem::path& dir) {
  PreparedDemonstration p;
  p.dir = dir;
  p.meta = recording::read_demonstration_meta(dir);
  if (p.meta.frames.empty()) {
    throw std::runtime_error(dir.string() + ": the demonstration has no frames");
  }
  p.first = recording::read_frame(dir, p.meta, 0);
  frame_to_cloud(p.first, p.meta.intrinsics, p.meta.depth_scale_m, p.cloud);
  return p;
}

}  // namespace drawerbench::widgets
