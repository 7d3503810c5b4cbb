#include "core/sim/dataset.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "core/common/input_error.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "core/kinematics/inverse_kinematics.hpp"

namespace drawerbench::sim {

namespace {

using nlohmann::json;

class Draw {
 public:
  explicit Draw(std::uint64_t seed) : gen_(seed) {}
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(gen_() >> 11) * 0x1.0p-53;
  }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
  int integer(int lo, int hi) {  // inclusive
    return lo + static_cast<int>(std::floor(uniform(0.0, 1.0) * (hi - lo + 1) - 1e-12));
  }
  template <class T>
  const T& pick(const std::vector<T>& v) {
    return v[static_cast<std::size_t>(integer(0, static_cast<int>(v.size()) - 1))];
  }

 private:
  std::mt19937_64 gen_;
};

struct Conditions {
  std::vector<std::string> views;
  double d_lo = 0.5, d_hi = 1.5;
  double max_oblique_deg = 60.0;
  double p_dark = 0.15, p_low_light = 0.2, p_clutter = 0.3, p_distractor = 0.2, p_door = 0.25;
  int max_fronts = 4;
  bool thesis_cabinet = false;
};

Conditions conditions_of(const std::string& preset) {
  Conditions c;
  if (preset == "mixed") {
    c.views = {"front", "left", "right", "above", "below"};
  } else if (preset == "thesis") {
    c.views = {"front", "left"};
    c.d_lo = 0.5;
    c.d_hi = 0.8;
    c.max_oblique_deg = 30.0;
    c.p_dark = c.p_clutter = c.p_distractor = c.p_door = 0.0;
    c.p_low_light = 1.0;  // the thesis recorded with the lights off
    c.thesis_cabinet = true;
  } else if (preset == "hard") {
    c.views = {"right", "above", "below"};
    c.d_lo = 0.9;
    c.d_hi = 1.5;
    c.max_oblique_deg = 60.0;
    c.p_dark = 0.4;
    c.p_low_light = 0.4;
    c.p_clutter = 0.6;
    c.p_distractor = 0.5;
    c.max_fronts = 4;
  } else {
    std::string names;
    for (const auto& p : dataset_presets()) names += (names.empty() ? "" : ", ") + p.name;
    throw InputError("--preset", "", "unknown preset \"" + preset + "\"", "use one of: " + names);
  }
  return c;
}

// How far inside the image border the closed moving front must lie (fraction of the image).
constexpr double kFramingMargin = 0.04;

// A camera pose the UR5 reaches comfortably, looking along `look` (base frame), with the image's
// x axis horizontal.
Eigen::Isometry3d camera_pose(const Eigen::Vector3d& position, const Eigen::Vector3d& look) {
  const Eigen::Vector3d z = look.normalized();
  Eigen::Vector3d x = Eigen::Vector3d::UnitZ().cross(z);
  x = x.norm() > 1e-6 ? Eigen::Vector3d(-x.normalized()) : Eigen::Vector3d::UnitX();
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = x;
  t.linear().col(1) = z.cross(x);
  t.linear().col(2) = z;
  t.translation() = position;
  return t;
}

}  // namespace

std::vector<DatasetPreset> dataset_presets() {
  return {
      {"mixed",
       "everything that matters, mixed: camera in front of, left of, right of, above and below "
       "the drawer, 0.5-1.5 m away, up to 60 deg oblique, the closed front framed inside the "
       "image; 1-4 fronts (coplanar neighbours), "
       "drawers and doors, bar and knob handles; dark fronts, low light, clutter, a second "
       "moving object, the demonstrator's arm in front"},
      {"thesis",
       "the thesis's setting: its two-drawer cabinet, camera in front or to the left at the "
       "drawer's height, 0.5-0.8 m, lights off"},
      {"hard",
       "where the thesis failed: views from the right, above (bird's-eye) and below, far (0.9-1.5 "
       "m), coplanar neighbours, dark fronts, clutter and distractors more often"}};
}

