# core/calibration: boards, intrinsics, hand-eye, calibration files (OpenCV aruco/calib3d, Ceres).
find_package(Ceres REQUIRED)
find_package(ZLIB REQUIRED)
find_package(OpenCV 4.5 REQUIRED COMPONENTS core imgproc imgcodecs calib3d aruco)

set(calibration_board_sources board.cpp detection.cpp camera_model.cpp intrinsics.cpp)
set(calibration_hand_eye_sources hand_eye.cpp)
set(calibration_file_sources calibration_file.cpp)
set(calibration_collection_sources viewpoints.cpp collection.cpp)

drawerbench_module(calibration
  SOURCES ${calibration_board_sources} ${calibration_hand_eye_sources} ${calibration_file_sources}
          ${calibration_collection_sources}
  PUBLIC_DEPS DrawerBench::kinematics DrawerBench::geometry DrawerBench::common Eigen3::Eigen
              nlohmann_json::nlohmann_json
  PRIVATE_DEPS ${OpenCV_LIBS} Ceres::ceres ZLIB::ZLIB)
