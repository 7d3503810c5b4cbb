drawerbench_module(recording
  SOURCES demonstration.cpp
  PUBLIC_DEPS DrawerBench::common Eigen3::Eigen
  PRIVATE_DEPS opencv_core opencv_imgcodecs opencv_imgproc)
