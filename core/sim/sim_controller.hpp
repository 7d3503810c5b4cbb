#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/geometry/ur_pose.hpp"
#include "core/kinematics/robot_model.hpp"
#include "core/sim/cell.hpp"
#include "core/sim/cycle_scheduler.hpp"
#include "core/sim/force_mode.hpp"
#include "core/sim/motion.hpp"
#include "core/sim/scenario.hpp"

namespace drawerbench::sim {

namespace urscript {
class ScriptError;
}

// UR robot modes and safety modes, with the numbers RTDE and the primary interface use.
enum class RobotMode : int {
  kNoController = -1,
  kDisconnected = 0,
  kConfirmSafety = 1,
  kBooting = 2,
  kPowerOff = 3,
  kPowerOn = 4,
  kIdle = 5,
  kBackdrive = 6,
  kRunning = 7
};
enum class SafetyMode : int {
  kNormal = 1,
  kReduced = 2,
  kProtectiveStop = 3,
  kRecovery = 4,
  kSafeguardStop = 5,
  kSystemEmergencyStop = 6,
  kRobotEmergencyStop = 7,
  kViolation = 8,
  kFault = 9
};
// RTDE runtime_state.
enum class RuntimeState : std::uint32_t {
  kStopping = 0,
  kStopped = 1,
  kPlaying = 2,
  kPausing = 3,
  kPaused = 4,
  kResuming = 5
};

inline constexpr int kRegisterCount = 48;

// Everything a client can read about the controller, copied at the end of every cycle.
struct ControllerState {
  double timestamp = 0.0;  // s since the controller started
  std::int64_t cycle = 0;
  Joints actual_q{}, actual_qd{}, target_q{}, target_qd{};
  geometry::UrPose actual_tcp_pose, target_tcp_pose;  // base frame, active TCP
  std::array<double, 6> actual_tcp_speed{};
  // Base frame, at the TCP: the sensor's reading less the payload set with set_payload (the
  // scenario's by default) and the offset taken by zero_ftsensor().
  std::array<double, 6> actual_tcp_force{};
  std::array<double, 6> ft_sensor_wrench{};  // FT 300-S raw reading, sensor frame
  RobotMode robot_mode = RobotMode::kRunning;
  SafetyMode safety_mode = SafetyMode::kNormal;
  RuntimeState runtime_state = RuntimeState::kStopped;
  double speed_scaling = 1.0;
  std::uint64_t digital_inputs = 0;
  std::uint64_t digital_outputs = 0;
  std::array<std::int32_t, kRegisterCount> input_int{}, output_int{};
  std::array<double, kRegisterCount> input_double{}, output_double{};
  bool force_mode_active = false;
  std::string program_name;  // empty when no program runs
};

// The cell's state at the end of a cycle (drawers, doors, grasp, contacts).
struct CellSnapshot {
  std::int64_t cycle = 0;
  std::vector<ArticulationState> articulations;
  bool grasping = false;
  std::string grasped;
  double coupling_force_n = 0.0;
  double contact_force_n = 0.0;
  std::string contact_part;
  std::array<double, 6> true_tcp_wrench{};  // noise-free external wrench at the TCP, base frame
  std::string last_protective_stop;         // reason of the latest protective stop
};

// What happened, in order: program start/stop (PROGRAM_XXX_STARTED/STOPPED key messages),
// textmsg() output, and runtime exceptions (with line and column, like the controller's).
struct ControllerEvent {
  enum class Kind { kProgramStarted, kProgramStopped, kTextMessage, kRuntimeException };
  std::uint64_t sequence = 0;
  Kind kind = Kind::kTextMessage;
  double timestamp = 0.0;
  std::string text;  // program name, message, or "code:detail" of the exception
  int line = 0;
  int column = 0;
};

// Timing of the real-time loop: how late each cycle started against its schedule (wake-up
// jitter) and how long the cycle's work took, as percentiles over all cycles since
// start_realtime().
struct RealtimeStats {
  std::int64_t cycles = 0;
  double late_p50_us = 0.0, late_p99_us = 0.0, late_max_us = 0.0;
  double work_p50_us = 0.0, work_p99_us = 0.0, work_max_us = 0.0;
  std::int64_t overruns = 0;       // cycles whose start was more than one period late
  bool realtime_priority = false;  // the loop thread got SCHED_FIFO
};

struct ControllerOptions {
  // 0 = the model's rate (125 Hz CB3, 500 Hz e-Series).
  double rate_hz = 0.0;
  Joints initial_q{0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0};
  std::size_t event_log_capacity = 10000;
  // RUNNING (powered, brakes released) so that programs run at once; POWER_OFF starts like a
  // real robot after boot (dashboard: power on, brake release).
  RobotMode initial_robot_mode = RobotMode::kRunning;
  // start_realtime() runs the clock this many times faster than the wall clock (1 = real time).
  // Servers and clients see the same protocol, only sooner: dry runs, calibration and training
  // sessions that need not wait for the robot.
  double clock_speedup = 1.0;
};

// The simulated UR controller's core: joint state, motion generation, URScript programs with
// threads in lockstep with the control cycle, registers and I/O. Protocol servers sit on top of
// it. Time advances only in step() (fast clock: call it in a loop; real time: start_realtime()),
// so both give identical results.
class SimController {
 public:
  SimController(kinematics::RobotModel model, ControllerOptions options = {});
  // A controller in a cell; the scenario's robot model and initial joints are used (the
  // options' initial_q only when the scenario has none).
  explicit SimController(const Scenario& scenario, ControllerOptions options = {});
  ~SimController();
  SimController(const SimController&) = delete;
  SimController& operator=(const SimController&) = delete;

