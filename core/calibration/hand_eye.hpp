#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <string>
#include <vector>

#include "core/calibration/camera_model.hpp"
#include "core/calibration/detection.hpp"

namespace drawerbench::calibration {

// One hand-eye sample: where the robot's TCP was (^B T_T, from RTDE actual_TCP_pose while the
// robot stood still) and what the camera saw from there.
struct HandEyeSample {
  Eigen::Isometry3d T_B_T = Eigen::Isometry3d::Identity();
  BoardDetection detection;
  std::string name;  // for messages and the report ("sample 3", an image file)
};

// Are the samples' orientations varied enough to fix T_T_C? Rotations between samples must be
// large and about at least two different axes; the hint tells the operator what to add.
struct DiversityReport {
  bool sufficient = false;
  double max_rotation_deg = 0.0;  // the largest rotation between two samples
  // Eigenvalues (descending, normalised to the largest) of the scatter of the rotation axes
  // between samples, weighted by angle: [1, 0, 0] = all about one axis.
  Eigen::Vector3d axis_spread = Eigen::Vector3d::Zero();
  std::string hint;  // empty when nothing is missing
};
DiversityReport check_pose_diversity(const std::vector<Eigen::Isometry3d>& T_B_T,
                                     double min_rotation_deg = 15.0);

struct HandEyeOptions {
  std::size_t min_samples = 5;
  double min_rotation_deg = 15.0;
  bool refine = true;     // the joint Ceres refinement after the closed-form methods
  double huber_px = 1.0;  // robust loss scale of the refinement
  // A sample is an outlier when its RMS residual exceeds both this factor times the median
  // sample's and the floor; outliers are reported and left out of a second refinement.
  double outlier_factor = 3.0;
  double outlier_floor_px = 1.0;
};

// One of OpenCV's closed-form methods (calibrateHandEye): TSAI, PARK, HORAUD, ANDREFF, DANIILIDIS.
struct MethodResult {
  std::string method;
  bool ok = false;
  std::string error;  // why it failed
  Eigen::Isometry3d T_T_C = Eigen::Isometry3d::Identity();
  double fit_px = 0.0;      // RMS corner reprojection over all samples (board pose averaged)
  double heldout_px = 0.0;  // leave-one-out: each sample predicted from a solve without it
};

struct SampleResidual {
  std::string name;
  std::size_t corners = 0;
  double rms_px = 0.0, max_px = 0.0;
  bool outlier = false;
};

struct HandEyeResult {
  Eigen::Isometry3d T_T_C = Eigen::Isometry3d::Identity();      // camera in the tool frame
  Eigen::Isometry3d T_B_board = Eigen::Isometry3d::Identity();  // the board in the base frame
  std::string method;            // "refined" (from `initial_method`) or the closed-form name
  std::string initial_method;    // the closed-form method with the smallest held-out error
  double reprojection_px = 0.0;  // RMS over the inlier samples' corners
  std::size_t corners = 0;       // corners used
  std::vector<MethodResult> methods;
  std::vector<SampleResidual> samples;  // every input sample, in order
  DiversityReport diversity;
  // One-sigma uncertainty of T_T_C from the refinement's covariance (0 when not refined).
  double sigma_translation_m = 0.0, sigma_rotation_deg = 0.0;
};

// All five closed-form methods, the one with the smallest held-out reprojection error as the
// start, then a robust joint refinement of T_T_C and T_B_board that minimises the corners'
// reprojection error over every sample. Throws InputError for too few usable samples (naming
// the unusable ones and why) or orientations that are not varied enough (with the hint).
HandEyeResult solve_hand_eye(const std::vector<HandEyeSample>& samples,
                             const CameraIntrinsics& intrinsics,
                             const HandEyeOptions& options = {});

// Angle of the rotation between two transforms (degrees) and distance between their origins.
double rotation_difference_deg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);
double translation_difference_m(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

}  // namespace drawerbench::calibration
