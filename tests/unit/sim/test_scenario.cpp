#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/common/input_error.hpp"
#include "core/sim/scenario.hpp"

namespace drawerbench::sim {
namespace {

using nlohmann::json;

json minimal_drawer_scenario() {
  return json::parse(R"({
    "format": "drawerbench-scenario", "version": 1, "name": "t", "seed": 5,
    "robot": {"model": "ur5e"},
    "cabinets": [{"name": "c", "pose": {"translation": [0, -0.6, 0.5], "rpy_deg": [0, 0, -90]},
                  "size_m": [0.5, 0.6, 0.7],
                  "drawers": [{"name": "d", "width_m": 0.5, "height_m": 0.3}]}]
  })");
}

// The InputError's field path for a scenario that must be rejected.
std::string rejected_field(const json& doc) {
  try {
    scenario_from_json(doc, "test.json");
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "test.json");
    return e.field();
  }
  ADD_FAILURE() << "accepted: " << doc.dump();
  return {};
}

TEST(Scenario, BuiltinScenariosLoad) {
  const auto names = builtin_scenario_names();
  ASSERT_GE(names.size(), 3U);
  for (const auto& n : names) {
    const Scenario s = builtin_scenario(n);
    EXPECT_FALSE(s.cabinets.empty()) << n;
    EXPECT_TRUE(s.initial_q.has_value()) << n;
  }
  const Scenario t = builtin_scenario("thesis_two_drawers");
  EXPECT_EQ(t.robot.name, "ur5");
  ASSERT_EQ(t.cabinets[0].drawers.size(), 2U);
  EXPECT_EQ(t.cabinets[0].drawers[1].name, "lower");
  EXPECT_DOUBLE_EQ(t.tool.payload_kg, 3.2);
  const Scenario d = builtin_scenario("door_cabinet_e_series");
  ASSERT_EQ(d.cabinets[0].doors.size(), 1U);
  EXPECT_EQ(d.cabinets[0].doors[0].hinge, DoorSpec::Hinge::kLeft);
  EXPECT_THROW(builtin_scenario("no_such"), InputError);
}

TEST(Scenario, DefaultsFillWhatIsLeftOut) {
  const Scenario s = scenario_from_json(minimal_drawer_scenario(), "test.json");
  EXPECT_EQ(s.robot.name, "ur5e");
  EXPECT_EQ(s.seed, 5U);
  const DrawerSpec& d = s.cabinets[0].drawers[0];
  EXPECT_DOUBLE_EQ(d.front_thickness_m, 0.018);
  EXPECT_DOUBLE_EQ(d.handle.standoff_m, 0.035);
  EXPECT_FALSE(s.initial_q.has_value());
  EXPECT_NEAR(s.cabinets[0].pose.translation().y(), -0.6, 1e-12);
}

