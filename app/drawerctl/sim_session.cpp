#include "app/drawerctl/sim_session.hpp"

namespace drawerbench::cli {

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

}  // namespace drawerbench::cli
