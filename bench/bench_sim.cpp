// Google Benchmark: the simulated controller on its fast clock.
#include <benchmark/benchmark.h>

#include <numbers>

#include "core/geometry/ur_pose.hpp"
#include "core/planning/grasp.hpp"
#include "core/planning/opening_trajectory.hpp"
#include "core/planning/tcp_to_gripper.hpp"
#include "core/robot/drawer_program.hpp"
#include "core/sim/cell_trials.hpp"
#include "core/sim/sim_controller.hpp"

using namespace drawerbench;

namespace {

// The Foundation's open/close program for the thesis's grasp: about 20 s of controller time.
std::string open_close_program() {
  constexpr double d = std::numbers::pi / 180.0;
  const geometry::UrPose grasp{-0.28492, -0.72485, 0.50144, 1.5515, 0.41584, -0.56722};
  const auto t_t_g =
      planning::tcp_to_gripper_from_tcp_rpy({90 * d, 45 * d, 0}, planning::thesis_R_B_G(), 0.28);
  const auto plan = planning::to_ur_waypoints(
      grasp, planning::opening_waypoints(geometry::T_B_T(geometry::to_isometry(grasp)), t_t_g,
                                         planning::thesis_T_A_G(0), 0.05, 4));
  return robot::open_close_program(plan.opening, plan.closing).render();
}

void run_fast_clock(benchmark::State& state, const char* robot) {
  const std::string program = open_close_program();
  double simulated = 0.0;
  for (auto _ : state) {
    sim::SimController c(kinematics::builtin_robot_model(robot));
    c.send_program(program);
    c.step(1);
    while (c.program_running()) c.step(1);
    simulated += c.state().timestamp;
  }
  // Controller seconds per wall-clock second.
  state.counters["realtime_factor"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}

void BM_SimFastClockOpenClose_CB3_125Hz(benchmark::State& state) { run_fast_clock(state, "ur5"); }
BENCHMARK(BM_SimFastClockOpenClose_CB3_125Hz)->Unit(benchmark::kMillisecond);

void BM_SimFastClockOpenClose_ESeries_500Hz(benchmark::State& state) {
  run_fast_clock(state, "ur5e");
}
BENCHMARK(BM_SimFastClockOpenClose_ESeries_500Hz)->Unit(benchmark::kMillisecond);

}  // namespace

// The cell at work: the thesis scenario's approach, grasp and 0.2 m opening of the lower drawer
// along a 5 degree misaligned direction in force mode (contacts, grasp coupling, drawer, sensor
// at 0.5 ms sub-steps), as `drawerctl sim force-demo` runs it.
void BM_CellTrialForceMode_CB3(benchmark::State& state) {
  const sim::Scenario scenario = sim::builtin_scenario("thesis_two_drawers");
  sim::CellTrialOptions o;
  o.drawer = "cabinet/lower";
  o.misalignment_deg = 5.0;
  double simulated = 0.0;
  for (auto _ : state) {
    const sim::CellTrialResult r = sim::run_cell_trial(scenario, o);
    benchmark::DoNotOptimize(r.rms_lateral_n);
    simulated += r.sim_time_s;
  }
  state.counters["realtime_factor"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_CellTrialForceMode_CB3)->Unit(benchmark::kMillisecond);