  // Compiles and starts a program, replacing the running one. A compile error is reported as a
  // runtime exception event and the program does not start (returns false).
  bool send_program(const std::string& source);
  // Stops the running program and the robot (stopj).
  void stop_program();
  bool program_running() const;
  // Pause holds the program and the robot where they are; resume continues.
  void pause_program();
  void resume_program();
  bool program_paused() const;

  // Robot and safety state machine, as the dashboard server drives it.
  void power_on();       // POWER_OFF -> IDLE
  void power_off();      // -> POWER_OFF; stops the program
  bool brake_release();  // IDLE -> RUNNING; false in any other mode
  // Protective stop: the program and the robot stop; programs are refused until unlocked.
  void trigger_protective_stop(const std::string& reason);
  // Unlocking is refused during the first 5 s after the stop (returns false then).
  bool unlock_protective_stop();

  // The simulated cell: drawers, doors, contacts, the gripper and the F/T sensor.
  CellSnapshot cell_state() const;
  // The gripper the Modbus server talks to (thread-safe on its own).
  RobotiqGripper& gripper() { return cell_->gripper(); }
  const Scenario& scenario() const { return cell_->scenario(); }

  // Advances the controller by `cycles` control cycles.
  void step(std::int64_t cycles = 1);
  // Runs step() at the control rate on a background thread until stop_realtime().
  void start_realtime();
  void stop_realtime();
  RealtimeStats realtime_stats() const;

  double cycle_time() const { return dt_; }
  const kinematics::RobotModel& model() const { return model_; }

  ControllerState state() const;
  // The state published at a recent cycle (the last kHistory cycles are kept), so that servers
  // that fall a little behind still send every cycle's own data; nullopt if too old or future.
  std::optional<ControllerState> state_at(std::int64_t cycle) const;
  static constexpr std::size_t kHistory = 256;
  // Blocks until a cycle after `after_cycle` has been published or the timeout passes; returns
  // the latest published cycle. Servers use it to send exactly once per cycle.
  std::int64_t wait_for_cycle(std::int64_t after_cycle, std::chrono::milliseconds timeout) const;
  // Events with sequence > after (0 for all kept so far).
  std::vector<ControllerEvent> events_after(std::uint64_t after) const;

