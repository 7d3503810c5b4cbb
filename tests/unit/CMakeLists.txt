drawerbench_test(test_common SOURCES common/test_json_fields.cpp common/test_statistics.cpp
  LIBS DrawerBench::common)
drawerbench_test(test_geometry
  SOURCES geometry/test_rotation.cpp geometry/test_pose_ops.cpp geometry/test_pose_json.cpp
          geometry/test_frames.cpp
  LIBS DrawerBench::geometry)
drawerbench_test(test_kinematics
  SOURCES kinematics/test_robot_model.cpp kinematics/test_forward_kinematics.cpp
          kinematics/test_inverse_kinematics.cpp
  LIBS DrawerBench::kinematics)
drawerbench_test(test_planning
  SOURCES planning/test_tcp_to_gripper.cpp planning/test_drawer_frame.cpp
          planning/test_grasp_and_waypoints.cpp planning/test_trial_plan.cpp
          planning/test_door_plan.cpp planning/test_viewpoint.cpp
  LIBS DrawerBench::planning)
drawerbench_test(test_robot
  SOURCES robot/test_urscript.cpp robot/test_drawer_program.cpp robot/test_rtde_protocol.cpp robot/test_primary_protocol.cpp
  LIBS DrawerBench::robot DrawerBench::planning)
drawerbench_test(test_sim
  SOURCES sim/test_scenario.cpp sim/test_cell.cpp sim/test_force_mode.cpp sim/test_cell_trials.cpp sim/test_urscript_parser.cpp sim/test_urscript_interpreter.cpp sim/test_sim_controller.cpp sim/test_rtde_server.cpp sim/test_dashboard_server.cpp sim/test_primary_server.cpp
  LIBS DrawerBench::sim DrawerBench::robot DrawerBench::planning)
drawerbench_test(test_sim_devices
  SOURCES sim_devices/test_robotiq_gripper.cpp sim_devices/test_robotiq_modbus_server.cpp
          sim_devices/test_ft_stream_server.cpp
  LIBS DrawerBench::simdevices)
drawerbench_test(test_render SOURCES render/test_render.cpp render/test_urdf.cpp LIBS DrawerBench::simrender)
drawerbench_test(test_recording
  SOURCES recording/test_demonstration.cpp recording/test_dataset.cpp recording/test_boards.cpp
  LIBS DrawerBench::recording DrawerBench::sim opencv_core opencv_imgproc opencv_aruco)
drawerbench_test(test_robot_devices
  SOURCES robot/test_ft300_protocol.cpp robot/test_robotiq_gripper_client.cpp
          robot/test_ft_sources.cpp
  LIBS DrawerBench::robot DrawerBench::simdevices)
drawerbench_test(test_robot_clients
  SOURCES robot_clients/test_rtde_client.cpp robot_clients/test_primary_client.cpp
  LIBS DrawerBench::robot DrawerBench::sim)
drawerbench_test(test_robot_dashboard_log SOURCES robot/test_dashboard_client.cpp robot/test_force_log.cpp LIBS DrawerBench::robot DrawerBench::sim)
drawerbench_test(test_vision_eval SOURCES vision/test_evaluation.cpp
  LIBS DrawerBench::vision DrawerBench::sim)
drawerbench_test(test_recording_meta_mutation SOURCES recording/test_meta_mutation.cpp
  LIBS DrawerBench::recording)
drawerbench_test(test_vision_detector SOURCES vision/test_detector.cpp
  LIBS DrawerBench::vision DrawerBench::sim DrawerBench::geometry)
drawerbench_test(test_calibration
  SOURCES calibration/test_hand_eye.cpp calibration/test_board_and_files.cpp
  LIBS DrawerBench::calibration DrawerBench::workflow)
drawerbench_test(test_workflow SOURCES workflow/test_trial_setup.cpp workflow/test_door_runner.cpp
          workflow/test_second_look.cpp
  LIBS DrawerBench::workflow DrawerBench::sim)
add_subdirectory(camera)
# app/session: the simulated wrist camera as a camera source, capture poses from RTDE.
drawerbench_test(test_session SOURCES session/test_camera_sources.cpp session/test_ur_ports.cpp
  LIBS DrawerBench::session DrawerBench::camera DrawerBench::vision)
