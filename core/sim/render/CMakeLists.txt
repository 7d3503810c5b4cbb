# simrender: the simulated RGB-D camera (Embree ray casting, the L515's sensor model, meshes).
find_package(embree 3 REQUIRED)
find_package(urdfdom REQUIRED)
drawerbench_module(simrender
  SOURCES mesh.cpp boards.cpp raycaster.cpp sensor_model.cpp urdf_model.cpp
  PUBLIC_DEPS DrawerBench::common Eigen3::Eigen Threads::Threads
  PRIVATE_DEPS embree opencv_core opencv_aruco)
target_include_directories(drawerbench_simrender SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(drawerbench_simrender PRIVATE ${urdfdom_LIBRARIES})
