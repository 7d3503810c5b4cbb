drawerbench_module(planning
  SOURCES tcp_to_gripper.cpp drawer_frame.cpp grasp.cpp opening_trajectory.cpp trial_plan.cpp viewpoint.cpp
  PUBLIC_DEPS DrawerBench::geometry DrawerBench::kinematics)
