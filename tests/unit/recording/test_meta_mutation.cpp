// Deterministic mutation test of the demonstration loader (the seeded, always-run sibling of
// core/recording/fuzz_demonstration_meta.cpp): thousands of mutated meta.json files are written
// into a temporary directory and read; each must be accepted (and then be consistent) or be
// rejected with an InputError -- no other exception, no crash.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <typeinfo>
#include <vector>

#include "core/common/input_error.hpp"
#include "core/recording/demonstration.hpp"

namespace drawerbench::recording {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json valid_meta() {
  json frames = json::array();
  for (int i = 0; i < 3; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", i);
    frames.push_back({{"index", i},
                      {"timestamp_s", 0.1 * i},
                      {"color", std::string("color/") + name},
                      {"depth", std::string("depth/") + name},
                      {"labels", std::string("labels/") + name},
                      {"tcp_pose", {0.1, -0.4, 0.3, 2.2, -2.2, 0.0}},
                      {"joints", {0.0, -1.57, 1.57, -1.57, -1.57, 0.0}}});
  }
  return {{"format", "drawerbench-demonstration"},
          {"version", 1},
          {"source", "simulator"},
          {"scenario", "thesis two-drawer cabinet"},
          {"intrinsics",
           {{"width", 640},
            {"height", 480},
            {"fx", 600.0},
            {"fy", 600.0},
            {"cx", 320.0},
            {"cy", 240.0}}},
          {"depth_scale_m", 0.00025},
          {"depth_aligned_to_color", true},
          {"frames", frames}};
}

// Values that break readers: wrong types, extremes of every number kind, empty containers.
json nasty_value(std::mt19937_64& rng) {
  const std::vector<json> values = {nullptr,
                                    true,
                                    false,
                                    "",
                                    "x",
                                    "../../etc/passwd",
                                    0,
                                    -1,
                                    1,
                                    16384,
                                    16385,
                                    0.5,
                                    -0.0,
                                    1e308,
                                    -1e308,
                                    1e-320,
                                    std::numeric_limits<std::int64_t>::min(),
                                    std::numeric_limits<std::int64_t>::max(),
                                    std::numeric_limits<std::uint64_t>::max(),
                                    2147483648.0,
                                    -2147483649.0,
                                    1e300,
                                    json::array(),
                                    json::object(),
                                    json::array({1, 2, 3}),
                                    json::array({1, 2, 3, 4, 5, 6}),
                                    json::array({json::array({json::array()})}),
                                    json::object({{"index", 0}})};
  return values[std::uniform_int_distribution<std::size_t>(0, values.size() - 1)(rng)];
}

// A random node of the document (the root included) to mutate in place.
json* random_node(json& root, std::mt19937_64& rng) {
  json* node = &root;
  while (true) {
    if ((!node->is_object() && !node->is_array()) || node->empty()) return node;
    if (std::uniform_int_distribution<int>(0, 3)(rng) == 0) return node;  // stop here
    const std::size_t k = std::uniform_int_distribution<std::size_t>(0, node->size() - 1)(rng);
    if (node->is_array()) {
      node = &(*node)[k];
    } else {
      auto it = node->begin();
      std::advance(it, static_cast<std::ptrdiff_t>(k));
      node = &it.value();
    }
  }
}

void mutate_structure(json& doc, std::mt19937_64& rng) {
  json* node = random_node(doc, rng);
  switch (std::uniform_int_distribution<int>(0, 6)(rng)) {
    case 0:
    case 1:
      *node = nasty_value(rng);
      break;
    case 2:  // remove a member or element
      if (node->is_object() && !node->empty()) {
        auto it = node->begin();
        std::advance(it, std::uniform_int_distribution<std::ptrdiff_t>(
                             0, static_cast<std::ptrdiff_t>(node->size()) - 1)(rng));
        node->erase(it);
      } else if (node->is_array() && !node->empty()) {
        node->erase(std::uniform_int_distribution<std::size_t>(0, node->size() - 1)(rng));
      }
      break;
    case 3:  // an unknown or repeated member, an extra element
      if (node->is_object()) {
        (*node)[std::uniform_int_distribution<int>(0, 1)(rng) ? "extra" : "index"] =
            nasty_value(rng);
      } else if (node->is_array()) {
        node->push_back(node->empty() ? nasty_value(rng) : node->back());
      }
      break;
    case 4:  // numbers nudged: off by one, negated, scaled
      if (node->is_number()) {
        const double v = node->get<double>();
        const double choices[] = {v + 1, v - 1, -v, v * 1e6, v / 3.0, std::nextafter(v, 1e9)};
        *node = choices[std::uniform_int_distribution<int>(0, 5)(rng)];
      } else {
        *node = nasty_value(rng);
      }
      break;
    case 5:  // many frames (each a copy of the first, so indices repeat)
      if (doc.contains("frames") && doc["frames"].is_array() && !doc["frames"].empty()) {
        const json f = doc["frames"][0];
        for (int i = 0; i < 50; ++i) doc["frames"].push_back(f);
      }
      break;
    default:  // timestamps going backwards
      if (doc.contains("frames") && doc["frames"].is_array() && doc["frames"].size() > 1 &&
          doc["frames"][1].is_object()) {
        doc["frames"][1]["timestamp_s"] = -1.0;
      }
      break;
  }
}

std::string mutate_text(std::string text, std::mt19937_64& rng) {
  static const std::vector<std::string> tokens = {
      "{",    "}",    "[",     "]",   ",",        ":",       "\"",
      "\\",   "-",    "1e999", "NaN", "Infinity", "\\u0000", "\xff",
      "\xc3", "null", "0x10",  "01",  "1.",       ".5",      "9999999999999999999999",
      "//",   "\n"};
  const int edits = std::uniform_int_distribution<int>(1, 4)(rng);
  for (int e = 0; e < edits && !text.empty(); ++e) {
    const std::size_t pos = std::uniform_int_distribution<std::size_t>(0, text.size() - 1)(rng);
    switch (std::uniform_int_distribution<int>(0, 4)(rng)) {
      case 0:  // flip a bit
        text[pos] =
            static_cast<char>(text[pos] ^ (1 << std::uniform_int_distribution<int>(0, 7)(rng)));
        break;
      case 1:  // delete a range
        text.erase(pos, std::uniform_int_distribution<std::size_t>(1, 20)(rng));
        break;
      case 2:  // insert a token
        text.insert(pos,
                    tokens[std::uniform_int_distribution<std::size_t>(0, tokens.size() - 1)(rng)]);
        break;
      case 3:  // truncate
        text.resize(pos);
        break;
      default:  // a random byte
        text[pos] = static_cast<char>(std::uniform_int_distribution<int>(0, 255)(rng));
        break;
    }
  }
  return text;
}

// What an accepted meta.json must satisfy (docs/formats.md, "Demonstration").
void expect_consistent(const DemonstrationMeta& m, const std::string& text) {
  EXPECT_GE(m.intrinsics.width, 1) << text;
  EXPECT_LE(m.intrinsics.width, 16384) << text;
  EXPECT_GE(m.intrinsics.height, 1) << text;
  EXPECT_LE(m.intrinsics.height, 16384) << text;
  EXPECT_GT(m.intrinsics.fx, 0.0) << text;
  EXPECT_GT(m.intrinsics.fy, 0.0) << text;
  EXPECT_GT(m.depth_scale_m, 0.0) << text;
  EXPECT_TRUE(std::isfinite(m.depth_scale_m)) << text;
  for (std::size_t i = 0; i < m.frames.size(); ++i) {
    EXPECT_EQ(m.frames[i].index, static_cast<int>(i)) << text;
    if (i > 0) {
      EXPECT_GE(m.frames[i].timestamp_s, m.frames[i - 1].timestamp_s) << text;
    }
    for (double v : m.frames[i].tcp_pose) EXPECT_TRUE(std::isfinite(v)) << text;
    for (double v : m.frames[i].joints) EXPECT_TRUE(std::isfinite(v)) << text;
  }
}

TEST(DemonstrationMetaMutation, OnlyInputErrorComesOut) {
  const fs::path root =
      fs::temp_directory_path() / ("drawerbench_meta_mutation_" + std::to_string(::getpid()));
  fs::remove_all(root);
  constexpr int kCases = 3000;
  std::mt19937_64 rng(20240501);
  int accepted = 0, rejected = 0;
  for (int i = 0; i < kCases; ++i) {
    json doc = valid_meta();
    std::string text;
    if (i % 5 < 3) {  // 60 %: structural mutations (1..3), then pretty or compact text
      const int n = std::uniform_int_distribution<int>(1, 3)(rng);
      for (int k = 0; k < n; ++k) mutate_structure(doc, rng);
      text = doc.dump(i % 2 ? 2 : -1);
    } else {  // 40 %: byte-level mutations of the valid text
      text = mutate_text(doc.dump(2), rng);
    }
    const fs::path dir = root / std::to_string(i);
    fs::create_directories(dir);
    std::ofstream(dir / "meta.json", std::ios::binary) << text;
    try {
      const DemonstrationMeta m = read_demonstration_meta(dir);
      ++accepted;
      expect_consistent(m, text);
    } catch (const InputError& e) {
      ++rejected;
      // The message names the file it came from.
      EXPECT_NE(std::string(e.what()).find("meta.json"), std::string::npos) << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "case " << i << ": " << typeid(e).name() << ": " << e.what() << "\n" << text;
    }
  }
  fs::remove_all(root);
  // Both outcomes must be exercised, or the mutations are too weak (or too strong).
  EXPECT_GT(accepted, kCases / 50) << "accepted " << accepted;
  EXPECT_GT(rejected, kCases / 2) << "rejected " << rejected;
  std::cout << "accepted " << accepted << ", rejected " << rejected << " of " << kCases << "\n";
}

// The unmutated document is accepted: the mutations start from a valid file.
TEST(DemonstrationMetaMutation, TheSeedDocumentIsValid) {
  const fs::path dir =
      fs::temp_directory_path() / ("drawerbench_meta_seed_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "meta.json") << valid_meta().dump(2);
  const DemonstrationMeta m = read_demonstration_meta(dir);
  fs::remove_all(dir);
  EXPECT_EQ(m.frames.size(), 3u);
  EXPECT_EQ(m.intrinsics.width, 640);
  EXPECT_DOUBLE_EQ(m.frames[2].timestamp_s, 0.2);
}

}  // namespace
}  // namespace drawerbench::recording
