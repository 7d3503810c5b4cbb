#pragma once

// Kept to C++17 (see camera_source.hpp).

#include <filesystem>

#include "core/camera/camera_source.hpp"

namespace drawerbench::camera {

// Plays back one of our own demonstrations (docs/formats.md, "Demonstration") through
// core/recording's reader; every frame carries its recorded capture pose.
class DemonstrationSource : public CameraSource {
 public:
  explicit DemonstrationSource(std::filesystem::path dir);
  std::string name() const override;
  std::string kind() const override { return "demonstration"; }
  void open() override;
  std::optional<std::size_t> frames() const override;
  std::optional<CameraFrame> next() override;

 private:
  std::filesystem::path dir_;
  std::optional<recording::DemonstrationMeta> meta_;
  int next_ = 0;
};

}  // namespace drawerbench::camera
