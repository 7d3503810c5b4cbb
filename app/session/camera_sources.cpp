#include "app/session/camera_sources.hpp"

#include <chrono>
#include <stdexcept>
#include <thread>

#include "core/kinematics/forward_kinematics.hpp"
#include "core/robot/rtde_client.hpp"

namespace drawerbench::session {

using namespace std::chrono_literals;

SimCameraSource::SimCameraSource(const sim::Scenario& scenario,
                                 const sim::SimController& controller, std::uint64_t seed,
                                 sim::CameraOptions options)
    : scenario_(scenario), controller_(controller), cell_(scenario), camera_(options), rng_(seed) {
  camera_.set_scene(cell_);
}

std::optional<camera::CameraFrame> SimCameraSource::next() {
  const sim::ControllerState st = controller_.state();
  for (const auto& a : controller_.cell_state().articulations)
    cell_.set_articulation_position(a.name, a.position);
  camera_.set_scene(cell_);
  const Eigen::Isometry3d T_B_C =
      kinematics::forward_kinematics(scenario_.robot, st.actual_q) * scenario_.tool.camera_mount;
  const auto f = camera_.capture(T_B_C, rng_);
  if (!f) return std::nullopt;
  camera::CameraFrame out;
  out.image.width = f->width;
  out.image.height = f->height;
  out.image.rgb = f->rgb;
  out.image.depth = f->depth;
  const auto& k = camera_.options().intrinsics;
  out.intrinsics = {k.width, k.height, k.fx, k.fy, k.cx, k.cy};
  out.depth_scale_m = f->depth_scale_m;
  out.timestamp_s = st.timestamp;
  out.tcp_pose = st.actual_tcp_pose.to_array();
  std::array<double, 6> q{};
  for (std::size_t i = 0; i < 6; ++i) q[i] = st.actual_q[i];
  out.joints = q;
  return out;
}

std::function<camera::CapturePose(const camera::CameraFrame&)> robot_capture_pose(
    const std::string& host, std::uint16_t rtde_port) {
  robot::RtdeClientOptions o;
  o.host = host;
  o.port = rtde_port;
  auto client = std::make_shared<robot::RtdeClient>(o);
  client->connect();
  const auto recipe = std::make_shared<robot::OutputRecipe>(
      client->setup_outputs({"timestamp", "actual_TCP_pose", "actual_q"}));
  client->start();
  return [client, recipe, host](const camera::CameraFrame&) {
    std::optional<robot::DataPackage> p = client->latest();
    for (int i = 0; !p && i < 200; ++i) {
      std::this_thread::sleep_for(10ms);
      p = client->latest();
    }
    if (!p) throw std::runtime_error("no RTDE state from " + host + " within 2 s");
    camera::CapturePose pose;
    pose.tcp_pose = p->get<std::array<double, 6>>(*recipe, "actual_TCP_pose");
    pose.joints = p->get<std::array<double, 6>>(*recipe, "actual_q");
    return pose;
  };
}

}  // namespace drawerbench::session
