#include "core/workflow/second_look.hpp"

#include <algorithm>
#include <cmath>

#include "core/common/text.hpp"

namespace drawerbench::workflow {

namespace {

bool is_part(vision::ArticulationClass c) {
  return c == vision::ArticulationClass::kDrawer || c == vision::ArticulationClass::kDoor;
}

double largest(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, x);
  return m;
}

}  // namespace

std::vector<SecondLookTarget> second_look_targets(const vision::DetectionResult& model,
                                                  const recording::CameraIntrinsics& cam,
                                                  const std::optional<Eigen::Vector3d>& up_C,
                                                  const SecondLookOptions& o) {
  if (is_part(model.cls)) {
    SecondLookTarget t;
    t.T_C_A = Eigen::Isometry3d(model.T_C_A);
    t.width_m = model.width_m;
    t.height_m = model.height_m;
    t.door = model.cls == vision::ArticulationClass::kDoor;
    t.travel_m = largest(model.states_m);
    std::vector<std::string> why;
    if (model.confidence < o.min_confidence) {
      why.push_back("confidence " + fixed(model.confidence, 2) + ", below " +
                    fixed(o.min_confidence, 2));
    }
    const Eigen::Vector3d c = t.T_C_A.translation();
    const Eigen::Vector3d x_A = t.T_C_A.linear().col(0);
    if (c.norm() > 1e-6) {
      const double off = std::acos(std::clamp(x_A.dot(c.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
      if (off > o.max_oblique_deg) why.push_back("seen " + fixed(off, 0) + " deg off its normal");
    }
    if (cam.fx > 0 && cam.fy > 0) {
      bool out = false;
      for (const double sy : {-0.5, 0.5}) {
        for (const double sz : {-0.5, 0.5}) {
          const Eigen::Vector3d p = t.T_C_A * Eigen::Vector3d(0.0, sy * t.width_m, sz * t.height_m);
          if (p.z() < 0.05) {
            out = true;
            continue;
          }
          const double u = cam.fx * p.x() / p.z() + cam.cx, v = cam.fy * p.y() / p.z() + cam.cy;
          out = out || u < o.border_margin_px || v < o.border_margin_px ||
                u > cam.width - 1 - o.border_margin_px || v > cam.height - 1 - o.border_margin_px;
        }
      }
      if (out) why.push_back("the front runs out of the image");
    }
    if (why.empty()) return {};
    for (const auto& w : why) t.why += (t.why.empty() ? "" : ", ") + w;
    return {t};
  }
  // "unknown": the plausible fronts among the hypotheses, the likeliest first.
  std::vector<int> fronts;
  for (std::size_t i = 0; i < model.hypotheses.size(); ++i) {
    const vision::Hypothesis& h = model.hypotheses[i];
    if (!is_part(h.cls)) continue;
    if (!(h.width_m >= o.min_size_m && h.width_m <= o.max_size_m && h.height_m >= o.min_size_m &&
          h.height_m <= o.max_size_m)) {
      continue;
    }
    const Eigen::Isometry3d T(h.T_C_A);
    if (!h.T_C_A.allFinite() || T.translation().norm() < 0.1) continue;
    if (up_C && std::abs(T.linear().col(0).dot(up_C->normalized())) >
                    std::sin(o.max_tilt_deg * M_PI / 180.0)) {
      continue;  // not upright: not a front
    }
    fronts.push_back(static_cast<int>(i));
  }
  std::stable_sort(fronts.begin(), fronts.end(), [&](int a, int b) {
    return model.hypotheses[static_cast<std::size_t>(a)].score >
           model.hypotheses[static_cast<std::size_t>(b)].score;
  });
  std::vector<SecondLookTarget> out;
  for (const int i : fronts) {
    const vision::Hypothesis& h = model.hypotheses[static_cast<std::size_t>(i)];
    SecondLookTarget t;
    t.T_C_A = Eigen::Isometry3d(h.T_C_A);
    t.width_m = h.width_m;
    t.height_m = h.height_m;
    t.door = h.cls == vision::ArticulationClass::kDoor;
    t.travel_m = t.door ? 0.0 : largest(h.states);
    t.hypothesis = i;
    t.why = "unknown (" + model.reason + "); looking at hypothesis " + std::to_string(i) + " (" +
            vision::to_string(h.cls) + ", " + fixed(h.width_m, 2) + " x " + fixed(h.height_m, 2) +
            " m)";
    out.push_back(std::move(t));
  }
  return out;
}

std::optional<SecondLookTarget> second_look_target(const vision::DetectionResult& model,
                                                   const recording::CameraIntrinsics& cam,
                                                   const std::optional<Eigen::Vector3d>& up_C,
                                                   const SecondLookOptions& o) {
  std::vector<SecondLookTarget> all = second_look_targets(model, cam, up_C, o);
  if (all.empty()) return std::nullopt;
  return std::move(all.front());
}

bool prefer_second_look(const vision::DetectionResult& first, const vision::DetectionResult& second,
                        double min_confidence) {
  if (is_part(second.cls) && second.confidence >= min_confidence) return true;
  if (is_part(first.cls) && first.confidence >= min_confidence) return false;
  if (is_part(second.cls) != is_part(first.cls)) return is_part(second.cls);
  return second.confidence > first.confidence;
}

}  // namespace drawerbench::workflow
