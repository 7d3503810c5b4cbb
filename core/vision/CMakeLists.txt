# core/vision: the drawer/door detector and its evaluation. PCL is used only by the baseline in
# baseline/ (its own target), so PCL headers stay out of everything else.
set(vision_detector_sources depth_sequence.cpp detector.cpp dark_front.cpp state_estimation.cpp ply_export.cpp
                            model_json.cpp)
set(vision_eval_sources evaluation.cpp)

drawerbench_module(vision
  SOURCES ${vision_detector_sources} ${vision_eval_sources}
  PUBLIC_DEPS DrawerBench::recording DrawerBench::common Eigen3::Eigen nlohmann_json::nlohmann_json)

add_subdirectory(baseline)
