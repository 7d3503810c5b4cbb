// The demonstration format (write, read back, errors) and the simulator's demonstrations with
// their ground truth.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/common/input_error.hpp"
#include "core/recording/demonstration.hpp"
#include "core/sim/sim_camera.hpp"
#include "tests/support/scratch_dir.hpp"

namespace drawerbench {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = drawerbench::test::scratch_root("demo_test_") / name;
  fs::remove_all(d);
  return d;
}

recording::DemonstrationMeta small_meta() {
  recording::DemonstrationMeta m;
  m.intrinsics = {8, 6, 10.0, 10.0, 4.0, 3.0};
  m.scenario = "test";
  return m;
}

recording::Frame small_frame(int seed) {
  recording::Frame f;
  f.width = 8;
  f.height = 6;
  for (int i = 0; i < 48; ++i) {
    f.rgb.push_back(static_cast<std::uint8_t>(seed + i));
    f.rgb.push_back(static_cast<std::uint8_t>(2 * i));
    f.rgb.push_back(static_cast<std::uint8_t>(255 - i));
    f.depth.push_back(static_cast<std::uint16_t>(1000 * seed + 37 * i));
    f.labels.push_back(static_cast<std::uint16_t>(i % 5));
  }
  return f;
}

TEST(Demonstration, RoundTrips) {
  const fs::path dir = fresh_dir("roundtrip");
  {
    recording::DemonstrationWriter w(dir, small_meta());
    w.add(small_frame(1), 0.0, {0.1, 0.2, 0.3, 0.0, 3.14, 0.0}, {0, -1.57, 1.57, -1.57, -1.57, 0});
    w.add(small_frame(2), 0.1, {0.1, 0.2, 0.3, 0.0, 3.14, 0.0}, {0, -1.57, 1.57, -1.57, -1.57, 0});
  }
  const auto meta = recording::read_demonstration_meta(dir);
  ASSERT_EQ(meta.frames.size(), 2U);
  EXPECT_EQ(meta.scenario, "test");
  EXPECT_DOUBLE_EQ(meta.frames[1].timestamp_s, 0.1);
  EXPECT_DOUBLE_EQ(meta.frames[0].tcp_pose[4], 3.14);
  for (int i = 0; i < 2; ++i) {
    const auto f = recording::read_frame(dir, meta, i);
    const auto g = small_frame(i + 1);
    EXPECT_EQ(f.rgb, g.rgb);
    EXPECT_EQ(f.depth, g.depth);
    EXPECT_EQ(f.labels, g.labels);
  }
  // A second recording into the same directory is refused (nothing is overwritten).
  EXPECT_THROW(recording::DemonstrationWriter(dir, small_meta()), InputError);
  fs::remove_all(dir);
}

TEST(Demonstration, BrokenRecordingsNameTheFileAndField) {
  const fs::path dir = fresh_dir("broken");
  {
    recording::DemonstrationWriter w(dir, small_meta());
    w.add(small_frame(1), 0.0, {}, {});
  }
  // A missing image names its file.
  fs::remove(dir / "depth" / "000000.png");
  const auto meta = recording::read_demonstration_meta(dir);
  try {
    recording::read_frame(dir, meta, 0);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(e.source().find("000000.png"), std::string::npos) << e.what();
  }
  // A bad field in meta.json names its path.
  auto j = nlohmann::json::parse(std::ifstream(dir / "meta.json"));
  j["intrinsics"]["fx"] = -3.0;
  std::ofstream(dir / "meta.json") << j.dump();
  try {
    recording::read_demonstration_meta(dir);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "intrinsics.fx");
  }
  j["intrinsics"]["fx"] = 10.0;
  j["frames"][0]["tcp_pose"] = {1, 2, 3};
  std::ofstream(dir / "meta.json") << j.dump();
  try {
    recording::read_demonstration_meta(dir);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "frames[0].tcp_pose");
  }
  fs::remove_all(dir);
}

