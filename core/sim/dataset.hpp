#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/sim/sim_camera.hpp"

namespace drawerbench::sim {

// A family of generated demonstrations (docs/formats.md, "Datasets").
struct DatasetPreset {
  std::string name;
  std::string description;
};
std::vector<DatasetPreset> dataset_presets();

// One generated demonstration: the cell, how it is recorded, and the conditions drawn for it.
struct DatasetSample {
  Scenario scenario;
  DemoOptions demo;
  std::string view;         // front, left, right, above, below
  double distance_m = 0.0;  // camera to the moving front's centre
  double azimuth_deg = 0.0, elevation_deg = 0.0;
  bool dark_front = false, low_light = false, clutter = false, distractor = false;
  bool door = false;
  int fronts = 0;  // drawers and doors in the cabinet
};

// Draws sample `index` of a preset from a seed (the same seed and index give the same sample).
// Throws InputError for an unknown preset.
DatasetSample generate_sample(const std::string& preset, std::uint64_t seed, int index);

// A sample's line in a dataset's index.json (docs/formats.md, "Datasets"): its directory there
// and its conditions.
nlohmann::json index_entry(const DatasetSample& sample, const std::string& dir);

// Writes `count` samples to out/NNNNNN/ (each a demonstration with ground truth) and
// out/index.json (the conditions of every sample). Returns the number written.
int write_dataset(const std::filesystem::path& out, const std::string& preset, int count,
                  std::uint64_t seed, int frames);

}  // namespace drawerbench::sim
