# Qt6 widgets. VTK renders on VtkView's own thread into an offscreen Qt OpenGL context; VTK's GUISupportQt
# (built against Qt5 on Debian) is never used, and no VTK header leaks into our headers.
# ForcePlot draws with QCustomPlot (Debian's Qt6 build, libqcustomplot-dev: CMake package
# QCustomPlotQt6; its target needs Qt6::PrintSupport, and QCUSTOMPLOT_USE_OPENGL stays off as
# Debian builds it) and exports SVG with Qt6 Svg (qt6-svg-dev). qcustomplot.h stays out of our
# headers. GLOBAL: the GUI tests and benchmarks include qcustomplot.h and link it too.
# ModelView shows demonstrations (core/recording's reader) and detections (core/vision's types).
find_package(Qt6 6.4 REQUIRED COMPONENTS PrintSupport Svg GLOBAL)
find_package(QCustomPlotQt6 REQUIRED GLOBAL)  # the package has no version file

set(CMAKE_AUTOMOC ON)
add_library(drawerbench_widgets STATIC vtk_view.cpp vtk_view.hpp force_plot.cpp force_plot.hpp
                                       model_view.cpp model_view.hpp model_view_geometry.cpp
                                       model_view_geometry.hpp)
add_library(DrawerBench::widgets ALIAS drawerbench_widgets)
target_include_directories(drawerbench_widgets PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(drawerbench_widgets
  PUBLIC Qt6::Widgets DrawerBench::robot DrawerBench::vision
  PRIVATE Qt6::OpenGL Qt6::PrintSupport Qt6::Svg QCustomPlotQt6::QCustomPlotQt6 ${VTK_LIBRARIES}
          drawerbench_warnings)
vtk_module_autoinit(TARGETS drawerbench_widgets MODULES ${VTK_LIBRARIES})