  // Written by RTDE clients (their input recipes).
  void set_input_int_register(int index, std::int32_t value);
  void set_input_double_register(int index, double value);
  void set_digital_inputs(std::uint64_t bits);

  // Scheduler hooks used by the built-ins (from script threads).
  CycleScheduler& scheduler() { return scheduler_; }

 private:
  friend class ControllerBuiltins;
  struct Program;

  void control_cycle();        // one cycle: motion, actual state, scripts, publication
  void update_actual_state();  // actual/target joints, TCP pose and speed from target_
  void physics(double dt);     // sub-stepped cell and force mode
  void protective_stop_locked(const std::string& reason);
  void fold_force_mode_offset();  // the program continues from where the robot is
  void publish_state();
  void emit(ControllerEvent event);
  void report_error(const urscript::ScriptError& e);
  void end_program(Program* program);
  // From a script thread: blocks until the motion is done, or, with a blend radius, until the
  // tool is within it of the goal (the next move then blends in).
  void run_motion(std::unique_ptr<Motion> motion, std::optional<Joints> goal = std::nullopt,
                  double blend_radius = 0.0);
  Joints motion_start() const;  // where the next move starts: a blended move's goal, or target

  kinematics::RobotModel model_;
  ControllerOptions options_;
  double dt_;
  CycleScheduler scheduler_;

  // Controller-side state (touched by the controller thread and by the script thread holding
  // the baton; never concurrently).
  JointState target_;
  std::unique_ptr<Motion> motion_;
  std::optional<Joints> blend_goal_;  // goal of the move being blended out of
  std::string motion_error_;
  ControllerState working_;
  std::unique_ptr<Program> program_;
  bool paused_ = false;
  std::int64_t cycle_ = 0;
  double protective_stop_time_ = -1.0;
  std::vector<std::unique_ptr<Program>> retired_;  // replaced programs whose threads unwind
  Eigen::Isometry3d tcp_ = Eigen::Isometry3d::Identity();
  std::unique_ptr<SimCell> cell_;
  ForceModeController force_mode_;
  Joints actual_q_{};
  Joints previous_actual_q_{};
  Eigen::Isometry3d previous_program_flange_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d previous_command_flange_ = Eigen::Isometry3d::Identity();
  Vector6d true_tcp_wrench_ = Vector6d::Zero();
  double payload_kg_ = 0.0;
  Eigen::Vector3d payload_cog_ = Eigen::Vector3d::Zero();
  Vector6d sensor_zero_ = Vector6d::Zero();  // zero_ftsensor(), sensor frame
  // The TCP wrench the controller measures with the flange at T_B_F.
  Vector6d measured_tcp_wrench(const Eigen::Isometry3d& T_B_F) const;
  std::string last_protective_stop_;
  CellSnapshot published_cell_;

  mutable std::mutex state_mutex_;
  mutable std::condition_variable cycle_cv_;
  ControllerState published_;
  std::vector<ControllerState> history_ = std::vector<ControllerState>(kHistory);
  std::deque<ControllerEvent> events_;
  std::uint64_t next_sequence_ = 1;

  std::mutex step_mutex_;  // one step() at a time
  std::atomic<bool> realtime_running_{false};
  std::thread realtime_thread_;
  // Histograms in 1 us bins up to 20 ms (the last bin collects everything above).
  mutable std::mutex stats_mutex_;
  std::vector<std::int64_t> late_histogram_ = std::vector<std::int64_t>(20001);
  std::vector<std::int64_t> work_histogram_ = std::vector<std::int64_t>(20001);
  double late_max_us_ = 0.0, work_max_us_ = 0.0;
  std::int64_t overruns_ = 0;
  std::atomic<bool> realtime_priority_{false};
};

}  // namespace drawerbench::sim
