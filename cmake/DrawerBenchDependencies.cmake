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

# ROS 1 (core/camera's bag and live-topic sources): Debian 12 ships ROS 1 Noetic-era roscpp,
# rosbag_storage and the message headers as plain packages (packaging/install-deps.sh). Their
# catkin CMake configs are not used: rosbag_storage's pulls in pluginlib's ament machinery,
# which runs Python modules that a non-Debian python3 (a pyenv) lacks, and pkg-config fails on
# the same pluginlib. The headers and libraries are found directly instead. The option is on by
# default when everything is there; without ROS, core/camera builds without those sources.
set(_drawerbench_ros_missing "")
set(_drawerbench_ros_includes "")
foreach(_header IN ITEMS ros/ros.h rosbag/bag.h sensor_msgs/Image.h std_msgs/Float32.h)
  string(MAKE_C_IDENTIFIER "${_header}" _var)
  find_path(DRAWERBENCH_ROS_INCLUDE_${_var} ${_header})
  if(NOT DRAWERBENCH_ROS_INCLUDE_${_var})
    list(APPEND _drawerbench_ros_missing ${_header})
  endif()
  list(APPEND _drawerbench_ros_includes ${DRAWERBENCH_ROS_INCLUDE_${_var}})
endforeach()
# rosbag/bag.h includes pluginlib and class_loader, which Debian installs one directory deeper
# (/usr/include/<package>/<package>/...), as ROS 2 packages are laid out.
foreach(_marker IN ITEMS pluginlib/class_loader.hpp class_loader/class_loader.hpp
                        rcpputils/shared_library.hpp rcutils/shared_library.h
                        ament_index_cpp/get_resource.hpp)
  get_filename_component(_pkg ${_marker} DIRECTORY)
  find_path(DRAWERBENCH_ROS_INCLUDE_${_pkg} ${_marker} PATH_SUFFIXES ${_pkg})
  if(NOT DRAWERBENCH_ROS_INCLUDE_${_pkg})
    list(APPEND _drawerbench_ros_missing ${_marker})
  endif()
  list(APPEND _drawerbench_ros_includes ${DRAWERBENCH_ROS_INCLUDE_${_pkg}})
endforeach()
set(_drawerbench_ros_libs "")
foreach(_lib IN ITEMS roscpp rosbag_storage roscpp_serialization rostime rosconsole xmlrpcpp
                      cpp_common roslz4 console_bridge boost_filesystem boost_system
                      boost_thread boost_chrono)
  find_library(DRAWERBENCH_ROS_LIB_${_lib} ${_lib})
  if(NOT DRAWERBENCH_ROS_LIB_${_lib})
    list(APPEND _drawerbench_ros_missing lib${_lib})
  endif()
  list(APPEND _drawerbench_ros_libs ${DRAWERBENCH_ROS_LIB_${_lib}})
endforeach()
if(_drawerbench_ros_missing)
  set(_drawerbench_ros_default OFF)
else()
  set(_drawerbench_ros_default ON)
endif()
option(DRAWERBENCH_WITH_ROS "ROS 1 bag and topic camera sources (Debian's roscpp, rosbag_storage)"
       ${_drawerbench_ros_default})
if(DRAWERBENCH_WITH_ROS)
  if(_drawerbench_ros_missing)
    message(FATAL_ERROR "DRAWERBENCH_WITH_ROS is ON but ROS 1 is incomplete (missing: "
                        "${_drawerbench_ros_missing}): run packaging/install-deps.sh, or "
                        "configure with -DDRAWERBENCH_WITH_ROS=OFF")
  endif()
  list(REMOVE_DUPLICATES _drawerbench_ros_includes)
  # Imported, so its headers are system headers: our warnings never fire inside ROS's.
  add_library(DrawerBench::ros1 INTERFACE IMPORTED)
  set_target_properties(DrawerBench::ros1 PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${_drawerbench_ros_includes}"
    INTERFACE_LINK_LIBRARIES "${_drawerbench_ros_libs};Threads::Threads")
  message(STATUS "ROS 1 camera sources: on")
else()
  if(_drawerbench_ros_missing)
    message(STATUS "ROS 1 camera sources: off (missing: ${_drawerbench_ros_missing})")
  else()
    message(STATUS "ROS 1 camera sources: off (DRAWERBENCH_WITH_ROS=OFF)")
  endif()
endif()

# The GUI stack: Qt6 and VTK's non-Qt rendering modules (VTK renders in widgets/VtkView).
if(DRAWERBENCH_BUILD_GUI)
  find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets OpenGL Test)
  find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel CommonColor
                                         CommonTransforms FiltersSources FiltersCore
                                         InteractionStyle RenderingCore RenderingOpenGL2)
endif()
