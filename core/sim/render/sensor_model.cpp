#include "core/sim/render/sensor_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace drawerbench::sim::render {

namespace {

// splitmix64: small, fast, good enough for sensor noise, and the same everywhere.
struct RowRng {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  // Irwin-Hall: the sum of four 16-bit uniforms, centred and scaled to unit variance.
  double normal() {
    const std::uint64_t r = next();
    const double sum = static_cast<double>((r & 0xFFFF) + ((r >> 16) & 0xFFFF) +
                                           ((r >> 32) & 0xFFFF) + (r >> 48)) /
                       65535.0;
    return (sum - 2.0) * 1.7320508075688772;  // sqrt(12 / 4)
  }
  // Two independent approximately normal deviates from one draw (triangular: the sum of two
  // 16-bit uniforms each, unit variance, tails cut at 2.45 sigma): for jitter and colour.
  void two_triangular(double& a, double& b) {
    const std::uint64_t r = next();
    constexpr double k = 2.449489742783178 / 65535.0;  // sqrt(6)
    a = (static_cast<double>((r & 0xFFFF) + ((r >> 16) & 0xFFFF)) - 65535.0) * k;
    b = (static_cast<double>(((r >> 32) & 0xFFFF) + (r >> 48)) - 65535.0) * k;
  }
  // Three from one draw, from pairs of 10-bit uniforms (enough for 8-bit colour noise).
  void three_triangular(double out[3]) {
    const std::uint64_t r = next();
    constexpr double k = 2.449489742783178 / 1023.0;
    for (int i = 0; i < 3; ++i) {
      const auto a = static_cast<double>((r >> (20 * i)) & 0x3FF);
      const auto b = static_cast<double>((r >> (20 * i + 10)) & 0x3FF);
      out[i] = (a + b - 1023.0) * k;
    }
  }
};

int round_to_int(double x) { return static_cast<int>(std::floor(x + 0.5)); }

}  // namespace

std::optional<RgbdFrame> apply_sensor(const IdealFrame& ideal, const DepthSensorModel& dm,
                                      const ColourModel& cm, std::mt19937_64& rng) {
  RgbdFrame out;
  if (!apply_sensor_into(ideal, dm, cm, rng, out)) return std::nullopt;
  return out;
}

