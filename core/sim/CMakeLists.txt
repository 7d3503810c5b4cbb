# simnet: the accept-thread + thread-per-client TCP base every simulated server uses.
drawerbench_module(simnet SOURCES tcp_server.cpp PUBLIC_DEPS Threads::Threads)

# simdevices: the cell's devices that speak their own protocols (Robotiq 3-Finger gripper over
# Modbus TCP, the FT 300-S URCap stream); they know nothing of the controller.
add_subdirectory(devices)
add_subdirectory(render)

# Built-in scenarios: resources/scenarios/*.json compiled in (drawerctl sim serve --scenario NAME).
set(generated ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenarios.cpp)
drawerbench_embed_json(${generated} core/sim/builtin_scenarios.hpp
  drawerbench::sim::detail builtin_scenario_texts BuiltinScenarioText
  ${PROJECT_SOURCE_DIR}/resources/scenarios/*.json)

drawerbench_module(sim
  SOURCES scenario.cpp cell.cpp force_mode.cpp cell_trials.cpp sim_camera.cpp dataset.cpp
          ${generated}
          urscript_lexer.cpp urscript_parser.cpp urscript_interpreter.cpp urscript_builtins.cpp
          cycle_scheduler.cpp motion.cpp sim_controller.cpp rtde_server.cpp dashboard_server.cpp
          primary_server.cpp
  PUBLIC_DEPS DrawerBench::geometry DrawerBench::kinematics DrawerBench::planning DrawerBench::robot
              DrawerBench::simnet DrawerBench::simdevices DrawerBench::simrender
              DrawerBench::recording Threads::Threads)

# libFuzzer target for the URScript front end (clang only): cmake -DDRAWERBENCH_FUZZ=ON
# -DCMAKE_CXX_COMPILER=clang++ ..., then run bin/fuzz_urscript -max_total_time=600.
if(DRAWERBENCH_FUZZ)
  add_executable(fuzz_urscript fuzz_urscript.cpp)
  target_link_libraries(fuzz_urscript PRIVATE drawerbench_sim)
  target_compile_options(fuzz_urscript PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_urscript PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
