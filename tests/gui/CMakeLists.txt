# GUI tests: QtTest, run under Xvfb. run_gui_test.sh starts one with xvfb-run when no display is
# set, so `ctest` works with or without an outer `xvfb-run -a`.
set(CMAKE_AUTOMOC ON)

function(drawerbench_gui_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} Qt6::Test drawerbench_warnings)
  add_test(NAME gui.${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_gui_test.sh $<TARGET_FILE:${name}>
                   -o ${CMAKE_CURRENT_BINARY_DIR}/${name}.txt,txt -o -,txt)
  set(env "DRAWERBENCH_SCREENSHOT_DIR=${CMAKE_CURRENT_BINARY_DIR};QT_XCB_GL_INTEGRATION=xcb_glx")
  if(CMAKE_CXX_FLAGS MATCHES "sanitize=address")
    # Under ASan, ICU (loaded by Qt) reports two one-time 56-byte allocations from a module that
    # is already unloaded at exit, so no suppression can name it. Leak checking is off for GUI
    # tests only; address and UB errors are still caught, and the core tests keep leak checks.
    string(APPEND env ";ASAN_OPTIONS=detect_leaks=0")
  endif()
  set_tests_properties(gui.${name} PROPERTIES ENVIRONMENT "${env}" TIMEOUT 120)
endfunction()

drawerbench_gui_test(test_vtk_view SOURCES test_vtk_view.cpp
  LIBS DrawerBench::widgets ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS test_vtk_view MODULES ${VTK_LIBRARIES})

drawerbench_gui_test(test_force_plot SOURCES test_force_plot.cpp
  LIBS DrawerBench::widgets DrawerBench::robot QCustomPlotQt6::QCustomPlotQt6)
# The lab's real FT 300 recordings are read from ../shared/data when that folder is there.
target_compile_definitions(test_force_plot PRIVATE DRAWERBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The 3D model view on simulated demonstrations and their detections (needs a display).
drawerbench_gui_test(test_model_view SOURCES test_model_view.cpp
  LIBS DrawerBench::widgets DrawerBench::sim DrawerBench::vision nlohmann_json::nlohmann_json
       ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS test_model_view MODULES ${VTK_LIBRARIES})
# Its geometry without VTK or a display (plain QtTest, no Xvfb).
add_executable(test_model_view_geometry test_model_view_geometry.cpp)
target_link_libraries(test_model_view_geometry PRIVATE DrawerBench::widgets Qt6::Test
                                                       drawerbench_warnings)
add_test(NAME gui.test_model_view_geometry
         COMMAND test_model_view_geometry -o ${CMAKE_CURRENT_BINARY_DIR}/test_model_view_geometry.txt,txt
                 -o -,txt)
set_tests_properties(gui.test_model_view_geometry PROPERTIES TIMEOUT 60)

# The drawerbench main window on the built-in simulated cell: panels, a whole trial by clicking
# Next, STOP, the views and every export. Two simulated trials with calibration: a longer limit.
drawerbench_gui_test(test_main_window SOURCES test_main_window.cpp
  LIBS DrawerBench::gui DrawerBench::robot ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS test_main_window MODULES ${VTK_LIBRARIES})
set_tests_properties(gui.test_main_window PROPERTIES TIMEOUT 400)
