#pragma once

#include <CLI/CLI.hpp>

namespace drawerbench::cli {

// Each adds its subcommand tree to the application; the callbacks run the command.
void add_kin_commands(CLI::App& app);
void add_plan_commands(CLI::App& app);
// Sets exit_code to the program's outcome (see cmd_sim.cpp).
void add_sim_commands(CLI::App& app, int& exit_code);
void add_bench_commands(CLI::App& app, int& exit_code);
// robot status / run-script / record-forces, and bench rtde (after add_bench_commands).
void add_robot_commands(CLI::App& app, int& exit_code);
// detect, estimate-state (cmd_vision.cpp); eval detect and bench detect (cmd_eval.cpp).
void add_vision_commands(CLI::App& app, int& exit_code);
void add_eval_commands(CLI::App& app, int& exit_code);
// calibrate board / intrinsics / handeye / tcp-gripper / check, and bench handeye (after
// add_bench_commands).
void add_calibrate_commands(CLI::App& app, int& exit_code);
// plan --model M --calibration C (after add_plan_commands).
void add_trial_plan_commands(CLI::App& app, int& exit_code);
// demo: the main job on the embedded simulator (cmd_demo.cpp).
void add_demo_commands(CLI::App& app, int& exit_code);
// import: a recording from a camera source into a demonstration (cmd_import.cpp).
void add_import_commands(CLI::App& app, int& exit_code);

}  // namespace drawerbench::cli
