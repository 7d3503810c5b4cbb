#pragma once

#include <string>
#include <vector>

#include "core/geometry/ur_pose.hpp"
#include "core/robot/urscript.hpp"

namespace drawerbench::robot {

enum class WaypointMotion {
  kMovejIk,  // movej(get_inverse_kin(p[...]), a, v) -- the thesis's choice
  kMovel,    // movel(p[...], a, v) -- straight line in tool space
};

struct OpenCloseProgramOptions {
  std::string name = "drawerbench_open_close";
  urscript::ForceModeSettings force;              // thesis settings by default
  urscript::MoveParams move{1.4, 0.2, 0.0, 0.0};  // thesis: a = 1.4, v = 0.2
  WaypointMotion motion = WaypointMotion::kMovejIk;
  bool zero_sensor = true;  // zero_ftsensor() right before force mode (avoids drift)
  // false: the same waypoints under pure position control (for comparisons and dry runs).
  bool use_force_mode = true;
};

// The thesis's opening/closing program (section 5.4): zero the F/T sensor, enter force mode with
// the current TCP pose (get_actual_tcp_pose(), not the non-standard tool_pose()) as task frame,
// follow the opening waypoints, then the closing waypoints, leave force mode. The gripper is
// driven separately (Modbus), before and after. Throws std::invalid_argument for empty waypoint
// lists, non-finite poses or invalid settings.
urscript::Program open_close_program(const std::vector<geometry::UrPose>& opening,
                                     const std::vector<geometry::UrPose>& closing,
                                     const OpenCloseProgramOptions& options = {});

// A program that moves to one pose (approach, pre-grasp, retreat).
urscript::Program move_program(const std::string& name, const geometry::UrPose& target,
                               WaypointMotion motion, const urscript::MoveParams& params);

}  // namespace drawerbench::robot