DatasetSample generate_sample(const std::string& preset, std::uint64_t seed, int index) {
  const Conditions c = conditions_of(preset);
  Draw draw(seed * 0x9E3779B97F4A7C15ULL +
            static_cast<std::uint64_t>(index) * 0xBF58476D1CE4E5B9ULL + 1);
  DatasetSample out;
  for (int attempt = 0; attempt < 200; ++attempt) {
    Scenario s = c.thesis_cabinet ? builtin_scenario("thesis_two_drawers") : empty_scenario();
    s.name = preset + " sample " + std::to_string(index);
    s.seed = seed + static_cast<std::uint64_t>(index);
    out = DatasetSample{};
    out.view = draw.pick(c.views);
    out.distance_m = draw.uniform(c.d_lo, c.d_hi);
    const double m = c.max_oblique_deg;
    double az = draw.uniform(-10.0, 10.0), el = draw.uniform(-10.0, 10.0);
    if (out.view == "left") az = draw.uniform(20.0, m);
    if (out.view == "right") az = -draw.uniform(20.0, m);
    if (out.view == "above") el = draw.uniform(25.0, std::min(m, 70.0));
    if (out.view == "below") el = -draw.uniform(15.0, std::min(m, 35.0));
    out.azimuth_deg = az;
    out.elevation_deg = el;

    // The camera: a comfortable reachable position, looking at the front's centre.
    // Looking down from above needs the camera high and the front not too far below it.
    const bool above = out.view == "above";
    const Eigen::Vector3d cam_pos(draw.uniform(-0.25, -0.1), draw.uniform(-0.3, -0.15),
                                  above ? draw.uniform(0.6, 0.85) : draw.uniform(0.35, 0.6));
    if (above) {
      const double deepest = (cam_pos.z() - 0.2) / std::sin(el * M_PI / 180.0);
      if (deepest < c.d_lo) continue;
      out.distance_m = std::min(out.distance_m, deepest);
    }
    const double heading = draw.uniform(-100.0, -80.0) * M_PI / 180.0;        // roughly -y_B
    const Eigen::Vector3d n_view(std::cos(heading), std::sin(heading), 0.0);  // camera to front
    // The front's outward normal (horizontal), turned by the azimuth from the line of sight.
    const double a = az * M_PI / 180.0, e = el * M_PI / 180.0;
    const Eigen::Vector3d outward =
        Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()) * Eigen::Vector3d(-n_view);
    // Line of sight: from the camera to the front, descending by the elevation.
    const Eigen::Vector3d horiz = -outward;
    const Eigen::Vector3d look =
        (Eigen::AngleAxisd(-a, Eigen::Vector3d::UnitZ()) * horiz * std::cos(e) -
         Eigen::Vector3d::UnitZ() * std::sin(e))
            .normalized();
    const Eigen::Vector3d center = cam_pos + out.distance_m * look;
    const Eigen::Isometry3d T_B_C = camera_pose(cam_pos, look);
    const Eigen::Isometry3d flange = T_B_C * s.tool.camera_mount.inverse();
    const auto q = kinematics::inverse_kinematics_near(s.robot, flange,
                                                       {-0.675, -2.07, 1.66, 0.41, -0.675, -0.785});
    if (!q) continue;  // not reachable: draw again
    {
      // The robot must be able to stand there: no camera holder inside its forearm.
      SimCell arm(s);
      arm.cycle(0.008, *q, kinematics::forward_kinematics(s.robot, *q));
      if (arm.report().self_collision) continue;
    }
    if (center.z() < 0.1) continue;  // the front must be above the table

    // The cabinet: x_K = -outward (into the cabinet), z_K up; the moving front at `center`.
    Eigen::Isometry3d T_B_K = Eigen::Isometry3d::Identity();
    T_B_K.linear().col(0) = -outward;
    T_B_K.linear().col(2) = Eigen::Vector3d::UnitZ();
    T_B_K.linear().col(1) = Eigen::Vector3d::UnitZ().cross(-outward);
    std::string part;
    if (c.thesis_cabinet) {
      CabinetSpec& cab = s.cabinets[0];
      const DrawerSpec& d = cab.drawers[1];  // the lower drawer moves
      T_B_K.translation() =
          center -
          T_B_K.linear() * Eigen::Vector3d(-d.front_thickness_m, d.center_m.x(), d.center_m.y());
      cab.pose = T_B_K;
      part = cab.name + "/" + d.name;
      s.obstacles.clear();
      out.fronts = 2;
    } else {
      CabinetSpec cab;
      cab.name = "cabinet";
      const int fronts = draw.integer(1, c.max_fronts);
      const double width = draw.uniform(0.4, 0.9);
      const double row_h = draw.uniform(0.15, 0.35);
      cab.size_m = Eigen::Vector3d(0.5, width + 0.04, fronts * (row_h + 0.005) + 0.04);
      cab.appearance.color =
          Eigen::Vector3d(draw.uniform(0.3, 0.9), draw.uniform(0.3, 0.8), draw.uniform(0.2, 0.7));
      const int moving = draw.integer(0, fronts - 1);
      const bool door_moves = draw.chance(c.p_door);
      out.dark_front = draw.chance(c.p_dark);
      Appearance front_look;
      front_look.color = Eigen::Vector3d::Constant(draw.uniform(0.6, 0.95));
      if (out.dark_front) front_look = {Eigen::Vector3d(0.04, 0.04, 0.05), 0.05};
      for (int i = 0; i < fronts; ++i) {
        const double z = -cab.size_m.z() / 2.0 + 0.02 + (i + 0.5) * (row_h + 0.005);
        HandleSpec h;
        h.shape = draw.chance(0.2) ? HandleSpec::Shape::kKnob : HandleSpec::Shape::kBar;
        h.length_m = h.shape == HandleSpec::Shape::kKnob
                         ? 0.03
                         : draw.uniform(0.096, std::min(0.3, width - 0.1));
        h.offset_m = Eigen::Vector2d(0.0, draw.uniform(-0.3, 0.3) * row_h);
        const bool static_door = i != moving && draw.chance(0.2);
        if ((i == moving && door_moves) || static_door) {
          DoorSpec d;
          d.name = "door" + std::to_string(i);
          d.hinge = draw.chance(0.5) ? DoorSpec::Hinge::kLeft : DoorSpec::Hinge::kRight;
          d.center_m = Eigen::Vector2d(0.0, z);
          d.width_m = width;
          d.height_m = row_h;
          h.offset_m.x() = (d.hinge == DoorSpec::Hinge::kLeft ? -1.0 : 1.0) *
                           (width / 2.0 - 0.06 - (h.shape == HandleSpec::Shape::kBar ? 0.0 : 0.0));
          if (h.shape == HandleSpec::Shape::kBar) h.length_m = std::min(h.length_m, 0.1);
          h.offset_m.x() = std::clamp(h.offset_m.x(), -(width / 2.0 - h.length_m / 2.0 - 0.01),
                                      width / 2.0 - h.length_m / 2.0 - 0.01);
          d.handle = h;
          d.appearance = front_look;
          cab.doors.push_back(d);
          if (i == moving) {
            part = "cabinet/" + d.name;
            out.door = true;
          }
        } else {
          DrawerSpec d;
          d.name = "drawer" + std::to_string(i);
          d.center_m = Eigen::Vector2d(0.0, z);
          d.width_m = width;
          d.height_m = row_h;
          d.depth_m = 0.45;
          d.travel_m = 0.35;
          d.handle = h;
          d.appearance = front_look;
          cab.drawers.push_back(d);
          if (i == moving) part = "cabinet/" + d.name;
        }
      }
      const double moving_z = -cab.size_m.z() / 2.0 + 0.02 + (moving + 0.5) * (row_h + 0.005);
      T_B_K.translation() = center - T_B_K.linear() * Eigen::Vector3d(-0.018, 0.0, moving_z);
      cab.pose = T_B_K;
      if (T_B_K.translation().z() - cab.size_m.z() / 2.0 < -0.05) continue;  // below the table
      s.cabinets = {cab};
      out.fronts = fronts;
      // A wall behind the cabinet.
      ObstacleSpec wall;
      wall.name = "wall";
      wall.pose = T_B_K * Eigen::Translation3d(cab.size_m.x() + 0.06, 0.0, 0.0);
      wall.size_m = Eigen::Vector3d(0.1, 3.0, 3.0);
      wall.appearance.color = Eigen::Vector3d::Constant(draw.uniform(0.5, 0.9));
      s.obstacles = {wall};
    }
    // The operator frames the part: the moving front, closed, lies inside the image with a
    // margin (a front the image border cuts has no measurable size; the detector says so, and
    // the capture view shows the operator where to stand).
    {
      double fw = 0.0, fh = 0.0;
      if (c.thesis_cabinet) {
        const DrawerSpec& d = s.cabinets[0].drawers[1];
        fw = d.width_m;
        fh = d.height_m;
      } else {
        fw = s.cabinets[0].size_m.y() - 0.04;
        fh = (s.cabinets[0].size_m.z() - 0.04) / out.fronts - 0.005;
      }
      const Eigen::Isometry3d T_C_B = T_B_C.inverse();
      const render::Intrinsics in = out.demo.camera.intrinsics;
      bool inside = true;
      for (const double sy : {-0.5, 0.5}) {
        for (const double sz : {-0.5, 0.5}) {
          const Eigen::Vector3d corner_B =
              center + T_B_K.linear() * Eigen::Vector3d(0.0, sy * fw, sz * fh);
          const Eigen::Vector3d p = T_C_B * corner_B;
          if (p.z() <= 0.1) {
            inside = false;
            continue;
          }
          const double u = in.fx * p.x() / p.z() + in.cx, v = in.fy * p.y() / p.z() + in.cy;
          const double mu = kFramingMargin * in.width, mv = kFramingMargin * in.height;
          inside = inside && u >= mu && u <= in.width - mu && v >= mv && v <= in.height - mv;
        }
      }
      if (!inside) continue;  // not framed: draw again
    }
    out.scenario = s;
    out.demo.part = part;
    out.demo.q = *q;
    out.demo.opening = out.door ? draw.uniform(0.6, 1.2) : draw.uniform(0.18, 0.3);
    out.demo.close_again = draw.chance(0.3);
    out.low_light = draw.chance(c.p_low_light);
    if (out.low_light) {
      out.demo.camera.colour.light_level = draw.uniform(0.15, 0.4);
      out.demo.camera.colour.noise = 4.0;
    }
    out.clutter = draw.chance(c.p_clutter);
    if (out.clutter) {
      const CabinetSpec& cab = s.cabinets[0];
      for (int i = 0, n = draw.integer(1, 4); i < n; ++i) {
        const Eigen::Vector3d size(draw.uniform(0.04, 0.15), draw.uniform(0.04, 0.15),
                                   draw.uniform(0.04, 0.2));
        const Eigen::Vector3d on_top(
            draw.uniform(0.05, cab.size_m.x() - 0.05),
            draw.uniform(-cab.size_m.y() / 2 + 0.05, cab.size_m.y() / 2 - 0.05),
            cab.size_m.z() / 2.0 + size.z() / 2.0);
        render::TriangleMesh box =
            render::box_mesh(cab.pose * Eigen::Translation3d(on_top) *
                                 Eigen::AngleAxisd(draw.uniform(0, M_PI), Eigen::Vector3d::UnitZ()),
                             size);
        box.name = "clutter";
        box.label = 2000;
        box.material.albedo = Eigen::Vector3f(static_cast<float>(draw.uniform(0, 1)),
                                              static_cast<float>(draw.uniform(0, 1)),
                                              static_cast<float>(draw.uniform(0, 1)));
        out.demo.clutter.push_back(std::move(box));
      }
    }
    out.distractor = draw.chance(c.p_distractor);
    if (out.distractor) {
      DemoOptions::Distractor d;
      const Eigen::Vector3d side = s.cabinets[0].pose.linear().col(1);
      const Eigen::Vector3d front = -s.cabinets[0].pose.linear().col(0);
      const Eigen::Vector3d base = center + front * draw.uniform(0.15, 0.35) -
                                   Eigen::Vector3d::UnitZ() * draw.uniform(0.0, 0.2);
      d.from = base + side * 0.5;
      d.to = base - side * 0.5;
      out.demo.distractor = d;
    }
    return out;
  }
  throw std::runtime_error("dataset: no reachable camera pose found for sample " +
                           std::to_string(index));
}

