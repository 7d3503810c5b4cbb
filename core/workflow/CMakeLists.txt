# core/workflow: the operator workflow and the workspace it records into (SQLite).
find_package(SQLite3 REQUIRED)
set(workflow_workspace_sources workspace.cpp)

drawerbench_module(workflow
  SOURCES ${workflow_workspace_sources}
  PUBLIC_DEPS DrawerBench::common
  PRIVATE_DEPS SQLite::SQLite3)
