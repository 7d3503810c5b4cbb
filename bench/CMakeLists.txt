add_executable(drawerbench_benchmarks bench_kinematics.cpp bench_sim.cpp)
target_link_libraries(drawerbench_benchmarks PRIVATE DrawerBench::kinematics DrawerBench::planning
                                                     DrawerBench::robot DrawerBench::sim
                                                     benchmark::benchmark drawerbench_warnings)

if(DRAWERBENCH_BUILD_GUI)
  # The live force plot's redraw and the 3D model view's render; needs a display (run it under
  # xvfb-run -a, like the GUI tests).
  add_executable(drawerbench_gui_benchmarks bench_force_plot.cpp bench_model_view.cpp)
  target_link_libraries(drawerbench_gui_benchmarks PRIVATE DrawerBench::widgets DrawerBench::robot
                                                           QCustomPlotQt6::QCustomPlotQt6
                                                           ${VTK_LIBRARIES} Qt6::OpenGL
                                                           benchmark::benchmark drawerbench_warnings)
  vtk_module_autoinit(TARGETS drawerbench_gui_benchmarks MODULES ${VTK_LIBRARIES})
endif()
