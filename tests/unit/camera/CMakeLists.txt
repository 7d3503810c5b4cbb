# core/camera: the sources without ROS (always built) ...
drawerbench_test(test_camera
  SOURCES test_association.cpp test_tum_source.cpp test_record.cpp test_registration.cpp
  LIBS DrawerBench::camera DrawerBench::recording opencv_core opencv_imgcodecs)

# ... and with ROS 1 (DRAWERBENCH_WITH_ROS): bags written here with rosbag_storage, and live
# topics through a real rosmaster from Debian's packages (skipped when rosmaster is missing).
# C++17 for the same reason as core/camera's ROS sources (ROS 1 message headers).
if(DRAWERBENCH_WITH_ROS)
  add_executable(camera_test_publisher camera_test_publisher.cpp)
  set_target_properties(camera_test_publisher PROPERTIES CXX_STANDARD 17)
  target_link_libraries(camera_test_publisher PRIVATE DrawerBench::ros1 drawerbench_warnings)

  drawerbench_test(test_camera_ros
    SOURCES test_bag_source.cpp test_ros_topic_source.cpp
    LIBS DrawerBench::camera DrawerBench::recording DrawerBench::ros1 opencv_core
         opencv_imgcodecs)
  set_target_properties(test_camera_ros PROPERTIES CXX_STANDARD 17)
  add_dependencies(test_camera_ros camera_test_publisher)
  target_compile_definitions(test_camera_ros PRIVATE
    DRAWERBENCH_CAMERA_TEST_PUBLISHER="$<TARGET_FILE:camera_test_publisher>")
endif()
