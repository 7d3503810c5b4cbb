#pragma once

#include <Eigen/Geometry>
#include <array>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/kinematics/robot_model.hpp"
#include "core/planning/trial_plan.hpp"
#include "core/robot/force_log.hpp"
#include "core/robot/urscript.hpp"
#include "core/vision/detector.hpp"

namespace drawerbench::workflow {

// One state sample of the robot (every RTDE package: the watchdog and the force log see all).
struct RobotSample {
  double timestamp_s = 0.0;  // controller time
  double host_time_s = 0.0;
  kinematics::Joints q{};
  Eigen::Isometry3d T_B_T = Eigen::Isometry3d::Identity();
  std::array<double, 6> tcp_force{};  // base frame at the TCP (actual_TCP_force)
  int safety_mode = 1;                // 1 normal, 3 protective stop, ...
  int robot_mode = -1;                // UR robot mode (7 running, 5 idle, ...); -1 unknown
  int output_register = 0;            // output_int_register_24: the program's progress
};

// What the runner drives; the application connects these to RTDE + primary (a real UR or the
// simulator), the gripper's Modbus client and a camera source.
class TrialRobot {
 public:
  virtual ~TrialRobot() = default;
  virtual std::vector<RobotSample> take_samples() = 0;  // every sample since the last call
  virtual void send_program(const std::string& script) = 0;
  virtual std::vector<std::string> take_errors() = 0;  // runtime exceptions, lost connection
  virtual void set_input_register(int value) = 0;      // input_int_register_24: the go signal
  virtual void stop() = 0;  // stop the program and the motion now (ends force mode)
};

struct GripStatus {
  int fingers_on_object = 0;
  bool moving = false;
  std::string fault;  // empty when none
};

class TrialGripper {
 public:
  virtual ~TrialGripper() = default;
  virtual void activate() = 0;  // pinch mode, ready
  virtual void open() = 0;      // returns when the fingers have stopped
  // Before the straight approach to the handle and to release it for the retreat: the fingers
  // only as far apart as a handle needs, narrower than fully open, so that they pass the
  // neighbours' handles. Default: open().
  virtual void preshape() { open(); }
  virtual void close() = 0;
  virtual GripStatus status() = 0;
};

class TrialCamera {
 public:
  virtual ~TrialCamera() = default;
  // One depth frame from where the camera is now, with the TCP pose it was taken at; nullopt
  // when the camera delivered none.
  virtual std::optional<vision::DepthSequence> frame() = 0;
};

enum class TrialStep {
  kLookAgain,   // before planning: a joint move to see the front straight on (the second look)
  kApproach,    // joint move to the pre-grasp pose
  kPreGrasp,    // gripper ready and pre-shaped, straight in to the grasp pose
  kZeroSensor,  // zero_ftsensor() before touching anything
  kGrasp,       // pinch
  kVerifyGrip,  // at least two fingers on the handle
  kOpen,        // force mode along the opening waypoints, then holding compliant
  kVerifyOpen,  // camera frame + single-frame state estimate (and the TCP's travel)
  kClose,       // the closing waypoints, still in force mode
  kVerifyClosed,
  kRelease,  // gripper opened to its pre-shape, still compliant
  kRetreat,  // force mode ends, straight back
};
std::string to_string(TrialStep step);

struct TrialOptions {
  bool step_through = false;  // each motion waits for `go`
  // Called before each step in step-through mode; return false to abort the trial.
  std::function<bool(TrialStep)> go;
  // Instead of go (takes precedence): asked every few milliseconds while the runner keeps
  // polling the robot (force log, watchdog, protective stops, the stop flag) until the operator
  // decides: nullopt while undecided, true to go, false to abort. For a GUI, where the operator
  // may take minutes while the gripper holds the handle.
  std::function<std::optional<bool>(TrialStep)> go_ready;
  robot::urscript::ForceModeSettings force;  // thesis settings by default (drawers)
  // Doors: force mode in the door's frame D (x_D along the arc, y_D radial, z_D along the
  // hinge), re-issued at every waypoint with D turned to the segment's middle angle: zero force
  // radially and along the hinge (so hinge-position errors of a centimetre or two build no large
  // forces), position along the arc and in every rotation.
  robot::urscript::ForceModeSettings door_force{
      {0, 1, 1, 0, 0, 0}, {0, 0, 0, 0, 0, 0}, 2, {0.1, 0.2, 0.2, 0.6, 0.6, 0.6}, std::nullopt};
  robot::urscript::MoveParams approach{1.2, 0.5, 0.0, 0.0};
  robot::urscript::MoveParams straight{0.5, 0.05, 0.0, 0.0};
  robot::urscript::MoveParams waypoints{1.4, 0.2, 0.0, 0.0};  // the thesis's a and v
  double lateral_limit_n = 40.0;  // watchdog: force across the opening axis (doors: radial and
                                  // along the hinge)
  double axial_limit_n = 80.0;    // along it (doors: along the arc)
  double verify_tolerance_m = 0.01;
  double verify_tolerance_rad = 5.0 * M_PI / 180.0;  // doors: the angle seen against the plan's
  double step_timeout_s = 60.0;                      // controller time
  std::filesystem::path folder;  // trial folder: force.csv, events.jsonl, script.urscript
  const std::atomic<bool>* stop = nullptr;  // set from any thread: stop at once
  std::function<void(const std::string&)> progress;
  // Every robot sample as it is polled, with its force-log row (sensor and task frame): the
  // live plot and the robot view. Called on the runner's thread; keep it short (push into a
  // queue).
  std::function<void(const RobotSample&, const robot::ForceLogSample&)> on_sample;
};

struct TrialResult {
  bool grasped = false, opened = false, closed = false, completed = false;
  bool protective_stop = false, watchdog = false, stopped_by_operator = false;
  std::string failed_step;          // where it ended early
  std::string comment;              // the trial's outcome in a sentence
  double opening_achieved_m = 0.0;  // from the TCP's travel along the axis
  double opening_seen_m = -1.0;     // from the camera (verify open), -1 when not measured
  double closed_seen_m = -1.0;      // verify closed
  // Doors (opening_achieved_m is then the grasp point's arc length, the *_seen_m stay -1).
  bool door = false;
  double opening_achieved_rad = 0.0;  // from the TCP's rotation about the hinge
  double opening_seen_rad = -1.0;     // from the camera (verify open), -1 when not measured
  double closed_seen_rad = -1.0;      // verify closed
  double peak_lateral_n = 0.0, rms_lateral_n = 0.0, peak_axial_n = 0.0;
  std::size_t samples = 0;
  std::vector<std::pair<std::string, double>> step_durations_s;
};

// The execution part of a trial (approach .. retreat) as a state machine. Every transition is
// written to folder/events.jsonl with its time, every robot sample to folder/force.csv (lateral
// and axial force in the drawer's frame, or in the door's frame turned with the door), every
// program to folder/script.urscript; all of it is
// flushed as it goes, so a crash or a lost connection keeps what happened. The watchdog checks
// every sample; a protective stop, a program error, a lost connection, the stop flag or a
// watchdog trip stops the robot (program stopped, force mode ended) and ends the trial with the
// reason. Nothing throws for these: they are results.
class TrialRunner {
 public:
  TrialRunner(TrialRobot& robot, TrialGripper& gripper, TrialCamera& camera,
              const kinematics::RobotModel& model, TrialOptions options);
  ~TrialRunner();
  TrialRunner(const TrialRunner&) = delete;
  TrialRunner& operator=(const TrialRunner&) = delete;

  TrialResult run(const planning::TrialPlan& plan, const vision::DetectionResult& detection,
                  const Eigen::Isometry3d& T_T_C, const Eigen::Isometry3d& capture_T_B_T);

  // A joint move before the trial (the second look's): in step-through mode it waits for the
  // operator's go like the trial's motions, and it is watched like them (protective stops,
  // program errors, a lost connection, the stop flag: the robot is stopped). Returns "" when the
  // robot got there, else why it did not. Logged as `step`'s events and program.
  std::string move_joints(TrialStep step, const kinematics::Joints& q);

  // Appends an event (for the steps before execution: capture, record, detect, plan).
  void log_event(const std::string& step, const std::string& state, const std::string& detail);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace drawerbench::workflow
