# core/workflow: the operator workflow and the workspace it records into (SQLite).
find_package(SQLite3 REQUIRED)
set(workflow_workspace_sources workspace.cpp)
set(workflow_planning_sources trial_setup.cpp second_look.cpp)
set(workflow_execution_sources trial_runner.cpp)

drawerbench_module(workflow
  SOURCES ${workflow_workspace_sources} ${workflow_planning_sources} ${workflow_execution_sources}
  PUBLIC_DEPS DrawerBench::robot DrawerBench::planning DrawerBench::calibration DrawerBench::vision DrawerBench::common
  PRIVATE_DEPS SQLite::SQLite3)
