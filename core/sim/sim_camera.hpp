#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/sim/cell.hpp"
#include "core/sim/render/raycaster.hpp"
#include "core/sim/render/sensor_model.hpp"
#include "core/sim/render/urdf_model.hpp"

namespace drawerbench::sim {

struct CameraOptions {
  render::Intrinsics intrinsics = render::Intrinsics::l515_640x480();
  render::DepthSensorModel depth;
  render::ColourModel colour;
};

// What each label id in a rendered label image is.
struct SceneLabel {
  std::uint32_t id = 0;
  std::string name;          // the cell box's name, or "human arm"
  std::string articulation;  // the drawer or door it belongs to ("" = none)
};
inline constexpr std::uint32_t kHumanLabel = 1000;
inline constexpr std::uint32_t kDistractorLabel = 1001;

// The simulated wrist camera: renders the cell's boxes (as they are now) and any extra meshes
// from a camera pose in the robot's base frame.
class SimCamera {
 public:
  explicit SimCamera(CameraOptions options = {});
  void set_scene(const SimCell& cell, std::vector<render::TriangleMesh> extra = {});
  const std::vector<SceneLabel>& labels() const { return labels_; }
  const CameraOptions& options() const { return options_; }
  render::IdealFrame render_ideal(const Eigen::Isometry3d& T_B_C) const;
  void render_ideal_into(const Eigen::Isometry3d& T_B_C, render::IdealFrame& out) const;
  std::optional<render::RgbdFrame> capture(const Eigen::Isometry3d& T_B_C,
                                           std::mt19937_64& rng) const;

 private:
  CameraOptions options_;
  render::Raycaster raycaster_;
  std::vector<SceneLabel> labels_;
  // URDF models parsed once (with their OBJ files) and reused for every frame.
  std::map<std::pair<std::string, double>, std::shared_ptr<const render::UrdfModel>> urdf_cache_;
};

// A demonstrator's arm (upper arm, forearm, hand) from a shoulder to a hand position, the elbow
// hanging down; label kHumanLabel.
std::vector<render::TriangleMesh> human_arm(const Eigen::Vector3d& shoulder,
                                            const Eigen::Vector3d& hand, const Eigen::Vector3d& up);

// A human demonstration rendered from the robot's camera.
struct DemoOptions {
  std::string part;  // "cabinet/drawer" or a door; empty: the scenario's first drawer
  int frames = 30;
  double fps = 10.0;
  double opening = 0.25;                // m for a drawer, rad for a door (clamped to its range)
  bool close_again = false;             // push it closed again before leaving
  std::optional<kinematics::Joints> q;  // robot pose; default: the scenario's recording_q, else
                                        // its initial_q
  CameraOptions camera;
  bool write_labels = true;
  // A second moving object: a box (size, base frame) that slides from `from` to `to` over the
  // demonstration (label kDistractorLabel), to test that detectors pick the right motion.
  struct Distractor {
    Eigen::Vector3d from = Eigen::Vector3d::Zero(), to = Eigen::Vector3d::Zero();
    Eigen::Vector3d size{0.12, 0.12, 0.12};
  };
  std::optional<Distractor> distractor;
  // Static extra meshes (clutter), base frame, labelled by the caller (ids >= 2000).
  std::vector<render::TriangleMesh> clutter;
};

// Writes the demonstration (docs/formats.md, "Demonstration") and ground_truth.json to `out`.
// Returns the ground truth as JSON text. Throws InputError for an unknown part or bad options.
std::string write_demonstration(const Scenario& scenario, const DemoOptions& options,
                                const std::filesystem::path& out);

// The ground truth write_demonstration would write, without rendering or writing anything (the
// frames' indices are 0..frames-1: no frame is dropped). For checks that need only the truth,
// such as whether the robot can work in a drawn cell.
std::string demonstration_truth(const Scenario& scenario, const DemoOptions& options);

}  // namespace drawerbench::sim
