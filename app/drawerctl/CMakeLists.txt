add_executable(drawerctl main.cpp cli_args.cpp cmd_kin.cpp cmd_plan.cpp cmd_sim.cpp cmd_robot.cpp
                         cmd_vision.cpp cmd_eval.cpp cmd_calibrate.cpp
                         cmd_trial_plan.cpp cmd_demo.cpp cmd_import.cpp)
target_link_libraries(drawerctl PRIVATE DrawerBench::kinematics DrawerBench::planning
                                        DrawerBench::robot DrawerBench::sim DrawerBench::vision DrawerBench::visionbaseline DrawerBench::calibration DrawerBench::workflow DrawerBench::session DrawerBench::camera CLI11::CLI11 nlohmann_json::nlohmann_json
                                        drawerbench_warnings)
target_compile_definitions(drawerctl PRIVATE DRAWERBENCH_VERSION="${PROJECT_VERSION}")
include(GNUInstallDirs)
install(TARGETS drawerctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
