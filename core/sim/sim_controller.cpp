#include "core/sim/sim_controller.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/prctl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>

#include "core/kinematics/forward_kinematics.hpp"
#include "core/kinematics/inverse_kinematics.hpp"
#include "core/sim/urscript_interpreter.hpp"
#include "core/sim/urscript_parser.hpp"

namespace drawerbench::sim {

using urscript::Builtin;
using urscript::BuiltinTable;
using urscript::CallContext;
using urscript::List;
using urscript::Pose;
using urscript::ScriptError;
using urscript::Value;

// ------------------------------------------------------------------------------------------
// A program: its interpreter and the thread host that runs its URScript threads.

struct SimController::Program : urscript::ThreadHost {
  SimController& controller;
  std::unique_ptr<urscript::Interpreter> interpreter;
  std::string name;
  std::vector<int> tasks;  // main first, then threads

  explicit Program(SimController& c) : controller(c) {}

  urscript::ThreadHandle start(std::function<void()> body) override {
    const int id = controller.scheduler_.spawn([this, body = std::move(body)] {
      try {
        body();
      } catch (const ScriptError& e) {
        controller.report_error(e);
        for (int t : tasks) controller.scheduler_.kill(t);
      }
    });
    tasks.push_back(id);
    return {id};
  }
  void join(urscript::ThreadHandle h) override {
    controller.scheduler_.wait_until(
        [this, id = h.id] { return controller.scheduler_.finished(id); });
  }
  void kill(urscript::ThreadHandle h) override { controller.scheduler_.kill(h.id); }

  bool finished() const {
    for (int t : tasks) {
      if (!controller.scheduler_.finished(t)) return false;
    }
    return true;
  }
};

// ------------------------------------------------------------------------------------------
// A motion given as a function (speedl, stopl).

namespace {

class FunctionMotion final : public Motion {
 public:
  explicit FunctionMotion(std::function<bool(double, JointState&, std::string&)> f)
      : f_(std::move(f)) {}
  bool step(double dt, JointState& s) override { return f_(dt, s, error_); }

