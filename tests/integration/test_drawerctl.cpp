// Runs the real drawerctl binary and checks its output, exit codes and error messages.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/geometry/ur_pose.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "tests/support/scratch_dir.hpp"

namespace {

struct Result {
  int status = -1;
  std::string out;  // stdout and stderr together
};

Result run(const std::string& args) {
  const std::string cmd = std::string(DRAWERCTL_PATH) + " " + args + " 2>&1";
  Result r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(pipe);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

nlohmann::json run_json(const std::string& args) {
  const Result r = run(args);
  EXPECT_EQ(r.status, 0) << r.out;
  return nlohmann::json::parse(r.out);
}

std::filesystem::path temp_dir() {
  auto d = drawerbench::test::scratch_root("drawerctl_test_");
  std::filesystem::create_directories(d);
  return d;
}

// A demonstration of the thesis cabinet's lower drawer, its detected model and a simulated
// hand-eye calibration (without T_T_G): what planning and running need.
bool record_detect_and_calibrate(const std::string& demo, const std::string& model,
                                 const std::string& cal) {
  return run("sim demo --out " + demo +
             " --scenario thesis_two_drawers --part cabinet/lower --close --frames 20")
                 .status == 0 &&
         run("detect " + demo + " --out " + model +
             " --camera-mount -0.0601,0.0601,0.06,0,0,-2.356194")
                 .status == 0 &&
         run("calibrate handeye --sim --samples 8 --seed 2 --out " + cal).status == 0;
}

}  // namespace

TEST(Drawerctl, VersionAndHelp) {
  const Result v = run("--version");
  EXPECT_EQ(v.status, 0);
  EXPECT_NE(v.out.find("drawerctl 0."), std::string::npos) << v.out;
  const Result h = run("--help");
  EXPECT_EQ(h.status, 0);
  EXPECT_NE(h.out.find("kin"), std::string::npos);
  EXPECT_NE(h.out.find("plan"), std::string::npos);
  EXPECT_NE(run("").status, 0);  // a subcommand is required
}

TEST(Drawerctl, ForwardKinematicsJsonMatchesTheLibrary) {
  const auto j = run_json("kin fk --robot ur5 --q 0.1,-1.2,1.3,-1.7,-1.57,0.4 --json");
  const auto expected =
      drawerbench::geometry::to_ur_pose(drawerbench::kinematics::forward_kinematics(
          drawerbench::kinematics::builtin_robot_model("ur5"), {0.1, -1.2, 1.3, -1.7, -1.57, 0.4}));
  ASSERT_EQ(j["pose"].size(), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(j["pose"][i].get<double>(), expected.to_array()[i]);
  const Result text = run("kin fk --robot ur5e --q 0,0,0,0,0,0");
  EXPECT_EQ(text.status, 0);
  EXPECT_NE(text.out.find("p[-0.817200, -0.232900, 0.062800"), std::string::npos) << text.out;
  const Result deg = run("kin fk --robot ur5 --deg --q 0,-90,0,-90,0,0 --json");
  EXPECT_NEAR(nlohmann::json::parse(deg.out)["pose"][2].get<double>(), 1.001059, 1e-9);
}

TEST(Drawerctl, InverseKinematicsJson) {
  const auto fk = run_json("kin fk --robot ur5 --q 0.4,-1.2,1.4,-1.6,-1.3,0.5 --json");
  std::string pose;
  for (int i = 0; i < 6; ++i)
    pose += (i ? "," : "") + drawerbench::geometry::format_number(fk["pose"][i].get<double>());
  const auto ik = run_json("kin ik --robot ur5 --pose " + pose + " --json");
  EXPECT_EQ(ik["solutions"].size(), 8u);
  EXPECT_TRUE(ik["nearest"].is_null());
  const auto near =
      run_json("kin ik --robot ur5 --pose " + pose + " --qnear 0.4,-1.2,1.4,-1.6,-1.3,0.5 --json");
  ASSERT_TRUE(near["nearest"].is_array());
  const double expected[6] = {0.4, -1.2, 1.4, -1.6, -1.3, 0.5};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(near["nearest"][i].get<double>(), expected[i], 1e-9);
}

TEST(Drawerctl, UnreachablePoseSaysSo) {
  const auto ik = run_json("kin ik --robot ur5 --pose 2,0,0.3,0,3.14,0 --qnear 0,0,0,0,0,0 --json");
  EXPECT_TRUE(ik["solutions"].empty());
  EXPECT_TRUE(ik["nearest"].is_null());
  const Result text = run("kin ik --robot ur5 --pose 2,0,0.3,0,3.14,0");
  EXPECT_EQ(text.status, 0);
  EXPECT_NE(text.out.find("not reachable"), std::string::npos);
}

TEST(Drawerctl, BadInputGetsAClearErrorAndExitCode2) {
  Result r = run("kin fk --robot ur5 --q 0,1,2,3,4");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("--q"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("expected 6"), std::string::npos) << r.out;
  r = run("kin fk --robot ur5 --q 0,1,x,3,4,5");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("\"x\" (item 3"), std::string::npos) << r.out;
  r = run("kin fk --robot ur5 --q 0,1,nan,3,4,5");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("not finite"), std::string::npos) << r.out;
  r = run("kin fk --robot ur10 --q 0,0,0,0,0,0");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("ur5e"), std::string::npos) << r.out;
  r = run("kin fk --robot-file /nonexistent/model.json --q 0,0,0,0,0,0");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("/nonexistent/model.json"), std::string::npos) << r.out;

  const auto dir = temp_dir();
  const auto bad_model = dir / "bad_model.json";
  std::ofstream(bad_model) << R"({"name": "x", "controller": "cb3", "dh": {"d": [0,0,0,0,0]}})";
  r = run("kin fk --robot-file " + bad_model.string() + " --q 0,0,0,0,0,0");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("dh.d"), std::string::npos) << r.out;
  std::filesystem::remove_all(dir);
}

TEST(Drawerctl, TcpToGripperReproducesThesisCode7) {
  const auto j = run_json("plan tcp-to-gripper --tcp-rpy-deg 90,45,0 --gripper-offset 0.28 --json");
  const auto& m = j["T_T_G"]["matrix"];
  EXPECT_NEAR(m[0][0].get<double>(), -0.7071, 1e-4);
  EXPECT_NEAR(m[0][1].get<double>(), 0.7071, 1e-4);
  EXPECT_NEAR(m[1][1].get<double>(), -0.7071, 1e-4);
  EXPECT_NEAR(m[2][3].get<double>(), 0.28, 1e-12);
}

TEST(Drawerctl, WaypointsAndOpenCloseScript) {
  const std::string grasp = "--grasp -0.28492,-0.72485,0.50144,1.5515,0.41584,-0.56722";
  const auto w = run_json("plan waypoints " + grasp + " --step 0.05 --count 4 --json");
  EXPECT_EQ(w["opening"].size(), 4u);
  EXPECT_EQ(w["closing"].size(), 4u);
  EXPECT_NEAR(w["opening"][3][1].get<double>(), -0.52589, 2e-4);
  EXPECT_EQ(w["closing"][3], w["grasp"]);

  const auto dir = temp_dir();
  const auto script = dir / "open_close.script";
  Result r = run("script open-close " + grasp + " --length 0.2 --step 0.05 -o " + script.string());
  EXPECT_EQ(r.status, 0) << r.out;
  std::ifstream in(script);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str().rfind("def drawerbench_open_close():\n", 0), 0u);
  EXPECT_NE(text.str().find("force_mode(task_frame"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(script.string() + ".tmp"));

  // Unwritable destination: a clear error and nothing left behind.
  const auto missing = dir / "no_such_dir" / "x.script";
  r = run("script open-close " + grasp + " -o " + missing.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find(missing.string()), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(missing));

  r = run("script open-close " + grasp + " --step 0");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("step"), std::string::npos) << r.out;
  std::filesystem::remove_all(dir);
}

