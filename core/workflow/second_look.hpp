#pragma once
// The second look: when the detector was unsure of what it saw from the capture pose, the
// robot moves its camera in front of the front (planning::plan_viewpoint) and the demonstration
// is recorded again from there. The thesis failed mostly on bird's-eye and side views; a front
// seen straight on is where detection is most reliable (docs/benchmarks.md, per viewpoint).

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "core/recording/demonstration.hpp"
#include "core/vision/detector.hpp"

namespace drawerbench::workflow {

struct SecondLookOptions {
  double min_confidence = 0.5;    // below it the model is not acted on (TrialPlanRequest's)
  double max_oblique_deg = 35.0;  // a front seen farther off its normal is sized less surely
  double border_margin_px = 4.0;  // a closed front's corner nearer the border: out of view
  // "unknown" is looked at again when a hypothesis is a front (a drawer or door of plausible
  // size, its normal within max_tilt_deg of horizontal when up is known).
  double min_size_m = 0.08, max_size_m = 1.5;
  double max_tilt_deg = 30.0;
};

// What to look at again and why.
struct SecondLookTarget {
  std::string why;  // "seen 52 deg off its normal", "confidence 0.42, below 0.50", ...
  Eigen::Isometry3d T_C_A = Eigen::Isometry3d::Identity();  // the front, capture camera frame
  double width_m = 0.0, height_m = 0.0;
  bool door = false;
  double travel_m = 0.0;  // drawers: the largest opening seen
  int hypothesis = -1;    // for "unknown": the hypothesis looked at; -1: the model itself
};

// Every front worth a second look, the likeliest first: for a drawer or door that is not good
// to act on as seen, the model's own front (one target); for "unknown", each hypothesis that is
// a plausible front, by score. Empty when the model is good to act on as it is, or "unknown"
// has no plausible front. up_C: the base's up in the camera frame.
std::vector<SecondLookTarget> second_look_targets(const vision::DetectionResult& model,
                                                  const recording::CameraIntrinsics& camera,
                                                  const std::optional<Eigen::Vector3d>& up_C,
                                                  const SecondLookOptions& options = {});

// The first of second_look_targets, or nullopt: nullopt when the model is good to act on as it
// is (a drawer or door, confident, seen within max_oblique_deg of its normal, its closed outline
// inside the image) or "unknown" has no hypothesis that is a front (nothing to look at).
std::optional<SecondLookTarget> second_look_target(const vision::DetectionResult& model,
                                                   const recording::CameraIntrinsics& camera,
                                                   const std::optional<Eigen::Vector3d>& up_C,
                                                   const SecondLookOptions& options = {});

// Which detection to act on after a second look: the second when it is a drawer or door that is
// confident enough; else the first when it is; else the more confident of the two.
bool prefer_second_look(const vision::DetectionResult& first, const vision::DetectionResult& second,
                        double min_confidence = 0.5);

}  // namespace drawerbench::workflow
