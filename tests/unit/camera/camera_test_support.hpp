#pragma once

// Shared by the camera tests (C++17: the ROS tests include it too).

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/common/input_error.hpp"

namespace drawerbench::camera::test {

namespace fs = std::filesystem;

// This process's scratch directory, removed when the process ends (the TUM tests write VGA
// PNGs) unless DRAWERBENCH_KEEP_TEST_FILES is set, for looking at a failure.
inline const fs::path& scratch_root() {
  struct Root {
    fs::path path = fs::temp_directory_path() / ("camera_test_" + std::to_string(::getpid()));
    ~Root() {
      std::error_code ec;
      if (!std::getenv("DRAWERBENCH_KEEP_TEST_FILES")) fs::remove_all(path, ec);
    }
  };
  static const Root root;
  return root.path;
}

inline fs::path fresh_dir(const std::string& name) {
  const fs::path d = scratch_root() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A recognisable colour pattern: red carries the frame number, green x, blue y.
inline std::vector<std::uint8_t> pattern_rgb(int width, int height, int frame) {
  std::vector<std::uint8_t> rgb;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      rgb.push_back(static_cast<std::uint8_t>(frame % 256));
      rgb.push_back(static_cast<std::uint8_t>(10 * x));
      rgb.push_back(static_cast<std::uint8_t>(20 * y));
    }
  }
  return rgb;
}

// Depth in raw units: 1000 + 100 * frame + x + width * y, 0 (no depth) at the last pixel.
inline std::vector<std::uint16_t> pattern_depth(int width, int height, int frame) {
  std::vector<std::uint16_t> depth;
  for (int i = 0; i < width * height; ++i) {
    depth.push_back(static_cast<std::uint16_t>(1000 + 100 * frame + i));
  }
  depth.back() = 0;
  return depth;
}

// The InputError's text a call throws ("(no InputError)" when it throws none), and a substring
// test, for the error-message checks.
inline std::string input_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

inline bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace drawerbench::camera::test