TEST(Drawerctl, SimRunDryRunsAGeneratedProgram) {
  const auto dir = temp_dir();
  const auto script = dir / "oc.script";
  Result r = run("script open-close --grasp -0.28492,-0.72485,0.50144,1.5515,0.41584,-0.56722 -o " +
                 script.string());
  ASSERT_EQ(r.status, 0) << r.out;
  // An empty cell with a noise-free F/T sensor: force mode then has nothing to comply with.
  const auto quiet = dir / "quiet.json";
  std::ofstream(quiet) << R"({"name": "quiet", "tool": {"ft_sensor": {"noise_force_n": [0, 0, 0],
                              "noise_torque_nm": [0, 0, 0]}}})";
  r = run("sim run --program " + script.string() + " --scenario " + quiet.string() + " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["result"], "ok");
  EXPECT_EQ(j["events"].front()["kind"], "program_started");
  EXPECT_EQ(j["events"].back()["kind"], "program_stopped");
  // The robot ends at the grasp pose (the closing path's last waypoint).
  EXPECT_NEAR(j["final_tcp_pose"][0].get<double>(), -0.28492, 1e-9);
  EXPECT_NEAR(j["final_tcp_pose"][1].get<double>(), -0.72485, 1e-9);
  // With the default (calibrated) sensor noise, what zeroing leaves of it lets force mode's
  // compliant axes creep: the robot ends near the grasp pose, not on it.
  r = run("sim run --program " + script.string() + " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto noisy = nlohmann::json::parse(r.out);
  EXPECT_NEAR(noisy["final_tcp_pose"][1].get<double>(), -0.72485, 0.1);

  // The thesis's own program names tool_pose(), which the controller does not know.
  const auto thesis = dir / "thesis.script";
  std::ofstream(thesis) << "def drawer_open():\n  force_mode(tool_pose(), [1, 1, 0, 0, 0, 0], "
                           "[0.0, 0.0, 0.0, 0.0, 0.0, 0.0], 2, [0.2, 0.2, 0.1, 0.6, 0.6, 0.35])\n"
                           "end\n";
  r = run("sim run --program " + thesis.string());
  EXPECT_EQ(r.status, 3);
  EXPECT_NE(r.out.find("line 2, column 14: compile_error_name_not_found:tool_pose"),
            std::string::npos)
      << r.out;

  r = run("sim run --program " + (dir / "missing.script").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("missing.script"), std::string::npos) << r.out;

  const auto endless = dir / "endless.script";
  std::ofstream(endless) << "def spin():\n  while True:\n    sync()\n  end\nend\n";
  r = run("sim run --program " + endless.string() + " --max-seconds 0.5");
  EXPECT_EQ(r.status, 4);
  EXPECT_NE(r.out.find("still running"), std::string::npos) << r.out;
  std::filesystem::remove_all(dir);
}

TEST(Drawerctl, SimServeAnswersRtdeOnLoopback) {
  FILE* pipe = popen((std::string(DRAWERCTL_PATH) +
                      " sim serve --robot ur5e --rtde-port 0 --dashboard-port 0 --primary-port 0 "
                      "--secondary-port 0 --realtime-port 0 --gripper-port 0 --ft-port 0 "
                      "--duration 2 2>&1")
                         .c_str(),
                     "r");
  ASSERT_NE(pipe, nullptr);
  char line[512] = {};
  ASSERT_NE(fgets(line, sizeof line, pipe), nullptr);
  const std::string banner(line);
  const std::string marker = "RTDE on 127.0.0.1:";
  const auto at = banner.find(marker);
  ASSERT_NE(at, std::string::npos) << banner;
  EXPECT_NE(banner.find("loopback only"), std::string::npos);
  const int port = std::stoi(banner.substr(at + marker.size()));
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  const unsigned char request[] = {0x00, 0x05, 0x56, 0x00, 0x02};  // protocol version 2
  ASSERT_EQ(::send(fd, request, sizeof request, 0), 5);
  unsigned char reply[4] = {};
  std::size_t got = 0;
  while (got < 4) {
    const ssize_t n = ::recv(fd, reply + got, 4 - got, 0);
    ASSERT_GT(n, 0);
    got += static_cast<std::size_t>(n);
  }
  EXPECT_EQ(reply[2], 0x56);
  EXPECT_EQ(reply[3], 1);  // accepted
  ::close(fd);

  // The dashboard on its own port: greeting, then a query.
  const std::string dmarker = "dashboard on 127.0.0.1:";
  const auto dat = banner.find(dmarker);
  ASSERT_NE(dat, std::string::npos) << banner;
  const int dport = std::stoi(banner.substr(dat + dmarker.size()));
  const int dfd = ::socket(AF_INET, SOCK_STREAM, 0);
  addr.sin_port = htons(static_cast<std::uint16_t>(dport));
  ASSERT_EQ(::connect(dfd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  const std::string query = "robotmode\n";
  ASSERT_EQ(::send(dfd, query.data(), query.size(), 0), static_cast<ssize_t>(query.size()));
  std::string text;
  char c = 0;
  int lines = 0;
  while (lines < 2 && ::recv(dfd, &c, 1, 0) == 1) {
    text += c;
    lines += c == '\n';
  }
  ::close(dfd);
  EXPECT_EQ(text, "Connected: Universal Robots Dashboard Server\nRobotmode: RUNNING\n");
  std::string rest;
  while (fgets(line, sizeof line, pipe)) rest += line;
  EXPECT_EQ(pclose(pipe), 0);
  EXPECT_NE(rest.find("stopped after"), std::string::npos) << rest;
}

namespace {

int port_after(const std::string& banner, const std::string& marker) {
  const auto at = banner.find(marker);
  if (at == std::string::npos) return -1;
  return std::stoi(banner.substr(at + marker.size()));
}

int connect_loopback(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

std::string recv_exactly(int fd, std::size_t n) {
  std::string out;
  char buf[256];
  while (out.size() < n) {
    const ssize_t got = ::recv(fd, buf, std::min(sizeof buf, n - out.size()), 0);
    if (got <= 0) break;
    out.append(buf, static_cast<std::size_t>(got));
  }
  return out;
}

}  // namespace

// The cell's devices next to the controller: the FT 300 stream carries the tool's weight (raw
// reading), the gripper answers Modbus TCP with the manual's bytes.
TEST(Drawerctl, SimServeWithAScenarioServesTheGripperAndTheFtStream) {
  FILE* pipe = popen((std::string(DRAWERCTL_PATH) +
                      " sim serve --scenario thesis_two_drawers --rtde-port 0 --dashboard-port 0 "
                      "--primary-port 0 --secondary-port 0 --realtime-port 0 --gripper-port 0 "
                      "--ft-port 0 --duration 2 2>&1")
                         .c_str(),
                     "r");
  ASSERT_NE(pipe, nullptr);
  char line[1024] = {};
  ASSERT_NE(fgets(line, sizeof line, pipe), nullptr);
  const std::string banner(line);
  EXPECT_NE(banner.find("thesis two-drawer cabinet"), std::string::npos) << banner;
  const int ft_port = port_after(banner, "FT 300 stream on 127.0.0.1:");
  const int gripper_port = port_after(banner, "gripper (Modbus) on 127.0.0.1:");
  ASSERT_GT(ft_port, 0) << banner;
  ASSERT_GT(gripper_port, 0) << banner;

  const int ft = connect_loopback(ft_port);
  ASSERT_GE(ft, 0);
  std::string stream = recv_exactly(ft, 400);
  ::close(ft);
  // "(Fx , Fy , Fz , Mx , My , Mz)": take the second complete tuple.
  const auto open = stream.find('(', stream.find(')'));
  const auto close = stream.find(')', open);
  ASSERT_NE(close, std::string::npos) << stream;
  std::string tuple = stream.substr(open + 1, close - open - 1);
  std::array<double, 3> f{};
  std::stringstream ss(tuple);
  std::string field;
  for (int i = 0; i < 3 && std::getline(ss, field, ','); ++i)
    f[static_cast<std::size_t>(i)] = std::stod(field);
  const double weight = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
  EXPECT_NEAR(weight, 3.2 * 9.81, 4.0) << tuple;  // the 3.2 kg tool hangs on the sensor

  const int g = connect_loopback(gripper_port);
  ASSERT_GE(g, 0);
  const unsigned char activate[] = {0x33, 0x9A, 0x00, 0x00, 0x00, 0x0D, 0x02, 0x10, 0x00, 0x00,
                                    0x00, 0x03, 0x06, 0x01, 0x00, 0x00, 0x00, 0x00, 0x00};
  ASSERT_EQ(::send(g, activate, sizeof activate, 0), static_cast<ssize_t>(sizeof activate));
  const std::string reply = recv_exactly(g, 12);
  ::close(g);
  const unsigned char expected[] = {0x33, 0x9A, 0x00, 0x00, 0x00, 0x06,
                                    0x02, 0x10, 0x00, 0x00, 0x00, 0x03};
  EXPECT_EQ(reply, std::string(reinterpret_cast<const char*>(expected), sizeof expected));
  std::string rest;
  while (fgets(line, sizeof line, pipe)) rest += line;
  EXPECT_EQ(pclose(pipe), 0) << rest;
}

TEST(Drawerctl, ForceDemoComparesPositionControlWithForceMode) {
  const nlohmann::json j = run_json("sim force-demo --drawer cabinet/lower --json");
  for (const char* mode : {"position_only", "force_mode"}) {
    ASSERT_TRUE(j.contains(mode)) << j.dump();
    for (const char* key : {"peak_lateral_n", "rms_lateral_n", "opening_m", "protective_stop"}) {
      EXPECT_TRUE(j[mode].contains(key)) << mode << "." << key;
    }
  }
  EXPECT_TRUE(j["position_only"]["peak_lateral_n"].get<double>() > 50.0 ||
              j["position_only"]["protective_stop"].get<bool>());
  EXPECT_LT(j["force_mode"]["rms_lateral_n"].get<double>(), 5.0);
  EXPECT_GT(j["force_mode"]["opening_m"].get<double>(), 0.19);
  EXPECT_FALSE(j["force_mode"]["protective_stop"].get<bool>());
}

TEST(Drawerctl, BadScenariosNameTheFieldAndExit2) {
  const auto dir = temp_dir();
  const auto bad = dir / "bad_scenario.json";
  std::ofstream(bad) << R"({"cabinets": [{"pose": {"ur_pose": [0, -0.6, 0.5, 0, 0, 0]},
                            "size_m": [0.5, 0.6, 0.7],
                            "drawers": [{"width_m": 0.5, "height_m": 0.3, "mass_kg": -2}]}]})";
  const Result r = run("sim check-scenario " + bad.string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("bad_scenario.json"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cabinets[0].drawers[0].mass_kg"), std::string::npos) << r.out;
  const Result missing =
      run("sim serve --scenario " + (dir / "nope.json").string() + " --duration 1");
  EXPECT_EQ(missing.status, 2) << missing.out;
  EXPECT_NE(missing.out.find("nope.json"), std::string::npos) << missing.out;
  const Result ok = run("sim check-scenario thesis_two_drawers");
  EXPECT_EQ(ok.status, 0) << ok.out;
  EXPECT_NE(ok.out.find("cabinet/lower"), std::string::npos) << ok.out;
  std::filesystem::remove_all(dir);
}

// drawerctl robot ... against `drawerctl sim serve` in another process, as a lab would use it
// against a real controller.
TEST(Drawerctl, RobotCommandsTalkToASimulatedController) {
  // The server must outlive every command below on a loaded machine (pclose waits for it).
  FILE* pipe = popen((std::string(DRAWERCTL_PATH) +
                      " sim serve --scenario thesis_two_drawers --rtde-port 0 --dashboard-port 0 "
                      "--primary-port 0 --secondary-port 0 --realtime-port 0 --gripper-port 0 "
                      "--ft-port 0 --duration 30 2>&1")
                         .c_str(),
                     "r");
  ASSERT_NE(pipe, nullptr);
  char line[1024] = {};
  ASSERT_NE(fgets(line, sizeof line, pipe), nullptr);
  const std::string banner(line);
  const std::string rtde = std::to_string(port_after(banner, "RTDE on 127.0.0.1:"));
  const std::string dash = std::to_string(port_after(banner, "dashboard on 127.0.0.1:"));
  const std::string prim = std::to_string(port_after(banner, "primary on 127.0.0.1:"));
  const std::string ft = std::to_string(port_after(banner, "FT 300 stream on 127.0.0.1:"));
  const std::string host = " --host 127.0.0.1";

  const nlohmann::json status =
      run_json("robot status" + host + " --rtde-port " + rtde + " --dashboard-port " + dash +
               " --primary-port " + prim + " --json");
  EXPECT_TRUE(status["reachable"].get<bool>()) << status.dump();
  EXPECT_EQ(status["rtde"]["controller_version"], "3.15.7.106331");
  EXPECT_EQ(status["rtde"]["robot_mode"], 7);
  EXPECT_EQ(status["dashboard"]["robotmode"], "RUNNING");
  EXPECT_EQ(status["dashboard"]["safetymode"], "NORMAL");
  EXPECT_EQ(status["primary"]["project"], "URControl");
  EXPECT_NEAR(status["rtde"]["actual_q"][0].get<double>(), -0.675142, 1e-5);

  // TCP-to-gripper from the robot's current TCP pose (thesis 5.3.2): the scenario's start pose
  // is the thesis's RPY(90, 45, 0) tool orientation, so T_T_G is code 7's -135 deg about z_T.
  const nlohmann::json tg =
      run_json("calibrate tcp-gripper" + host + " --rtde-port " + rtde + " --json");
  EXPECT_EQ(tg["source"], "measured");
  EXPECT_NEAR(tg["rpy_deg"][2].get<double>(), -135.0, 1e-3);
  EXPECT_NEAR(tg["T_T_G"][2][3].get<double>(), 0.28, 1e-12);

  const auto dir = temp_dir() / "robot";
  std::filesystem::create_directories(dir);
  const auto ok = dir / "hello.script";
  std::ofstream(ok) << "def hello():\n  textmsg(\"hello\")\n  sleep(0.2)\nend\n";
  const nlohmann::json run_ok =
      run_json("robot run-script " + ok.string() + host + " --port " + prim + " --json");
  EXPECT_TRUE(run_ok["ok"].get<bool>()) << run_ok.dump();
  EXPECT_EQ(run_ok["texts"], nlohmann::json::array({"hello"}));
  EXPECT_GT(run_ok["duration_s"].get<double>(), 0.1);

  const auto bad = dir / "bad.script";
  std::ofstream(bad) << "def bad():\n  x = 1\n  no_such_function(x)\nend\n";
  Result r = run("robot run-script " + bad.string() + host + " --port " + prim);
  EXPECT_EQ(r.status, 3) << r.out;
  EXPECT_NE(r.out.find("line 3, column 3: compile_error_name_not_found:no_such_function"),
            std::string::npos)
      << r.out;
  r = run("robot run-script " + (dir / "missing.script").string() + host + " --port " + prim);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("missing.script"), std::string::npos) << r.out;
  const auto layout = dir / "layout.script";
  std::ofstream(layout) << "  def indented():\n  sync()\nend\n";
  r = run("robot run-script " + layout.string() + host + " --port " + prim);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("column 1"), std::string::npos) << r.out;

  const auto log = dir / "forces.csv";
  const nlohmann::json rec =
      run_json("robot record-forces" + host + " --ft-port " + ft + " --rtde-port " + rtde +
               " --out " + log.string() + " --seconds 1 --phase rest --json");
  EXPECT_GE(rec["samples"].get<int>(), 60) << rec.dump();  // the URCap streams at 100 Hz
  EXPECT_EQ(rec["malformed"], 0);
  EXPECT_TRUE(rec["tcp_poses"].get<bool>());
  std::ifstream in(log);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("# source: FT 300 URCap stream at 127.0.0.1:" + ft), std::string::npos);
  EXPECT_NE(text.find(",rest,"), std::string::npos);
  // The tool hangs on the sensor: about 3.2 kg * 9.81 N/kg of raw reading.
  EXPECT_GT(rec["peak_force_n"].get<double>(), 25.0);
  r = run("robot record-forces" + host + " --ft-port " + ft + " --out " + log.string() +
          " --seconds 1");
  EXPECT_EQ(r.status, 2) << r.out;  // an existing log is never overwritten by accident
  EXPECT_NE(r.out.find("forces.csv"), std::string::npos) << r.out;
  r = run("robot record-forces" + host + " --source ati --out " + (dir / "x.csv").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("--source"), std::string::npos) << r.out;

  // The log reads back, and the summary sees the tool's weight on the sensor.
  const nlohmann::json summary = run_json("robot force-log " + log.string() + " --json");
  EXPECT_EQ(summary["format"], "drawerbench");
  EXPECT_EQ(summary["samples"], rec["samples"]);
  EXPECT_EQ(summary["phases"], nlohmann::json::array({"rest"}));
  EXPECT_GT(summary["peak_force_n"].get<double>(), 25.0);

  // The gripper on its Modbus port: activate in pinch mode, close on nothing, open.
  const std::string grip = std::to_string(port_after(banner, "gripper (Modbus) on 127.0.0.1:"));
  const nlohmann::json act =
      run_json("robot gripper activate" + host + " --port " + grip + " --mode pinch --json");
  EXPECT_TRUE(act["status"]["ready"].get<bool>()) << act.dump();
  EXPECT_EQ(act["status"]["mode"], "pinch");
  const nlohmann::json closed =
      run_json("robot gripper close" + host + " --port " + grip + " --json");
  EXPECT_FALSE(closed["object_held"].get<bool>()) << closed.dump();
  r = run("robot gripper close" + host + " --port " + grip + " --force 300");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("force"), std::string::npos) << r.out;

  // Nothing listens on this port: a clear connection error, not a hang.
  r = run("robot run-script " + ok.string() + " --host 127.0.0.1 --port 1 --connect-timeout 1");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("127.0.0.1:1"), std::string::npos) << r.out;
  pclose(pipe);
  std::filesystem::remove_all(dir);
}

