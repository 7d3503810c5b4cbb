#pragma once

// A test process's scratch folder under the system temp directory, removed when its tests end
// (ctest runs each test in a process of its own, so each has its own folder).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace drawerbench::test {

class RemoveWhenDone : public ::testing::Environment {
 public:
  explicit RemoveWhenDone(std::filesystem::path path) : path_(std::move(path)) {}
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }

 private:
  std::filesystem::path path_;
};

// temp/<prefix><pid>, registered once per prefix for removal at the end of the test run.
inline std::filesystem::path scratch_root(const std::string& prefix) {
  static const std::filesystem::path root = [&] {
    std::filesystem::path p =
        std::filesystem::temp_directory_path() / (prefix + std::to_string(::getpid()));
    ::testing::AddGlobalTestEnvironment(new RemoveWhenDone(p));
    return p;
  }();
  return root;
}

}  // namespace drawerbench::test
