#pragma once

#include <array>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/geometry/ur_pose.hpp"

namespace drawerbench::robot::urscript {

// A URScript expression. Built only through the typed factories, so every number is finite and
// formatted to round-trip, every name is an identifier and every string is a valid literal.
// Throws std::invalid_argument on bad input, naming it.
class Expr {
 public:
  static Expr number(double value);
  static Expr integer(long long value);
  static Expr boolean(bool value);
  static Expr string(std::string_view text);  // no quotes, backslashes or line breaks
  static Expr pose(const geometry::UrPose& pose);
  static Expr list(std::span<const double> values);
  static Expr list(std::span<const int> values);
  static Expr list(const std::vector<Expr>& items);
  static Expr name(std::string_view identifier);
  static Expr call(std::string_view function, const std::vector<Expr>& args = {},
                   const std::vector<std::pair<std::string, Expr>>& keyword_args = {});

  const std::string& text() const noexcept { return text_; }

 private:
  explicit Expr(std::string text) : text_(std::move(text)) {}
  std::string text_;
};

// Checks that `name` is a URScript identifier (letter or underscore, then letters, digits,
// underscores; not a keyword). Throws std::invalid_argument otherwise.
void require_identifier(std::string_view name, std::string_view what);

// Motion parameters of movej/movel: acceleration, speed, time, blend radius (SI units; joint
// space rad/s^2 and rad/s for movej, tool space m/s^2 and m/s for movel).
struct MoveParams {
  double a = 1.4;
  double v = 1.05;
  double t = 0.0;  // > 0 overrides a and v
  double r = 0.0;  // blend radius
  void validate() const;
};

// force_mode(task_frame, selection_vector, wrench, type, limits). Defaults: the thesis's
// settings (TCP x and y compliant with zero force, max 0.2 m/s there; z position-controlled with
// at most 0.1 m deviation; rotations within 0.6, 0.6, 0.35 rad).
struct ForceModeSettings {
  std::array<int, 6> selection{1, 1, 0, 0, 0, 0};
  std::array<double, 6> wrench{0, 0, 0, 0, 0, 0};
  int type = 2;
  std::array<double, 6> limits{0.2, 0.2, 0.1, 0.6, 0.6, 0.35};
  std::optional<double> damping;  // force_mode_set_damping, [0, 1]; controller default 0.005
  void validate() const;
};

// A program: "def name():", an indented body, "end", every line ending in "\n" (what the
// primary/secondary interface expects). A new def program replaces the running one.
class Program {
 public:
  explicit Program(std::string name);

  Program& comment(std::string_view text);
  Program& statement(const Expr& expression);
  Program& assign(std::string_view variable, const Expr& value);

  Program& movej_joints(std::span<const double, 6> q, const MoveParams& params);
  // movej(get_inverse_kin(pose), ...): joint move to a pose, IK solved by the controller.
  Program& movej_pose(const geometry::UrPose& pose, const MoveParams& params);
  Program& movel(const geometry::UrPose& pose, const MoveParams& params);
  Program& force_mode(const Expr& task_frame, const ForceModeSettings& settings);
  Program& end_force_mode();
  Program& zero_ftsensor();
  Program& sleep(double seconds);
  Program& sync();
  Program& textmsg(std::string_view text);
  // write_output_integer_register(index, value): progress the host reads over RTDE.
  Program& set_output_register(int index, int value);
  // Waits (sync() per cycle; force mode stays active) until read_input_integer_register(index)
  // reaches `value`: the host's go for the next step, written over RTDE.
  Program& wait_for_input_register(int index, int value);

  const std::string& name() const noexcept { return name_; }
  const std::vector<std::string>& body() const noexcept { return body_; }
  std::string render() const;

 private:
  std::string name_;
  std::vector<std::string> body_;
};

}  // namespace drawerbench::robot::urscript
