// drawerctl: DrawerBench's command-line tool. Thin: every command is a call into core/.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "commands.hpp"
#include "core/common/input_error.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "drawerctl - DrawerBench command-line tool: kinematics, planning and URScript for "
      "teaching a UR5 to open a drawer from one demonstration"};
  app.set_version_flag("--version",
                       std::string("drawerctl ") + DRAWERBENCH_VERSION + " (DrawerBench)");
  app.require_subcommand(1);
  drawerbench::cli::add_kin_commands(app);
  drawerbench::cli::add_plan_commands(app);
  int exit_code = 0;
  drawerbench::cli::add_sim_commands(app, exit_code);
  drawerbench::cli::add_bench_commands(app, exit_code);
  drawerbench::cli::add_robot_commands(app, exit_code);
  drawerbench::cli::add_vision_commands(app, exit_code);
  drawerbench::cli::add_eval_commands(app, exit_code);
  drawerbench::cli::add_calibrate_commands(app, exit_code);
  drawerbench::cli::add_trial_plan_commands(app, exit_code);
  drawerbench::cli::add_demo_commands(app, exit_code);
  drawerbench::cli::add_import_commands(app, exit_code);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const drawerbench::InputError& e) {
    std::cerr << "drawerctl: error: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "drawerctl: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "drawerctl: failed: " << e.what() << "\n";
    return 1;
  }
  return exit_code;
}
