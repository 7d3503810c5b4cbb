# Third-party dependencies, all from Debian 12 packages (packaging/install-deps.sh).

# The trap (../shared/reference/gui-stack.md): Debian's VTK Qt module, PCL's CMake config (it asks
# VTK for GUISupportQt whenever io/features/segmentation are requested) and OpenCV's highgui drag
# Qt5 in, and Qt5 and Qt6 cannot share a process. Qt5 is therefore banned before any find:
#  - VTK is found with non-Qt components only (GUISupportQt is never requested);
#  - PCL, when core/vision finds it, inherits the ban (checked: common, io, features and
#    segmentation configure cleanly next to Qt6; PLY/PCD I/O still works);
#  - OpenCV must be found by component (core imgproc imgcodecs calib3d aruco), never highgui.
set(CMAKE_DISABLE_FIND_PACKAGE_Qt5 ON)

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
# OpenCV: only the modules we use (core, imgproc, imgcodecs for PNG recordings, aruco for
# calibration boards); Qt5 is banned
# above.
find_package(OpenCV 4.5 REQUIRED COMPONENTS core imgproc imgcodecs aruco)
# PCL: only for the planar-segmentation baseline of `bench detect` (core/vision/baseline). Found
# after the Qt5 ban above, which it inherits (its config asks VTK for GUISupportQt otherwise).
find_package(PCL 1.12 REQUIRED COMPONENTS common features segmentation)

if(DRAWERBENCH_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(DRAWERBENCH_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# The GUI stack: Qt6 and VTK's non-Qt rendering modules (VTK renders in widgets/VtkView).
if(DRAWERBENCH_BUILD_GUI)
  find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets OpenGL OpenGLWidgets Test)
  find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel CommonColor
                                         CommonTransforms FiltersSources FiltersCore
                                         InteractionStyle RenderingCore RenderingOpenGL2)
endif()
