find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBMODBUS REQUIRED IMPORTED_TARGET libmodbus)

# Wire formats and program generation (shared with the simulator).
set(robot_protocol_sources urscript.cpp drawer_program.cpp rtde_protocol.cpp primary_protocol.cpp)
# Controller clients: sockets, RTDE, primary/secondary.
set(robot_controller_sources tcp_connection.cpp rtde_client.cpp primary_client.cpp
                             rtde_force_source.cpp)
# Cell devices: Robotiq 3-Finger over Modbus TCP, FT 300-S (URCap stream, direct serial).
set(robot_device_sources ft300_protocol.cpp robotiq_gripper_client.cpp ft_stream_source.cpp ft300_serial_source.cpp)
# Dashboard client and force logs.
set(robot_dashboard_log_sources dashboard_client.cpp force_log.cpp)

drawerbench_module(robot
  SOURCES ${robot_protocol_sources} ${robot_controller_sources} ${robot_device_sources}
          ${robot_dashboard_log_sources}
  PUBLIC_DEPS DrawerBench::geometry Threads::Threads
  PRIVATE_DEPS PkgConfig::LIBMODBUS)

# libFuzzer target for the primary/secondary parser (clang only): cmake -DDRAWERBENCH_FUZZ=ON
# -DCMAKE_CXX_COMPILER=clang++ ..., then bin/fuzz_primary -max_total_time=300.
if(DRAWERBENCH_FUZZ)
  add_executable(fuzz_primary fuzz_primary.cpp)
  target_link_libraries(fuzz_primary PRIVATE drawerbench_robot)
  target_compile_options(fuzz_primary PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_primary PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