// A simulated demonstration: the labelled front pixels lie on the ground-truth front, the
// states follow the opening, the demonstrator's arm is visible.
TEST(SimDemonstration, GroundTruthAgreesWithTheRenderedLabels) {
  const fs::path dir = fresh_dir("sim");
  const sim::Scenario s = sim::builtin_scenario("thesis_two_drawers");
  sim::DemoOptions o;
  o.part = "cabinet/lower";
  o.frames = 12;
  o.camera.depth.enabled = false;  // exact depth
  o.camera.colour.enabled = false;
  const auto gt = nlohmann::json::parse(sim::write_demonstration(s, o, dir));
  EXPECT_EQ(gt["class"], "drawer");
  const auto meta = recording::read_demonstration_meta(dir);
  ASSERT_EQ(meta.frames.size(), 12U);
  ASSERT_EQ(gt["states_m"].size(), 12U);
  EXPECT_DOUBLE_EQ(gt["states_m"][0].get<double>(), 0.0);
  EXPECT_NEAR(gt["states_m"][11].get<double>(), 0.25, 1e-6);
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = gt["T_C_A"][r][c].get<double>();
  }
  const Eigen::Isometry3d T_A_C(m.inverse());
  std::uint16_t front = 0, human = 0;
  for (const auto& l : gt["labels"]) {
    if (l["name"] == "cabinet/lower front") front = l["id"].get<std::uint16_t>();
    if (l["name"] == "human arm") human = l["id"].get<std::uint16_t>();
  }
  ASSERT_GT(front, 0);
  ASSERT_EQ(human, sim::kHumanLabel);
  const auto f0 = recording::read_frame(dir, meta, 0);
  const auto& k = meta.intrinsics;
  int on_front = 0, on_face = 0;
  for (int v = 0; v < k.height; v += 3) {
    for (int u = 0; u < k.width; u += 3) {
      const std::size_t p = static_cast<std::size_t>(v * k.width + u);
      if (f0.labels[p] != front || f0.depth[p] == 0) continue;
      const double z = f0.depth[p] * meta.depth_scale_m;
      const Eigen::Vector3d c((u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z);
      const Eigen::Vector3d a = T_A_C * c;
      // On the front board: its outer face (x = 0) or, seen from above, its top edge.
      EXPECT_GE(a.x(), -0.001);
      EXPECT_LE(a.x(), 0.018 + 0.001);
      EXPECT_LE(std::abs(a.y()), gt["width_m"].get<double>() / 2 + 0.002);
      EXPECT_LE(std::abs(a.z()), gt["height_m"].get<double>() / 2 + 0.002);
      if (std::abs(a.x()) < 0.001) ++on_face;
      ++on_front;
    }
  }
  EXPECT_GT(on_front, 500);
  EXPECT_GT(on_face, on_front * 9 / 10);
  int arm_pixels = 0;
  for (int i = 0; i < 12; ++i) {
    const auto f = recording::read_frame(dir, meta, i);
    arm_pixels += static_cast<int>(std::count(f.labels.begin(), f.labels.end(), human));
  }
  EXPECT_GT(arm_pixels, 1000);
  // The handle's centre is in front of the front (towards the camera), inside it laterally.
  const Eigen::Vector3d h(gt["handle_C"][0].get<double>(), gt["handle_C"][1].get<double>(),
                          gt["handle_C"][2].get<double>());
  EXPECT_NEAR((T_A_C * h).x(), -0.035, 1e-9);
  fs::remove_all(dir);
}

TEST(SimDemonstration, DoorsHaveAHingeAndAngles) {
  const fs::path dir = fresh_dir("door");
  sim::DemoOptions o;
  o.part = "cabinet/door";
  o.frames = 6;
  o.opening = 0.8;
  const auto scenario = sim::builtin_scenario("door_cabinet_e_series");
  const auto gt = nlohmann::json::parse(sim::write_demonstration(scenario, o, dir));
  EXPECT_EQ(gt["class"], "door");
  ASSERT_TRUE(gt.contains("states_rad"));
  EXPECT_TRUE(gt.contains("hinge_axis_C"));
  EXPECT_NEAR(gt["states_rad"][5].get<double>(), 0.8, 1e-6);
  // demonstration_truth: the same ground truth without rendering (the campaign's reach check).
  EXPECT_EQ(nlohmann::json::parse(sim::demonstration_truth(scenario, o)), gt);
  o.part = "cabinet/attic";
  EXPECT_THROW(sim::demonstration_truth(scenario, o), InputError);
  fs::remove_all(dir);
}

TEST(SimDemonstration, BadOptionsAreInputErrors) {
  sim::DemoOptions o;
  o.part = "cabinet/attic";
  EXPECT_THROW(
      sim::write_demonstration(sim::builtin_scenario("thesis_two_drawers"), o, fresh_dir("bad")),
      InputError);
  o.part.clear();
  o.frames = 1;
  EXPECT_THROW(
      sim::write_demonstration(sim::builtin_scenario("thesis_two_drawers"), o, fresh_dir("bad2")),
      InputError);
}

}  // namespace
}  // namespace drawerbench
