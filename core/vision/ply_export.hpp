#pragma once

#include <filesystem>

#include "core/vision/detector.hpp"

namespace drawerbench::vision {

// Writes one binary little-endian PLY per frame (frame_000000.ply, ...: x y z as float in the
// camera frame, red green blue from the colour image) into `out_dir`, which must not exist yet
// or be empty. With a model, the chosen front's outline is added to each file as an edge list.
// Returns the number of files written. Throws InputError naming the directory or frame.
int export_ply(const std::filesystem::path& demo_dir, const std::filesystem::path& out_dir,
               const DetectionResult* model = nullptr);

}  // namespace drawerbench::vision
