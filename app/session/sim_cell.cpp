#include "app/session/sim_cell.hpp"

#include <chrono>
#include <cmath>

#include "app/session/ur_ports.hpp"
#include "core/calibration/hand_eye.hpp"
#include "core/kinematics/forward_kinematics.hpp"

namespace drawerbench::session {

// ---------------------------------------------------------------- SimCellServers

SimCellServers::SimCellServers(const sim::Scenario& scenario, double speedup, bool with_gripper) {
  sim::ControllerOptions co;
  co.clock_speedup = speedup;
  controller = std::make_unique<sim::SimController>(scenario, co);
  sim::RtdeServerOptions ro;
  ro.port = 0;
  rtde = std::make_unique<sim::RtdeServer>(*controller, ro);
  sim::PrimaryServerOptions po;
  po.primary_port = 0;
  po.secondary_port = 0;
  po.realtime_port = 0;
  primary = std::make_unique<sim::PrimaryServer>(*controller, po);
  if (with_gripper) {
    sim::RobotiqModbusServerOptions go;
    go.port = 0;
    gripper = std::make_unique<sim::RobotiqModbusServer>(controller->gripper(), go);
  }
  controller->start_realtime();
}

SimCellServers::~SimCellServers() {
  if (gripper) gripper->stop();
  rtde->stop();
  primary->stop();
  controller->stop_realtime();
}

// ---------------------------------------------------------------- cameras

SimTrialCamera::SimTrialCamera(const sim::Scenario& scenario, const sim::SimController& controller,
                               std::uint64_t seed, bool lose_frames)
    : scenario_(scenario),
      controller_(controller),
      cell_(scenario),
      rng_(seed),
      lose_frames_(lose_frames) {}

std::optional<vision::DepthSequence> SimTrialCamera::frame() {
  if (lose_frames_) return std::nullopt;
  const sim::ControllerState st = controller_.state();
  for (const auto& a : controller_.cell_state().articulations)
    cell_.set_articulation_position(a.name, a.position);
  sim::SimCamera camera;
  camera.set_scene(cell_);
  const Eigen::Isometry3d T_B_C =
      kinematics::forward_kinematics(scenario_.robot, st.actual_q) * scenario_.tool.camera_mount;
  const auto f = camera.capture(T_B_C, rng_);
  if (!f) return std::nullopt;
  vision::DepthSequence seq;
  const auto& k = camera.options().intrinsics;
  seq.intrinsics = {k.width, k.height, k.fx, k.fy, k.cx, k.cy};
  std::vector<float> depth(f->depth.size());
  for (std::size_t i = 0; i < depth.size(); ++i) {
    depth[i] =
        f->depth[i] == 0 ? std::nanf("") : static_cast<float>(f->depth[i] * f->depth_scale_m);
  }
  seq.depth_m.push_back(std::move(depth));
  seq.tcp_poses.push_back(st.actual_tcp_pose.to_array());
  seq.timestamps_s.push_back(st.timestamp);
  return seq;
}

SimWristCamera::SimWristCamera(const sim::Scenario& scenario, const sim::SimController& controller,
                               std::uint64_t seed)
    : scenario_(scenario), controller_(controller), cell_(scenario), rng_(seed) {
  sim::CameraOptions o;
  o.depth.enabled = false;  // the board is found in colour
  camera_ = std::make_unique<sim::SimCamera>(o);
  camera_->set_scene(cell_);
}

std::optional<calibration::GreyImage> SimWristCamera::grab() {
  const sim::ControllerState st = controller_.state();
  last_T_B_C_ =
      kinematics::forward_kinematics(scenario_.robot, st.actual_q) * scenario_.tool.camera_mount;
  last_T_B_T_ = geometry::to_isometry(st.actual_tcp_pose);
  const auto frame = camera_->capture(last_T_B_C_, rng_);
  if (!frame) return std::nullopt;
  return calibration::grey_from_rgb(frame->rgb.data(), frame->width, frame->height);
}

calibration::CameraIntrinsics intrinsics_from_render(const sim::render::Intrinsics& k) {
  calibration::CameraIntrinsics c;
  c.width = k.width;
  c.height = k.height;
  c.fx = k.fx;
  c.fy = k.fy;
  c.cx = k.cx;
  c.cy = k.cy;
  c.source = "factory (simulated L515)";
  return c;
}

// ---------------------------------------------------------------- calibration

sim::Scenario calibration_scenario(const std::string& name, std::uint64_t seed,
                                   const calibration::BoardConfig& b,
                                   Eigen::Isometry3d* T_B_C_start) {
  sim::Scenario s = sim::builtin_scenario(name, seed);
  if (s.recording_q) s.initial_q = s.recording_q;
  if (!s.initial_q) s.initial_q = kinematics::Joints{0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0};
  const Eigen::Isometry3d T_B_C =
      kinematics::forward_kinematics(s.robot, *s.initial_q) * s.tool.camera_mount;
  std::mt19937_64 rng(seed * 7919 + 17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  sim::BoardSpec spec;
  spec.name = "calibration board";
  spec.type = b.type == calibration::BoardConfig::Type::kCharuco
                  ? sim::BoardSpec::Type::kCharuco
                  : sim::BoardSpec::Type::kChessboard;
  spec.squares_x = b.squares_x;
  spec.squares_y = b.squares_y;
  spec.square_m = b.square_m;
  spec.marker_m = b.marker_m;
  spec.dictionary = b.dictionary;
  // Facing the camera: the board's +z towards it, its x along the image's x.
  const double distance = 0.5 + 0.05 * u(rng);
  spec.pose = T_B_C * Eigen::Translation3d(0.02 * u(rng), 0.02 * u(rng), distance) *
              Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
              Eigen::AngleAxisd(0.15 * u(rng), Eigen::Vector3d::UnitX()) *
              Eigen::AngleAxisd(0.15 * u(rng), Eigen::Vector3d::UnitY()) *
              Eigen::AngleAxisd(0.2 * u(rng), Eigen::Vector3d::UnitZ());
  s.boards.push_back(spec);
  if (T_B_C_start != nullptr) *T_B_C_start = T_B_C;
  return s;
}

calibration::WorkcellModel workcell_from(const sim::Scenario& scenario) {
  calibration::WorkcellModel cell;
  const sim::SimCell sc(scenario);
  for (const sim::CellBox& b : sc.boxes()) {
    cell.obstacles.push_back({b.name, b.pose, b.size});
  }
  // The tool as spheres in the TCP frame: flange and sensor, gripper body, fingertips, camera.
  cell.tool_spheres = {{Eigen::Vector3d(0, 0, 0.02), 0.055},
                       {Eigen::Vector3d(0, 0, 0.12), 0.07},
                       {Eigen::Vector3d(0, 0, 0.24), 0.06},
                       {scenario.tool.camera_mount.translation(), 0.05}};
  cell.self_spheres = {{scenario.tool.camera_mount.translation(), 0.05}};
  cell.floor_z_m = -0.05;
  return cell;
}

SimHandEye simulated_hand_eye(
    const std::string& scenario_name, std::uint64_t seed, std::size_t samples, double speedup,
    const calibration::BoardConfig& board, const std::function<void(const std::string&)>& progress,
    const decltype(calibration::AutoCalibrationOptions::on_image)& on_image) {
  SimHandEye out;
  Eigen::Isometry3d T_B_C0;
  const sim::Scenario scenario = calibration_scenario(scenario_name, seed, board, &T_B_C0);
  SimCellServers cell(scenario, speedup);
  UrCalibrationRobot robot("127.0.0.1", cell.rtde->port(), cell.primary->primary_port(), 1.0, 1.4);
  SimWristCamera camera(scenario, *cell.controller, seed * 104729 + 3);
  out.intrinsics = intrinsics_from_render(camera.options().intrinsics);
  calibration::AutoCalibrationOptions ao;
  ao.samples = samples;
  ao.viewpoints.seed = seed;
  ao.cell = workcell_from(scenario);
  ao.collect.settle_s = 0.2;
  ao.progress = progress;
  ao.on_image = on_image;
  const auto t0 = std::chrono::steady_clock::now();
  out.run = calibration::auto_calibrate(robot, camera, scenario.robot, board, out.intrinsics, ao);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.truth = camera.true_T_T_C();
  return out;
}

calibration::CalibrationFile simulated_calibration(const std::string& scenario, std::uint64_t seed,
                                                   double speedup, double* error_translation_m,
                                                   double* error_rotation_deg) {
  const calibration::BoardConfig board;  // the default ChArUco board of `calibrate board`
  const SimHandEye he = simulated_hand_eye(scenario, seed, 15, speedup, board);
  calibration::CalibrationFile f;
  f.camera = he.intrinsics;
  f.board = board;
  f.hand_eye = calibration::hand_eye_entry(he.run.result);
  if (error_translation_m)
    *error_translation_m = calibration::translation_difference_m(he.run.result.T_T_C, he.truth);
  if (error_rotation_deg)
    *error_rotation_deg = calibration::rotation_difference_deg(he.run.result.T_T_C, he.truth);
  return f;
}

}  // namespace drawerbench::session
