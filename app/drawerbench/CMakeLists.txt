# drawerbench, the workbench GUI (Qt6): the main window, its panels and the trial worker. The
# worker drives the robot through the session layer (app/session); widgets/ never touch
# sockets.
set(CMAKE_AUTOMOC ON)
add_library(drawerbench_gui STATIC main_window.cpp main_window.hpp panels.cpp panels.hpp
                                   trial_worker.cpp trial_worker.hpp image_view.cpp image_view.hpp
                                   report.cpp report.hpp latency_probe.cpp latency_probe.hpp
                                   capture_preview.cpp capture_preview.hpp palette.cpp palette.hpp)
target_include_directories(drawerbench_gui PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(drawerbench_gui PUBLIC DrawerBench::widgets DrawerBench::session DrawerBench::camera
                                              DrawerBench::kinematics DrawerBench::planning
                                              Qt6::Widgets
                                      PRIVATE drawerbench_warnings)
# Qt's emit/signals/slots macros clash with core (SimController::emit): Q_EMIT and friends.
target_compile_definitions(drawerbench_gui PUBLIC QT_NO_KEYWORDS)
add_library(DrawerBench::gui ALIAS drawerbench_gui)

include(GNUInstallDirs)
add_executable(drawerbench main.cpp)
target_link_libraries(drawerbench PRIVATE DrawerBench::gui drawerbench_warnings)
target_compile_definitions(drawerbench PRIVATE DRAWERBENCH_VERSION="${PROJECT_VERSION}")
install(TARGETS drawerbench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
