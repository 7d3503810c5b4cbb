#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/recording/demonstration.hpp"

namespace drawerbench::vision {

// Depth frames of a demonstration in metres (NaN = no depth), with what the detector needs.
struct DepthSequence {
  recording::CameraIntrinsics intrinsics;
  std::vector<std::vector<float>> depth_m;  // per frame, row-major width*height
  std::vector<std::array<double, 6>> tcp_poses;
  std::vector<double> timestamps_s;
  // Reads frame k's colour image as 8-bit grey (row-major), when asked (dark fronts, which
  // return no depth, show the gaps between them only in colour); empty where depth is not
  // aligned to colour. May throw InputError naming the image.
  std::function<std::vector<std::uint8_t>(int)> read_grey;
  int width() const { return intrinsics.width; }
  int height() const { return intrinsics.height; }
};

// Reads meta.json and every frame's depth image (colour is read only when the detector asks
// for it through read_grey, the labels never) and checks
// what the detector relies on: at least 5 frames, a plausible depth scale (0.01 mm .. 10 mm per
// unit), finite capture poses, depth in at least one frame. Throws InputError naming the file,
// field or frame and the fix.
DepthSequence load_depth_sequence(const std::filesystem::path& demo_dir);

enum class ArticulationClass { kDrawer, kDoor, kUnknown };
std::string to_string(ArticulationClass c);

// Sides of a front without depth (-y_A, +y_A, -z_A, +z_A) beyond which, past a gap, lies
// another front without depth: there its silhouette cannot be told from the neighbour's.
using DarkNeighbours = std::array<bool, 4>;

// One hypothesis the detector considered: a moving plane in the scene, the model fitted to it,
// and why it won or lost.
struct Hypothesis {
  ArticulationClass cls = ArticulationClass::kUnknown;
  double score = 0.0;  // higher is better; comparable between hypotheses of one detection
  int moving_points = 0;
  double travel_m = 0.0;   // drawers: largest opening seen; doors: 0
  double angle_rad = 0.0;  // doors: largest opening angle seen
  double width_m = 0.0, height_m = 0.0;
  Eigen::Vector3d centre_C = Eigen::Vector3d::Zero();  // front centre, first state
  Eigen::Vector3d normal_C = Eigen::Vector3d::Zero();  // x_A: into the cabinet
  std::string verdict;                                 // "chosen" or the reason it lost
  // The model this hypothesis would be (drawers and doors; accept_hypothesis builds it): its
  // front frame S_A at the first state, its per-frame states (m or rad), a door's hinge and
  // the handle if one was found on it.
  Eigen::Matrix4d T_C_A = Eigen::Matrix4d::Identity();
  std::vector<double> states;
  std::optional<Eigen::Vector3d> hinge_point_C, hinge_axis_C, handle_C;
  bool front_without_depth = false;
  double front_thickness_m = 0.0;
  DarkNeighbours dark_neighbours{};
};

// The model H of the issue: class, canonical front frame, size, opening direction and states.
struct DetectionResult {
  ArticulationClass cls = ArticulationClass::kUnknown;
  std::string reason;       // why this class (for unknown: nothing moved, camera moved, ...)
  double confidence = 0.0;  // 0..1
  // Canonical front frame S_A in the camera frame at the first frame's state (docs/formats.md).
  Eigen::Matrix4d T_C_A = Eigen::Matrix4d::Identity();
  double width_m = 0.0, height_m = 0.0;
  Eigen::Vector3d opening_direction_C = Eigen::Vector3d::Zero();  // -x_A for drawers
  std::vector<double> states_m;    // drawers: opening per frame (0 = first frame's state)
  std::vector<double> states_rad;  // doors: opening angle per frame
  std::optional<Eigen::Vector3d> hinge_point_C, hinge_axis_C;  // doors
  std::optional<Eigen::Vector3d> handle_C;  // the handle's centre, first state, if seen
  // Drawers whose front returned no depth (dark to the sensor): outlined from the hole it left,
  // its states from its silhouette, assuming a board this thick (estimate_state does the same).
  bool front_without_depth = false;
  double front_thickness_m = 0.0;
  DarkNeighbours dark_neighbours{};
  std::vector<Hypothesis> hypotheses;
  double seconds = 0.0;  // detection time after loading
  // -1, or the hypothesis the operator accepted in place of the detector's choice.
  int accepted_hypothesis = -1;
};

// The model with hypothesis `index` of `detection` accepted by the operator in place of the
// detector's choice: its class, frame, size, states, hinge and handle; confidence 1 (the
// operator vouches for it), the reason saying so, the verdicts updated, the hypotheses kept.
// std::invalid_argument naming the index when it is out of range or the hypothesis is not a
// drawer or door with a size and one state per frame.
DetectionResult accept_hypothesis(const DetectionResult& detection, int index);

struct DetectorOptions {
  // Base +z in the camera frame (from the capture pose and the camera mount, R_C_B * e_z), to
  // tell width from height; without it the image's up (-y of the optical frame) is used.
  std::optional<Eigen::Vector3d> up_in_camera;
  int grid_step_px = 2;               // pixels sampled for motion and planes
  double motion_threshold_m = 0.015;  // a pixel moved when its depth changed by more than this
  double plane_inlier_m = 0.006;      // RANSAC inlier distance (noise at 1.5 m is ~3 mm)
  double min_travel_m = 0.03;         // a drawer must open at least this much
  double min_angle_rad = 0.20;        // a door at least this much (about 11 degrees)
  int min_moving_points = 150;        // on the sampling grid
  // A drawer's front slides along its normal: one whose full extent moved farther than this
  // across its face over the recording was something carried past.
  double max_sideways_slide_m = 0.08;
  // Fronts without depth (dark to the sensor) are sized from their outline on the cabinet's
  // face and on their own face this far in front of it: overlay fronts are boards of 16-22 mm.
  double dark_front_thickness_m = 0.018;
  // A door's hinge axis lies at its panel's back face, this far behind its face (the board's
  // thickness, which the planes of its states cannot measure): the reported hinge and the
  // door's size across it end there.
  double door_thickness_m = 0.018;
  unsigned seed = 1;  // RANSAC's sampling
};

DetectionResult detect(const DepthSequence& sequence, const DetectorOptions& options = {});

// Single-frame state estimation (the thesis's DDD-SE): the opening (drawer, metres from the
// model's first state) or angle (door, rad) of the model's part in one depth frame, with a
// confidence 0..1 (the fraction of the expected front that supports the estimate).
struct StateEstimate {
  bool valid = false;
  double state = 0.0;
  double confidence = 0.0;
  int support_points = 0;
  std::string reason;  // when not valid
};
StateEstimate estimate_state(const DetectionResult& model, const DepthSequence& sequence,
                             int frame);

}  // namespace drawerbench::vision
