# Core libraries: no Qt here. Dependency direction is downwards only:
# sim -> planning, robot -> kinematics -> geometry -> common (nothing in core uses sim).
add_subdirectory(common)
add_subdirectory(geometry)
add_subdirectory(kinematics)
add_subdirectory(planning)
add_subdirectory(robot)
add_subdirectory(recording)
add_subdirectory(camera)
add_subdirectory(vision)
add_subdirectory(calibration)
add_subdirectory(workflow)
add_subdirectory(sim)