bool apply_sensor_into(const IdealFrame& ideal, const DepthSensorModel& dm, const ColourModel& cm,
                       std::mt19937_64& rng, RgbdFrame& out) {
  if (!(dm.depth_scale_m > 0.0) || dm.patch_px < 1 || !(dm.max_range_m > dm.min_range_m) ||
      dm.correlated_fraction < 0.0 || dm.correlated_fraction > 1.0) {
    throw std::invalid_argument(
        "depth sensor model: bad depth scale, patch size, range or correlated fraction");
  }
  const int w = ideal.width, h = ideal.height;
  const auto n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  const std::uint64_t frame_seed = rng();
  RowRng frame_rng{frame_seed};
  if (dm.frame_drop_probability > 0.0 && frame_rng.uniform() < dm.frame_drop_probability) {
    return false;
  }
  out.width = w;
  out.height = h;
  out.depth_scale_m = dm.depth_scale_m;
  out.depth.resize(n);
  out.rgb.resize(3 * n);
  out.label = ideal.label;
  const auto at = [w](int u, int v) {
    return static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u);
  };

  // Correlated noise: a coarse grid of unit normals, bilinearly interpolated.
  const int gw = w / dm.patch_px + 2, gh = h / dm.patch_px + 2;
  std::vector<double> grid(static_cast<std::size_t>(gw) * static_cast<std::size_t>(gh), 0.0);
  if (dm.enabled) {
    for (auto& g : grid) g = frame_rng.normal();
  }
  const double cos_max = std::cos(dm.max_incidence_deg * M_PI / 180.0);
  const double wc = std::sqrt(dm.correlated_fraction);
  const double ww = std::sqrt(1.0 - dm.correlated_fraction);
  // Bilinear interpolation of unit normals has a standard deviation of about 0.6 on average.
  constexpr double kBilinearStd = 0.6;

  // Bilinear weights of the noise grid, per column.
  std::vector<int> col_x0(static_cast<std::size_t>(w));
  std::vector<double> col_fx(static_cast<std::size_t>(w));
  for (int u = 0; u < w; ++u) {
    const double gx = static_cast<double>(u) / dm.patch_px;
    col_x0[static_cast<std::size_t>(u)] = static_cast<int>(gx);
    col_fx[static_cast<std::size_t>(u)] = gx - static_cast<int>(gx);
  }
  const double inv_scale = 1.0 / dm.depth_scale_m;
  const auto rows = [&](int v_begin, int v_end) {
    for (int v = v_begin; v < v_end; ++v) {
      RowRng r{frame_seed ^ (0xD1B54A32D192ED03ULL * static_cast<std::uint64_t>(v + 1))};
      const double gy = static_cast<double>(v) / dm.patch_px;
      const int y0 = static_cast<int>(gy);
      const double fy = gy - y0;
      const double* row0 =
          grid.data() + static_cast<std::size_t>(y0) * static_cast<std::size_t>(gw);
      const double* row1 = row0 + gw;
      for (int u = 0; u < w; ++u) {
        const std::size_t p = at(u, v);
        out.depth[p] = 0;
        std::size_t src = p;
        if (dm.enabled && dm.lateral_jitter_px > 0.0) {
          // Lateral jitter: the return comes from a neighbouring point.
          double du, dv;
          r.two_triangular(du, dv);
          const int ju = std::clamp(round_to_int(u + dm.lateral_jitter_px * du), 0, w - 1);
          const int jv = std::clamp(round_to_int(v + dm.lateral_jitter_px * dv), 0, h - 1);
          src = at(ju, jv);
        }
        double z = ideal.depth_m[src];
        if (z <= 0.0) continue;
        if (dm.enabled) {
          if (ideal.cos_incidence[src] < cos_max) continue;                   // grazing
          if (ideal.ir_reflectivity[src] < dm.min_ir_reflectivity) continue;  // dark surface
          // A depth discontinuity next to the pixel: missing, or mixed (a flying pixel).
          double other = z;
          const int uu[4] = {u + 1, u - 1, u, u};
          const int vv[4] = {v, v, v + 1, v - 1};
          for (int k = 0; k < 4; ++k) {
            if (uu[k] < 0 || vv[k] < 0 || uu[k] >= w || vv[k] >= h) continue;
            const double zn = ideal.depth_m[at(uu[k], vv[k])];
            const double jump = zn > 0.0 ? std::abs(zn - z) : std::abs(z);
            if (jump > std::abs(other - z)) other = zn > 0.0 ? zn : 0.0;
          }
          if (std::abs(other - z) > dm.edge_jump_m) {
            if (other <= 0.0 || r.uniform() < dm.edge_dropout) continue;
            const double mix = r.uniform();
            z = mix * z + (1.0 - mix) * other;
          }
          const double sigma = dm.noise_base_m + dm.noise_per_m * z;
          const int x0 = col_x0[static_cast<std::size_t>(u)];
          const double fx = col_fx[static_cast<std::size_t>(u)];
          const double* g0 = row0 + x0;
          const double* g1 = row1 + x0;
          const double corr = (1 - fx) * (1 - fy) * g0[0] + fx * (1 - fy) * g0[1] +
                              (1 - fx) * fy * g1[0] + fx * fy * g1[1];
          z += sigma * (wc * corr / kBilinearStd + ww * r.normal());
        }
        if (z < dm.min_range_m || z > dm.max_range_m) continue;
        const double units = std::floor(z * inv_scale + 0.5);
        out.depth[p] = static_cast<std::uint16_t>(std::clamp(units, 1.0, 65535.0));
      }
      // Colour: Lambertian with the light at the camera, plus ambient; background dark grey.
      for (int u = 0; u < w; ++u) {
        const std::size_t p = at(u, v);
        const bool hit = ideal.depth_m[p] > 0.0f;
        const double shade = hit ? (cm.ambient + (1.0 - cm.ambient) * ideal.cos_incidence[p]) : 1.0;
        double noise[3] = {0.0, 0.0, 0.0};
        if (cm.enabled) r.three_triangular(noise);
        for (int ch = 0; ch < 3; ++ch) {
          const double albedo = hit ? ideal.albedo[p][ch] : (ch == 2 ? 0.09 : 0.08);
          const double value = 255.0 * albedo * shade * cm.light_level + cm.noise * noise[ch];
          out.rgb[3 * p + static_cast<std::size_t>(ch)] =
              static_cast<std::uint8_t>(std::clamp(round_to_int(value), 0, 255));
        }
      }
    }
  };
  const unsigned threads = std::max(1U, std::min(std::thread::hardware_concurrency(), 8U));
  const int per = (h + static_cast<int>(threads) - 1) / static_cast<int>(threads);
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) {
    const int b = static_cast<int>(t) * per, e = std::min(h, b + per);
    if (b < e) pool.emplace_back(rows, b, e);
  }
  rows(0, std::min(h, per));
  for (auto& th : pool) th.join();
  return true;
}

}  // namespace drawerbench::sim::render