TEST(Scenario, InvalidFieldsNameTheirPath) {
  json j = minimal_drawer_scenario();
  j["cabinets"][0]["drawers"][0]["mass_kg"] = -1.0;
  EXPECT_EQ(rejected_field(j), "cabinets[0].drawers[0].mass_kg");

  j = minimal_drawer_scenario();
  j["cabinets"][0]["drawers"][0]["travel_m"] = 0.6;  // deeper than the cabinet
  EXPECT_EQ(rejected_field(j), "cabinets[0].drawers[0].travel_m");

  j = minimal_drawer_scenario();
  j["cabinets"][0]["drawers"][0]["colour"] = "red";
  EXPECT_EQ(rejected_field(j), "cabinets[0].drawers[0].colour");

  j = minimal_drawer_scenario();
  j["cabinets"][0]["drawers"][0]["handle"] = {{"offset_m", {0.3, 0.0}}};
  EXPECT_EQ(rejected_field(j), "cabinets[0].drawers[0].handle.offset_m");

  j = minimal_drawer_scenario();
  j["cabinets"][0]["drawers"][0]["center_m"] = {0.0, 0.3};  // off the cabinet's face
  EXPECT_EQ(rejected_field(j), "cabinets[0].drawers[0].center_m");

  j = minimal_drawer_scenario();
  j["cabinets"][0]["doors"] =
      json::array({{{"hinge", "top"}, {"width_m", 0.3}, {"height_m", 0.3}}});
  EXPECT_EQ(rejected_field(j), "cabinets[0].doors[0].hinge");

  j = minimal_drawer_scenario();
  j["cabinets"][0]["pose"] = {{"matrix", {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 2, 0}, {0, 0, 0, 1}}}};
  EXPECT_EQ(rejected_field(j).rfind("cabinets[0].pose", 0), 0U);

  j = minimal_drawer_scenario();
  j["robot"]["model"] = "ur10";
  EXPECT_EQ(rejected_field(j), "robot.model");

  j = minimal_drawer_scenario();
  j["robot"]["initial_q"] = {0, 0, 0, 0, 0, 7.0};
  EXPECT_EQ(rejected_field(j), "robot.initial_q[5]");

  j = minimal_drawer_scenario();
  j["safety"] = {{"force_limit_n", 1000.0}};
  EXPECT_EQ(rejected_field(j), "safety.force_limit_n");

  j = minimal_drawer_scenario();
  j["version"] = 2;
  EXPECT_EQ(rejected_field(j), "version");

  j = minimal_drawer_scenario();
  j["cabinets"][0]["drawers"].push_back(j["cabinets"][0]["drawers"][0]);  // same name twice
  EXPECT_EQ(rejected_field(j), "");
}

TEST(Scenario, RandomValuesFollowTheSeed) {
  json j = minimal_drawer_scenario();
  j["cabinets"][0]["drawers"][0]["mass_kg"] = {{"uniform", {1.0, 5.0}}};
  j["cabinets"][0]["drawers"][0]["coulomb_friction_n"] = {{"normal", {4.0, 1.0}}, {"min", 0.0}};
  const Scenario a = scenario_from_json(j, "test.json");
  const Scenario b = scenario_from_json(j, "test.json");
  const Scenario c = scenario_from_json(j, "test.json", 6);
  const DrawerSpec& da = a.cabinets[0].drawers[0];
  EXPECT_EQ(da.mass_kg, b.cabinets[0].drawers[0].mass_kg);
  EXPECT_EQ(da.coulomb_friction_n, b.cabinets[0].drawers[0].coulomb_friction_n);
  EXPECT_NE(da.mass_kg, c.cabinets[0].drawers[0].mass_kg);
  EXPECT_EQ(c.seed, 6U);
  EXPECT_GE(da.mass_kg, 1.0);
  EXPECT_LE(da.mass_kg, 5.0);
  // Over many seeds the draws cover the range.
  double lo = 10.0, hi = 0.0;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const double m = scenario_from_json(j, "test.json", seed).cabinets[0].drawers[0].mass_kg;
    lo = std::min(lo, m);
    hi = std::max(hi, m);
  }
  EXPECT_LT(lo, 1.2);
  EXPECT_GT(hi, 4.8);

  j["cabinets"][0]["drawers"][0]["mass_kg"] = {{"uniform", {5.0, 1.0}}};
  EXPECT_EQ(rejected_field(j), "cabinets[0].drawers[0].mass_kg.uniform");
  j["cabinets"][0]["drawers"][0]["mass_kg"] = {{"uniform", {1.0, 2.0}}, {"spread", 1}};
  EXPECT_EQ(rejected_field(j), "cabinets[0].drawers[0].mass_kg.spread");
}

TEST(Scenario, FilesAreReadWithTheirPathInErrors) {
  EXPECT_THROW(load_scenario("/nonexistent/scenario.json"), InputError);
  try {
    load_scenario(std::string(DRAWERBENCH_SOURCE_DIR) +
                  "/resources/scenarios/thesis_two_drawers.json");
  } catch (...) {
    ADD_FAILURE() << "the shipped scenario file does not load";
  }
}

}  // namespace
}  // namespace drawerbench::sim
