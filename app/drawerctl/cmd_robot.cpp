// drawerctl robot ...: talk to a UR controller (a real one, or `drawerctl sim serve`) with the
// product's clients; and drawerctl bench rtde, the RTDE client's long-run benchmark.
#include <time.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "cli_args.hpp"
#include "commands.hpp"
#include "core/common/input_error.hpp"
#include "core/geometry/ur_pose.hpp"
#include "core/kinematics/robot_model.hpp"
#include "core/robot/dashboard_client.hpp"
#include "core/robot/force_log.hpp"
#include "core/robot/ft300_serial_source.hpp"
#include "core/robot/ft_stream_source.hpp"
#include "core/robot/primary_client.hpp"
#include "core/robot/robotiq_gripper_client.hpp"
#include "core/robot/rtde_client.hpp"
#include "core/robot/rtde_force_source.hpp"
#include "core/sim/rtde_server.hpp"
#include "core/sim/sim_controller.hpp"

namespace drawerbench::cli {
namespace {

using namespace std::chrono_literals;
using robot::Millis;

struct Ports {
  std::uint16_t rtde = 30004;
  std::uint16_t primary = 30001;
  std::uint16_t dashboard = 29999;
  std::uint16_t ft = 63351;
};

void add_host_options(CLI::App* cmd, std::string& host, double& timeout_s) {
  cmd->add_option("--host", host, "controller address (a real UR, or `drawerctl sim serve`)")
      ->required();
  cmd->add_option("--connect-timeout", timeout_s, "seconds to wait for each connection")
      ->capture_default_str()
      ->check(CLI::Range(0.05, 60.0));
}

Millis to_ms(double seconds) { return Millis(static_cast<long long>(seconds * 1000.0)); }

// ---------------------------------------------------------------- robot status

struct StatusOptions {
  std::string host;
  double timeout_s = 2.0;
  Ports ports;
  bool json = false;
};

int robot_status(const StatusOptions& o) {
  nlohmann::json out = {{"host", o.host}};
  int failures = 0;
  // RTDE: versions and one package of the robot's state.
  try {
    robot::RtdeClientOptions ro;
    ro.host = o.host;
    ro.port = o.ports.rtde;
    ro.connect_timeout = to_ms(o.timeout_s);
    ro.reply_timeout = to_ms(o.timeout_s);
    robot::RtdeClient rtde(ro);
    rtde.connect();
    const robot::OutputRecipe r =
        rtde.setup_outputs({"timestamp", "robot_mode", "safety_mode", "runtime_state",
                            "speed_scaling", "actual_q", "actual_TCP_pose", "actual_TCP_force"},
                           10.0);
    rtde.start();
    const auto p = rtde.wait_next(to_ms(o.timeout_s));
    nlohmann::json j = {{"protocol_version", rtde.protocol_version()},
                        {"controller_version", rtde.controller_version().text()},
                        {"e_series", rtde.controller_version().e_series()},
                        {"max_frequency_hz", rtde.default_frequency_hz()}};
    if (p) {
      j["timestamp_s"] = p->get<double>(r, "timestamp");
      j["robot_mode"] = p->get<std::int32_t>(r, "robot_mode");
      j["safety_mode"] = p->get<std::int32_t>(r, "safety_mode");
      j["runtime_state"] = p->get<std::uint32_t>(r, "runtime_state");
      j["speed_scaling"] = p->get<double>(r, "speed_scaling");
      j["actual_q"] = p->get<std::array<double, 6>>(r, "actual_q");
      j["actual_TCP_pose"] = p->get<std::array<double, 6>>(r, "actual_TCP_pose");
      j["actual_TCP_force"] = p->get<std::array<double, 6>>(r, "actual_TCP_force");
    } else {
      j["error"] = "no data package within the timeout";
      ++failures;
    }
    out["rtde"] = j;
  } catch (const std::exception& e) {
    out["rtde"] = {{"error", e.what()}};
    ++failures;
  }
  // Dashboard: modes and program as the operator sees them.
  try {
    robot::DashboardOptions dopt;
    dopt.connect_timeout = to_ms(o.timeout_s);
    dopt.reply_timeout = to_ms(o.timeout_s);
    robot::DashboardClient dash(o.host, o.ports.dashboard, dopt);
    const auto program = dash.program_state();
    nlohmann::json j = {{"robotmode", robot::to_string(dash.robotmode())},
                        {"safetymode", robot::to_string(dash.safetymode())},
                        {"program_state", robot::to_string(program.state)},
                        {"program", program.program},
                        {"polyscope_version", dash.polyscope_version()}};
    try {
      j["remote_control"] = dash.is_in_remote_control();
    } catch (const std::exception&) {
      // CB-series controllers have no Local/Remote mode and do not know the command.
    }
    out["dashboard"] = j;
  } catch (const std::exception& e) {
    out["dashboard"] = {{"error", e.what()}};
    ++failures;
  }
  // Primary interface: the version message and the robot mode data.
  try {
    robot::PrimaryClientOptions po;
    po.host = o.host;
    po.port = o.ports.primary;
    po.connect_timeout = to_ms(o.timeout_s);
    po.version_timeout = to_ms(o.timeout_s);
    robot::PrimaryClient primary(po);
    primary.connect();
    const auto v = *primary.version();
    nlohmann::json j = {{"project", v.text},
                        {"version", std::to_string(v.major) + "." + std::to_string(v.minor) + "." +
                                        std::to_string(v.bugfix) + "." + std::to_string(v.build)}};
    if (const auto s = primary.wait_state(to_ms(o.timeout_s)); s && s->state.mode) {
      j["program_running"] = s->state.mode->program_running;
      j["protective_stopped"] = s->state.mode->protective_stopped;
      j["emergency_stopped"] = s->state.mode->emergency_stopped;
    }
    out["primary"] = j;
  } catch (const std::exception& e) {
    out["primary"] = {{"error", e.what()}};
    ++failures;
  }
  out["reachable"] = failures == 0;
  if (o.json) {
    print_json(out);
  } else {
    std::cout << "controller " << o.host << "\n";
    for (const char* part : {"rtde", "dashboard", "primary"}) {
      const auto& j = out[part];
      std::cout << "  " << part << ": ";
      if (j.contains("error")) {
        std::cout << "ERROR " << j["error"].get<std::string>() << "\n";
        continue;
      }
      bool first = true;
      for (const auto& [k, v] : j.items()) {
        if (k == "actual_q" || k == "actual_TCP_pose" || k == "actual_TCP_force") {
          std::cout << (first ? "" : ", ") << k << " " << human_list(v.get<std::vector<double>>());
        } else {
          std::cout << (first ? "" : ", ") << k << " "
                    << (v.is_string() ? v.get<std::string>() : v.dump());
        }
        first = false;
      }
      std::cout << "\n";
    }
  }
  return failures == 0 ? 0 : 3;
}

// ---------------------------------------------------------------- robot run-script

struct RunScriptOptions {
  std::string file;
  std::string host;
  double timeout_s = 2.0;
  std::uint16_t port = 30001;
  double start_timeout_s = 5.0;
  double run_timeout_s = 60.0;
  bool json = false;
};

int robot_run_script(const RunScriptOptions& o) {
  std::ifstream in(o.file, std::ios::binary);
  if (!in) {
    throw InputError(o.file, "", "cannot read the URScript file",
                     "check the path (a .script text file with def name(): ... end)");
  }
  std::stringstream text;
  text << in.rdbuf();
  std::string script = text.str();
  if (!script.empty() && script.back() != '\n') script += '\n';
  try {
    (void)robot::check_program_layout(script);
  } catch (const std::invalid_argument& e) {
    throw InputError(o.file, "", e.what(), "fix the program's first and last lines");
  }
  robot::PrimaryClientOptions po;
  po.host = o.host;
  po.port = o.port;
  po.connect_timeout = to_ms(o.timeout_s);
  po.version_timeout = to_ms(o.timeout_s);
  robot::PrimaryClient client(po);
  client.connect();
  const robot::ProgramRun run =
      client.run_program(script, to_ms(o.start_timeout_s), to_ms(o.run_timeout_s));
  if (o.json) {
    nlohmann::json ex = nlohmann::json::array();
    for (const auto& e : run.exceptions) {
      ex.push_back({{"line", e.line}, {"column", e.column}, {"text", e.text}});
    }
    print_json({{"program", run.name},
                {"started", run.started},
                {"stopped", run.stopped},
                {"timed_out", run.timed_out},
                {"connection_lost", run.connection_lost},
                {"duration_s", run.duration_s},
                {"texts", run.texts},
                {"runtime_exceptions", ex},
                {"ok", run.ok()}});
  } else {
    for (const auto& t : run.texts) std::cout << "textmsg: " << t << "\n";
    for (const auto& e : run.exceptions) {
      std::cout << "runtime exception at " << o.file << ": " << e.describe() << "\n";
    }
    std::cout << run.summary() << "\n";
  }
  if (run.ok()) return 0;
  if (run.connection_lost) return 1;
  if (!run.exceptions.empty()) return 3;
  return 4;  // did not start or did not stop in time
}

// ---------------------------------------------------------------- robot record-forces

struct RecordOptions {
  std::string host;
  double timeout_s = 2.0;
  Ports ports;
  std::string out;
  double seconds = 10.0;
  std::string source = "urcap";
  std::string device;
  std::string phase = "record";
  bool overwrite = false;
  bool json = false;
};

std::atomic<bool> g_interrupted{false};
void on_interrupt(int) { g_interrupted = true; }

// RTDE's actual_TCP_force is in the base frame at the TCP; the log's sensor columns then hold it
// rotated into the TCP frame (the sensor frame of that source is the TCP frame).
robot::ForceSample to_tcp_frame(robot::ForceSample s) {
  if (!s.tcp_pose) return s;
  const Eigen::Matrix3d R =
      geometry::to_isometry(geometry::UrPose::from_array(*s.tcp_pose)).rotation();
  const Eigen::Vector3d f = R.transpose() * Eigen::Vector3d(s.wrench[0], s.wrench[1], s.wrench[2]);
  const Eigen::Vector3d m = R.transpose() * Eigen::Vector3d(s.wrench[3], s.wrench[4], s.wrench[5]);
  s.wrench = {f.x(), f.y(), f.z(), m.x(), m.y(), m.z()};
  return s;
}

int robot_record_forces(const RecordOptions& o) {
  if (!(o.seconds > 0.0 && o.seconds <= 24 * 3600.0)) {
    throw InputError("--seconds", "", "must be in (0, 86400], got " + std::to_string(o.seconds));
  }
  // Before any connection: a finished experiment's log is never replaced by a repeated command.
  if (!o.overwrite && std::filesystem::exists(o.out)) {
    throw InputError(o.out, "", "the file already exists",
                     "choose another --out, move the old log away, or pass --overwrite");
  }
  std::unique_ptr<robot::ForceSource> source;
  robot::RtdeClientOptions ro;
  ro.host = o.host;
  ro.port = o.ports.rtde;
  ro.connect_timeout = to_ms(o.timeout_s);
  ro.reply_timeout = to_ms(o.timeout_s);
  double rate = 100.0;
  if (o.source == "rtde") {
    source = std::make_unique<robot::RtdeForceSource>(ro);
  } else if (o.source == "urcap") {
    robot::FtStreamSourceOptions fo;
    fo.host = o.host;
    fo.port = o.ports.ft;
    fo.connect_timeout = to_ms(o.timeout_s);
    source = std::make_unique<robot::FtStreamSource>(fo);
  } else if (o.source == "serial") {
    if (o.device.empty()) {
      throw InputError("--device", "", "--source serial needs the sensor's serial device",
                       "give --device /dev/ttyUSB0 (or its /dev/serial/by-id/ name)");
    }
    robot::Ft300SerialSourceOptions so;
    so.device = o.device;
    source = std::make_unique<robot::Ft300SerialSource>(so);
  } else {
    throw InputError("--source", "", "unknown force source '" + o.source + "'",
                     "use rtde, urcap (the Robotiq URCap stream, port 63351) or serial");
  }
  // The TCP pose for every row: from the source itself (RTDE), else from a side RTDE client when
  // the controller answers (a serial sensor may be read without any robot).
  std::unique_ptr<robot::RtdeClient> poses;
  robot::OutputRecipe pose_recipe;
  std::string pose_note;
  if (o.source != "rtde" && !o.host.empty()) {
    try {
      poses = std::make_unique<robot::RtdeClient>(ro);
      poses->connect();
      pose_recipe = poses->setup_outputs({"actual_TCP_pose"}, 125.0);
      poses->start();
    } catch (const std::exception& e) {
      poses.reset();
      pose_note = std::string("no TCP poses (RTDE: ") + e.what() + ")";
      std::cerr << "drawerctl: warning: " << pose_note << "\n";
    }
  }
  source->start();
  if (o.source == "rtde") rate = dynamic_cast<robot::RtdeForceSource&>(*source).rate_hz();
  robot::ForceLogWriterOptions wo;
  wo.source = source->name() +
              (o.source == "rtde" ? " (rotated into the TCP frame: here S = the TCP frame)" : "");
  wo.overwrite = o.overwrite;
  wo.nominal_rate_hz = rate;
  robot::ForceLogWriter log(o.out, wo);
  log.set_phase(o.phase);

  g_interrupted = false;
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  const auto t0 = std::chrono::steady_clock::now();
  const auto end = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(o.seconds));
  std::uint64_t written = 0;
  double peak = 0.0;
  while (std::chrono::steady_clock::now() < end && !g_interrupted) {
    std::this_thread::sleep_for(20ms);
    std::optional<std::array<double, 6>> pose;
    if (poses) {
      if (const auto p = poses->latest()) {
        pose = p->get<std::array<double, 6>>(pose_recipe, "actual_TCP_pose");
      }
    }
    for (robot::ForceSample s : source->take()) {
      if (o.source == "rtde") s = to_tcp_frame(s);
      if (!s.tcp_pose) s.tcp_pose = pose;
      log.write(
          s, s.tcp_pose ? std::optional(geometry::UrPose::from_array(*s.tcp_pose)) : std::nullopt);
      peak = std::max(peak, std::hypot(s.wrench[0], s.wrench[1], s.wrench[2]));
      ++written;
    }
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  const robot::ForceSourceStats st = source->stats();
  source->stop();
  log.close();
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (o.json) {
    print_json({{"out", o.out},
                {"source", source->name()},
                {"samples", written},
                {"seconds", elapsed},
                {"rate_hz", elapsed > 0 ? static_cast<double>(written) / elapsed : 0.0},
                {"peak_force_n", peak},
                {"dropped", st.dropped},
                {"malformed", st.malformed},
                {"reconnects", st.reconnects},
                {"tcp_poses", poses != nullptr || o.source == "rtde"},
                {"last_error", st.last_error},
                {"interrupted", g_interrupted.load()}});
  } else {
    std::cout << "recorded " << written << " samples in " << std::fixed << std::setprecision(2)
              << elapsed << " s from " << source->name() << " to " << o.out << " (peak |F| " << peak
              << " N, dropped " << st.dropped << ", malformed " << st.malformed << ", reconnects "
              << st.reconnects << ")" << (pose_note.empty() ? "" : "; " + pose_note) << "\n";
    if (!st.last_error.empty()) std::cout << "last fault: " << st.last_error << "\n";
  }
  return written > 0 ? 0 : 3;
}

// ---------------------------------------------------------------- robot gripper

struct GripperOptions {
  std::string action;
  std::string host;
  double timeout_s = 2.0;
  std::uint16_t port = 502;
  int unit = 2;
  std::string mode = "pinch";
  int position = 255, speed = 255, force = 128;
  double wait_s = 10.0;
  bool json = false;
};

nlohmann::json status_json(const robot::GripperStatus& s) {
  return {{"activated", s.activated},
          {"ready", s.ready()},
          {"mode", robot::to_string(s.mode)},
          {"fault", s.fault},
          {"description", s.describe()}};
}

int robot_gripper(const GripperOptions& o) {
  robot::RobotiqGripperClientOptions go;
  go.host = o.host;
  go.port = o.port;
  go.unit_id = o.unit;
  go.connect_timeout = to_ms(o.timeout_s);
  robot::RobotiqGripperClient g(go);
  g.connect();
  nlohmann::json out = {{"gripper", g.endpoint()}, {"action", o.action}};
  if (o.action == "activate") {
    g.activate(to_ms(o.wait_s));
    if (o.mode != "basic") {
      const std::map<std::string, robot::GraspMode> modes = {
          {"pinch", robot::GraspMode::kPinch},
          {"wide", robot::GraspMode::kWide},
          {"scissor", robot::GraspMode::kScissor}};
      const auto it = modes.find(o.mode);
      if (it == modes.end()) {
        throw InputError("--mode", "", "unknown grasping mode '" + o.mode + "'",
                         "use basic, pinch (the thesis's), wide or scissor");
      }
      g.set_mode(it->second, to_ms(o.wait_s));
    }
  } else if (o.action == "open" || o.action == "close" || o.action == "move") {
    const int position = o.action == "open" ? 0 : o.action == "close" ? 255 : o.position;
    g.move(position, o.speed, o.force);
    const robot::GripResult r = g.wait_until_stopped(to_ms(o.wait_s));
    out["object_held"] = r.object_held;
    out["stopped_on_object"] = r.stopped_on_object;
    out["positions"] = r.positions;
  } else if (o.action != "status") {
    throw InputError("action", "", "unknown gripper action '" + o.action + "'",
                     "use status, activate, open, close or move");
  }
  out["status"] = status_json(g.status());
  if (o.json) {
    print_json(out);
  } else {
    std::cout << "gripper " << g.endpoint() << ": "
              << out["status"]["description"].get<std::string>();
    if (out.contains("object_held")) {
      std::cout << (out["object_held"].get<bool>() ? "; object held" : "; no object held");
    }
    std::cout << "\n";
  }
  return 0;
}

// ---------------------------------------------------------------- robot force-log

struct ForceLogOptions {
  std::string file;
  bool json = false;
};

int robot_force_log(const ForceLogOptions& o) {
  const robot::ForceLog log = robot::read_force_log(o.file);
  std::array<double, 6> mean{}, sq{}, peak{};
  for (const auto& s : log.samples) {
    for (std::size_t i = 0; i < 6; ++i) {
      mean[i] += s.wrench_sensor[i];
      sq[i] += s.wrench_sensor[i] * s.wrench_sensor[i];
      peak[i] = std::max(peak[i], std::abs(s.wrench_sensor[i]));
    }
  }
  const double n = static_cast<double>(log.samples.size());
  std::array<double, 6> sd{};
  for (std::size_t i = 0; i < 6 && n > 0; ++i) {
    mean[i] /= n;
    sd[i] = std::sqrt(std::max(0.0, sq[i] / n - mean[i] * mean[i]));
  }
  double peak_force = 0.0;
  std::vector<std::string> phases;
  for (const auto& s : log.samples) {
    peak_force = std::max(peak_force,
                          std::hypot(s.wrench_sensor[0], s.wrench_sensor[1], s.wrench_sensor[2]));
    if (phases.empty() || phases.back() != s.phase) phases.push_back(s.phase);
  }
  const double duration = log.samples.size() > 1
                              ? log.samples.back().source_time_s - log.samples.front().source_time_s
                              : 0.0;
  const nlohmann::json j = {
      {"file", o.file},
      {"format", log.format == robot::ForceLogFormat::kDrawerBench ? "drawerbench" : "ft300"},
      {"source", log.source},
      {"samples", log.samples.size()},
      {"duration_s", duration},
      {"nominal_rate_hz", log.nominal_rate_hz},
      {"rate_assumed", log.rate_assumed},
      {"phases", phases},
      {"mean_sensor", mean},
      {"std_sensor", sd},
      {"peak_abs_sensor", peak},
      {"peak_force_n", peak_force},
      {"warnings", log.warnings}};
  if (o.json) {
    print_json(j);
  } else {
    std::cout << o.file << ": " << log.samples.size() << " samples, " << std::fixed
              << std::setprecision(2) << duration << " s"
              << (log.rate_assumed ? " (at an assumed " : " (") << log.nominal_rate_hz
              << " Hz), source " << log.source << "\n"
              << "  mean Fx Fy Fz Mx My Mz: " << human_list({mean.begin(), mean.end()}) << "\n"
              << "  std                   : " << human_list({sd.begin(), sd.end()}) << "\n"
              << "  peak |F| " << peak_force << " N\n";
    for (const auto& w : log.warnings) std::cout << "  warning: " << w << "\n";
  }
  return 0;
}

// ---------------------------------------------------------------- bench rtde

struct BenchRtdeOptions {
  std::string host;  // empty: an in-process simulated e-Series controller on loopback
  std::uint16_t port = 30004;
  double seconds = 600.0;
  double frequency_hz = 0.0;
  bool json = false;
};

int bench_rtde(const BenchRtdeOptions& o) {
  std::unique_ptr<sim::SimController> controller;
  std::unique_ptr<sim::RtdeServer> server;
  robot::RtdeClientOptions ro;
  if (o.host.empty()) {
    controller = std::make_unique<sim::SimController>(kinematics::builtin_robot_model("ur5e"));
    sim::RtdeServerOptions so;
    so.port = 0;
    server = std::make_unique<sim::RtdeServer>(*controller, so);
    controller->start_realtime();
    ro.port = server->port();
  } else {
    ro.host = o.host;
    ro.port = o.port;
  }
  robot::RtdeClient client(ro);
  client.connect();
  // A typical workflow recipe: what the force plot and the watchdog read every cycle.
  const robot::OutputRecipe recipe = client.setup_outputs(
      {"timestamp", "actual_q", "actual_qd", "target_q", "actual_TCP_pose", "target_TCP_pose",
       "actual_TCP_speed", "actual_TCP_force", "robot_mode", "safety_mode", "runtime_state",
       "speed_scaling", "actual_digital_input_bits"},
      o.frequency_hz);
  client.start();
  const auto t0 = std::chrono::steady_clock::now();
  const auto end = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(o.seconds));
  // A consumer that wakes every 10 ms, as a GUI timer or the workflow would.
  std::uint64_t consumed = 0;
  double first_ts = -1.0, last_ts = -1.0;
  while (std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(10ms);
    for (const auto& p : client.take_all()) {
      const double ts = p.get<double>(recipe, "timestamp");
      if (first_ts < 0.0) first_ts = ts;
      last_ts = ts;
      ++consumed;
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const robot::RtdeClientStats s = client.stats();
  client.disconnect();
  if (server) server->stop();
  if (controller) controller->stop_realtime();
  const double span = last_ts - first_ts;
  const auto expected = static_cast<std::uint64_t>(std::llround(span * recipe.rate_hz)) + 1;
  const std::uint64_t lost = s.dropped + s.controller_gaps;
  const nlohmann::json j = {
      {"controller", o.host.empty() ? std::string("simulated UR5e (in-process, loopback)")
                                    : o.host + ":" + std::to_string(o.port)},
      {"rate_hz", recipe.rate_hz},
      {"seconds", wall},
      {"packages", s.packages},
      {"consumed", consumed},
      {"expected_from_timestamps", expected},
      {"lost", lost},
      {"dropped_by_client", s.dropped},
      {"controller_gaps", s.controller_gaps},
      {"stalls", s.stalls},
      {"reconnects", s.reconnects},
      {"reader_cpu_s", s.reader_cpu_s},
      {"reader_cpu_percent", 100.0 * s.reader_cpu_s / wall}};
  if (o.json) {
    print_json(j);
  } else {
    std::cout << std::fixed << std::setprecision(3) << "RTDE at " << recipe.rate_hz << " Hz for "
              << wall << " s: " << s.packages << " packages (" << expected
              << " expected from the timestamps), lost " << lost << " (client buffer " << s.dropped
              << ", controller gaps " << s.controller_gaps << "), reader thread CPU "
              << s.reader_cpu_s << " s = " << 100.0 * s.reader_cpu_s / wall << " %\n";
  }
  return lost == 0 && s.packages == expected ? 0 : 3;
}

}  // namespace

void add_robot_commands(CLI::App& app, int& exit_code) {
  auto* rc = app.add_subcommand(
      "robot", "talk to a UR controller: a real one, or the simulator (`drawerctl sim serve`)");
  rc->require_subcommand(1);

  auto so = std::make_shared<StatusOptions>();
  auto* status = rc->add_subcommand("status", "RTDE, dashboard and primary-interface status");
  add_host_options(status, so->host, so->timeout_s);
  status->add_option("--rtde-port", so->ports.rtde)->capture_default_str();
  status->add_option("--dashboard-port", so->ports.dashboard)->capture_default_str();
  status->add_option("--primary-port", so->ports.primary)->capture_default_str();
  status->add_flag("--json", so->json, "print JSON");
  status->callback([so, &exit_code] { exit_code = robot_status(*so); });

  auto ro = std::make_shared<RunScriptOptions>();
  auto* run = rc->add_subcommand(
      "run-script",
      "send a URScript program and follow it until it stops (exit 0 ok, 3 runtime "
      "exception, 4 timed out, 1 connection lost)");
  run->add_option("file", ro->file, "URScript file (def name(): ... end)")->required();
  add_host_options(run, ro->host, ro->timeout_s);
  run->add_option("--port", ro->port, "primary (30001) or secondary (30002) port")
      ->capture_default_str();
  run->add_option("--start-timeout", ro->start_timeout_s, "seconds to wait for the start")
      ->capture_default_str();
  run->add_option("--timeout", ro->run_timeout_s, "seconds to wait for the program to stop")
      ->capture_default_str();
  run->add_flag("--json", ro->json, "print JSON");
  run->callback([ro, &exit_code] { exit_code = robot_run_script(*ro); });

  auto fo = std::make_shared<RecordOptions>();
  auto* rec = rc->add_subcommand(
      "record-forces", "record forces to a CSV force log (docs/formats.md), sample by sample");
  add_host_options(rec, fo->host, fo->timeout_s);
  rec->add_option("--out", fo->out, "force log CSV to write (refused if it exists)")->required();
  rec->add_option("--seconds", fo->seconds, "how long to record (Ctrl-C stops early)")
      ->capture_default_str();
  rec->add_option("--source", fo->source,
                  "urcap (Robotiq URCap stream on the controller), rtde (actual_TCP_force) or "
                  "serial (FT 300 on a USB serial port, --device)")
      ->capture_default_str();
  rec->add_option("--device", fo->device, "serial device of the FT 300 (--source serial)");
  rec->add_option("--ft-port", fo->ports.ft, "URCap stream port")->capture_default_str();
  rec->add_option("--rtde-port", fo->ports.rtde)->capture_default_str();
  rec->add_option("--phase", fo->phase, "phase label written in every row")->capture_default_str();
  rec->add_flag("--overwrite", fo->overwrite, "replace an existing log");
  rec->add_flag("--json", fo->json, "print a JSON summary");
  rec->callback([fo, &exit_code] { exit_code = robot_record_forces(*fo); });

  auto go = std::make_shared<GripperOptions>();
  auto* grip = rc->add_subcommand(
      "gripper", "Robotiq 3-Finger over Modbus TCP: status, activate [--mode], open, close, move");
  grip->add_option("action", go->action, "status | activate | open | close | move")->required();
  add_host_options(grip, go->host, go->timeout_s);
  grip->add_option("--port", go->port, "Modbus TCP port (502; `sim serve` prints its own)")
      ->capture_default_str();
  grip->add_option("--unit", go->unit, "Modbus unit id")->capture_default_str();
  grip->add_option("--mode", go->mode, "grasping mode set after activation")->capture_default_str();
  grip->add_option("--position", go->position, "0 open .. 255 closed (move)")
      ->capture_default_str();
  grip->add_option("--speed", go->speed, "0..255")->capture_default_str();
  grip->add_option("--force", go->force, "0..255")->capture_default_str();
  grip->add_option("--wait", go->wait_s, "seconds to wait for the gripper")->capture_default_str();
  grip->add_flag("--json", go->json, "print JSON");
  grip->callback([go, &exit_code] { exit_code = robot_gripper(*go); });

  auto lo = std::make_shared<ForceLogOptions>();
  auto* fl = rc->add_subcommand(
      "force-log",
      "read a force log (ours, or an FT 300 recording x,y,z,Mx,My,Mz) and summarise it");
  fl->add_option("file", lo->file, "CSV force log")->required();
  fl->add_flag("--json", lo->json, "print JSON");
  fl->callback([lo, &exit_code] { exit_code = robot_force_log(*lo); });

  CLI::App* bench = app.get_subcommand("bench");
  auto bo = std::make_shared<BenchRtdeOptions>();
  auto* br = bench->add_subcommand(
      "rtde",
      "stream RTDE at the controller's full rate and count lost packages and the "
      "client's CPU (default: an in-process simulated UR5e, 10 minutes)");
  br->add_option("--host", bo->host, "a controller to measure against (default: in-process sim)");
  br->add_option("--port", bo->port)->capture_default_str();
  br->add_option("--seconds", bo->seconds)->capture_default_str()->check(CLI::Range(0.1, 86400.0));
  br->add_option("--frequency", bo->frequency_hz, "Hz; 0 = the controller's maximum")
      ->capture_default_str();
  br->add_flag("--json", bo->json, "print JSON");
  br->callback([bo, &exit_code] { exit_code = bench_rtde(*bo); });
}

}  // namespace drawerbench::cli
