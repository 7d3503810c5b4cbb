#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/vision/detector.hpp"

namespace drawerbench::vision {

// The model as `drawerctl detect --json` prints it and `--out model.json` writes it (keys:
// format, version, class, reason, confidence, T_C_A (4x4 row-major), width_m, height_m,
// opening_direction_C, states_m | states_rad, hinge_point_C, hinge_axis_C, handle_C (null when
// not seen), hypotheses, seconds).
nlohmann::json model_to_json(const DetectionResult& model);
// Reads a model file written by model_to_json; InputError names the file and field.
DetectionResult read_model(const std::filesystem::path& path);

}  // namespace drawerbench::vision
