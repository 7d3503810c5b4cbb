// drawerctl sim run: dry-run a URScript program on the simulated controller.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "cli_args.hpp"
#include "commands.hpp"
#include "core/common/input_error.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "core/sim/cell_trials.hpp"
#include "core/sim/dashboard_server.hpp"
#include "core/sim/dataset.hpp"
#include "core/sim/devices/ft_stream_server.hpp"
#include "core/sim/devices/robotiq_modbus_server.hpp"
#include "core/sim/primary_server.hpp"
#include "core/sim/rtde_server.hpp"
#include "core/sim/sim_camera.hpp"
#include "core/sim/sim_controller.hpp"

#include <csignal>

namespace drawerbench::cli {
namespace {

constexpr const char* kHomeQ = "0,-1.5708,1.5708,-1.5708,-1.5708,0";

struct SimRunOptions {
  std::string program;
  std::string scenario;
  std::int64_t seed = -1;
  std::string robot = "ur5";
  std::string robot_file;
  std::string q;
  double max_seconds = 600.0;
  bool realtime = false;
  bool json = false;
};

// The cell: --scenario (a file, or the name of a built-in one) or, without it, the empty cell
// with --robot / --robot-file. --q overrides the scenario's initial joints.
sim::Scenario select_scenario(const std::string& scenario, std::int64_t seed,
                              const std::string& robot, const std::string& robot_file,
                              const std::string& q) {
  std::optional<std::uint64_t> seed_override;
  if (seed >= 0) seed_override = static_cast<std::uint64_t>(seed);
  sim::Scenario s;
  if (!scenario.empty()) {
    const auto names = sim::builtin_scenario_names();
    const bool builtin = std::find(names.begin(), names.end(), scenario) != names.end();
    s = builtin ? sim::builtin_scenario(scenario, seed_override)
                : sim::load_scenario(scenario, seed_override);
  } else {
    s = sim::empty_scenario();
    s.robot = select_robot(robot, robot_file);
    if (seed_override) s.seed = *seed_override;
  }
  if (!q.empty() || !s.initial_q)
    s.initial_q = parse_array<6>(q.empty() ? kHomeQ : q, "--q", kHomeQ);
  return s;
}

std::string read_program(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(path, "", "cannot open the URScript program",
                     "check the path (--program FILE)");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string describe(const sim::ControllerEvent& e) {
  switch (e.kind) {
    case sim::ControllerEvent::Kind::kProgramStarted:
      return "PROGRAM_" + e.text + "_STARTED";
    case sim::ControllerEvent::Kind::kProgramStopped:
      return "PROGRAM_" + e.text + "_STOPPED";
    case sim::ControllerEvent::Kind::kTextMessage:
      return "textmsg: " + e.text;
    case sim::ControllerEvent::Kind::kRuntimeException:
      return "runtime exception at line " + std::to_string(e.line) + ", column " +
             std::to_string(e.column) + ": " + e.text;
  }
  return e.text;
}

const char* kind_name(sim::ControllerEvent::Kind k) {
  switch (k) {
    case sim::ControllerEvent::Kind::kProgramStarted:
      return "program_started";
    case sim::ControllerEvent::Kind::kProgramStopped:
      return "program_stopped";
    case sim::ControllerEvent::Kind::kTextMessage:
      return "text_message";
    case sim::ControllerEvent::Kind::kRuntimeException:
      return "runtime_exception";
  }
  return "";
}

// Exit status 0: the program ran to its end; 3: it raised a runtime exception or did not start;
// 4: it was still running after --max-seconds of controller time.
int run_program(const SimRunOptions& o) {
  const std::string source = read_program(o.program);
  sim::SimController controller(select_scenario(o.scenario, o.seed, o.robot, o.robot_file, o.q));
  const bool started = controller.send_program(source);
  const auto max_cycles = static_cast<std::int64_t>(o.max_seconds / controller.cycle_time() + 0.5);
  std::uint64_t seen = 0;
  bool failed = !started;
  nlohmann::json events = nlohmann::json::array();
  const auto drain = [&] {
    for (const auto& e : controller.events_after(seen)) {
      seen = e.sequence;
      failed = failed || e.kind == sim::ControllerEvent::Kind::kRuntimeException;
      if (o.json) {
        nlohmann::json j = {{"t", e.timestamp}, {"kind", kind_name(e.kind)}, {"text", e.text}};
        if (e.line > 0) {
          j["line"] = e.line;
          j["column"] = e.column;
        }
        events.push_back(j);
      } else {
        std::cout << "[" << std::fixed << std::setprecision(3) << e.timestamp << " s] "
                  << describe(e) << "\n";
      }
    }
  };
  std::int64_t cycles = 0;
  if (started) {
    if (o.realtime) controller.start_realtime();
    do {
      if (o.realtime) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        cycles = controller.state().cycle;
      } else {
        controller.step(1);
        ++cycles;
      }
      drain();
    } while (controller.program_running() && cycles < max_cycles);
    controller.stop_realtime();
  }
  drain();
  const bool timed_out = controller.program_running();
  const sim::ControllerState s = controller.state();
  if (o.json) {
    print_json({{"events", events},
                {"controller_time_s", s.timestamp},
                {"final_q", s.actual_q},
                {"final_tcp_pose", s.actual_tcp_pose.to_array()},
                {"result", timed_out ? "timeout" : (failed ? "error" : "ok")}});
  } else {
    std::cout << "controller time " << std::fixed << std::setprecision(3) << s.timestamp
              << " s; final joints " << human_list({s.actual_q.begin(), s.actual_q.end()})
              << "\nfinal TCP pose " << human_pose(s.actual_tcp_pose) << "\n";
    if (timed_out) std::cout << "still running after --max-seconds " << o.max_seconds << "\n";
  }
  if (timed_out) return 4;
  return failed ? 3 : 0;
}

struct ServeOptions {
  std::string scenario;
  std::int64_t seed = -1;
  std::string robot = "ur5";
  std::string robot_file;
  std::string q;
  int gripper_port = 502;
  int ft_port = 63351;
  std::string bind = "127.0.0.1";
  int rtde_port = 30004;
  int dashboard_port = 29999;
  int primary_port = 30001;
  int secondary_port = 30002;
  int realtime_port = 30003;
  std::string program_dir;
  bool powered_off = false;
  bool local_control = false;
  double duration_s = 0.0;
};

std::uint16_t checked_port(int port, const char* option) {
  if (port < 0 || port > 65535) {
    throw InputError(option, "", std::to_string(port) + " is not a TCP port",
                     "use 1..65535 (0 picks a free one)");
  }
  return static_cast<std::uint16_t>(port);
}

template <class Server, class Options>
std::unique_ptr<Server> listen(sim::SimController& controller, const Options& options,
                               const char* option, const std::string& bind, int port) {
  try {
    return std::make_unique<Server>(controller, options);
  } catch (const std::system_error& e) {
    throw InputError(option, "",
                     "cannot listen on " + bind + ":" + std::to_string(port) + ": " + e.what(),
                     "pick a free port or stop the program that holds it");
  }
}

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

int serve(const ServeOptions& o) {
  sim::ControllerOptions options;
  if (o.powered_off) options.initial_robot_mode = sim::RobotMode::kPowerOff;
  const sim::Scenario scenario = select_scenario(o.scenario, o.seed, o.robot, o.robot_file, o.q);
  sim::SimController controller(scenario, options);
  sim::RtdeServerOptions rtde_options;
  rtde_options.bind_address = o.bind;
  rtde_options.port = checked_port(o.rtde_port, "--rtde-port");
  auto rtde = listen<sim::RtdeServer>(controller, rtde_options, "--rtde-port", o.bind, o.rtde_port);
  sim::DashboardServerOptions dash_options;
  dash_options.bind_address = o.bind;
  dash_options.port = checked_port(o.dashboard_port, "--dashboard-port");
  dash_options.program_directory = o.program_dir;
  dash_options.remote_control = !o.local_control;
  auto dashboard = listen<sim::DashboardServer>(controller, dash_options, "--dashboard-port",
                                                o.bind, o.dashboard_port);
  sim::PrimaryServerOptions primary_options;
  primary_options.bind_address = o.bind;
  primary_options.primary_port = checked_port(o.primary_port, "--primary-port");
  primary_options.secondary_port = checked_port(o.secondary_port, "--secondary-port");
  primary_options.realtime_port = checked_port(o.realtime_port, "--realtime-port");
  auto primary = listen<sim::PrimaryServer>(controller, primary_options,
                                            "--primary-port/--secondary-port/--realtime-port",
                                            o.bind, o.primary_port);
  // The cell's devices: the Robotiq 3-Finger gripper (Modbus TCP) and the FT 300 URCap stream.
  sim::RobotiqModbusServerOptions gripper_options;
  gripper_options.bind_address = o.bind;
  gripper_options.port = checked_port(o.gripper_port, "--gripper-port");
  std::unique_ptr<sim::RobotiqModbusServer> gripper;
  try {
    gripper = std::make_unique<sim::RobotiqModbusServer>(controller.gripper(), gripper_options);
  } catch (const std::system_error& e) {
    throw InputError(
        "--gripper-port", "",
        "cannot listen on " + o.bind + ":" + std::to_string(o.gripper_port) + ": " + e.what(),
        o.gripper_port < 1024 ? "ports below 1024 need root: use --gripper-port 5020 (or 0 for any)"
                              : "pick a free port or stop the program that holds it");
  }
  sim::FtStreamServerOptions ft_options;
  ft_options.bind_address = o.bind;
  ft_options.port = checked_port(o.ft_port, "--ft-port");
  std::unique_ptr<sim::FtStreamServer> ft;
  try {
    ft = std::make_unique<sim::FtStreamServer>(
        [&controller] { return controller.state().ft_sensor_wrench; }, ft_options);
  } catch (const std::system_error& e) {
    throw InputError(
        "--ft-port", "",
        "cannot listen on " + o.bind + ":" + std::to_string(o.ft_port) + ": " + e.what(),
        "pick a free port or stop the program that holds it");
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  controller.start_realtime();
  std::cout << "simulated " << controller.model().name << " controller at "
            << 1.0 / controller.cycle_time() << " Hz in \"" << scenario.name << "\"; RTDE on "
            << o.bind << ":" << rtde->port() << ", dashboard on " << o.bind << ":"
            << dashboard->port() << ", primary on " << o.bind << ":" << primary->primary_port()
            << ", secondary on " << o.bind << ":" << primary->secondary_port() << ", realtime on "
            << o.bind << ":" << primary->realtime_port() << ", gripper (Modbus) on " << o.bind
            << ":" << gripper->port() << ", FT 300 stream on " << o.bind << ":" << ft->port()
            << (o.bind == "127.0.0.1" ? " (loopback only)" : "") << "; Ctrl-C stops" << std::endl;
  const auto start = std::chrono::steady_clock::now();
  std::uint64_t seen = 0;
  while (!g_stop.load()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    for (const auto& e : controller.events_after(seen)) {
      seen = e.sequence;
      std::cout << "[" << std::fixed << std::setprecision(3) << e.timestamp << " s] " << describe(e)
                << std::endl;
    }
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (o.duration_s > 0.0 && elapsed >= o.duration_s) break;
  }
  rtde->stop();
  dashboard->stop();
  primary->stop();
  gripper->stop();
  ft->stop();
  controller.stop_realtime();
  const sim::RealtimeStats st = controller.realtime_stats();
  std::cout << "stopped after " << controller.state().timestamp << " s of controller time; "
            << st.cycles << " real-time cycles, start lateness p50 " << st.late_p50_us
            << " us, p99 " << st.late_p99_us << " us, max " << st.late_max_us
            << " us; cycle work p99 " << st.work_p99_us << " us; overruns " << st.overruns
            << (st.realtime_priority ? "; SCHED_FIFO" : "; normal priority") << std::endl;
  return 0;
}

struct ForceDemoOptions {
  std::string scenario = "thesis_two_drawers";
  std::int64_t seed = -1;
  std::string drawer;
  double misalignment_deg = 5.0;
  double opening_m = 0.2;
  bool json = false;
};

nlohmann::json trial_json(const sim::CellTrialResult& r) {
  return {{"peak_lateral_n", r.peak_lateral_n},
          {"rms_lateral_n", r.rms_lateral_n},
          {"opening_m", r.opening_m},
          {"protective_stop", r.protective_stop},
          {"stop_reason", r.stop_reason},
          {"grasped", r.grasped},
          {"opened", r.opened},
          {"peak_contact_n", r.peak_contact_n},
          {"sim_time_s", r.sim_time_s}};
}

// Opens the drawer along a direction misaligned by --misalignment-deg, once under pure position
// control and once in the thesis's force mode, and reports the lateral forces. Exit status 0
// when both trials ran (whatever their outcome), 3 when a trial could not grasp the drawer.
int force_demo(const ForceDemoOptions& o) {
  const sim::Scenario scenario = select_scenario(o.scenario, o.seed, "ur5", "", "");
  if (!(o.opening_m > 0.0) || o.opening_m > 1.0) {
    throw InputError("--opening", "", std::to_string(o.opening_m) + " m is not a usable opening",
                     "use a value in (0, 1] m");
  }
  if (!(std::abs(o.misalignment_deg) <= 45.0)) {
    throw InputError("--misalignment-deg", "", std::to_string(o.misalignment_deg) + " deg",
                     "use a value in [-45, 45]");
  }
  sim::CellTrialOptions t;
  t.drawer = o.drawer;
  t.misalignment_deg = o.misalignment_deg;
  t.opening_m = o.opening_m;
  t.force_mode = false;
  const sim::CellTrialResult position = sim::run_cell_trial(scenario, t);
  t.force_mode = true;
  const sim::CellTrialResult force = sim::run_cell_trial(scenario, t);
  if (o.json) {
    print_json({{"scenario", scenario.name},
                {"misalignment_deg", o.misalignment_deg},
                {"commanded_opening_m", o.opening_m},
                {"position_only", trial_json(position)},
                {"force_mode", trial_json(force)}});
  } else {
    std::cout << "scenario \"" << scenario.name << "\": opening " << o.opening_m << " m along a "
              << o.misalignment_deg << " deg misaligned direction\n";
    for (const auto& [label, r] :
         {std::pair{"position only", &position}, std::pair{"force mode", &force}}) {
      std::cout << std::fixed << std::setprecision(2) << "  " << label << ": lateral force peak "
                << r->peak_lateral_n << " N, RMS " << r->rms_lateral_n << " N; opened "
                << std::setprecision(3) << r->opening_m << " m; "
                << (r->protective_stop ? "protective stop (" + r->stop_reason + ")"
                                       : std::string("no protective stop"))
                << (r->grasped ? "" : "; the gripper did not hold the handle") << "\n";
    }
  }
  return position.grasped && force.grasped ? 0 : 3;
}

int check_scenario(const std::string& path, std::int64_t seed) {
  const sim::Scenario s = select_scenario(path, seed, "ur5", "", "");
  std::cout << "scenario \"" << s.name << "\" (" << s.source << "): robot " << s.robot.name
            << ", seed " << s.seed << ", " << s.cabinets.size() << " cabinet(s), "
            << s.obstacles.size() << " obstacle(s)\n";
  for (const auto& c : s.cabinets) {
    for (const auto& d : c.drawers) {
      std::cout << "  drawer " << c.name << "/" << d.name << ": " << d.width_m << " x "
                << d.height_m << " m, travel " << d.travel_m << " m, mass " << d.mass_kg
                << " kg, friction " << d.coulomb_friction_n << " N\n";
    }
    for (const auto& d : c.doors) {
      std::cout << "  door " << c.name << "/" << d.name << ": " << d.width_m << " x " << d.height_m
                << " m, hinge " << (d.hinge == sim::DoorSpec::Hinge::kLeft ? "left" : "right")
                << ", range " << d.min_angle_rad << ".." << d.max_angle_rad << " rad\n";
    }
  }
  return 0;
}

struct DemoCliOptions {
  std::string scenario = "thesis_two_drawers";
  std::int64_t seed = -1;
  std::string out;
  std::string part;
  int frames = 30;
  double fps = 10.0;
  double opening = 0.25;
  bool close_again = false;
  std::string q;
  bool ideal = false;
  double light = 1.0;
};

int run_demo(const DemoCliOptions& o) {
  const sim::Scenario s = select_scenario(o.scenario, o.seed, "ur5", "", "");
  sim::DemoOptions d;
  d.part = o.part;
  d.frames = o.frames;
  d.fps = o.fps;
  d.opening = o.opening;
  d.close_again = o.close_again;
  if (!o.q.empty()) d.q = parse_array<6>(o.q, "--q", kHomeQ);
  d.camera.depth.enabled = !o.ideal;
  d.camera.colour.enabled = !o.ideal;
  if (!(o.light >= 0.0 && o.light <= 2.0)) {
    throw InputError("--light", "", std::to_string(o.light),
                     "use a level in [0, 2] (1 = lab lighting)");
  }
  d.camera.colour.light_level = o.light;
  const std::string gt = sim::write_demonstration(s, d, o.out);
  const auto j = nlohmann::json::parse(gt);
  std::cout << "wrote " << j["frames"].size() << " frames of " << j["class"].get<std::string>()
            << " " << j["part"].get<std::string>() << " to " << o.out
            << " (meta.json, color/, depth/, labels/, ground_truth.json)\n";
  return 0;
}

struct BenchRenderOptions {
  std::string scenario = "thesis_two_drawers";
  int frames = 50;
  bool json = false;
};

int bench_render(const BenchRenderOptions& o) {
  const sim::Scenario s = select_scenario(o.scenario, -1, "ur5", "", "");
  if (o.frames < 1 || o.frames > 100000) {
    throw InputError("--frames", "", std::to_string(o.frames), "use 1..100000");
  }
  sim::SimCell cell(s);
  sim::SimCamera camera;
  camera.set_scene(cell);
  const kinematics::Joints q = s.initial_q ? *s.initial_q : parse_array<6>(kHomeQ, "--q", kHomeQ);
  const Eigen::Isometry3d T_B_C = kinematics::forward_kinematics(s.robot, q) * s.tool.camera_mount;
  std::mt19937_64 rng(s.seed);
  std::vector<double> ideal_ms, full_ms;
  std::size_t valid = 0;
  sim::render::IdealFrame ideal;
  sim::render::RgbdFrame frame;
  for (int i = 0; i < o.frames; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    camera.render_ideal_into(T_B_C, ideal);
    const auto t1 = std::chrono::steady_clock::now();
    const bool ok = sim::render::apply_sensor_into(ideal, camera.options().depth,
                                                   camera.options().colour, rng, frame);
    const auto t2 = std::chrono::steady_clock::now();
    ideal_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    full_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t0).count());
    if (ok) {
      valid = static_cast<std::size_t>(std::count_if(frame.depth.begin(), frame.depth.end(),
                                                     [](std::uint16_t d) { return d > 0; }));
    }
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  const auto k = camera.options().intrinsics;
  if (o.json) {
    print_json({{"scenario", s.name},
                {"width", k.width},
                {"height", k.height},
                {"frames", o.frames},
                {"raycast_ms_median", median(ideal_ms)},
                {"frame_ms_median", median(full_ms)},
                {"valid_depth_pixels", valid}});
  } else {
    std::cout << "scenario \"" << s.name << "\", " << k.width << "x" << k.height << ", " << o.frames
              << " frames: ray casting " << std::fixed << std::setprecision(2) << median(ideal_ms)
              << " ms, with the sensor model " << median(full_ms) << " ms per frame (median); "
              << valid << " pixels with depth\n";
  }
  return 0;
}

}  // namespace

void add_bench_commands(CLI::App& app, int& exit_code) {
  auto* bench = app.add_subcommand("bench", "measure the speed of DrawerBench's own parts");
  bench->require_subcommand(1);
  auto bo = std::make_shared<BenchRenderOptions>();
  auto* render = bench->add_subcommand("render", "time the simulated camera on a scenario");
  render->add_option("--scenario", bo->scenario, "scenario file or built-in name")
      ->capture_default_str();
  render->add_option("--frames", bo->frames, "frames to time")->capture_default_str();
  render->add_flag("--json", bo->json, "print JSON");
  render->callback([bo, &exit_code] { exit_code = bench_render(*bo); });
}

void add_sim_commands(CLI::App& app, int& exit_code) {
  auto* simc = app.add_subcommand("sim", "the built-in simulated UR controller");
  simc->require_subcommand(1);
  auto o = std::make_shared<SimRunOptions>();
  auto* run = simc->add_subcommand(
      "run", "dry-run a URScript program on the simulated controller (fast clock by default)");
  run->add_option("--program", o->program, "URScript file (def ... end)")->required();
  run->add_option("--scenario", o->scenario,
                  "scenario file or built-in name (see 'drawerctl sim scenarios'); default: an "
                  "empty cell with --robot");
  run->add_option("--seed", o->seed, "seed for the scenario's random values and sensor noise");
  run->add_option("--robot", o->robot, "built-in robot model (without --scenario)")
      ->capture_default_str();
  run->add_option("--robot-file", o->robot_file, "robot model JSON; overrides --robot");
  run->add_option("--q", o->q,
                  "initial joint angles (rad); default: the scenario's, else the home pose " +
                      std::string(kHomeQ));
  run->add_option("--max-seconds", o->max_seconds, "stop after this much controller time")
      ->capture_default_str();
  run->add_flag("--realtime", o->realtime, "run at the controller's real rate instead");
  run->add_flag("--json", o->json, "print JSON");
  run->callback([o, &exit_code] { exit_code = run_program(*o); });

  auto so = std::make_shared<ServeOptions>();
  auto* srv = simc->add_subcommand("serve",
                                   "run the simulated controller in real time and serve RTDE, "
                                   "dashboard, primary, secondary and realtime");
  srv->add_option("--scenario", so->scenario,
                  "scenario file or built-in name (see 'drawerctl sim scenarios'); default: an "
                  "empty cell with --robot");
  srv->add_option("--seed", so->seed, "seed for the scenario's random values and sensor noise");
  srv->add_option("--robot", so->robot,
                  "built-in robot model without --scenario (ur5 = CB3 125 Hz, ur5e = 500 Hz)")
      ->capture_default_str();
  srv->add_option("--robot-file", so->robot_file, "robot model JSON; overrides --robot");
  srv->add_option("--q", so->q,
                  "initial joint angles (rad); default: the scenario's, else the home pose");
  srv->add_option("--gripper-port", so->gripper_port,
                  "Robotiq 3-Finger Modbus TCP port (502 needs root; 0 = any free port)")
      ->capture_default_str();
  srv->add_option("--ft-port", so->ft_port, "FT 300 URCap stream port (0 = any free port)")
      ->capture_default_str();
  srv->add_option("--bind", so->bind, "address to listen on (loopback by default)")
      ->capture_default_str();
  srv->add_option("--rtde-port", so->rtde_port, "RTDE port (0 = any free port)")
      ->capture_default_str();
  srv->add_option("--dashboard-port", so->dashboard_port, "dashboard port (0 = any free port)")
      ->capture_default_str();
  srv->add_option("--primary-port", so->primary_port, "primary interface port (0 = any free)")
      ->capture_default_str();
  srv->add_option("--secondary-port", so->secondary_port, "secondary interface port")
      ->capture_default_str();
  srv->add_option("--realtime-port", so->realtime_port, "realtime interface port")
      ->capture_default_str();
  srv->add_option("--program-dir", so->program_dir, "where the dashboard's 'load <file>' looks");
  srv->add_flag("--powered-off", so->powered_off,
                "start in POWER_OFF (dashboard: power on, brake release) like a real robot");
  srv->add_flag("--local-control", so->local_control,
                "e-Series in Local Control: the dashboard refuses commands that move the robot");
  srv->add_option("--duration", so->duration_s, "stop after this many seconds (0 = until Ctrl-C)")
      ->capture_default_str();
  srv->callback([so, &exit_code] { exit_code = serve(*so); });

  auto fo = std::make_shared<ForceDemoOptions>();
  auto* demo = simc->add_subcommand(
      "force-demo",
      "open a drawer along a misaligned direction under position control and under force mode "
      "(fast clock) and compare the lateral forces");
  demo->add_option("--scenario", fo->scenario, "scenario file or built-in name")
      ->capture_default_str();
  demo->add_option("--seed", fo->seed, "seed for the scenario's random values and sensor noise");
  demo->add_option("--drawer", fo->drawer, "cabinet/drawer (default: the scenario's first)");
  demo->add_option("--misalignment-deg", fo->misalignment_deg,
                   "opening direction error about the drawer's vertical axis")
      ->capture_default_str();
  demo->add_option("--opening", fo->opening_m, "commanded opening (m)")->capture_default_str();
  demo->add_flag("--json", fo->json, "print JSON (keys position_only and force_mode)");
  demo->callback([fo, &exit_code] { exit_code = force_demo(*fo); });

  auto dm = std::make_shared<DemoCliOptions>();
  auto* dcmd = simc->add_subcommand(
      "demo",
      "render a human demonstration (drawer or door) from the robot's camera, with ground truth");
  dcmd->add_option("--scenario", dm->scenario, "scenario file or built-in name")
      ->capture_default_str();
  dcmd->add_option("--seed", dm->seed, "seed (scenario's random values, sensor noise)");
  dcmd->add_option("--out", dm->out, "new directory for the recording")->required();
  dcmd->add_option("--part", dm->part,
                   "cabinet/drawer or cabinet/door (default: the first drawer)");
  dcmd->add_option("--frames", dm->frames, "number of frames")->capture_default_str();
  dcmd->add_option("--fps", dm->fps, "frame rate")->capture_default_str();
  dcmd->add_option("--opening", dm->opening, "how far it is opened (m, or rad for a door)")
      ->capture_default_str();
  dcmd->add_flag("--close", dm->close_again, "close it again before leaving");
  dcmd->add_option("--q", dm->q, "robot joints (rad); default: the scenario's initial joints");
  dcmd->add_flag("--ideal", dm->ideal, "no sensor noise or dropouts (depth only quantised)");
  dcmd->add_option("--light", dm->light, "light level (1 = lab, 0.2 = lights off)")
      ->capture_default_str();
  dcmd->callback([dm, &exit_code] { exit_code = run_demo(*dm); });

  struct DatasetCli {
    std::string out, preset = "mixed";
    int count = 10;
    std::int64_t seed = 1;
    int frames = 20;
  };
  auto ds = std::make_shared<DatasetCli>();
  std::string presets_help = "preset:";
  for (const auto& p : sim::dataset_presets())
    presets_help += " " + p.name + " (" + p.description + ");";
  auto* dset = simc->add_subcommand(
      "dataset", "write many generated demonstrations over the conditions that matter");
  dset->add_option("--out", ds->out, "new directory for the dataset")->required();
  dset->add_option("--count", ds->count, "number of demonstrations")->capture_default_str();
  dset->add_option("--seed", ds->seed, "seed: the same seed gives the same dataset")
      ->capture_default_str();
  dset->add_option("--preset", ds->preset, presets_help)->capture_default_str();
  dset->add_option("--frames", ds->frames, "frames per demonstration (10 fps)")
      ->capture_default_str();
  dset->callback([ds, &exit_code] {
    if (ds->seed < 0) throw InputError("--seed", "", std::to_string(ds->seed), "use a seed >= 0");
    const int n = sim::write_dataset(ds->out, ds->preset, ds->count,
                                     static_cast<std::uint64_t>(ds->seed), ds->frames);
    std::cout << "wrote " << n << " demonstrations (preset " << ds->preset << ") to " << ds->out
              << " (index.json lists their conditions)\n";
    exit_code = 0;
  });

  auto* list = simc->add_subcommand("scenarios", "list the built-in scenarios");
  list->callback([] {
    for (const auto& name : sim::builtin_scenario_names()) {
      const sim::Scenario s = sim::builtin_scenario(name);
      std::cout << name << ": " << s.name << " (" << s.robot.name << ")\n";
    }
  });
  auto check_path = std::make_shared<std::string>();
  auto check_seed = std::make_shared<std::int64_t>(-1);
  auto* check = simc->add_subcommand("check-scenario",
                                     "validate a scenario file and summarise what it contains");
  check->add_option("scenario", *check_path, "scenario file or built-in name")->required();
  check->add_option("--seed", *check_seed, "seed for the scenario's random values");
  check->callback([check_path, check_seed, &exit_code] {
    exit_code = check_scenario(*check_path, *check_seed);
  });
}

}  // namespace drawerbench::cli
