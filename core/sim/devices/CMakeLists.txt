find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBMODBUS REQUIRED IMPORTED_TARGET libmodbus)

drawerbench_module(simdevices
  SOURCES robotiq_gripper.cpp robotiq_modbus_server.cpp ft_stream_server.cpp
  PUBLIC_DEPS DrawerBench::simnet DrawerBench::robot Threads::Threads
  PRIVATE_DEPS PkgConfig::LIBMODBUS)
