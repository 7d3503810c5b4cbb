#pragma once

#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "core/sim/render/raycaster.hpp"

namespace drawerbench::sim::render {

// The RealSense L515's depth and colour as the simulator models them. Defaults follow the facts
// in docs/formats.md ("Simulated camera"): sigma_z = 1 mm + 1.5 mm per metre, half of it
// spatially correlated (patchy) and half white, 0.5 px lateral jitter, 0.25 mm quantisation,
// 0.25..9 m range, no depth beyond 72 degrees incidence or on surfaces whose IR reflectivity is
// under 0.15, and a band of missing or mixed ("flying") depth at discontinuities.
struct DepthSensorModel {
  double depth_scale_m = 0.00025;  // one uint16 unit
  double min_range_m = 0.25;
  double max_range_m = 9.0;
  double noise_base_m = 0.001;
  double noise_per_m = 0.0015;
  double correlated_fraction = 0.5;  // of the noise variance, in patches of patch_px
  int patch_px = 8;
  double lateral_jitter_px = 0.5;
  double max_incidence_deg = 72.0;
  double min_ir_reflectivity = 0.15;
  double edge_jump_m = 0.03;  // a discontinuity: neighbours differing by more
  double edge_dropout = 0.5;  // at a discontinuity: missing with this probability,
                              // otherwise mixed (between the two surfaces)
  double frame_drop_probability = 0.0;
  bool enabled = true;  // false: ideal depth, only quantised
};

struct ColourModel {
  double light_level = 1.0;  // 0 = dark room, 1 = lab lighting
  double ambient = 0.35;     // share of light that does not depend on the surface's angle
  double noise = 2.0;        // per-channel standard deviation in 8-bit units at full light
  bool enabled = true;
};

struct RgbdFrame {
  int width = 0, height = 0;
  double depth_scale_m = 0.00025;
  std::vector<std::uint16_t> depth;  // row-major, 0 = no depth
  std::vector<std::uint8_t> rgb;     // row-major RGB8
  std::vector<std::uint32_t> label;  // ground truth: the part each pixel's ray hit (0 = none)
};

// Turns an ideal frame into what the sensor delivers; nullopt when the frame is dropped.
// Deterministic for a given random engine state: one draw from `rng` seeds the frame, each row
// has its own generator (splitmix64) so rows are processed in parallel. Depth noise uses
// Irwin-Hall sums of four uniforms (sigma exact, tails cut at 3.5 sigma); lateral jitter and
// colour noise sums of two (triangular, sigma exact, tails cut at 2.4 sigma).
std::optional<RgbdFrame> apply_sensor(const IdealFrame& ideal, const DepthSensorModel& depth,
                                      const ColourModel& colour, std::mt19937_64& rng);
// The same into an existing frame (buffers reused); false when the frame is dropped.
bool apply_sensor_into(const IdealFrame& ideal, const DepthSensorModel& depth,
                       const ColourModel& colour, std::mt19937_64& rng, RgbdFrame& out);

}  // namespace drawerbench::sim::render