TEST(Drawerctl, EvalDetectAndBenchDetectOnATinyDataset) {
  const auto dir = temp_dir() / "eval_dataset";
  std::filesystem::remove_all(dir);
  Result r = run("sim dataset --out " + dir.string() + " --count 3 --frames 8");
  ASSERT_EQ(r.status, 0) << r.out;

  const nlohmann::json j = run_json("eval detect --dataset " + dir.string() + " --json");
  const std::vector<std::string> keys = {"count",
                                         "success_rate",
                                         "class_accuracy",
                                         "confident_wrong_rate",
                                         "median_position_error_m",
                                         "p95_position_error_m",
                                         "median_axis_error_deg",
                                         "p95_axis_error_deg",
                                         "median_size_error_m",
                                         "median_state_error_m"};
  ASSERT_TRUE(j.contains("overall")) << j.dump();
  for (const auto& k : keys) EXPECT_TRUE(j["overall"].contains(k)) << k;
  EXPECT_EQ(j["overall"]["count"], 3);
  EXPECT_EQ(j["overall"]["errors"], 0) << j["samples"].dump();
  ASSERT_EQ(j["samples"].size(), 3u);
  // Every sample sits in one group of each condition; the groups' counts add up per condition.
  std::map<std::string, int> per_condition;
  for (const auto& [name, g] : j["groups"].items()) {
    for (const auto& k : keys) EXPECT_TRUE(g.contains(k)) << name << "." << k;
    per_condition[name.substr(0, name.find('_'))] += g["count"].get<int>();
    const double s = g["success_rate"].get<double>();
    EXPECT_GE(s, 0.0);
    EXPECT_LE(s, 1.0);
  }
  for (const char* c : {"viewpoint", "distance", "size", "occlusion", "lighting"}) {
    EXPECT_EQ(per_condition[c], 3) << c;
  }
  // The success rate is the share of samples marked a success.
  int successes = 0;
  for (const auto& s : j["samples"]) successes += s["success"].get<bool>() ? 1 : 0;
  EXPECT_DOUBLE_EQ(j["overall"]["success_rate"].get<double>(), successes / 3.0);

  r = run("eval detect --dataset " + dir.string() + " --limit 1");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("overall"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("000000"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("000001"), std::string::npos) << "--limit 1 ran more: " << r.out;

  r = run("eval detect --dataset " + (dir / "nothing").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("index.json"), std::string::npos) << r.out;

  const nlohmann::json b =
      run_json("bench detect " + (dir / "000000").string() + " --repeat 1 --json");
  EXPECT_GT(b["detect_s"].get<double>(), 0.0);
  EXPECT_GT(b["baseline_s"].get<double>(), 0.0);
  EXPECT_NEAR(b["ratio"].get<double>(), b["baseline_s"].get<double>() / b["detect_s"].get<double>(),
              1e-9);
  EXPECT_GT(b["baseline_planes_per_frame_median"].get<double>(), 0.0)
      << "the baseline's settings must find planes in noisy depth";
  std::filesystem::remove_all(dir);
}

// detect and estimate-state on a recorded demonstration of the thesis cabinet, as an operator
// would run them; and their errors.
// A simulated demonstration rewritten in the TUM RGB-D layout (the same PNGs, listed in rgb.txt
// and depth.txt), imported and detected. TUM depth is 5000 units per metre where ours is 4000,
// so the imported scene is 0.8 times the size: the front's width shows the scale was applied.
TEST(Drawerctl, ImportTumAndDemonstrationsThenDetect) {
  namespace fs = std::filesystem;
  const auto dir = temp_dir() / "import";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto demo = dir / "demo";
  Result r = run("sim demo --out " + demo.string() +
                 " --scenario thesis_two_drawers --part cabinet/lower --frames 12 --opening 0.2");
  ASSERT_EQ(r.status, 0) << r.out;
  nlohmann::json meta;
  std::ifstream(demo / "meta.json") >> meta;
  const auto tum = dir / "tum";
  fs::create_directories(tum / "rgb");
  fs::create_directories(tum / "depth");
  std::ofstream rgb_txt(tum / "rgb.txt"), depth_txt(tum / "depth.txt");
  rgb_txt << "# color images\n";
  depth_txt << "# depth maps\n";
  for (const auto& f : meta["frames"]) {
    const double t = 1311868164.0 + f["timestamp_s"].get<double>();
    const std::string name = std::to_string(f["index"].get<int>()) + ".png";
    fs::copy_file(demo / f["color"].get<std::string>(), tum / "rgb" / name);
    fs::copy_file(demo / f["depth"].get<std::string>(), tum / "depth" / name);
    rgb_txt << std::fixed << t << " rgb/" << name << "\n";
    depth_txt << std::fixed << t + 0.004 << " depth/" << name << "\n";
  }
  rgb_txt.close();
  depth_txt.close();
  std::string pose;
  for (const auto& v : meta["frames"][0]["tcp_pose"])
    pose += (pose.empty() ? "" : ",") + std::to_string(v.get<double>());
  const auto imported = dir / "imported";
  const nlohmann::json j = run_json("import --kind tum --path " + tum.string() + " --intrinsics " +
                                    (demo / "meta.json").string() + " --capture-pose " + pose +
                                    " --out " + imported.string() + " --json");
  EXPECT_EQ(j["frames"], 12);
  EXPECT_EQ(j["kind"], "tum");
  EXPECT_DOUBLE_EQ(j["depth_scale_m"].get<double>(), 0.0002);
  const nlohmann::json d = run_json("detect " + imported.string() +
                                    " --json --camera-mount -0.0601,0.0601,0.06,0,0,-2.35619449");
  EXPECT_EQ(d["class"], "drawer") << d["reason"];
  EXPECT_NEAR(d["width_m"].get<double>(), 0.8 * 0.56, 0.01);
  EXPECT_NEAR(d["states_m"].back().get<double>(), 0.8 * 0.2, 0.01);

  const nlohmann::json again = run_json("import --kind demonstration --path " + demo.string() +
                                        " --out " + (dir / "again").string() + " --json");
  EXPECT_EQ(again["frames"], 12);

  // With a robot connected (the simulator served on loopback, standing at its default pose),
  // each frame's capture pose is the robot's, not the recording's.
  {
    FILE* pipe = popen((std::string(DRAWERCTL_PATH) +
                        " sim serve --rtde-port 0 --dashboard-port 0 --primary-port 0 "
                        "--secondary-port 0 --realtime-port 0 --duration 15 2>&1")
                           .c_str(),
                       "r");
    ASSERT_NE(pipe, nullptr);
    char line[1024] = {};
    ASSERT_NE(fgets(line, sizeof line, pipe), nullptr);
    const int rtde = port_after(line, "RTDE on 127.0.0.1:");
    const auto robot_posed = dir / "robot_posed";
    const nlohmann::json rp = run_json(
        "import --kind demonstration --path " + demo.string() + " --out " + robot_posed.string() +
        " --robot-host 127.0.0.1 --robot-rtde-port " + std::to_string(rtde) + " --json");
    EXPECT_EQ(rp["frames"], 12);
    nlohmann::json m2;
    std::ifstream(robot_posed / "meta.json") >> m2;
    EXPECT_EQ(m2["frames"][0]["tcp_pose"], m2["frames"][11]["tcp_pose"]);  // it stood still
    EXPECT_NE(m2["frames"][0]["tcp_pose"], meta["frames"][0]["tcp_pose"]);
    const Result both =
        run("import --kind demonstration --path " + demo.string() + " --out " +
            (dir / "both").string() + " --robot-host 127.0.0.1 --capture-pose " + pose);
    EXPECT_EQ(both.status, 2) << both.out;
    EXPECT_NE(both.out.find("--robot-host"), std::string::npos) << both.out;
    pclose(pipe);
  }

  // Bad input: the option, the value and the fix.
  r = run("import --kind kinect --path " + tum.string() + " --out " + (dir / "x").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("--kind"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tum"), std::string::npos) << r.out;
  r = run("import --kind tum --out " + (dir / "x").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("--path"), std::string::npos) << r.out;
  r = run("import --kind tum --path " + tum.string() + " --out " + imported.string());
  EXPECT_EQ(r.status, 2) << r.out;  // never over a recording
  fs::remove(tum / "rgb.txt");
  r = run("import --kind tum --camera fr1 --path " + tum.string() + " --out " +
          (dir / "y").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("rgb.txt"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "y" / "meta.json"));
  fs::remove_all(dir);
}

TEST(Drawerctl, DetectAndEstimateStateOnADemonstration) {
  const auto dir = temp_dir() / "detect";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto demo = dir / "demo";
  Result r = run("sim demo --out " + demo.string() +
                 " --scenario thesis_two_drawers --part cabinet/lower --frames 12 --opening 0.2");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto model = dir / "model.json";
  // The default tool's camera mount (docs/formats.md) tells the detector where up is.
  const nlohmann::json j =
      run_json("detect " + demo.string() + " --json --out " + model.string() + " --export-ply " +
               (dir / "ply").string() + " --camera-mount -0.0601,0.0601,0.06,0,0,-2.35619449");
  for (const char* k : {"class", "reason", "confidence", "T_C_A", "width_m", "height_m", "states_m",
                        "handle_C", "hypotheses"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  EXPECT_EQ(j["class"], "drawer") << j["reason"];
  EXPECT_NEAR(j["width_m"].get<double>(), 0.56, 0.01);
  EXPECT_NEAR(j["height_m"].get<double>(), 0.32, 0.01);
  EXPECT_NEAR(j["states_m"].back().get<double>(), 0.2, 0.01);
  EXPECT_TRUE(std::filesystem::exists(model));
  EXPECT_TRUE(std::filesystem::exists(dir / "ply" / "frame_000011.ply"));

  const nlohmann::json e = run_json("estimate-state --model " + model.string() + " --demo " +
                                    demo.string() + " --frame 11 --json");
  EXPECT_TRUE(e["valid"].get<bool>()) << e.dump();
  EXPECT_NEAR(e["state_m"].get<double>(), 0.2, 0.01);

  // The operator's choice: the chosen hypothesis accepted into a new file; an index that names
  // no hypothesis is refused with the file named, and nothing is written.
  const auto accepted = dir / "accepted.json";
  const nlohmann::json a = run_json("accept-hypothesis --model " + model.string() +
                                    " --index 0 --json --out " + accepted.string());
  EXPECT_EQ(a["accepted_hypothesis"], 0);
  EXPECT_EQ(a["class"], j["class"]);
  EXPECT_EQ(a["states_m"], j["states_m"]);
  EXPECT_NE(a["reason"].get<std::string>().find("accepted by the operator"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(accepted));
  const auto refused = dir / "refused.json";
  r = run("accept-hypothesis --model " + model.string() + " --index 99 --out " + refused.string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("hypothesis 99 does not exist"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(model.string()), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(refused));

  r = run("estimate-state --model " + model.string() + " --demo " + demo.string() + " --frame 40");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("--frame"), std::string::npos) << r.out;
  std::ofstream(dir / "bad_model.json")
      << "{\"format\": \"drawerbench-model\", \"class\": \"lid\"}";
  r = run("estimate-state --model " + (dir / "bad_model.json").string() + " --demo " +
          demo.string() + " --frame 1");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("class"), std::string::npos) << r.out;
  r = run("detect " + (dir / "missing").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("meta.json"), std::string::npos) << r.out;
  std::filesystem::remove_all(dir);
}

TEST(Drawerctl, CalibrateHandEyeInTheSimulatorThenOfflineThenCheck) {
  const auto dir = temp_dir() / "calibrate";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string cal = (dir / "cal.json").string();
  const auto j = run_json("calibrate handeye --sim --samples 10 --seed 5 --json --out " + cal +
                          " --workspace " + (dir / "ws").string() + " --save-samples " +
                          (dir / "samples").string());
  ASSERT_EQ(j["T_T_C"].size(), 4U);
  ASSERT_EQ(j["T_T_C"][0].size(), 4U);
  EXPECT_EQ(j["method"], "refined");
  EXPECT_LT(j["reprojection_px"].get<double>(), 1.0);
  EXPECT_LT(j["error_translation_m"].get<double>(), 1e-3);
  EXPECT_LT(j["error_rotation_deg"].get<double>(), 0.1);
  EXPECT_TRUE(j["opencv_best"].contains("error_translation_m"));
  EXPECT_TRUE(j["opencv_best"].contains("error_rotation_deg"));
  EXPECT_EQ(j["methods"].size(), 5U);
  EXPECT_EQ(j["samples"], 10);
  EXPECT_TRUE(std::filesystem::exists(dir / "ws" / "workbench.sqlite"));
  EXPECT_TRUE(std::filesystem::exists(dir / "ws" / j["workspace_file"].get<std::string>()));

  // The saved samples solve offline to the same result.
  const auto off =
      run_json("calibrate handeye --samples-dir " + (dir / "samples").string() + " --json");
  for (int r = 0; r < 3; ++r) {
    EXPECT_NEAR(off["T_T_C"][r][3].get<double>(), j["T_T_C"][r][3].get<double>(), 1e-7);
  }

  // Without T_T_G the calibration may not be used for planning, and check says why.
  const auto no_gripper = run("calibrate check " + cal);
  EXPECT_EQ(no_gripper.status, 2) << no_gripper.out;
  EXPECT_NE(no_gripper.out.find("calibrate tcp-gripper"), std::string::npos) << no_gripper.out;
  // The thesis's code-7 example completes it.
  const auto tg = run_json(
      "calibrate tcp-gripper --tcp-rpy-deg 90,45,0 --gripper-offset 0.28 --out " + cal + " --json");
  EXPECT_NEAR(tg["T_T_G"][0][0].get<double>(), -0.7071, 1e-4);
  EXPECT_NEAR(tg["T_T_G"][0][1].get<double>(), 0.7071, 1e-4);
  EXPECT_NEAR(tg["T_T_G"][2][3].get<double>(), 0.28, 1e-12);
  EXPECT_NEAR(tg["rpy_deg"][2].get<double>(), -135.0, 1e-9);
  const auto ok = run("calibrate check " + cal);
  EXPECT_EQ(ok.status, 0) << ok.out;
  EXPECT_NE(ok.out.find("usable for planning"), std::string::npos);
  // The hand-eye part survived the update.
  std::ifstream in(cal);
  const auto file = nlohmann::json::parse(in);
  EXPECT_EQ(file["hand_eye"]["samples"], 10);
  EXPECT_EQ(file["version"], 1);
  std::filesystem::remove_all(dir);
}

TEST(Drawerctl, CalibrationInputErrorsAreClear) {
  const auto dir = temp_dir() / "calibrate_bad";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  // A recorded sample set where one sample lacks its robot pose.
  nlohmann::json samples = nlohmann::json::array();
  for (int i = 0; i < 6; ++i) {
    nlohmann::json s = {{"corners", {{0, 100.0, 100.0}, {1, 120.0, 100.0}}}};
    if (i != 3) s["tcp_pose"] = {0.1, -0.4, 0.3, 2.2, -2.2, 0.0};
    samples.push_back(s);
  }
  const nlohmann::json camera = {{"width", 640}, {"height", 480}, {"fx", 600.0},
                                 {"fy", 600.0},  {"cx", 320.0},   {"cy", 240.0}};
  std::filesystem::create_directories(dir / "a");
  std::ofstream(dir / "a" / "samples.json")
      << nlohmann::json{{"camera", camera}, {"samples", samples}}.dump();
  const auto mismatch = run("calibrate handeye --samples-dir " + (dir / "a").string());
  EXPECT_EQ(mismatch.status, 2) << mismatch.out;
  EXPECT_NE(mismatch.out.find("6 samples with 5 robot poses and 6 images"), std::string::npos)
      << mismatch.out;
  // A corner id the board does not have names the field.
  samples[3]["tcp_pose"] = {0.1, -0.4, 0.3, 2.2, -2.2, 0.0};
  samples[0]["corners"][1][0] = 99;
  std::filesystem::create_directories(dir / "b");
  std::ofstream(dir / "b" / "samples.json")
      << nlohmann::json{{"camera", camera}, {"samples", samples}}.dump();
  const auto bad_id = run("calibrate handeye --samples-dir " + (dir / "b").string());
  EXPECT_EQ(bad_id.status, 2) << bad_id.out;
  EXPECT_NE(bad_id.out.find("samples[0].corners[1]"), std::string::npos) << bad_id.out;
  // Too few usable samples: every one is named with why.
  samples[0]["corners"][1][0] = 1;
  std::filesystem::create_directories(dir / "c");
  std::ofstream(dir / "c" / "samples.json")
      << nlohmann::json{{"camera", camera}, {"samples", samples}}.dump();
  const auto few = run("calibrate handeye --samples-dir " + (dir / "c").string());
  EXPECT_EQ(few.status, 2) << few.out;
  EXPECT_NE(few.out.find("0 of 6 samples are usable"), std::string::npos) << few.out;
  EXPECT_NE(few.out.find("fewer than 6 corners"), std::string::npos) << few.out;

  const auto count = run("calibrate handeye --sim --samples 3");
  EXPECT_EQ(count.status, 2);
  EXPECT_NE(count.out.find("--samples"), std::string::npos) << count.out;
  const auto both = run("calibrate handeye --sim --samples-dir " + (dir / "a").string());
  EXPECT_EQ(both.status, 2);
  EXPECT_NE(both.out.find("exactly one of --sim and --samples-dir"), std::string::npos) << both.out;
  const auto board =
      run("calibrate board --square 0.03 --marker 0.04 --out " + (dir / "b.pdf").string());
  EXPECT_EQ(board.status, 2);
  EXPECT_NE(board.out.find("marker_m"), std::string::npos) << board.out;
  const auto ext = run("calibrate board --out " + (dir / "b.txt").string());
  EXPECT_EQ(ext.status, 2);
  EXPECT_NE(ext.out.find(".pdf"), std::string::npos) << ext.out;
  const auto printed = run("calibrate board --out " + (dir / "board.pdf").string());
  EXPECT_EQ(printed.status, 0) << printed.out;
  std::ifstream pdf(dir / "board.pdf", std::ios::binary);
  std::string head(8, '\0');
  pdf.read(head.data(), 8);
  EXPECT_EQ(head, "%PDF-1.4");
  std::ofstream(dir / "broken.json") << R"({"format": "drawerbench-calibration", "version": 7})";
  const auto newer = run("calibrate check " + (dir / "broken.json").string());
  EXPECT_EQ(newer.status, 2);
  EXPECT_NE(newer.out.find("newer DrawerBench"), std::string::npos) << newer.out;
  std::filesystem::remove_all(dir);
}

TEST(Drawerctl, CalibrateIntrinsicsFromSimulatedViews) {
  const auto j = run_json("calibrate intrinsics --sim --views 12 --seed 4 --json");
  EXPECT_LT(std::abs(j["error_fx_px"].get<double>()), 6.0);
  EXPECT_LT(std::abs(j["error_cx_px"].get<double>()), 6.0);
  EXPECT_LT(j["rms_px"].get<double>(), 1.0);
  EXPECT_EQ(j["views"].size(), 12U);
}

TEST(Drawerctl, PlanFromADetectedDrawerAndACalibration) {
  const auto dir = temp_dir() / "trial_plan";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string demo = (dir / "demo").string(), model = (dir / "model.json").string();
  const std::string cal = (dir / "cal.json").string();
  ASSERT_TRUE(record_detect_and_calibrate(demo, model, cal));
  // Without T_T_G the planner refuses and says why.
  const auto refused = run("plan --model " + model + " --calibration " + cal + " --demo " + demo);
  EXPECT_EQ(refused.status, 2) << refused.out;
  EXPECT_NE(refused.out.find("cannot be used for planning"), std::string::npos) << refused.out;
  EXPECT_NE(refused.out.find("T_T_G"), std::string::npos) << refused.out;
  ASSERT_EQ(run("calibrate tcp-gripper --tcp-rpy-deg 90,45,0 --out " + cal).status, 0);
  const auto plan =
      run_json("plan --model " + model + " --calibration " + cal + " --demo " + demo + " --json");
  EXPECT_TRUE(plan["feasible"].get<bool>()) << plan.dump();
  EXPECT_GT(plan["opening_m"].get<double>(), 0.15);
  ASSERT_GE(plan["poses"].size(), 7U);
  EXPECT_EQ(plan["poses"][0]["name"], "pre-grasp");
  EXPECT_EQ(plan["poses"][1]["name"], "grasp");
  EXPECT_EQ(plan["poses"].back()["name"], "retreat");
  // An opening longer than the robot can follow is refused with the pose that fails.
  const auto too_long = run("plan --model " + model + " --calibration " + cal + " --demo " + demo +
                            " --opening 0.9 --json");
  EXPECT_EQ(too_long.status, 3) << too_long.out;
  const auto j = nlohmann::json::parse(too_long.out);
  EXPECT_FALSE(j["feasible"].get<bool>());
  EXPECT_FALSE(j["failure"].get<std::string>().empty());
  EXPECT_NE(j["failed_pose"].get<std::string>().find("open"), std::string::npos) << j.dump();
  const auto missing = run("plan --calibration " + cal);
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.out.find("--model and --calibration are required"), std::string::npos)
      << missing.out;
  std::filesystem::remove_all(dir);
}

namespace {

std::size_t line_count(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::size_t n = 0;
  std::string line;
  while (std::getline(in, line)) ++n;
  return n;
}

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(Drawerctl, DemoOpensAndClosesTheDrawerOnTheEmbeddedCell) {
  const auto ws = temp_dir() / "demo_ws";
  std::filesystem::remove_all(ws);
  const auto j = run_json("demo --seed 1 --json --workspace " + ws.string());
  EXPECT_TRUE(j["phases"]["detection"].get<bool>()) << j.dump(1);
  EXPECT_TRUE(j["phases"]["robot_protection"].get<bool>()) << j.dump(1);
  EXPECT_TRUE(j["phases"]["open_close"].get<bool>()) << j.dump(1);
  EXPECT_TRUE(j["success"].get<bool>());
  EXPECT_LT(j["peak_lateral_n"].get<double>(), 10.0);
  EXPECT_GT(j["peak_lateral_n"].get<double>(), 0.0);
  EXPECT_NEAR(j["opening_achieved_m"].get<double>(), j["opening_planned_m"].get<double>(), 0.01);
  EXPECT_NEAR(j["opening_seen_m"].get<double>(), j["opening_planned_m"].get<double>(), 0.01);
  EXPECT_NEAR(j["closed_seen_m"].get<double>(), 0.0, 0.01);
  // The evidence: a force log with a row per sample, every transition, every program.
  EXPECT_GT(line_count(j["force_log"].get<std::string>()), 500U);
  const std::string events = read_text(j["events"].get<std::string>());
  for (const char* step :
       {"record demonstration", "detect", "plan", "approach", "pre-grasp", "zero sensor",
        "verify grip", "open", "verify open", "close", "verify closed", "release", "retreat"}) {
    EXPECT_NE(events.find("\"step\":\"" + std::string(step) + "\""), std::string::npos) << step;
  }
  const std::string scripts = read_text(j["scripts"].get<std::string>());
  EXPECT_NE(scripts.find("force_mode("), std::string::npos);
  EXPECT_NE(scripts.find("read_input_integer_register(24)"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(ws / "workbench.sqlite"));
  std::filesystem::remove_all(ws);
}

TEST(Drawerctl, DemoOpensAndClosesTheDoorOfTheESeriesCabinet) {
  const auto ws = temp_dir() / "demo_door_ws";
  std::filesystem::remove_all(ws);
  const auto j = run_json(
      "demo --scenario door_cabinet_e_series --part cabinet/door --seed 1 --json --workspace " +
      ws.string());
  EXPECT_EQ(j["detection"]["class"], "door") << j.dump(1);
  EXPECT_TRUE(j["phases"]["detection"].get<bool>()) << j.dump(1);
  EXPECT_TRUE(j["phases"]["robot_protection"].get<bool>()) << j.dump(1);
  EXPECT_TRUE(j["phases"]["open_close"].get<bool>()) << j.dump(1);
  EXPECT_TRUE(j["success"].get<bool>());
  EXPECT_TRUE(j["door"].get<bool>());
  // Opened by the plan's angle (camera and robot agree within 5 degrees) and closed again.
  const double deg = M_PI / 180.0;
  const double planned = j["opening_planned_rad"].get<double>();
  EXPECT_GE(planned, 15.0 * deg);
  EXPECT_LE(planned, 60.0 * deg + 1e-9);
  EXPECT_NEAR(j["opening_achieved_rad"].get<double>(), planned, 5.0 * deg);
  EXPECT_NEAR(j["opening_seen_rad"].get<double>(), planned, 5.0 * deg);
  EXPECT_NEAR(j["closed_seen_rad"].get<double>(), 0.0, 5.0 * deg);
  EXPECT_LT(j["peak_lateral_n"].get<double>(), 10.0);
  EXPECT_GT(j["peak_lateral_n"].get<double>(), 0.0);
  const std::string events = read_text(j["events"].get<std::string>());
  for (const char* step : {"plan", "approach", "grasp", "verify grip", "open", "verify open",
                           "close", "verify closed", "release", "retreat"}) {
    EXPECT_NE(events.find("\"step\":\"" + std::string(step) + "\""), std::string::npos) << step;
  }
  EXPECT_NE(events.find(" deg; expected "), std::string::npos);
  // Force mode in the door's frame, re-issued along the arc.
  const std::string scripts = read_text(j["scripts"].get<std::string>());
  std::size_t frames = 0;
  for (auto at = scripts.find("force_mode(p["); at != std::string::npos;
       at = scripts.find("force_mode(p[", at + 1)) {
    ++frames;
  }
  EXPECT_GT(frames, 10U);
  EXPECT_GT(line_count(j["force_log"].get<std::string>()), 500U);
  std::filesystem::remove_all(ws);
}

TEST(Drawerctl, DemoFaultsEndInASafeStopWithTheReasonAndTheLog) {
  const auto ws = temp_dir() / "demo_faults";
  std::filesystem::remove_all(ws);
  struct Case {
    const char* fault;
    const char* failed_step;
    const char* reason;
  };
  for (const Case& c : {Case{"stuck", "open", "force watchdog"},
                        Case{"connection-drop", "open", "lost the connection"},
                        Case{"grasp-miss", "verify grip", "grasp missed"},
                        Case{"gripper-fault", "pre-grasp", "activation fault"}}) {
    const Result r =
        run(std::string("demo --seed 1 --json --fault ") + c.fault + " --workspace " + ws.string());
    EXPECT_EQ(r.status, 3) << c.fault << ": " << r.out;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_FALSE(j["success"].get<bool>()) << c.fault;
    EXPECT_EQ(j["failed_step"], c.failed_step) << c.fault;
    EXPECT_NE(j["comment"].get<std::string>().find(c.reason), std::string::npos) << j["comment"];
    EXPECT_NE(j["comment"].get<std::string>().find("stopped"), std::string::npos) << j["comment"];
    EXPECT_GT(line_count(j["force_log"].get<std::string>()), 100U) << c.fault;
    if (std::string(c.fault) == "grasp-miss") {
      // The handle 3 cm too low is a detection outside the benchmark's 1 cm, and judged so.
      EXPECT_FALSE(j["phases"]["detection"].get<bool>()) << j.dump(1);
      EXPECT_NE(j["comment"].get<std::string>().find("grasp height off by"), std::string::npos)
          << j["comment"];
    }
    EXPECT_NE(read_text(j["events"].get<std::string>()).find(c.reason), std::string::npos)
        << c.fault;
  }
  // A lost verification frame falls back on the robot's own travel, and says so.
  const auto lost = run_json("demo --seed 1 --json --fault frame-loss --workspace " + ws.string());
  EXPECT_TRUE(lost["success"].get<bool>()) << lost.dump(1);
  EXPECT_LT(lost["opening_seen_m"].get<double>(), 0.0);
  EXPECT_NE(read_text(lost["events"].get<std::string>()).find("no camera frame"),
            std::string::npos);
  const auto bad = run("demo --fault meteor");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("--fault"), std::string::npos) << bad.out;
  std::filesystem::remove_all(ws);
}

TEST(Drawerctl, CampaignPrintsTheThesisTablesAndTotals) {
  const auto ws = temp_dir() / "campaign_ws";
  std::filesystem::remove_all(ws);
  const auto j =
      run_json("campaign --trials 2 --seed 3 --preset thesis --json --workspace " + ws.string());
  ASSERT_EQ(j["trials"].size(), 2U);
  const auto& t = j["totals"];
  EXPECT_EQ(t["count"], 2);
  for (const char* k : {"full_success_rate", "detection_rate", "protection_rate", "open_close_rate",
                        "median_peak_lateral_n", "p95_peak_lateral_n"}) {
    ASSERT_TRUE(t.contains(k)) << k;
    EXPECT_GE(t[k].get<double>(), 0.0) << k;
  }
  for (const auto& trial : j["trials"]) {
    for (const char* k : {"detection", "robot_protection", "open_close", "success", "comment"}) {
      EXPECT_TRUE(trial.contains(k)) << k;
    }
    // Every trial explains itself, success or not.
    EXPECT_FALSE(trial["comment"].get<std::string>().empty());
  }
  // Its demonstrations are a detection dataset: evaluated against their ground truth, the
  // detection rate is the campaign's own where every detection is confident.
  const std::string folder = j["folder"].get<std::string>();
  ASSERT_TRUE(std::filesystem::exists(std::filesystem::path(folder) / "index.json")) << folder;
  const auto ev = run_json("eval detect --dataset " + folder + " --json");
  EXPECT_EQ(ev["overall"]["count"], 2);
  ASSERT_EQ(ev["samples"].size(), 2U);
  for (std::size_t i = 0; i < 2; ++i) {
    const auto& s = ev["samples"][i];
    EXPECT_EQ(s["dir"], "trial-" + std::to_string(i) + "/demo");
    // (Unless the trial looked again from in front and acted on that.)
    if (s["confidence"].get<double>() >= 0.5 &&
        !j["trials"][i]["second_look"]["acted_on"].get<bool>()) {
      EXPECT_EQ(s["success"].get<bool>(), j["trials"][i]["detection"].get<bool>()) << s.dump(1);
    }
  }
  // Two trials at a time (the default on two cores) and one at a time run the same cells in the
  // same order, and list them in trial order.
  EXPECT_EQ(t["jobs"].get<int>(),
            std::min(2, static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1U, 4U))));
  const auto serial = run_json(
      "campaign --trials 2 --seed 3 --preset thesis --json --jobs 1 "
      "--workspace " +
      ws.string());
  EXPECT_EQ(serial["totals"]["jobs"], 1);
  ASSERT_EQ(serial["trials"].size(), 2U);
  for (std::size_t i = 0; i < 2; ++i) {
    const auto& a = j["trials"][i];
    const auto& b = serial["trials"][i];
    EXPECT_EQ(a["trial"], static_cast<int>(i) + 1);
    for (const char* k : {"trial", "sample", "view", "part", "detection", "success"}) {
      EXPECT_EQ(a[k], b[k]) << k << " of trial " << i + 1;
    }
  }
  const auto badjobs = run("campaign --jobs 17");
  EXPECT_EQ(badjobs.status, 2);
  EXPECT_NE(badjobs.out.find("--jobs"), std::string::npos) << badjobs.out;
  const auto text = run("campaign --trials 1 --seed 3 --preset thesis --workspace " + ws.string());
  EXPECT_EQ(text.status, 0) << text.out;
  EXPECT_NE(text.out.find("Table 6.1"), std::string::npos);
  EXPECT_NE(text.out.find("Table 6.2"), std::string::npos);
  EXPECT_NE(text.out.find("full success"), std::string::npos);
  // The mixed preset places many cabinets out of the UR5's reach: those cells are set up
  // again (the planner refuses their true model), and the campaign says how many and why.
  const auto mixed =
      run_json("campaign --trials 1 --seed 2026 --preset mixed --json --workspace " + ws.string());
  ASSERT_EQ(mixed["trials"].size(), 1U);
  const int redrawn = mixed["totals"]["samples_redrawn"].get<int>();
  EXPECT_GT(redrawn, 0);
  EXPECT_EQ(mixed["trials"][0]["sample"].get<int>(), redrawn);
  int reasons = 0;
  for (const auto& [why, count] : mixed["totals"]["redraw_reasons"].items()) {
    EXPECT_FALSE(why.empty());
    reasons += count.get<int>();
  }
  EXPECT_EQ(reasons, redrawn);
  const auto negative = run("campaign --first-sample -1");
  EXPECT_EQ(negative.status, 2);
  EXPECT_NE(negative.out.find("--first-sample"), std::string::npos) << negative.out;
  const auto bad = run("campaign --preset nowhere");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("--preset"), std::string::npos) << bad.out;
  const auto few = run("campaign --frames 3");
  EXPECT_EQ(few.status, 2);
  EXPECT_NE(few.out.find("--frames"), std::string::npos) << few.out;
  std::filesystem::remove_all(ws);
}

// Sample 304 of seed 2026 shows a drawer 52 degrees off its normal: the detector is right but
// unsure (0.42). The trial moves the camera in front of it, the person demonstrates again, and
// the model from there is acted on; without the second look the trial stops at detection.
TEST(Drawerctl, CampaignLooksAgainFromInFrontWhenTheDetectorIsUnsure) {
  const auto ws = temp_dir() / "second_look_ws";
  std::filesystem::remove_all(ws);
  const std::string args =
      "campaign --trials 1 --seed 2026 --first-sample 304 --json --workspace " + ws.string();
  const auto j = run_json(args);
  ASSERT_EQ(j["trials"].size(), 1U);
  const auto& t = j["trials"][0];
  EXPECT_EQ(t["sample"], 304);
  const auto& look = t["second_look"];
  EXPECT_TRUE(look["looked"].get<bool>()) << look.dump(1);
  EXPECT_TRUE(look["acted_on"].get<bool>()) << look.dump(1);
  EXPECT_NE(look["reason"].get<std::string>().find("deg off its normal"), std::string::npos)
      << look.dump(1);
  EXPECT_TRUE(t["detection"].get<bool>()) << t.dump(1);
  EXPECT_TRUE(t["success"].get<bool>()) << t.dump(1);
  EXPECT_EQ(j["totals"]["second_looks"], 1);
  const std::filesystem::path folder = t["trial_folder"].get<std::string>();
  EXPECT_TRUE(std::filesystem::exists(folder / "second-look" / "meta.json"));
  EXPECT_TRUE(std::filesystem::exists(folder / "model-first-look.json"));
  const std::string events = read_text(folder / "events.jsonl");
  EXPECT_NE(events.find(R"("state":"planned","step":"look again")"), std::string::npos) << events;
  EXPECT_NE(events.find(R"("state":"done","step":"look again")"), std::string::npos);
  // The model acted on is the second look's: evaluated against that recording's truth.
  const auto model = nlohmann::json::parse(read_text(folder / "model.json"));
  EXPECT_GE(model["confidence"].get<double>(), 0.5);

  const auto once = run_json(args + " --no-second-look");
  const auto& t1 = once["trials"][0];
  EXPECT_FALSE(t1["second_look"]["looked"].get<bool>());
  EXPECT_FALSE(t1["detection"].get<bool>()) << t1.dump(1);
  EXPECT_NE(t1["comment"].get<std::string>().find("not confident enough"), std::string::npos)
      << t1.dump(1);
  std::filesystem::remove_all(ws);
}

// Sample 919 of seed 2026: a door seen from below, its outline cut by the image border
// (confidence 0.19). From the second look it is still unsure (0.27, 37 deg off its normal); the
// third look, at the front the second saw, is confident and the door opens and closes. With one
// look after the first the trial stops at detection.
TEST(Drawerctl, CampaignLooksAThirdTimeWhileTheSecondLookIsStillUnsure) {
  const auto ws = temp_dir() / "third_look_ws";
  std::filesystem::remove_all(ws);
  const std::string args =
      "campaign --trials 1 --seed 2026 --first-sample 919 --json --workspace " + ws.string();
  const auto j = run_json(args);
  ASSERT_EQ(j["trials"].size(), 1U);
  const auto& t = j["trials"][0];
  EXPECT_EQ(t["sample"], 919);
  const auto& look = t["second_look"];
  EXPECT_EQ(look["looks"], 2) << look.dump(1);
  EXPECT_TRUE(look["acted_on"].get<bool>()) << look.dump(1);
  EXPECT_NE(look["outcome"].get<std::string>().find("looked a third time"), std::string::npos)
      << look.dump(1);
  EXPECT_TRUE(t["success"].get<bool>()) << t.dump(1);
  EXPECT_EQ(j["totals"]["third_looks"], 1);
  const std::filesystem::path folder = t["trial_folder"].get<std::string>();
  for (const char* f : {"second-look/meta.json", "third-look/meta.json", "model-first-look.json",
                        "model-second-look.json", "model-third-look.json"}) {
    EXPECT_TRUE(std::filesystem::exists(folder / f)) << f;
  }
  // model.json is the third look's, the one acted on.
  EXPECT_EQ(read_text(folder / "model.json"), read_text(folder / "model-third-look.json"));

  const auto once = run_json(args + " --max-looks 1");
  const auto& t1 = once["trials"][0];
  EXPECT_EQ(t1["second_look"]["looks"], 1);
  EXPECT_FALSE(t1["detection"].get<bool>()) << t1.dump(1);
  const auto bad = run("campaign --max-looks 3");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("--max-looks"), std::string::npos) << bad.out;
  const auto bad_demo = run("demo --max-looks -1");
  EXPECT_EQ(bad_demo.status, 2);
  EXPECT_NE(bad_demo.out.find("--max-looks"), std::string::npos) << bad_demo.out;
  std::filesystem::remove_all(ws);
}

// Sample 806 of seed 2026: a dark drawer below a dark neighbour. From the grasp pose the
// verification camera sees less than a third of its outline clear of the border and of the
// neighbour; the silhouette fit there read 0.384 m for 0.206 m and failed the trial. Now the
// camera says it cannot measure, and the robot's own travel verifies the opening.
TEST(Drawerctl, CampaignVerifiesADarkDrawerByTheRobotWhereTheCameraSeesTooLittleOfIt) {
  const auto ws = temp_dir() / "verify_dark_ws";
  std::filesystem::remove_all(ws);
  const auto j = run_json("campaign --trials 1 --seed 2026 --first-sample 806 --json --workspace " +
                          ws.string());
  const auto& t = j["trials"][0];
  EXPECT_TRUE(t["success"].get<bool>()) << t.dump(1);
  const std::string events =
      read_text(std::filesystem::path(t["trial_folder"].get<std::string>()) / "events.jsonl");
  EXPECT_NE(events.find("state not measurable from this view: the dark front's outline is not "
                        "seen clear"),
            std::string::npos)
      << events;
  std::filesystem::remove_all(ws);
}

TEST(Drawerctl, RunExecutesAPlanOnAControllerInAnotherProcess) {
  const auto dir = temp_dir() / "run_robot";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string demo = (dir / "demo").string(), model = (dir / "model.json").string();
  const std::string cal = (dir / "cal.json").string();
  ASSERT_TRUE(record_detect_and_calibrate(demo, model, cal));
  ASSERT_EQ(run("calibrate tcp-gripper --tcp-rpy-deg 90,45,0 --out " + cal).status, 0);
  // The controller in real time in its own process, as a robot would be (for 60 s: the trial
  // takes about 30; pclose waits for the server to end).
  FILE* pipe = popen((std::string(DRAWERCTL_PATH) +
                      " sim serve --scenario thesis_two_drawers --rtde-port 0 --dashboard-port 0 "
                      "--primary-port 0 --secondary-port 0 --realtime-port 0 --gripper-port 0 "
                      "--ft-port 0 --duration 60 2>&1")
                         .c_str(),
                     "r");
  ASSERT_NE(pipe, nullptr);
  char line[1024] = {};
  ASSERT_NE(fgets(line, sizeof line, pipe), nullptr);
  const std::string banner(line);
  const std::string args =
      " --host 127.0.0.1 --rtde-port " + std::to_string(port_after(banner, "RTDE on 127.0.0.1:")) +
      " --primary-port " + std::to_string(port_after(banner, "primary on 127.0.0.1:")) +
      " --gripper-port " + std::to_string(port_after(banner, "gripper (Modbus) on 127.0.0.1:"));
  const auto j = run_json("run" + args + " --model " + model + " --calibration " + cal +
                          " --demo " + demo + " --json --workspace " + (dir / "ws").string());
  EXPECT_TRUE(j["completed"].get<bool>()) << j.dump(1);
  EXPECT_GT(j["opening_achieved_m"].get<double>(), 0.15);
  EXPECT_LT(j["peak_lateral_n"].get<double>(), 10.0);
  // Without a camera source, verification says it used the robot's own travel.
  std::ifstream ev(j["events"].get<std::string>());
  std::ostringstream events;
  events << ev.rdbuf();
  EXPECT_NE(events.str().find("no camera frame"), std::string::npos);
  pclose(pipe);
  std::filesystem::remove_all(dir);
}
