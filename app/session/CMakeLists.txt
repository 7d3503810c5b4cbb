# The application's session layer (no Qt): the embedded simulated cell, the workflow's and the
# calibration's ports over RTDE + primary + Modbus, and a simulated trial run step by step.
# drawerctl and the drawerbench GUI share it; core stays free of it (core does not depend on
# the simulator).
drawerbench_module(session
  SOURCES sim_cell.cpp ur_ports.cpp trial_hooks.cpp simulated_trial.cpp robot_trial.cpp
          camera_sources.cpp
  PUBLIC_DEPS DrawerBench::sim DrawerBench::camera DrawerBench::workflow DrawerBench::calibration DrawerBench::vision
              DrawerBench::robot nlohmann_json::nlohmann_json)
