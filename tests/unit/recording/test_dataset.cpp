#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "core/common/input_error.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "core/recording/demonstration.hpp"
#include "core/sim/dataset.hpp"

namespace drawerbench::sim {
namespace {

TEST(Dataset, SamplesCoverTheConditionsAndFollowTheSeed) {
  std::map<std::string, int> views;
  int dark = 0, low = 0, clutter = 0, distractor = 0, doors = 0, several = 0;
  for (int i = 0; i < 120; ++i) {
    const DatasetSample s = generate_sample("mixed", 11, i);
    ++views[s.view];
    dark += s.dark_front;
    low += s.low_light;
    clutter += s.clutter;
    distractor += s.distractor;
    doors += s.door;
    several += s.fronts > 1;
    EXPECT_GE(s.distance_m, 0.5);
    EXPECT_LE(s.distance_m, 1.5);
    EXPECT_LE(std::abs(s.azimuth_deg), 60.0);
    ASSERT_TRUE(s.demo.q.has_value());
  }
  for (const char* v : {"front", "left", "right", "above", "below"}) {
    EXPECT_GE(views[v], 5) << v;
  }
  EXPECT_GT(dark, 5);
  EXPECT_GT(low, 5);
  EXPECT_GT(clutter, 5);
  EXPECT_GT(distractor, 5);
  EXPECT_GT(doors, 5);
  EXPECT_GT(several, 30);
  const DatasetSample a = generate_sample("hard", 5, 7), b = generate_sample("hard", 5, 7);
  EXPECT_EQ(a.view, b.view);
  EXPECT_EQ(a.distance_m, b.distance_m);
  EXPECT_EQ(a.demo.part, b.demo.part);
  EXPECT_NE(generate_sample("hard", 6, 7).distance_m, a.distance_m);
  EXPECT_THROW(generate_sample("nonsense", 1, 0), InputError);
}

TEST(Dataset, WritesDemonstrationsWithAnIndexAndTheMovingPartInView) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("dataset_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  ASSERT_EQ(write_dataset(dir, "thesis", 2, 4, 4), 2);
  const auto index = nlohmann::json::parse(std::ifstream(dir / "index.json"));
  ASSERT_EQ(index["samples"].size(), 2U);
  for (const auto& s : index["samples"]) {
    const auto sub = dir / s["dir"].get<std::string>();
    const auto meta = recording::read_demonstration_meta(sub);
    EXPECT_EQ(meta.frames.size(), 4U);
    const auto gt = nlohmann::json::parse(std::ifstream(sub / "ground_truth.json"));
    std::uint16_t front = 0;
    for (const auto& l : gt["labels"]) {
      if (l["name"] == s["part"].get<std::string>() + " front")
        front = l["id"].get<std::uint16_t>();
    }
    ASSERT_GT(front, 0);
    const auto f = recording::read_frame(sub, meta, 0);
    EXPECT_GT(std::count(f.labels.begin(), f.labels.end(), front), 5000) << s.dump();
  }
  // A second dataset into the same directory is refused.
  EXPECT_THROW(write_dataset(dir, "thesis", 1, 4, 4), InputError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace drawerbench::sim

namespace drawerbench::sim {
namespace {

// A demonstration of a URDF model's drawer (a prismatic joint): the front is the moving link's
// outward face, the states follow the joint.
TEST(SimDemonstration, UrdfDrawersCanBeDemonstrated) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("urdf_demo_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "mobility.urdf") << R"(<?xml version="1.0"?>
<robot name="cabinet">
  <link name="base"/>
  <link name="link_0"><visual><origin xyz="0 0 -0.3"/><geometry><box size="0.6 0.6 0.6"/></geometry></visual></link>
  <link name="link_1"><visual><geometry><box size="0.4 0.2 0.02"/></geometry></visual></link>
  <joint name="joint_0" type="fixed"><parent link="base"/><child link="link_0"/></joint>
  <joint name="joint_1" type="prismatic"><parent link="link_0"/><child link="link_1"/>
    <origin xyz="0 0 0.01"/><axis xyz="0 0 1"/><limit lower="0" upper="0.3"/></joint>
</robot>
)";
  Scenario s = empty_scenario();
  const kinematics::Joints home{0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0};
  s.initial_q = home;
  const Eigen::Isometry3d T_B_C =
      kinematics::forward_kinematics(s.robot, home) * s.tool.camera_mount;
  ModelSpec m;
  m.name = "cab";
  m.urdf = dir / "mobility.urdf";
  m.pose =
      T_B_C * Eigen::Translation3d(0.0, 0.0, 0.9) *
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());  // the drawer opens towards the camera
  s.models.push_back(m);
  DemoOptions o;
  o.part = "cab/joint_1";
  o.frames = 6;
  o.opening = 0.2;
  o.camera.depth.enabled = false;
  const auto gt = nlohmann::json::parse(write_demonstration(s, o, dir / "demo"));
  EXPECT_EQ(gt["class"], "drawer");
  EXPECT_NEAR(gt["states_m"][5].get<double>(), 0.2, 1e-9);
  EXPECT_NEAR(gt["width_m"].get<double>() * gt["height_m"].get<double>(), 0.4 * 0.2, 1e-6);
  // x_A (into the cabinet) points away from the camera; the front is 0.9 - 0.02 m away.
  EXPECT_GT(gt["T_C_A"][2][0].get<double>(), 0.99);
  EXPECT_NEAR(gt["T_C_A"][2][3].get<double>(), 0.88, 1e-3);
  const auto meta = recording::read_demonstration_meta(dir / "demo");
  const auto first = recording::read_frame(dir / "demo", meta, 0);
  const auto last = recording::read_frame(dir / "demo", meta, 5);
  std::uint16_t front = 0;
  for (const auto& l : gt["labels"]) {
    if (l["name"] == "cab/link_1") front = l["id"].get<std::uint16_t>();
  }
  ASSERT_GT(front, 0);
  int both = 0;
  for (std::size_t p = 0; p < first.labels.size(); p += 7) {
    if (first.labels[p] != front || last.labels[p] != front) continue;  // the hand covers some
    EXPECT_NEAR(first.depth[p] * meta.depth_scale_m, 0.88, 0.002);
    EXPECT_NEAR(last.depth[p] * meta.depth_scale_m, 0.68, 0.002);  // opened 0.2 m
    ++both;
  }
  EXPECT_GT(both, 100);
  o.part = "cab/joint_0";  // fixed: not a drawer
  EXPECT_THROW(write_demonstration(s, o, dir / "demo2"), InputError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace drawerbench::sim
