// The trial's gripper port over Modbus TCP against the simulated 3-Finger Gripper served on
// loopback: pre-shaped for the approach (narrower than fully open), open, and the grip.
#include <gtest/gtest.h>

#include "app/session/sim_cell.hpp"
#include "app/session/ur_ports.hpp"
#include "core/sim/scenario.hpp"

using namespace drawerbench;

TEST(ModbusTrialGripper, PreshapesNarrowerThanFullyOpenForTheApproach) {
  sim::Scenario scenario = sim::builtin_scenario("thesis_two_drawers", 1);
  scenario.initial_q = scenario.recording_q;
  session::SimCellServers cell(scenario, 5.0, true);
  session::ModbusTrialGripper gripper("127.0.0.1", cell.gripper->port());
  gripper.activate();
  gripper.open();
  for (double p : cell.controller->gripper().finger_positions()) EXPECT_NEAR(p, 0.0, 3.0);
  gripper.preshape();
  for (double p : cell.controller->gripper().finger_positions()) {
    EXPECT_NEAR(p, session::ModbusTrialGripper::kPreshapePosition, 3.0);
  }
  // Between the fully open span and a handle's thickness: about 82 mm between the fingertips.
  const double gap = scenario.tool.gripper.open_gap_m *
                     (1.0 - session::ModbusTrialGripper::kPreshapePosition / 255.0);
  EXPECT_GT(gap, 0.06);
  EXPECT_LT(gap, 0.6 * scenario.tool.gripper.open_gap_m);
  const workflow::GripStatus s = gripper.status();
  EXPECT_TRUE(s.fault.empty()) << s.fault;
  EXPECT_EQ(s.fingers_on_object, 0);  // nothing between the fingers
  gripper.open();
  for (double p : cell.controller->gripper().finger_positions()) EXPECT_NEAR(p, 0.0, 3.0);
}
