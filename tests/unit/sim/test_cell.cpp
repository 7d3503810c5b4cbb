// The cell's mechanics on their own: doors, end stops, slipping, self-collision and the F/T
// sensor's noise against the real FT 300-S recordings.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/kinematics/forward_kinematics.hpp"
#include "core/planning/grasp.hpp"
#include "core/sim/cell.hpp"
#include "core/sim/cell_trials.hpp"

namespace drawerbench::sim {
namespace {

const ArticulationState& find(const std::vector<ArticulationState>& all, const std::string& n) {
  for (const auto& a : all) {
    if (a.name == n) return a;
  }
  throw std::runtime_error("no articulation " + n);
}

// The flange pose that puts the gripper on the handle of a front (thesis grasp).
Eigen::Isometry3d grasp_flange(const Scenario& s, const Eigen::Isometry3d& front,
                               const HandleSpec& h) {
  const Eigen::Isometry3d T_A_G = Eigen::Translation3d(0.0, h.offset_m.x(), h.offset_m.y()) *
                                  planning::thesis_T_A_G(h.standoff_m).isometry();
  return front * T_A_G * s.tool.gripper_mount.inverse();
}

// Closes the gripper on whatever is between the fingers (the flange held still).
void close_gripper(SimCell& cell, const Eigen::Isometry3d& flange, const kinematics::Joints& q) {
  const auto write = [&cell](const std::array<std::uint16_t, 3>& r) {
    cell.gripper().write_output_registers(0, r.data(), 3);
  };
  write(GripperCommand::activate());
  for (int i = 0; i < 400 && !cell.gripper().activated(); ++i) cell.cycle(0.008, q, flange);
  write(GripperCommand::pinch(255, 200, 200));
  for (int i = 0; i < 600; ++i) {
    cell.cycle(0.008, q, flange);
    cell.step(0.008, flange, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  }
}

// Moves the flange from `from` to `to` in `steps` cycles of 8 ms (16 sub-steps each).
void move(SimCell& cell, const Eigen::Isometry3d& from, const Eigen::Isometry3d& to, int steps,
          const kinematics::Joints& q, bool* slipped = nullptr) {
  const Eigen::Quaterniond r0(from.linear()), r1(to.linear());
  Eigen::Isometry3d prev = from;
  for (int i = 1; i <= steps * 16; ++i) {
    const double s = static_cast<double>(i) / (steps * 16);
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear() = r0.slerp(s, r1).toRotationMatrix();
    p.translation() = (1 - s) * from.translation() + s * to.translation();
    const double h = 0.0005;
    const Eigen::AngleAxisd dr(p.linear() * prev.linear().transpose());
    cell.step(h, p, (p.translation() - prev.translation()) / h, dr.angle() * dr.axis() / h);
    if (slipped && cell.report().slipped) *slipped = true;
    prev = p;
    if (i % 16 == 0) cell.cycle(0.008, q, p);
  }
}

TEST(Cell, ADoorFollowsTheGripperAroundItsHinge) {
  const Scenario s = builtin_scenario("door_cabinet_e_series");
  SimCell cell(s);
  const DoorSpec& spec = s.cabinets[0].doors[0];
  const ArticulationState door = find(cell.articulations(), "cabinet/door");
  EXPECT_TRUE(door.door);
  EXPECT_DOUBLE_EQ(door.position, 0.0);
  const Eigen::Isometry3d grasp = grasp_flange(s, door.front_pose, spec.handle);
  const kinematics::Joints q{0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0};
  close_gripper(cell, grasp, q);
  ASSERT_TRUE(cell.report().grasping);
  EXPECT_EQ(cell.report().grasped, "cabinet/door");
  // Swing the grasp 0.6 rad about the hinge (left edge of the door, vertical axis), opening.
  const Eigen::Vector3d hinge =
      door.front_pose * Eigen::Vector3d(spec.thickness_m, spec.width_m / 2.0, 0.0);
  const Eigen::Vector3d axis = door.front_pose.linear().col(2);
  const Eigen::Isometry3d turn =
      Eigen::Translation3d(hinge) * Eigen::AngleAxisd(-0.6, axis) * Eigen::Translation3d(-hinge);
  move(cell, grasp, turn * grasp, 300, q);
  const ArticulationState opened = find(cell.articulations(), "cabinet/door");
  EXPECT_NEAR(opened.position, 0.6, 0.03);
  // The free edge came out of the cabinet (towards -x_A of the closed front).
  const Eigen::Vector3d edge_closed = door.front_pose * Eigen::Vector3d(0, -spec.width_m / 2, 0);
  const Eigen::Vector3d edge_open = opened.front_pose * Eigen::Vector3d(0, -spec.width_m / 2, 0);
  EXPECT_LT((door.front_pose.inverse() * edge_open).x(),
            (door.front_pose.inverse() * edge_closed).x() - 0.1);
}

TEST(Cell, ADrawerStopsAtItsTravelAndAHardPullSlipsOutOfTheGrip) {
  const Scenario s = builtin_scenario("thesis_two_drawers");
  SimCell cell(s);
  const DrawerSpec& spec = s.cabinets[0].drawers[1];
  const ArticulationState closed = find(cell.articulations(), "cabinet/lower");
  const Eigen::Isometry3d grasp = grasp_flange(s, closed.front_pose, spec.handle);
  const kinematics::Joints q{0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0};
  close_gripper(cell, grasp, q);
  ASSERT_TRUE(cell.report().grasping);
  // Pull 0.1 m beyond the end stop along the drawer's axis.
  const Eigen::Vector3d out = -closed.front_pose.linear().col(0);
  bool slipped = false;
  move(cell, grasp, Eigen::Translation3d((spec.travel_m + 0.1) * out) * grasp, 500, q, &slipped);
  const ArticulationState end = find(cell.articulations(), "cabinet/lower");
  EXPECT_LE(end.position, spec.travel_m + 1e-9);
  EXPECT_GT(end.position, spec.travel_m - 0.01);
  EXPECT_TRUE(slipped);
  EXPECT_FALSE(cell.report().grasping);
  // The fingers then close on nothing.
  for (int i = 0; i < 300; ++i) cell.cycle(0.008, q, Eigen::Translation3d(0.45 * out) * grasp);
  EXPECT_FALSE(cell.gripper().holding_object());
}

TEST(Cell, PinchModeTurnsFingersBAndCTogetherSoTheyHoldAKnob) {
  // A 3 cm knob on the thesis's lower drawer: in pinch mode B and C stand 2.5 cm apart and close
  // on it opposite A; with the basic mode's 5.5 cm spread they pass either side of it.
  Scenario s = builtin_scenario("thesis_two_drawers");
  DrawerSpec& spec = s.cabinets[0].drawers[1];
  spec.handle.shape = HandleSpec::Shape::kKnob;
  spec.handle.length_m = 0.03;
  SimCell cell(s);
  const ArticulationState closed = find(cell.articulations(), "cabinet/lower");
  const Eigen::Isometry3d grasp = grasp_flange(s, closed.front_pose, spec.handle);
  const kinematics::Joints q{0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0};
  close_gripper(cell, grasp, q);
  EXPECT_TRUE(cell.report().grasping);
  const auto status = cell.gripper().object_status();
  for (int f = 0; f < 3; ++f) EXPECT_EQ(status[static_cast<std::size_t>(f)], 2) << "finger " << f;

  Scenario wide = s;
  wide.tool.gripper.pinch_spread_m = wide.tool.gripper.finger_spread_m;
  SimCell basic(wide);
  close_gripper(basic, grasp, q);
  EXPECT_FALSE(basic.report().grasping);
}

TEST(Cell, CameraHolderAgainstTheForearmIsASelfCollision) {
  const Scenario s = empty_scenario();
  SimCell cell(s);
  const kinematics::Joints home{0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0};
  cell.cycle(0.008, home, kinematics::forward_kinematics(s.robot, home));
  EXPECT_FALSE(cell.report().self_collision);
  const kinematics::Joints folded{0.0, -1.5708, 2.2, 0.75, -2.25, 0.0};
  cell.cycle(0.008, folded, kinematics::forward_kinematics(s.robot, folded));
  EXPECT_TRUE(cell.report().self_collision);
  EXPECT_NE(cell.report().self_collision_part.find("forearm"), std::string::npos);
}

TEST(Cell, TheRawSensorReadingCarriesTheToolWeightAndBias) {
  Scenario s = empty_scenario();
  s.tool.ft_sensor.bias_force_n = Eigen::Vector3d(3.0, -2.0, 1.0);
  s.tool.ft_sensor.noise_force_n.setZero();
  s.tool.ft_sensor.noise_torque_nm.setZero();
  SimCell cell(s);
  const Eigen::Isometry3d flange =
      Eigen::Translation3d(0.3, 0.2, 0.4) * Eigen::Isometry3d::Identity();
  cell.advance_sensor(0.008, flange);
  // z_F up: the sensor sees the payload's weight along -z plus the bias.
  EXPECT_NEAR(cell.sensor_wrench()[2], 1.0 - s.tool.payload_kg * 9.81, 1e-9);
  EXPECT_NEAR(cell.sensor_wrench()[0], 3.0, 1e-9);
  const Vector6d weight = cell.payload_wrench(flange, s.tool.payload_kg, s.tool.payload_cog_m);
  EXPECT_NEAR(weight[2], -s.tool.payload_kg * 9.81, 1e-9);
  EXPECT_NEAR((cell.sensor_wrench() - weight)[2], 1.0, 1e-9);
}

// Per-axis standard deviation and lag-1 autocorrelation of a series of wrenches.
struct NoiseStats {
  std::array<double, 6> std{}, lag1{};
};
NoiseStats stats(const std::vector<std::array<double, 6>>& rows) {
  NoiseStats out;
  for (std::size_t c = 0; c < 6; ++c) {
    double mean = 0;
    for (const auto& r : rows) mean += r[c];
    mean /= static_cast<double>(rows.size());
    double var = 0, cov = 0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      var += (rows[i][c] - mean) * (rows[i][c] - mean);
      if (i > 0) cov += (rows[i][c] - mean) * (rows[i - 1][c] - mean);
    }
    out.std[c] = std::sqrt(var / static_cast<double>(rows.size()));
    out.lag1[c] = cov / var;
  }
  return out;
}

// The simulated sensor at rest, sampled at 100 Hz like the URCap stream, has the noise of the
// real FT 300-S recordings (their first 2 s, before the robot moves): per axis, the median over
// the recordings.
TEST(Cell, SensorNoiseMatchesTheRealFt300Recordings) {
  const std::filesystem::path dir =
      std::filesystem::path(DRAWERBENCH_SHARED_DIR) / "data" / "real-ft300-logs";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no real recordings at " << dir;
  std::vector<NoiseStats> real;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".csv") continue;
    std::ifstream in(entry.path());
    std::string line;
    std::getline(in, line);  // header
    std::vector<std::array<double, 6>> rows;
    while (rows.size() < 200 && std::getline(in, line)) {
      std::array<double, 6> r{};
      std::stringstream ss(line);
      std::string cell;
      for (std::size_t c = 0; c < 6 && std::getline(ss, cell, ','); ++c) r[c] = std::stod(cell);
      rows.push_back(r);
    }
    real.push_back(stats(rows));
  }
  ASSERT_GE(real.size(), 5U);
  const auto median = [&real](bool lag, std::size_t c) {
    std::vector<double> v;
    for (const auto& s : real) v.push_back(lag ? s.lag1[c] : s.std[c]);
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  SimCell cell(empty_scenario());
  const Eigen::Isometry3d flange =
      Eigen::Translation3d(0.3, 0.2, 0.4) * Eigen::Isometry3d::Identity();
  std::vector<std::array<double, 6>> sim;
  for (int i = 0; i < 5000; ++i) {
    // The controller draws noise every sub-step; the stream samples every 10 ms.
    for (int k = 0; k < 20; ++k) cell.advance_sensor(0.0005, flange);
    std::array<double, 6> r{};
    for (int c = 0; c < 6; ++c) r[static_cast<std::size_t>(c)] = cell.sensor_wrench()[c];
    sim.push_back(r);
  }
  const NoiseStats s = stats(sim);
  for (std::size_t c = 0; c < 6; ++c) {
    EXPECT_NEAR(s.std[c], median(false, c), 0.3 * median(false, c)) << "axis " << c;
    EXPECT_NEAR(s.lag1[c], median(true, c), 0.15) << "axis " << c;
  }
}

}  // namespace
}  // namespace drawerbench::sim
