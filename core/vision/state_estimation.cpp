// Single-frame state estimation (the thesis's DDD-SE) for a detected model.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/vision/detail.hpp"
#include "core/vision/detector.hpp"

namespace drawerbench::vision {

namespace {
// A dark front's state counts only where moving its silhouette 2 cm makes this share of its
// perimeter (in grid cells) misfit more.
constexpr double kDarkFitContrast = 0.12;
}  // namespace

StateEstimate estimate_state(const DetectionResult& model, const DepthSequence& sequence,
                             int frame) {
  StateEstimate out;
  if (frame < 0 || frame >= static_cast<int>(sequence.depth_m.size())) {
    throw std::invalid_argument("estimate_state: frame " + std::to_string(frame) +
                                " is outside 0.." +
                                std::to_string(static_cast<int>(sequence.depth_m.size()) - 1));
  }
  if (model.cls == ArticulationClass::kUnknown) {
    out.reason = "the model is 'unknown': there is no part to estimate";
    return out;
  }
  const Eigen::Vector3d c0 = model.T_C_A.block<3, 1>(0, 3);
  const Eigen::Vector3d x = model.T_C_A.block<3, 1>(0, 0);
  const Eigen::Vector3d y = model.T_C_A.block<3, 1>(0, 1);
  const Eigen::Vector3d z = model.T_C_A.block<3, 1>(0, 2);
  const double hw = 0.5 * model.width_m - 0.01, hh = 0.5 * model.height_m - 0.01;
  std::vector<double> votes;
  int inside = 0;
  const int step = 2;
  if (model.cls == ArticulationClass::kDrawer && model.front_without_depth) {
    // A front without depth: only its silhouette shows where it is.
    const double max_state = model.states_m.empty()
                                 ? 0.35
                                 : *std::max_element(model.states_m.begin(), model.states_m.end());
    detail::Grid g;
    g.step = step;
    g.cols = sequence.width() / step;
    g.rows = sequence.height() / step;
    const detail::DarkFrontBox box{
        c0, x, y, z, model.width_m, model.height_m, model.front_thickness_m, model.dark_neighbours};
    const detail::SilhouetteFit fit = detail::fit_dark_silhouette(
        sequence, frame, g, box, 0.0, std::max(0.1, max_state + 0.15), nullptr);
    if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
      std::fprintf(
          stderr, "dark state fit: %.3f m, %ld cells off, runner-up %ld, perimeter %d (%d clear)\n",
          fit.state, fit.error_cells, fit.runner_up_error_cells, fit.perimeter_cells,
          fit.clear_perimeter_cells);
    }
    if (fit.error_cells >= 0 && fit.clear_perimeter_cells * 3 < fit.perimeter_cells) {
      out.reason =
          "the dark front's outline is not seen clear of the image border and of its dark "
          "neighbours from this view";
      return out;
    }
    if (fit.error_cells < 0 || fit.error_cells > 2L * fit.perimeter_cells) {
      out.reason = "the dark front's silhouette does not fit where the model puts it";
      return out;
    }
    // Pinned down: 2 cm away, the silhouette must fit clearly worse.
    const double contrast =
        static_cast<double>(fit.runner_up_error_cells - fit.error_cells) / fit.perimeter_cells;
    if (fit.runner_up_error_cells < 0 || contrast < kDarkFitContrast) {
      out.reason =
          "the dark front's silhouette does not pin its state down from this view (its outline "
          "is not seen against the scene behind it)";
      return out;
    }
    out.valid = true;
    out.state = fit.state;
    out.support_points = std::max(0, fit.perimeter_cells - static_cast<int>(fit.error_cells));
    out.confidence =
        std::clamp(std::min(1.0 - static_cast<double>(fit.error_cells) / fit.perimeter_cells,
                            contrast / (4.0 * kDarkFitContrast)),
                   0.0, 1.0);
    return out;
  }
  if (model.cls == ArticulationClass::kDrawer) {
    const double max_state = model.states_m.empty()
                                 ? 0.5
                                 : *std::max_element(model.states_m.begin(), model.states_m.end());
    const double hi = std::max(0.1, max_state + 0.15);
    for (int v = 0; v < sequence.height(); v += step) {
      for (int u = 0; u < sequence.width(); u += step) {
        const auto p = detail::point_at(sequence, frame, u, v);
        if (!p) continue;
        const Eigen::Vector3d q = *p - c0;
        if (std::abs(q.dot(y)) > hw || std::abs(q.dot(z)) > hh) continue;
        const double t = -q.dot(x);
        if (t < -0.03 || t > hi) continue;
        ++inside;
        votes.push_back(t);
      }
    }
    int support = 0;
    const auto s = detail::vote(votes, -0.03, hi, 0.004, 15, &support);
    if (!s) {
      out.reason = "no part of the front is visible where the model puts it";
      return out;
    }
    out.valid = true;
    out.state = *s;
    out.support_points = support;
    out.confidence = inside > 0 ? std::min(1.0, 1.5 * support / static_cast<double>(inside)) : 0.0;
    return out;
  }
  // Door: the angle of the points near the door about the hinge.
  if (model.front_without_depth) {
    // The points near a dark door are the cabinet's face behind it and whatever lies beside it:
    // voting with them would measure those.
    out.reason =
        "a dark door (no depth on its panel) is not measured from one frame: its silhouette "
        "needs the whole recording";
    return out;
  }
  if (!model.hinge_point_C || !model.hinge_axis_C) {
    out.reason = "the door model has no hinge";
    return out;
  }
  const Eigen::Vector3d h = *model.hinge_point_C, a = model.hinge_axis_C->normalized();
  // The axis may lie behind the face (a hinge at the panel's back face): the face's offset from
  // it, and its direction across the closed face.
  const double face_offset = std::max(0.0, (h - c0).dot(x));
  Eigen::Vector3d closed_dir = c0 - h;
  closed_dir -= a * a.dot(closed_dir);
  closed_dir -= x * x.dot(closed_dir);
  closed_dir.normalize();
  const double reach = 2.0 * (c0 - h).dot(closed_dir);
  const double along0 = (c0 - h).dot(a);
  const double half_along = std::abs(a.dot(z)) > 0.7 ? 0.5 * model.height_m : 0.5 * model.width_m;
  for (int v = 0; v < sequence.height(); v += step) {
    for (int u = 0; u < sequence.width(); u += step) {
      const auto p = detail::point_at(sequence, frame, u, v);
      if (!p) continue;
      const Eigen::Vector3d q = *p - h;
      if (std::abs(q.dot(a) - along0) > half_along - 0.01) continue;
      Eigen::Vector3d r = q - a * a.dot(q);
      const double dist = r.norm();
      if (dist < 0.05 || dist > reach) continue;
      ++inside;
      // Behind the closed face lies what the door closes onto (the cabinet's face, its inside),
      // never the door: its face turns out towards the camera.
      if ((*p - c0).dot(x) > 0.01) continue;
      votes.push_back(detail::door_angle(*p, h, a, closed_dir, -x, face_offset));
    }
  }
  int support = 0;
  const auto s = detail::vote(votes, -0.1, 2.0, 0.01, 15, &support);
  if (!s) {
    out.reason = "the door is not visible where the model puts it";
    return out;
  }
  out.valid = true;
  out.state = *s;
  out.support_points = support;
  out.confidence = inside > 0 ? std::min(1.0, 1.5 * support / static_cast<double>(inside)) : 0.0;
  return out;
}

}  // namespace drawerbench::vision