json index_entry(const DatasetSample& sample, const std::string& dir) {
  return {{"dir", dir},
          {"part", sample.demo.part},
          {"class", sample.door ? "door" : "drawer"},
          {"view", sample.view},
          {"distance_m", sample.distance_m},
          {"azimuth_deg", sample.azimuth_deg},
          {"elevation_deg", sample.elevation_deg},
          {"fronts", sample.fronts},
          {"dark_front", sample.dark_front},
          {"low_light", sample.low_light},
          {"clutter", sample.clutter},
          {"distractor", sample.distractor}};
}

int write_dataset(const std::filesystem::path& out, const std::string& preset, int count,
                  std::uint64_t seed, int frames) {
  if (count < 1 || count > 100000) {
    throw InputError("--count", "", std::to_string(count), "use 1..100000");
  }
  conditions_of(preset);  // validates the preset before anything is written
  std::filesystem::create_directories(out);
  if (std::filesystem::exists(out / "index.json")) {
    throw InputError(out.string(), "", "already holds a dataset (index.json)",
                     "choose another --out directory or remove the old dataset");
  }
  json index = {{"format", "drawerbench-dataset"},
                {"version", 1},
                {"preset", preset},
                {"seed", seed},
                {"samples", json::array()}};
  for (int i = 0; i < count; ++i) {
    DatasetSample sample = generate_sample(preset, seed, i);
    sample.demo.frames = frames;
    std::ostringstream name;
    name << std::setw(6) << std::setfill('0') << i;
    write_demonstration(sample.scenario, sample.demo, out / name.str());
    index["samples"].push_back(index_entry(sample, name.str()));
    // The index is rewritten after every sample, so an interrupted run still describes what
    // it wrote.
    const auto tmp = out / "index.json.tmp";
    std::ofstream(tmp) << index.dump(2) << "\n";
    std::filesystem::rename(tmp, out / "index.json");
  }
  return count;
}

}  // namespace drawerbench::sim
