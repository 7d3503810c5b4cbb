#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "core/common/input_error.hpp"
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