 private:
  std::function<bool(double, JointState&, std::string&)> f_;
};

Joints joints_of(const CallContext& c, const Value& v, const char* what) {
  const auto n = c.numbers(v, 6, what);
  return {n[0], n[1], n[2], n[3], n[4], n[5]};
}

Value list_of(const Joints& q) { return List(q.begin(), q.end()); }

double opt_number(const CallContext& c, const Value& v, double fallback, const char* what) {
  return v.is_none() ? fallback : c.number(v, what);
}

}  // namespace

// ------------------------------------------------------------------------------------------
// The robot's built-ins.

class ControllerBuiltins {
 public:
  static BuiltinTable table(SimController& sc);
};

BuiltinTable ControllerBuiltins::table(SimController& sc) {
  BuiltinTable t = urscript::pure_builtins();
  const kinematics::RobotModel& model = sc.model_;
  SimController* self = &sc;

  const auto flange_of = [self](const Pose& tcp_pose) {
    return geometry::to_isometry(geometry::UrPose::from_array(tcp_pose)) * self->tcp_.inverse();
  };
  const auto check_limits = [&model](const CallContext& c, const Joints& q) {
    const int j = kinematics::first_joint_outside_limits(model, q);
    if (j >= 0) {
      c.fail("runtime_error_joint_limit", "joint " + std::to_string(j + 1) + " target " +
                                              std::to_string(q[j]) + " rad is outside its limits");
    }
  };
  const auto motion_done = [self](const CallContext& c) {
    if (!self->motion_error_.empty()) {
      const std::string e = self->motion_error_;
      self->motion_error_.clear();
      c.fail("runtime_error_motion", e);
    }
  };
  const auto ik = [self, &model](const CallContext& c, const Pose& tcp_pose,
                                 const Joints& qnear) -> Joints {
    const Eigen::Isometry3d flange =
        geometry::to_isometry(geometry::UrPose::from_array(tcp_pose)) * self->tcp_.inverse();
    const auto q = kinematics::inverse_kinematics_near(model, flange, qnear);
    if (!q) {
      c.fail("runtime_error_inverse_kinematics",
             "no solution for " + Value(tcp_pose).to_display() + " within the joint limits");
    }
    return *q;
  };

  const auto blend_radius = [](const CallContext& c, const Value& v) {
    const double r = opt_number(c, v, 0.0, "r");
    if (r < 0.0) c.fail("runtime_error_value", "blend radius r must not be negative");
    return r;
  };

  // --- motion
  t["movej"] = {
      {"q", "a", "v", "t", "r"},
      1,
      true,
      [=, &model](CallContext& c, std::vector<Value>& a) -> Value {
        const Joints start = self->motion_start();
        const Joints q = a[0].is_pose() ? ik(c, c.pose(a[0], "q"), start) : joints_of(c, a[0], "q");
        check_limits(c, q);
        self->run_motion(make_movej(model, start, q, opt_number(c, a[1], 1.4, "a"),
                                    opt_number(c, a[2], 1.05, "v"), opt_number(c, a[3], 0.0, "t")),
                         q, blend_radius(c, a[4]));
        motion_done(c);
        return {};
      }};
  const auto linear = [=, &model](double default_a, double default_v) {
    return [=, &model](CallContext& c, std::vector<Value>& a) -> Value {
      const Eigen::Isometry3d goal =
          a[0].is_pose() ? flange_of(c.pose(a[0], "pose"))
                         : kinematics::forward_kinematics(model, joints_of(c, a[0], "pose"));
      const Joints start = self->motion_start();
      const Joints q_goal =
          ik(c, geometry::to_ur_pose(goal * self->tcp_).to_array(), start);  // reachable?
      self->run_motion(
          make_movel(model, start, goal, opt_number(c, a[1], default_a, "a"),
                     opt_number(c, a[2], default_v, "v"), opt_number(c, a[3], 0.0, "t")),
          q_goal, blend_radius(c, a[4]));
      motion_done(c);
      return {};
    };
  };
  t["movel"] = {{"pose", "a", "v", "t", "r"}, 1, true, linear(1.2, 0.25)};
  t["movep"] = {{"pose", "a", "v", "t", "r"}, 1, true, linear(1.2, 0.25)};
  t["speedj"] = {
      {"qd", "a", "t"}, 2, true, [=](CallContext& c, std::vector<Value>& a) -> Value {
        const Joints qd = joints_of(c, a[0], "qd");
        const double acc = c.number(a[1], "a");
        const double dur = opt_number(c, a[2], 0.0, "t");
        self->blend_goal_.reset();
        self->motion_ = make_speedj(qd, acc, 0.0);
        self->scheduler_.wait_cycles(std::max<std::int64_t>(1, std::llround(dur / self->dt_)));
        return {};
      }};
  t["speedl"] = {
      {"xd", "a", "t", "aRot"},
      2,
      true,
      [=, &model](CallContext& c, std::vector<Value>& a) -> Value {
        const auto xd = c.numbers(a[0], 6, "xd");
        const double acc = c.number(a[1], "a");
        const double dur = opt_number(c, a[2], 0.0, "t");
        Eigen::Matrix<double, 6, 1> twist;
        for (int i = 0; i < 6; ++i) twist[i] = xd[i];
        auto speed =
            std::make_shared<Eigen::Matrix<double, 6, 1>>(Eigen::Matrix<double, 6, 1>::Zero());
        self->blend_goal_.reset();
        self->motion_ = std::make_unique<FunctionMotion>(
            [&model, twist, acc, speed](double dt, JointState& s, std::string& err) {
              // Ramp the tool twist, then joint speeds from the Jacobian.
              const Eigen::Matrix<double, 6, 1> diff = twist - *speed;
              const double n = diff.head<3>().norm();
              *speed += n > acc * dt ? Eigen::Matrix<double, 6, 1>(diff * (acc * dt / n)) : diff;
              const auto j = kinematics::jacobian(model, s.q);
              Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>> svd(
                  j, Eigen::ComputeFullU | Eigen::ComputeFullV);
              if (svd.singularValues()(5) < 1e-3) {
                err = "speedl: the robot is at a singularity";
                s.qd = {};
                return false;
              }
              const Eigen::Matrix<double, 6, 1> qd = svd.solve(*speed);
              for (int i = 0; i < 6; ++i) {
                s.qd[i] = qd[i];
                s.q[i] += qd[i] * dt;
              }
              return true;
            });
        self->scheduler_.wait_cycles(std::max<std::int64_t>(1, std::llround(dur / self->dt_)));
        motion_done(c);
        return {};
      }};
  t["servoj"] = {{"q", "a", "v", "t", "lookahead_time", "gain"},
                 1,
                 true,
                 [=](CallContext& c, std::vector<Value>& a) -> Value {
                   const Joints q = joints_of(c, a[0], "q");
                   check_limits(c, q);
                   const double dur = opt_number(c, a[3], 0.002, "t");
                   self->run_motion(make_servoj(self->target_.q, q, dur));
                   return {};
                 }};
  const auto stop = [=](CallContext& c, std::vector<Value>& a) -> Value {
    self->run_motion(make_stopj(c.number(a[0], "a")));
    return {};
  };
  t["stopj"] = {{"a"}, 1, true, stop};
  t["stopl"] = {{"a", "aRot"}, 1, true, stop};

  // --- time
  t["sleep"] = {
      {"t"}, 1, true, [=](CallContext& c, std::vector<Value>& a) -> Value {
        const double s = c.number(a[0], "t");
        if (s < 0.0) c.fail("runtime_error_value", "sleep time must not be negative");
        self->scheduler_.wait_cycles(std::max<std::int64_t>(1, std::llround(s / self->dt_)));
        return {};
      }};
  t["sync"] = {{}, 0, true, [=](CallContext&, std::vector<Value>&) -> Value {
                 self->scheduler_.wait_cycles(1);
                 return {};
               }};

  // --- state
  t["get_actual_tcp_pose"] = {{}, 0, false, [=](CallContext&, std::vector<Value>&) -> Value {
                                return self->working_.actual_tcp_pose.to_array();
                              }};
  t["get_target_tcp_pose"] = {{}, 0, false, [=](CallContext&, std::vector<Value>&) -> Value {
                                return self->working_.target_tcp_pose.to_array();
                              }};
  t["get_actual_joint_positions"] = {{}, 0, false, [=](CallContext&, std::vector<Value>&) -> Value {
                                       return list_of(self->working_.actual_q);
                                     }};
  t["get_target_joint_positions"] = {{}, 0, false, [=](CallContext&, std::vector<Value>&) -> Value {
                                       return list_of(self->working_.target_q);
                                     }};
  t["get_actual_joint_speeds"] = {{}, 0, false, [=](CallContext&, std::vector<Value>&) -> Value {
                                    return list_of(self->working_.actual_qd);
                                  }};
  t["get_actual_tcp_speed"] = {{}, 0, false, [=](CallContext&, std::vector<Value>&) -> Value {
                                 return list_of(self->working_.actual_tcp_speed);
                               }};
  t["get_tcp_force"] = {{}, 0, false, [=](CallContext&, std::vector<Value>&) -> Value {
                          return list_of(self->working_.actual_tcp_force);
                        }};
  t["is_steady"] = {{}, 0, false, [=](CallContext&, std::vector<Value>&) -> Value {
                      double speed = 0.0;
                      for (double v : self->target_.qd) speed = std::max(speed, std::abs(v));
                      return !self->motion_ && speed < 1e-6;
                    }};
  t["get_inverse_kin"] = {{"x", "qnear", "maxPositionError", "maxOrientationError", "tcp"},
                          1,
                          false,
                          [=](CallContext& c, std::vector<Value>& a) -> Value {
                            const Joints qnear =
                                a[1].is_none() ? self->target_.q : joints_of(c, a[1], "qnear");
                            return list_of(ik(c, c.pose(a[0], "x"), qnear));
                          }};
  t["get_forward_kin"] = {
      {"q", "tcp"}, 0, false, [=, &model](CallContext& c, std::vector<Value>& a) -> Value {
        const Joints q = a[0].is_none() ? self->target_.q : joints_of(c, a[0], "q");
        const Eigen::Isometry3d tcp =
            a[1].is_none()
                ? self->tcp_
                : geometry::to_isometry(geometry::UrPose::from_array(c.pose(a[1], "tcp")));
        return geometry::to_ur_pose(kinematics::forward_kinematics(model, q) * tcp).to_array();
      }};
  t["set_tcp"] = {{"pose"}, 1, false, [=](CallContext& c, std::vector<Value>& a) -> Value {
                    self->tcp_ =
                        geometry::to_isometry(geometry::UrPose::from_array(c.pose(a[0], "pose")));
                    return {};
                  }};
  // The payload the controller compensates in its TCP force (mass kg, centre of gravity in the
  // flange frame, m).
  t["set_payload"] = {{"m", "cog"}, 1, false, [=](CallContext& c, std::vector<Value>& a) -> Value {
                        const double m = c.number(a[0], "m");
                        if (m < 0.0) c.fail("runtime_error_value", "negative mass");
                        self->payload_kg_ = m;
                        if (!a[1].is_none()) {
                          const auto cog = c.numbers(a[1], 3, "cog");
                          self->payload_cog_ = Eigen::Vector3d(cog[0], cog[1], cog[2]);
                        }
                        return {};
                      }};

  // --- I/O and registers
  const auto bit_index = [](const CallContext& c, const Value& v) {
    const std::int64_t n = c.integer(v, "n");
    if (n < 0 || n > 63)
      c.fail("runtime_error_index", "digital I/O " + std::to_string(n) + " does not exist");
    return static_cast<int>(n);
  };
  t["set_digital_out"] = {
      {"n", "b"}, 2, false, [=](CallContext& c, std::vector<Value>& a) -> Value {
        const int n = bit_index(c, a[0]);
        const auto* b = std::get_if<bool>(&a[1].v);
        if (!b) c.fail("runtime_error_type", "b must be a bool");
        const std::uint64_t mask = std::uint64_t{1} << n;
        self->working_.digital_outputs =
            *b ? (self->working_.digital_outputs | mask) : (self->working_.digital_outputs & ~mask);
        return {};
      }};
  t["set_standard_digital_out"] = t["set_digital_out"];
  t["get_digital_out"] = {{"n"}, 1, false, [=](CallContext& c, std::vector<Value>& a) -> Value {
                            return ((self->working_.digital_outputs >> bit_index(c, a[0])) & 1U) !=
                                   0;
                          }};
  t["get_digital_in"] = {{"n"}, 1, false, [=](CallContext& c, std::vector<Value>& a) -> Value {
                           return ((self->working_.digital_inputs >> bit_index(c, a[0])) & 1U) != 0;
                         }};
  t["get_standard_digital_in"] = t["get_digital_in"];
  const auto reg_index = [](const CallContext& c, const Value& v) {
    const std::int64_t n = c.integer(v, "address");
    if (n < 0 || n >= kRegisterCount) {
      c.fail("runtime_error_index", "register " + std::to_string(n) + " outside 0..47");
    }
    return static_cast<std::size_t>(n);
  };
  t["read_input_integer_register"] = {
      {"address"}, 1, false, [=](CallContext& c, std::vector<Value>& a) -> Value {
        return static_cast<std::int64_t>(self->working_.input_int[reg_index(c, a[0])]);
      }};
  t["read_input_float_register"] = {
      {"address"}, 1, false, [=](CallContext& c, std::vector<Value>& a) -> Value {
        return self->working_.input_double[reg_index(c, a[0])];
      }};
  t["read_output_integer_register"] = {
      {"address"}, 1, false, [=](CallContext& c, std::vector<Value>& a) -> Value {
        return static_cast<std::int64_t>(self->working_.output_int[reg_index(c, a[0])]);
      }};
  t["read_output_float_register"] = {
      {"address"}, 1, false, [=](CallContext& c, std::vector<Value>& a) -> Value {
        return self->working_.output_double[reg_index(c, a[0])];
      }};
  t["write_output_integer_register"] = {
      {"address", "value"}, 2, false, [=](CallContext& c, std::vector<Value>& a) -> Value {
        const std::int64_t v = c.integer(a[1], "value");
        if (v < INT32_MIN || v > INT32_MAX) {
          c.fail("runtime_error_value", "value outside int32");
        }
        self->working_.output_int[reg_index(c, a[0])] = static_cast<std::int32_t>(v);
        return {};
      }};
  t["write_output_float_register"] = {
      {"address", "value"}, 2, false, [=](CallContext& c, std::vector<Value>& a) -> Value {
        self->working_.output_double[reg_index(c, a[0])] = c.number(a[1], "value");
        return {};
      }};

  // --- force mode: admittance in the task frame (core/sim/force_mode.hpp)
  t["force_mode"] = {{"task_frame", "selection_vector", "wrench", "type", "limits"},
                     5,
                     false,
                     [=](CallContext& c, std::vector<Value>& a) -> Value {
                       ForceModeSettings fm;
                       fm.task_frame = geometry::to_isometry(
                           geometry::UrPose::from_array(c.pose(a[0], "task_frame")));
                       const auto sel = c.numbers(a[1], 6, "selection_vector");
                       for (std::size_t i = 0; i < 6; ++i) {
                         if (sel[i] != 0.0 && sel[i] != 1.0) {
                           c.fail("runtime_error_value", "selection_vector entries must be 0 or 1");
                         }
                         fm.selection[i] = sel[i] == 1.0;
                       }
                       const auto wrench = c.numbers(a[2], 6, "wrench");
                       const std::int64_t type = c.integer(a[3], "type");
                       if (type < 1 || type > 3)
                         c.fail("runtime_error_value", "type must be 1, 2 or 3");
                       const auto limits = c.numbers(a[4], 6, "limits");
                       for (int i = 0; i < 6; ++i) {
                         if (!(limits[static_cast<std::size_t>(i)] > 0.0)) {
                           c.fail("runtime_error_value", "limits must be positive");
                         }
                         fm.wrench[i] = wrench[static_cast<std::size_t>(i)];
                         fm.limits[i] = limits[static_cast<std::size_t>(i)];
                       }
                       fm.type = static_cast<int>(type);
                       self->force_mode_.start(fm);
                       self->working_.force_mode_active = true;
                       return {};
                     }};
  t["end_force_mode"] = {{}, 0, false, [=](CallContext&, std::vector<Value>&) -> Value {
                           self->fold_force_mode_offset();
                           self->force_mode_.stop();
                           self->working_.force_mode_active = false;
                           return {};
                         }};
  t["force_mode_set_damping"] = {
      {"damping"}, 1, false, [=](CallContext& c, std::vector<Value>& a) -> Value {
        const double d = c.number(a[0], "damping");
        if (d < 0.0 || d > 1.0) {
          c.fail("runtime_error_value", "damping must be in [0, 1]");
        }
        self->force_mode_.set_damping(d);
        return {};
      }};
  if (model.controller == kinematics::ControllerGeneration::kESeries) {
    t["force_mode_set_gain_scaling"] = {
        {"scaling"}, 1, false, [=](CallContext& c, std::vector<Value>& a) -> Value {
          const double scaling = c.number(a[0], "scaling");
          if (scaling < 0.0 || scaling > 2.0) {
            c.fail("runtime_error_value", "scaling must be in [0, 2]");
          }
          self->force_mode_.set_gain_scaling(scaling);
          return {};
        }};
  }
  t["zero_ftsensor"] = {{}, 0, false, [=](CallContext&, std::vector<Value>&) -> Value {
                          const Eigen::Isometry3d flange =
                              kinematics::forward_kinematics(self->model_, self->actual_q_);
                          // Zeroing averages the reading (about 0.1 s), not one noisy sample.
                          self->sensor_zero_ = self->cell_->sensor_wrench_filtered() -
                                               self->cell_->payload_wrench(
                                                   flange, self->payload_kg_, self->payload_cog_);
                          return {};
                        }};
  return t;
}

// ------------------------------------------------------------------------------------------

namespace {
Scenario empty_cell_for(kinematics::RobotModel model) {
  Scenario s = empty_scenario();
  s.robot = std::move(model);
  return s;
}
}  // namespace

SimController::SimController(kinematics::RobotModel model, ControllerOptions options)
    : SimController(empty_cell_for(std::move(model)), options) {}

SimController::SimController(const Scenario& scenario, ControllerOptions options)
    : model_(scenario.robot),
      options_(options),
      dt_(1.0 / (options.rate_hz > 0.0 ? options.rate_hz : model_.controller_rate_hz())) {
  cell_ = std::make_unique<SimCell>(scenario);
  payload_kg_ = scenario.tool.payload_kg;  // as set on the pendant
  payload_cog_ = scenario.tool.payload_cog_m;
  target_.q = scenario.initial_q ? *scenario.initial_q : options_.initial_q;
  actual_q_ = previous_actual_q_ = target_.q;
  previous_program_flange_ = previous_command_flange_ =
      kinematics::forward_kinematics(model_, target_.q);
  working_.robot_mode = options_.initial_robot_mode;
  cell_->cycle(dt_, actual_q_, previous_command_flange_);
  cell_->advance_sensor(dt_, previous_command_flange_);
  update_actual_state();  // clients connecting before the first cycle see the real pose
  publish_state();
}

SimController::~SimController() {
  stop_realtime();
  // Unwind and join the script threads while the programs they run still exist.
  scheduler_.shutdown();
}

void SimController::report_error(const ScriptError& e) {
  ControllerEvent ev;
  ev.kind = ControllerEvent::Kind::kRuntimeException;
  ev.text = e.controller_text();
  ev.line = e.pos().line;
  ev.column = e.pos().column;
  emit(std::move(ev));
}

bool SimController::send_program(const std::string& source) {
  std::lock_guard step_lock(step_mutex_);
  if (working_.robot_mode != RobotMode::kRunning || working_.safety_mode != SafetyMode::kNormal) {
    report_error(
        ScriptError("program_refused", {0, 0},
                    working_.safety_mode != SafetyMode::kNormal
                        ? "the robot is protective-stopped (unlock it first)"
                        : "the robot is not running (power on and release the brakes first)"));
    return false;
  }
  auto program = std::make_unique<Program>(*this);
  try {
    program->interpreter = std::make_unique<urscript::Interpreter>(
        urscript::parse(source), ControllerBuiltins::table(*this));
  } catch (const ScriptError& e) {
    report_error(e);
    return false;
  }
  program->name = program->interpreter->program_name();
  program->interpreter->on_message = [this](const std::string& text) {
    ControllerEvent ev;
    ev.kind = ControllerEvent::Kind::kTextMessage;
    ev.text = text;
    emit(std::move(ev));
  };
  program->interpreter->set_thread_host(program.get());
  // A new program replaces the running one: its tasks end (unwind) in the next cycle.
  if (program_) {
    for (int t : program_->tasks) scheduler_.kill(t);
    retired_.push_back(std::move(program_));
  }
  Program* p = program.get();
  program_ = std::move(program);
  p->start([this, p] {
    {
      ControllerEvent ev;
      ev.kind = ControllerEvent::Kind::kProgramStarted;
      ev.text = p->name;
      emit(std::move(ev));
      working_.program_name = p->name;
      working_.runtime_state = RuntimeState::kPlaying;
    }
    struct End {
      SimController& c;
      Program* p;
      ~End() { c.end_program(p); }
    } end{*this, p};
    try {
      p->interpreter->run();
    } catch (const ScriptError& e) {
      report_error(e);  // before the program-stopped message, as the controller does
    }
  });
  return true;
}

void SimController::end_program(Program* p) {
  // Threads end with their program; the robot stops.
  for (int t : p->tasks) scheduler_.kill(t);
  fold_force_mode_offset();
  force_mode_.stop();
  motion_ = make_stopj(10.0);
  blend_goal_.reset();
  working_.force_mode_active = false;
  if (program_.get() == p) {
    working_.program_name.clear();
    working_.runtime_state = RuntimeState::kStopped;
  }
  ControllerEvent ev;
  ev.kind = ControllerEvent::Kind::kProgramStopped;
  ev.text = p->name;
  emit(std::move(ev));
}

void SimController::stop_program() {
  std::lock_guard step_lock(step_mutex_);
  paused_ = false;
  if (program_) {
    for (int t : program_->tasks) scheduler_.kill(t);
  }
}

void SimController::pause_program() {
  std::lock_guard step_lock(step_mutex_);
  if (!working_.program_name.empty()) {
    paused_ = true;
    working_.runtime_state = RuntimeState::kPaused;
  }
}

void SimController::resume_program() {
  std::lock_guard step_lock(step_mutex_);
  if (paused_) {
    paused_ = false;
    working_.runtime_state = RuntimeState::kPlaying;
  }
}

bool SimController::program_paused() const {
  std::lock_guard lock(state_mutex_);
  return published_.runtime_state == RuntimeState::kPaused;
}

void SimController::power_on() {
  std::lock_guard step_lock(step_mutex_);
  if (working_.robot_mode == RobotMode::kPowerOff) working_.robot_mode = RobotMode::kIdle;
  publish_state();
}

void SimController::power_off() {
  {
    std::lock_guard step_lock(step_mutex_);
    working_.robot_mode = RobotMode::kPowerOff;
    paused_ = false;
    if (program_) {
      for (int t : program_->tasks) scheduler_.kill(t);
    }
    motion_.reset();
    blend_goal_.reset();
    target_.qd = {};
    publish_state();
  }
}

bool SimController::brake_release() {
  std::lock_guard step_lock(step_mutex_);
  if (working_.robot_mode != RobotMode::kIdle) return false;
  working_.robot_mode = RobotMode::kRunning;
  publish_state();
  return true;
}

void SimController::trigger_protective_stop(const std::string& reason) {
  std::lock_guard step_lock(step_mutex_);
  protective_stop_locked(reason);
  publish_state();
}

void SimController::fold_force_mode_offset() {
  if (!force_mode_.has_offset()) return;
  target_.q = actual_q_;
  target_.qd = {};
  previous_program_flange_ = kinematics::forward_kinematics(model_, target_.q);
  force_mode_.clear_offset();
  if (motion_) motion_ = make_stopj(10.0);
  blend_goal_.reset();
}

void SimController::protective_stop_locked(const std::string& reason) {
  fold_force_mode_offset();
  force_mode_.stop();
  working_.force_mode_active = false;
  last_protective_stop_ = reason;
  working_.safety_mode = SafetyMode::kProtectiveStop;
  protective_stop_time_ = working_.timestamp;
  paused_ = false;
  if (program_) {
    for (int t : program_->tasks) scheduler_.kill(t);
  }
  motion_.reset();
  blend_goal_.reset();
  target_.qd = {};
  ControllerEvent ev;
  ev.kind = ControllerEvent::Kind::kRuntimeException;
  ev.text = "protective_stop:" + reason;
  emit(std::move(ev));
}

bool SimController::unlock_protective_stop() {
  std::lock_guard step_lock(step_mutex_);
  if (working_.safety_mode != SafetyMode::kProtectiveStop) return true;
  if (working_.timestamp - protective_stop_time_ < 5.0) return false;
  working_.safety_mode = SafetyMode::kNormal;
  publish_state();
  return true;
}

bool SimController::program_running() const {
  std::lock_guard lock(state_mutex_);
  return !published_.program_name.empty();
}

namespace {

// Two motions at once: the previous one runs out its blend while the next one starts from the
// previous goal; the commanded joints are their sum minus that goal, so speed changes smoothly
// and the path cuts the corner inside the blend radius.
class BlendedMotion final : public Motion {
 public:
  BlendedMotion(std::unique_ptr<Motion> previous, const JointState& previous_state,
                std::unique_ptr<Motion> next, const Joints& previous_goal)
      : a_(std::move(previous)), b_(std::move(next)), sa_(previous_state), goal_(previous_goal) {
    sb_.q = previous_goal;
  }
  bool step(double dt, JointState& state) override {
    if (a_ && !a_->step(dt, sa_)) {
      if (!a_->error().empty()) {
        error_ = a_->error();
        return false;
      }
      a_.reset();
    }
    const bool more = b_->step(dt, sb_);
    if (!more && !b_->error().empty()) error_ = b_->error();
    for (std::size_t i = 0; i < 6; ++i) {
      state.q[i] = a_ ? sa_.q[i] + sb_.q[i] - goal_[i] : sb_.q[i];
      state.qd[i] = a_ ? sa_.qd[i] + sb_.qd[i] : sb_.qd[i];
    }
    return more || (a_ != nullptr && error_.empty());
  }

