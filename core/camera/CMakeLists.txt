drawerbench_module(camera
  SOURCES camera_source.cpp association.cpp demonstration_source.cpp tum_source.cpp
          source_factory.cpp registration.cpp
  PUBLIC_DEPS DrawerBench::recording DrawerBench::common
  PRIVATE_DEPS opencv_core opencv_imgcodecs opencv_imgproc)

# The ROS 1 sources (bag files, live topics) exist only with DRAWERBENCH_WITH_ROS
# (cmake/DrawerBenchDependencies.cmake). ROS 1's generated message headers use
# std::allocator<void>::rebind, which C++20 removed, so these files are compiled as C++17 in an
# object library of their own and linked into drawerbench_camera; their headers and the headers
# they include from core/ stay C++17.
if(DRAWERBENCH_WITH_ROS)
  add_library(drawerbench_camera_ros OBJECT ros_conversion.cpp bag_source.cpp
                                            ros_topic_source.cpp)
  set_target_properties(drawerbench_camera_ros PROPERTIES CXX_STANDARD 17
                                                          POSITION_INDEPENDENT_CODE ON)
  target_include_directories(drawerbench_camera_ros PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(drawerbench_camera_ros PRIVATE DrawerBench::ros1 DrawerBench::recording
                                                       opencv_core opencv_imgcodecs
                                                       drawerbench_warnings)
  target_sources(drawerbench_camera PRIVATE $<TARGET_OBJECTS:drawerbench_camera_ros>)
  target_link_libraries(drawerbench_camera PRIVATE DrawerBench::ros1)
  target_compile_definitions(drawerbench_camera PUBLIC DRAWERBENCH_WITH_ROS=1)
else()
  target_compile_definitions(drawerbench_camera PUBLIC DRAWERBENCH_WITH_ROS=0)
endif()
