#include "core/robot/drawer_program.hpp"

#include <stdexcept>

namespace drawerbench::robot {
namespace {

void add_motion(urscript::Program& program, const geometry::UrPose& pose, WaypointMotion motion,
                const urscript::MoveParams& params) {
  if (motion == WaypointMotion::kMovejIk) {
    program.movej_pose(pose, params);
  } else {
    program.movel(pose, params);
  }
}

}  // namespace

urscript::Program open_close_program(const std::vector<geometry::UrPose>& opening,
                                     const std::vector<geometry::UrPose>& closing,
                                     const OpenCloseProgramOptions& options) {
  if (opening.empty()) throw std::invalid_argument("open/close program: no opening waypoints");
  if (closing.empty()) throw std::invalid_argument("open/close program: no closing waypoints");
  options.force.validate();
  options.move.validate();

  urscript::Program program(options.name);
  program.comment("DrawerBench: open and close a drawer under hybrid force/position control");
  if (options.use_force_mode) program.textmsg("drawerbench: force mode start");
  if (options.zero_sensor) program.zero_ftsensor();
  if (options.use_force_mode) {
    program.assign("task_frame", urscript::Expr::call("get_actual_tcp_pose"));
    program.force_mode(urscript::Expr::name("task_frame"), options.force);
  }
  program.textmsg("drawerbench: opening");
  for (const auto& pose : opening) add_motion(program, pose, options.motion, options.move);
  program.textmsg("drawerbench: closing");
  for (const auto& pose : closing) add_motion(program, pose, options.motion, options.move);
  if (options.use_force_mode) {
    program.end_force_mode();
    program.textmsg("drawerbench: force mode end");
  }
  return program;
}

urscript::Program move_program(const std::string& name, const geometry::UrPose& target,
                               WaypointMotion motion, const urscript::MoveParams& params) {
  urscript::Program program(name);
  add_motion(program, target, motion, params);
  return program;
}

}  // namespace drawerbench::robot
