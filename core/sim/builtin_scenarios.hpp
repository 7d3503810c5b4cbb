#pragma once

#include <string_view>
#include <vector>

namespace drawerbench::sim::detail {

struct BuiltinScenarioText {
  std::string_view name;
  std::string_view text;
};

// The JSON of every file in resources/scenarios/, compiled in (generated source).
const std::vector<BuiltinScenarioText>& builtin_scenario_texts();

}  // namespace drawerbench::sim::detail
