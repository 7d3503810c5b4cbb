// Calibration boards rendered by the simulated camera are detected by OpenCV like printed ones.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/common/input_error.hpp"
#include "core/sim/sim_camera.hpp"

namespace drawerbench::sim {
namespace {

TEST(Boards, ARenderedCharucoBoardIsDetected) {
  Scenario s = empty_scenario();
  BoardSpec b;
  b.name = "charuco";
  b.squares_x = 5;
  b.squares_y = 7;
  b.square_m = 0.04;
  b.marker_m = 0.03;
  // 0.55 m in front of a camera at the base frame's origin looking along +x_B, slightly turned.
  Eigen::Isometry3d T_B_C = Eigen::Isometry3d::Identity();
  T_B_C.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // z_C = +x_B, x_C = -y_B, y_C = -z_B
  T_B_C.translation() = Eigen::Vector3d(0.0, 0.0, 0.5);
  b.pose = T_B_C * Eigen::Translation3d(0.0, 0.0, 0.55) *
           Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
           Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY());
  s.boards.push_back(b);
  SimCell cell(s);
  CameraOptions o;
  o.depth.enabled = false;
  o.colour.enabled = false;
  SimCamera camera(o);
  camera.set_scene(cell);
  std::mt19937_64 rng(1);
  const auto frame = camera.capture(T_B_C, rng);
  ASSERT_TRUE(frame);
  cv::Mat rgb(frame->height, frame->width, CV_8UC3, const_cast<std::uint8_t*>(frame->rgb.data()));
  cv::Mat gray;
  cv::cvtColor(rgb, gray, cv::COLOR_RGB2GRAY);
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(gray, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_5X5_100),
                           corners, ids);
  // A 5 x 7 ChArUco board has 17 markers with ids 0..16.
  EXPECT_GE(ids.size(), 15U);
  for (int id : ids) {
    EXPECT_GE(id, 0);
    EXPECT_LE(id, 16);
  }
  // The board's pixels carry its label and lie at the right depth.
  std::uint32_t label = 0;
  for (const auto& l : camera.labels()) {
    if (l.name == "charuco") label = l.id;
  }
  ASSERT_GT(label, 0U);
  EXPECT_EQ(frame->label[240 * 640 + 320], label);
  EXPECT_NEAR(frame->depth[240 * 640 + 320] * frame->depth_scale_m, 0.55, 0.01);
}

TEST(Boards, BadBoardsAreRejected) {
  EXPECT_THROW(render::charuco_texture(5, 7, 0.04, 0.05, "DICT_5X5_100"), std::invalid_argument);
  EXPECT_THROW(render::charuco_texture(5, 7, 0.04, 0.03, "DICT_9X9"), std::invalid_argument);
  EXPECT_THROW(render::chessboard_texture(1, 7), std::invalid_argument);
  nlohmann::json j = nlohmann::json::parse(
      R"({"boards": [{"type": "charuco", "square_m": 0.03, "marker_m": 0.04,
                      "pose": {"ur_pose": [0, 0, 0, 0, 0, 0]}}]})");
  try {
    scenario_from_json(j, "b.json");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "boards[0].marker_m");
  }
  j["boards"][0]["type"] = "aprilgrid";
  try {
    scenario_from_json(j, "b.json");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "boards[0].type");
  }
}

}  // namespace
}  // namespace drawerbench::sim

namespace drawerbench::sim {
namespace {

TEST(SceneMeshes, ObjMeshesFromTheScenarioAreRendered) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("mesh_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  // A 0.4 m square facing -x at x = 0.8 (in front of a camera looking along +x).
  std::ofstream(dir / "square.obj")
      << "v 0 -0.2 -0.2\nv 0 0.2 -0.2\nv 0 0.2 0.2\nv 0 -0.2 0.2\nf 1 2 3 4\n";
  std::ofstream(dir / "scene.json") << R"({"meshes": [{"name": "square", "obj": "square.obj",
      "pose": {"translation": [0.8, 0, 0.5], "rpy_deg": [0, 0, 0]}, "color": [1, 0, 0]}]})";
  const Scenario s = load_scenario(dir / "scene.json");
  SimCell cell(s);
  CameraOptions o;
  o.depth.enabled = false;
  o.colour.enabled = false;
  SimCamera camera(o);
  camera.set_scene(cell);
  Eigen::Isometry3d T_B_C = Eigen::Isometry3d::Identity();
  T_B_C.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T_B_C.translation() = Eigen::Vector3d(0.0, 0.0, 0.5);
  std::mt19937_64 rng(1);
  const auto f = camera.capture(T_B_C, rng);
  ASSERT_TRUE(f);
  const std::size_t centre = 240 * 640 + 320;
  EXPECT_NEAR(f->depth[centre] * f->depth_scale_m, 0.8, 0.001);
  EXPECT_GT(f->rgb[3 * centre], 200);  // red
  EXPECT_LT(f->rgb[3 * centre + 1], 30);
  std::ofstream(dir / "bad.json")
      << R"({"meshes": [{"obj": "nothere.obj", "pose": {"ur_pose": [0,0,0,0,0,0]}}]})";
  try {
    load_scenario(dir / "bad.json");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "meshes[0].obj");
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace drawerbench::sim