 private:
  std::unique_ptr<Motion> a_, b_;
  JointState sa_, sb_;
  Joints goal_;
};

}  // namespace

Joints SimController::motion_start() const {
  return blend_goal_ && motion_ ? *blend_goal_ : target_.q;
}

void SimController::run_motion(std::unique_ptr<Motion> motion, std::optional<Joints> goal,
                               double blend_radius) {
  if (blend_goal_ && motion_ && goal) {
    // The previous move is inside its blend radius: blend into this one.
    motion = std::make_unique<BlendedMotion>(std::move(motion_), target_, std::move(motion),
                                             *blend_goal_);
  }
  blend_goal_.reset();
  motion_ = std::move(motion);
  Motion* m = motion_.get();
  if (blend_radius > 0.0 && goal) {
    // Return (and let the next move blend in) once the tool is within r of this move's goal.
    const Eigen::Vector3d goal_tcp =
        (kinematics::forward_kinematics(model_, *goal) * tcp_).translation();
    scheduler_.wait_until([this, m, &goal_tcp, blend_radius] {
      if (motion_.get() != m) return true;
      const Eigen::Vector3d now =
          (kinematics::forward_kinematics(model_, target_.q) * tcp_).translation();
      return (now - goal_tcp).norm() < blend_radius;
    });
    if (motion_.get() == m) blend_goal_ = goal;
    return;
  }
  scheduler_.wait_until([this, m] { return motion_.get() != m; });
}

void SimController::step(std::int64_t cycles) {
  std::lock_guard step_lock(step_mutex_);
  for (std::int64_t i = 0; i < cycles; ++i) control_cycle();
}

void SimController::control_cycle() {
  // 1. Motion: advance the commanded state; a finished motion is dropped. Paused: hold still.
  if (paused_) {
    target_.qd = {};
  } else if (motion_) {
    const bool more = motion_->step(dt_, target_);
    if (!more) {
      motion_error_ = motion_->error();
      motion_.reset();
      blend_goal_.reset();
    }
  } else {
    target_.qd = {};
  }
  // 2. The cell (contacts, drawers, grasp, sensor) and force mode, then the actual state.
  working_.cycle = ++cycle_;  // controller time runs on while paused; script time does not
  working_.timestamp = static_cast<double>(working_.cycle) * dt_;
  physics(dt_);
  update_actual_state();
  // 3. Scripts react to this cycle's state (not while paused).
  if (!paused_) scheduler_.run_cycle();
  // 4. Retired programs whose threads have all unwound are freed.
  std::erase_if(retired_, [](const std::unique_ptr<Program>& p) { return p->finished(); });
  publish_state();
}

void SimController::physics(double dt) {
  const Eigen::Isometry3d program_flange = kinematics::forward_kinematics(model_, target_.q);
  const SafetySpec& safety = cell_->scenario().safety;
  // Sub-steps of at most 0.5 ms keep the contact and coupling springs stable.
  const int n = std::max(1, static_cast<int>(std::ceil(dt / 0.0005 - 1e-9)));
  const double h = dt / n;
  const Eigen::Isometry3d tcp_inv = tcp_.inverse();
  const Eigen::Quaterniond q0(previous_program_flange_.linear());
  const Eigen::Quaterniond q1(program_flange.linear());
  Eigen::Isometry3d command = previous_command_flange_;
  std::string stop_reason;
  for (int k = 1; k <= n; ++k) {
    const double s = static_cast<double>(k) / n;
    Eigen::Isometry3d program = Eigen::Isometry3d::Identity();
    program.linear() = q0.slerp(s, q1).toRotationMatrix();
    program.translation() =
        (1.0 - s) * previous_program_flange_.translation() + s * program_flange.translation();
    const Eigen::Isometry3d program_tcp = program * tcp_;
    command = force_mode_.active() || force_mode_.has_offset()
                  ? Eigen::Isometry3d(force_mode_.apply(program_tcp) * tcp_inv)
                  : program;
    const Eigen::Vector3d v = (command.translation() - previous_command_flange_.translation()) / h;
    const Eigen::AngleAxisd dr(command.linear() * previous_command_flange_.linear().transpose());
    const Eigen::Vector3d w = dr.angle() * dr.axis() / h;
    cell_->step(h, command, v, w);
    cell_->advance_sensor(h, command);
    previous_command_flange_ = command;
    const Vector6d measured = measured_tcp_wrench(command);
    if (force_mode_.active()) {
      const Eigen::Vector3d v_tcp =
          v + w.cross((command * tcp_).translation() - command.translation());
      const std::string violation = force_mode_.update(h, measured, program_tcp, v_tcp);
      if (!violation.empty() && stop_reason.empty()) stop_reason = violation;
    }
    const CellReport& r = cell_->report();
    const double external = r.flange_wrench.head<3>().norm();
    if (external > safety.force_limit_n && stop_reason.empty()) {
      stop_reason = r.contact_force_n > r.coupling_force_n
                        ? "collision: " + r.contact_part + ", " +
                              std::to_string(static_cast<int>(external)) + " N"
                        : "force limit: " + std::to_string(static_cast<int>(external)) +
                              " N at the tool exceeds " +
                              std::to_string(static_cast<int>(safety.force_limit_n)) + " N";
    }
    if (r.slipped) {
      ControllerEvent ev;
      ev.kind = ControllerEvent::Kind::kTextMessage;
      ev.text = "gripper: the handle slipped out of the fingers";
      emit(std::move(ev));
    }
    if (!stop_reason.empty()) break;
  }
  previous_program_flange_ = program_flange;
  // The true (noise-free) external wrench at the TCP.
  const CellReport& r = cell_->report();
  const Eigen::Vector3d p_tcp = (command * tcp_).translation();
  true_tcp_wrench_.head<3>() = r.flange_wrench.head<3>();
  true_tcp_wrench_.tail<3>() =
      r.flange_wrench.tail<3>() - (p_tcp - command.translation()).cross(r.flange_wrench.head<3>());

  // The joints that put the flange where the compliant command is.
  previous_actual_q_ = actual_q_;
  if (force_mode_.has_offset()) {
    const auto q = kinematics::inverse_kinematics_near(model_, command, actual_q_);
    if (q) {
      actual_q_ = *q;
    } else if (stop_reason.empty()) {
      stop_reason = "force mode: the compliant pose is out of reach";
    }
  } else {
    actual_q_ = target_.q;
  }
  cell_->cycle(dt, actual_q_, command);
  if (cell_->report().self_collision && stop_reason.empty()) {
    stop_reason = "self-collision: " + cell_->report().self_collision_part;
  }
  if (!stop_reason.empty() && working_.safety_mode == SafetyMode::kNormal) {
    protective_stop_locked(stop_reason);
    // The robot stops where it is.
    previous_command_flange_ = kinematics::forward_kinematics(model_, actual_q_);
    previous_program_flange_ = previous_command_flange_;
  }
}

void SimController::update_actual_state() {
  working_.target_q = target_.q;
  working_.target_qd = target_.qd;
  working_.actual_q = actual_q_;
  const bool compliant = actual_q_ != target_.q;
  for (std::size_t i = 0; i < 6; ++i) {
    working_.actual_qd[i] =
        compliant ? (actual_q_[i] - previous_actual_q_[i]) / dt_ : target_.qd[i];
  }
  const Eigen::Isometry3d target_tcp = kinematics::forward_kinematics(model_, target_.q) * tcp_;
  working_.target_tcp_pose = geometry::to_ur_pose(target_tcp);  // rotation angle in [0, pi]
  working_.actual_tcp_pose =
      compliant ? geometry::to_ur_pose(kinematics::forward_kinematics(model_, actual_q_) * tcp_)
                : working_.target_tcp_pose;
  Eigen::Matrix<double, 6, 1> qd;
  for (int i = 0; i < 6; ++i) qd[i] = working_.actual_qd[static_cast<std::size_t>(i)];
  const Eigen::Matrix<double, 6, 1> twist = kinematics::jacobian(model_, actual_q_) * qd;
  for (int i = 0; i < 6; ++i) working_.actual_tcp_speed[static_cast<std::size_t>(i)] = twist[i];
  const Eigen::Isometry3d flange = kinematics::forward_kinematics(model_, actual_q_);
  const Vector6d measured = measured_tcp_wrench(flange);
  const Vector6d sensor = cell_->sensor_wrench();
  for (int i = 0; i < 6; ++i) {
    working_.actual_tcp_force[static_cast<std::size_t>(i)] = measured[i];
    working_.ft_sensor_wrench[static_cast<std::size_t>(i)] = sensor[i];
  }
}

Vector6d SimController::measured_tcp_wrench(const Eigen::Isometry3d& T_B_F) const {
  const Vector6d compensated = cell_->sensor_wrench() -
                               cell_->payload_wrench(T_B_F, payload_kg_, payload_cog_) -
                               sensor_zero_;
  return cell_->sensor_to_tcp(T_B_F, tcp_, compensated);
}

CellSnapshot SimController::cell_state() const {
  std::lock_guard lock(state_mutex_);
  return published_cell_;
}

void SimController::publish_state() {
  CellSnapshot cell;
  cell.cycle = working_.cycle;
  cell.articulations = cell_->articulations();
  const CellReport& r = cell_->report();
  cell.grasping = r.grasping;
  cell.grasped = r.grasped;
  cell.coupling_force_n = r.coupling_force_n;
  cell.contact_force_n = r.contact_force_n;
  cell.contact_part = r.contact_part;
  for (int i = 0; i < 6; ++i)
    cell.true_tcp_wrench[static_cast<std::size_t>(i)] = true_tcp_wrench_[i];
  cell.last_protective_stop = last_protective_stop_;
  {
    std::lock_guard lock(state_mutex_);
    published_ = working_;
    published_cell_ = std::move(cell);
    history_[static_cast<std::size_t>(working_.cycle) % kHistory] = working_;
  }
  cycle_cv_.notify_all();
}

std::int64_t SimController::wait_for_cycle(std::int64_t after_cycle,
                                           std::chrono::milliseconds timeout) const {
  std::unique_lock lock(state_mutex_);
  cycle_cv_.wait_for(lock, timeout, [&] { return published_.cycle > after_cycle; });
  return published_.cycle;
}

std::optional<ControllerState> SimController::state_at(std::int64_t cycle) const {
  std::lock_guard lock(state_mutex_);
  if (cycle < 0 || cycle > published_.cycle ||
      published_.cycle - cycle >= static_cast<std::int64_t>(kHistory)) {
    return std::nullopt;
  }
  const ControllerState& s = history_[static_cast<std::size_t>(cycle) % kHistory];
  if (s.cycle != cycle) return std::nullopt;
  return s;
}

ControllerState SimController::state() const {
  std::lock_guard lock(state_mutex_);
  return published_;
}

void SimController::emit(ControllerEvent event) {
  std::lock_guard lock(state_mutex_);
  event.sequence = next_sequence_++;
  event.timestamp = working_.timestamp;
  events_.push_back(std::move(event));
  while (events_.size() > options_.event_log_capacity) events_.pop_front();
}

std::vector<ControllerEvent> SimController::events_after(std::uint64_t after) const {
  std::lock_guard lock(state_mutex_);
  std::vector<ControllerEvent> out;
  for (const auto& e : events_) {
    if (e.sequence > after) out.push_back(e);
  }
  return out;
}

void SimController::set_input_int_register(int index, std::int32_t value) {
  std::lock_guard step_lock(step_mutex_);
  working_.input_int.at(static_cast<std::size_t>(index)) = value;
}

void SimController::set_input_double_register(int index, double value) {
  std::lock_guard step_lock(step_mutex_);
  working_.input_double.at(static_cast<std::size_t>(index)) = value;
}

void SimController::set_digital_inputs(std::uint64_t bits) {
  std::lock_guard step_lock(step_mutex_);
  working_.digital_inputs = bits;
}

void SimController::start_realtime() {
  if (realtime_running_.exchange(true)) return;
  {
    std::lock_guard lock(stats_mutex_);
    std::fill(late_histogram_.begin(), late_histogram_.end(), 0);
    std::fill(work_histogram_.begin(), work_histogram_.end(), 0);
    late_max_us_ = work_max_us_ = 0.0;
    overruns_ = 0;
  }
  realtime_thread_ = std::thread([this] {
    // Linux pads sleeps by a 50 us "timer slack" by default; the control loop wants its wake-up
    // on time (this only affects this thread).
    prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
    // Real-time priority when the process may have it (root, or CAP_SYS_NICE / rtprio limits);
    // otherwise the loop runs at normal priority and its stats show the difference.
    sched_param param{};
    param.sched_priority = 50;
    realtime_priority_.store(pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0);
    using clock = std::chrono::steady_clock;
    const double speedup = std::clamp(options_.clock_speedup, 0.01, 1000.0);
    const auto period =
        std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(dt_ / speedup));
    auto next = clock::now() + period;
    // Sleep until shortly before the deadline, then spin: a timer wake-up on a VM can be
    // hundreds of microseconds late, a spinning thread is not (it costs about 15 % of a core at
    // 500 Hz).
    const auto spin = std::chrono::microseconds(speedup > 1.0 ? 0 : 300);
    while (realtime_running_.load()) {
      std::this_thread::sleep_until(next - spin);
      while (clock::now() < next) {
      }
      const auto start = clock::now();
      step(1);
      const auto end = clock::now();
      const double late = std::chrono::duration<double, std::micro>(start - next).count();
      const double work = std::chrono::duration<double, std::micro>(end - start).count();
      {
        std::lock_guard lock(stats_mutex_);
        const auto bin = [](double us) {
          return static_cast<std::size_t>(std::clamp(us, 0.0, 20000.0));
        };
        ++late_histogram_[bin(late)];
        ++work_histogram_[bin(work)];
        late_max_us_ = std::max(late_max_us_, late);
        work_max_us_ = std::max(work_max_us_, work);
        if (late > dt_ * 1e6) ++overruns_;
      }
      next += period;
      // After a long stall, do not try to catch up with a burst of cycles.
      if (clock::now() > next + 10 * period) next = clock::now() + period;
    }
  });
}

RealtimeStats SimController::realtime_stats() const {
  std::lock_guard lock(stats_mutex_);
  RealtimeStats st;
  for (std::int64_t n : late_histogram_) st.cycles += n;
  const auto percentile = [&st](const std::vector<std::int64_t>& h, double p) {
    const auto target = static_cast<std::int64_t>(std::ceil(p * static_cast<double>(st.cycles)));
    std::int64_t seen = 0;
    for (std::size_t i = 0; i < h.size(); ++i) {
      seen += h[i];
      if (seen >= target && target > 0) return static_cast<double>(i);
    }
    return 0.0;
  };
  st.late_p50_us = percentile(late_histogram_, 0.50);
  st.late_p99_us = percentile(late_histogram_, 0.99);
  st.late_max_us = late_max_us_;
  st.work_p50_us = percentile(work_histogram_, 0.50);
  st.work_p99_us = percentile(work_histogram_, 0.99);
  st.work_max_us = work_max_us_;
  st.overruns = overruns_;
  st.realtime_priority = realtime_priority_.load();
  return st;
}

void SimController::stop_realtime() {
  realtime_running_.store(false);
  if (realtime_thread_.joinable()) realtime_thread_.join();
}

}  // namespace drawerbench::sim
