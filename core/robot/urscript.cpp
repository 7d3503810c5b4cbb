#include "core/robot/urscript.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>

namespace drawerbench::robot::urscript {
namespace {

constexpr std::array<std::string_view, 20> kKeywords{
    "def",  "end",  "if",     "elif",  "else", "while", "for", "return", "thread", "run",
    "kill", "join", "global", "local", "and",  "or",    "not", "True",   "False",  "sec"};

std::string join(const std::vector<std::string>& parts) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i) out += ", ";
    out += parts[i];
  }
  return out;
}

void require_finite(double v, std::string_view what) {
  if (!std::isfinite(v)) {
    throw std::invalid_argument("URScript: " + std::string(what) + " must be finite, got " +
                                std::to_string(v));
  }
}

}  // namespace

void require_identifier(std::string_view name, std::string_view what) {
  const auto bad = [&](const std::string& why) {
    throw std::invalid_argument("URScript: " + std::string(what) + " \"" + std::string(name) +
                                "\" " + why);
  };
  if (name.empty()) bad("is empty");
  const auto c0 = static_cast<unsigned char>(name.front());
  if (!(std::isalpha(c0) || c0 == '_')) bad("must start with a letter or '_'");
  for (char ch : name) {
    const auto c = static_cast<unsigned char>(ch);
    if (!(std::isalnum(c) || c == '_')) bad("may contain only letters, digits and '_'");
  }
  if (std::find(kKeywords.begin(), kKeywords.end(), name) != kKeywords.end()) {
    bad("is a URScript keyword");
  }
}

Expr Expr::number(double value) {
  require_finite(value, "number");
  return Expr(geometry::format_number(value));
}

Expr Expr::integer(long long value) { return Expr(std::to_string(value)); }

Expr Expr::boolean(bool value) { return Expr(value ? "True" : "False"); }

Expr Expr::string(std::string_view text) {
  for (char ch : text) {
    if (ch == '"' || ch == '\\' || ch == '\n' || ch == '\r' ||
        std::iscntrl(static_cast<unsigned char>(ch))) {
      throw std::invalid_argument(
          "URScript: string literals may not contain quotes, backslashes or control characters: "
          "\"" +
          std::string(text) + "\"");
    }
  }
  return Expr("\"" + std::string(text) + "\"");
}

Expr Expr::pose(const geometry::UrPose& pose) {
  if (!pose.is_finite()) throw std::invalid_argument("URScript: pose has a non-finite value");
  return Expr(geometry::to_string(pose));
}

Expr Expr::list(std::span<const double> values) {
  std::vector<std::string> parts;
  for (double v : values) parts.push_back(number(v).text());
  return Expr("[" + join(parts) + "]");
}

Expr Expr::list(std::span<const int> values) {
  std::vector<std::string> parts;
  for (int v : values) parts.push_back(std::to_string(v));
  return Expr("[" + join(parts) + "]");
}

Expr Expr::list(const std::vector<Expr>& items) {
  std::vector<std::string> parts;
  for (const Expr& e : items) parts.push_back(e.text());
  return Expr("[" + join(parts) + "]");
}

Expr Expr::name(std::string_view identifier) {
  require_identifier(identifier, "name");
  return Expr(std::string(identifier));
}

Expr Expr::call(std::string_view function, const std::vector<Expr>& args,
                const std::vector<std::pair<std::string, Expr>>& keyword_args) {
  require_identifier(function, "function name");
  std::vector<std::string> parts;
  for (const Expr& e : args) parts.push_back(e.text());
  for (const auto& [key, value] : keyword_args) {
    require_identifier(key, "keyword argument");
    parts.push_back(key + "=" + value.text());
  }
  return Expr(std::string(function) + "(" + join(parts) + ")");
}

void MoveParams::validate() const {
  require_finite(a, "acceleration a");
  require_finite(v, "speed v");
  require_finite(t, "time t");
  require_finite(r, "blend radius r");
  if (!(a > 0.0)) throw std::invalid_argument("URScript: acceleration a must be positive");
  if (!(v > 0.0)) throw std::invalid_argument("URScript: speed v must be positive");
  if (t < 0.0) throw std::invalid_argument("URScript: time t must not be negative");
  if (r < 0.0) throw std::invalid_argument("URScript: blend radius r must not be negative");
}

