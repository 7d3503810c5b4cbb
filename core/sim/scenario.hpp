#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/common/json_fields.hpp"
#include "core/kinematics/robot_model.hpp"

namespace drawerbench::sim {

// A simulated cell, as a scenario file describes it (docs/formats.md, "Scenario"). Frames:
//  W  the world (the scenario's frame; every pose below is in W unless named otherwise);
//  B  the robot base (T_W_B = base_pose);
//  F  the tool flange (the TCP with set_tcp(p[0,0,0,0,0,0]); called T in the thesis);
//  G  the gripper frame (origin between the fingertips, z_G the approach direction, fingers
//     closing along y_G: finger A on -y_G, fingers B and C on +y_G, spread along x_G; in the
//     thesis's grasp x_G = -y_A runs along a bar handle and finger A is above it);
//  K  a cabinet's front frame (origin at the centre of the carcass's front face, x_K into the
//     cabinet, z_K up, y_K = z_K x x_K, i.e. to the left as seen from the front);
//  A  a drawer front's frame (canonical drawer frame: origin at the centre of the front's outer
//     face, x_A into the cabinet, the drawer opens along -x_A).

// How a part looks to the camera: diffuse colour (linear RGB, 0..1) and infrared reflectivity
// (0..1; the L515 returns no depth from surfaces below about 0.15: black fronts vanish).
struct Appearance {
  Eigen::Vector3d color{0.8, 0.8, 0.78};
  double ir_reflectivity = 0.8;
};

struct HandleSpec {
  enum class Shape { kBar, kKnob };
  Shape shape = Shape::kBar;
  double length_m = 0.128;    // bar: along y_A; knob: its diameter
  double diameter_m = 0.012;  // bar's cross-section; knob's neck
  double standoff_m = 0.035;  // from the front's outer face to the handle's axis (along -x_A)
  Eigen::Vector2d offset_m = Eigen::Vector2d::Zero();  // (y_A, z_A) of the handle on the front
  Appearance appearance{{0.55, 0.55, 0.58}, 0.7};
};

struct DrawerSpec {
  std::string name;
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();  // (y_K, z_K) of the front's centre
  double width_m = 0.5;
  double height_m = 0.3;
  double front_thickness_m = 0.018;  // overlay front: lies on the carcass's face when closed
  double depth_m = 0.45;             // drawer box behind the front
  double travel_m = 0.35;            // end stop when open
  double mass_kg = 3.0;
  double coulomb_friction_n = 4.0;
  double viscous_friction_n_s_per_m = 8.0;
  double rail_lateral_stiffness_n_per_m = 40000.0;  // across the opening axis
  double rail_rotational_stiffness_nm_per_rad = 400.0;
  double initial_opening_m = 0.0;
  HandleSpec handle;
  Appearance appearance{{0.85, 0.84, 0.8}, 0.85};
};

struct DoorSpec {
  enum class Hinge { kLeft, kRight };  // as seen from the front
  std::string name;
  Hinge hinge = Hinge::kLeft;
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();  // (y_K, z_K) of the closed door's centre
  double width_m = 0.4;
  double height_m = 0.6;
  double thickness_m = 0.018;
  double min_angle_rad = 0.0;
  double max_angle_rad = 1.75;
  double mass_kg = 4.0;
  double coulomb_friction_nm = 0.3;
  double viscous_friction_nm_s_per_rad = 0.5;
  double hinge_stiffness_n_per_m = 100000.0;  // compliance of the hinges (all but the axis)
  double hinge_rotational_stiffness_nm_per_rad = 2000.0;
  double initial_angle_rad = 0.0;
  HandleSpec handle;  // offset measured from the door's centre; place it near the free edge
  Appearance appearance{{0.85, 0.84, 0.8}, 0.85};
};

struct CabinetSpec {
  std::string name;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // T_W_K
  Eigen::Vector3d size_m{0.5, 0.6, 0.7};                   // depth (x_K), width (y_K), height (z_K)
  std::vector<DrawerSpec> drawers;
  std::vector<DoorSpec> doors;
  Appearance appearance{{0.72, 0.58, 0.42}, 0.8};  // the carcass
};

// A static box (wall, floor, table): centred at its pose.
struct ObstacleSpec {
  std::string name;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Vector3d size_m{1.0, 1.0, 0.02};
  Appearance appearance{{0.5, 0.5, 0.5}, 0.6};
};

using Vector6 = Eigen::Matrix<double, 6, 1>;

// A printed calibration board lying in its pose's x-y plane (centred, facing +z).
struct BoardSpec {
  enum class Type { kCharuco, kChessboard };
  std::string name;
  Type type = Type::kCharuco;
  int squares_x = 5, squares_y = 7;
  double square_m = 0.04;
  double marker_m = 0.03;                                  // ChArUco only
  std::string dictionary = "DICT_5X5_100";                 // ChArUco only
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // world frame
};

// An articulated model from a URDF file (PartNet-Mobility layout) placed in the cell. The camera
// renders it; the cell's mechanics do not touch it (no contacts, no grasp).
struct ModelSpec {
  std::string name;
  std::filesystem::path urdf;  // resolved against the scenario file's directory
  double scale = 1.0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // world frame
  std::vector<std::pair<std::string, double>> joints;      // positions (m or rad)
};

// A static triangle mesh from a Wavefront OBJ file (camera only).
struct MeshSpec {
  std::string name;
  std::filesystem::path obj;  // resolved against the scenario file's directory
  double scale = 1.0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // world frame
  Appearance appearance{{0.6, 0.6, 0.6}, 0.7};
};

struct FtSensorSpec {
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();  // T_F_S, sensor in the flange frame
  // Noise calibrated to the real FT 300-S logs (docs/formats.md says how): standard deviation
  // per axis at rest, and the lag-1 correlation of consecutive 100 Hz samples (Fx..Mz).
  Eigen::Vector3d noise_force_n{0.54, 0.66, 0.63};
  Eigen::Vector3d noise_torque_nm{0.040, 0.035, 0.006};
  Vector6 noise_correlation_100hz = (Vector6() << 0.43, 0.44, 0.54, 0.38, 0.26, 0.67).finished();
  Eigen::Vector3d bias_force_n = Eigen::Vector3d::Zero();
  Eigen::Vector3d bias_torque_nm = Eigen::Vector3d::Zero();
  double drift_force_n_per_s = 0.0;  // random-walk rate of the bias (per sqrt(s))
  double drift_torque_nm_per_s = 0.0;
};

struct GripperSpec {
  double open_gap_m = 0.155;                   // between opposing fingertips at position 0
  double finger_radius_m = 0.01;               // fingertip capsules
  double finger_length_m = 0.075;              // along z_G, ending at the tip
  double finger_spread_m = 0.055;              // between fingers B and C along x_G (basic mode)
  double pinch_spread_m = 0.025;               // the same in pinch mode (turned towards each other)
  double coupling_stiffness_n_per_m = 5000.0;  // finger compliance holding the handle
  double coupling_damping_n_s_per_m = 60.0;
  double coupling_rotational_stiffness_nm_per_rad = 60.0;
  double coupling_rotational_damping_nm_s_per_rad = 0.8;
  double grip_limit_n = 250.0;                    // a larger pull or push slips out of the grip
  Eigen::Vector3d body_size_m{0.15, 0.11, 0.10};  // palm box, in G, behind the fingers
};

struct ToolSpec {
  Eigen::Isometry3d gripper_mount = Eigen::Isometry3d::Identity();  // T_F_G (true TCP-to-gripper)
  Eigen::Isometry3d camera_mount = Eigen::Isometry3d::Identity();   // T_F_C (true hand-eye)
  Eigen::Vector3d camera_size_m{0.026, 0.061, 0.061};  // L515 body, centred on the camera frame
  Eigen::Vector3d holder_size_m{0.05, 0.04, 0.10};     // bracket between flange and camera
  double payload_kg = 3.2;
  Eigen::Vector3d payload_cog_m{0.0, 0.0, 0.1};  // in F
  FtSensorSpec ft_sensor;
  GripperSpec gripper;
};

struct SafetySpec {
  double force_limit_n = 150.0;  // TCP force that protective-stops (UR default, normal mode)
  double contact_stiffness_n_per_m = 50000.0;
  double contact_damping_n_s_per_m = 300.0;
};

struct Scenario {
  std::string name = "empty cell";
  std::string description;
  std::uint64_t seed = 1;
  kinematics::RobotModel robot;
  Eigen::Isometry3d base_pose = Eigen::Isometry3d::Identity();  // T_W_B
  std::optional<kinematics::Joints> initial_q;
  // Where the robot records demonstrations from (drawerctl sim demo); default: initial_q.
  std::optional<kinematics::Joints> recording_q;
  ToolSpec tool;
  SafetySpec safety;
  std::vector<CabinetSpec> cabinets;
  std::vector<ObstacleSpec> obstacles;
  std::vector<BoardSpec> boards;
  std::vector<ModelSpec> models;
  std::vector<MeshSpec> meshes;
  // Where the scenario came from (file path or label), for messages.
  std::string source;
};

// The cell without furniture: the robot (a built-in model by name) and the default tool.
Scenario empty_scenario(const std::string& robot_name = "ur5");

// Reads a scenario. Any number may instead be {"uniform": [lo, hi]} or {"normal": [mean, std]}
// (optionally with "min"/"max" clamps): it is drawn from the scenario's seed (or seed_override),
// in document order, so one seed always gives the same cell. Invalid scenarios throw InputError
// with the file, the field path and the reason.
Scenario scenario_from_json(const nlohmann::json& value, const std::string& source,
                            std::optional<std::uint64_t> seed_override = std::nullopt);
Scenario load_scenario(const std::filesystem::path& path,
                       std::optional<std::uint64_t> seed_override = std::nullopt);

// The example scenarios shipped in resources/scenarios (compiled in), by name.
std::vector<std::string> builtin_scenario_names();
Scenario builtin_scenario(const std::string& name,
                          std::optional<std::uint64_t> seed_override = std::nullopt);

}  // namespace drawerbench::sim