void ForceModeSettings::validate() const {
  for (int s : selection) {
    if (s != 0 && s != 1) {
      throw std::invalid_argument("force_mode: selection entries must be 0 or 1");
    }
  }
  for (double w : wrench) require_finite(w, "force_mode wrench");
  if (type < 1 || type > 3) {
    throw std::invalid_argument("force_mode: type must be 1, 2 or 3, got " + std::to_string(type));
  }
  for (std::size_t i = 0; i < limits.size(); ++i) {
    require_finite(limits[i], "force_mode limit");
    if (!(limits[i] > 0.0)) {
      throw std::invalid_argument("force_mode: limit " + std::to_string(i) +
                                  " must be positive (speed on compliant axes, deviation on "
                                  "the others)");
    }
  }
  if (damping) {
    require_finite(*damping, "force_mode damping");
    if (*damping < 0.0 || *damping > 1.0) {
      throw std::invalid_argument("force_mode_set_damping: damping must be in [0, 1]");
    }
  }
}

namespace {

std::vector<std::pair<std::string, Expr>> move_kwargs(const MoveParams& p) {
  p.validate();
  std::vector<std::pair<std::string, Expr>> kw{{"a", Expr::number(p.a)}, {"v", Expr::number(p.v)}};
  if (p.t > 0.0) kw.emplace_back("t", Expr::number(p.t));
  if (p.r > 0.0) kw.emplace_back("r", Expr::number(p.r));
  return kw;
}

}  // namespace

Program::Program(std::string name) : name_(std::move(name)) {
  require_identifier(name_, "program name");
}

Program& Program::comment(std::string_view text) {
  if (text.find_first_of("\r\n") != std::string_view::npos) {
    throw std::invalid_argument("URScript: a comment must be a single line");
  }
  body_.push_back("# " + std::string(text));
  return *this;
}

Program& Program::statement(const Expr& expression) {
  body_.push_back(expression.text());
  return *this;
}

Program& Program::assign(std::string_view variable, const Expr& value) {
  require_identifier(variable, "variable");
  body_.push_back(std::string(variable) + " = " + value.text());
  return *this;
}

Program& Program::movej_joints(std::span<const double, 6> q, const MoveParams& params) {
  return statement(
      Expr::call("movej", {Expr::list(std::span<const double>(q))}, move_kwargs(params)));
}

Program& Program::movej_pose(const geometry::UrPose& pose, const MoveParams& params) {
  return statement(Expr::call("movej", {Expr::call("get_inverse_kin", {Expr::pose(pose)})},
                              move_kwargs(params)));
}

Program& Program::movel(const geometry::UrPose& pose, const MoveParams& params) {
  return statement(Expr::call("movel", {Expr::pose(pose)}, move_kwargs(params)));
}

Program& Program::force_mode(const Expr& task_frame, const ForceModeSettings& s) {
  s.validate();
  if (s.damping) statement(Expr::call("force_mode_set_damping", {Expr::number(*s.damping)}));
  return statement(Expr::call("force_mode",
                              {task_frame, Expr::list(std::span<const int>(s.selection)),
                               Expr::list(std::span<const double>(s.wrench)), Expr::integer(s.type),
                               Expr::list(std::span<const double>(s.limits))}));
}

Program& Program::end_force_mode() { return statement(Expr::call("end_force_mode")); }

Program& Program::zero_ftsensor() { return statement(Expr::call("zero_ftsensor")); }

Program& Program::sleep(double seconds) {
  require_finite(seconds, "sleep time");
  if (seconds < 0.0) throw std::invalid_argument("URScript: sleep time must not be negative");
  return statement(Expr::call("sleep", {Expr::number(seconds)}));
}

Program& Program::sync() { return statement(Expr::call("sync")); }

Program& Program::textmsg(std::string_view text) {
  return statement(Expr::call("textmsg", {Expr::string(text)}));
}

Program& Program::set_output_register(int index, int value) {
  if (index < 0 || index > 47) throw std::invalid_argument("URScript: output register index 0..47");
  return statement(
      Expr::call("write_output_integer_register", {Expr::integer(index), Expr::integer(value)}));
}

Program& Program::wait_for_input_register(int index, int value) {
  if (index < 0 || index > 47) throw std::invalid_argument("URScript: input register index 0..47");
  body_.push_back("while read_input_integer_register(" + std::to_string(index) + ") < " +
                  std::to_string(value) + ":");
  body_.push_back("  sync()");
  body_.push_back("end");
  return *this;
}

std::string Program::render() const {
  if (body_.empty()) {
    throw std::logic_error("URScript: program " + name_ + " has no statements");
  }
  std::string out = "def " + name_ + "():\n";
  for (const std::string& line : body_) out += "  " + line + "\n";
  out += "end\n";
  return out;
}

}  // namespace drawerbench::robot::urscript
