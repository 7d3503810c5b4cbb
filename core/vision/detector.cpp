// The drawer/door detector: track the plane that moves through the demonstration.
//
// 1. Sanity: the capture pose must not change (a moving camera makes every pixel "move").
// 2. Motion: on a pixel grid, a point moved in frame k when it came closer to the camera than in
//    frame 0 by more than motion_threshold_m (fronts open towards the viewer; the demonstrator's
//    arm moves too, but it is not a plane).
// 3. Hypotheses: in the frame whose moving points hold the largest plane (RANSAC), up to three
//    planes are taken from the moving points; for each, the largest connected region of its
//    inliers is the candidate front.
// 4. Model selection on the candidate's pixels: their plane in frame 0 (closed) against frame K
//    (open). Parallel and displaced along the normal: a drawer (prismatic); turned about an axis
//    in both planes: a door (revolute); otherwise not articulated. A part that moves in jumps
//    (something passing by) or does not move back and forth continuously is rejected.
// 5. The chosen front: extents in its own plane (width along the horizontal in-plane axis,
//    height along the up axis), the canonical frame S_A at the first frame's state, the state of
//    every frame by voting, and the handle as the points standing 1-8 cm out of the front.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <numeric>
#include <queue>
#include <set>
#include <sstream>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "core/common/text.hpp"
#include "core/vision/detail.hpp"
#include "core/vision/detector.hpp"

namespace drawerbench::vision {

namespace detail {

Plane fit_plane(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Plane pl;
  pl.n = es.eigenvectors().col(0).normalized();
  pl.d = pl.n.dot(mean);
  return pl;
}

std::optional<Plane> ransac_plane(const std::vector<Eigen::Vector3d>& points, double inlier_m,
                                  int iterations, std::mt19937& rng) {
  if (points.size() < 3) return std::nullopt;
  std::uniform_int_distribution<std::size_t> pick(0, points.size() - 1);
  Plane best;
  std::size_t best_count = 0;
  for (int it = 0; it < iterations; ++it) {
    const Eigen::Vector3d& a = points[pick(rng)];
    const Eigen::Vector3d& b = points[pick(rng)];
    const Eigen::Vector3d& c = points[pick(rng)];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-9) continue;
    n.normalize();
    const double d = n.dot(a);
    std::size_t count = 0;
    for (const auto& p : points) count += std::abs(n.dot(p) - d) < inlier_m;
    if (count > best_count) {
      best_count = count;
      best.n = n;
      best.d = d;
    }
  }
  if (best_count < 3) return std::nullopt;
  for (int refine = 0; refine < 2; ++refine) {
    std::vector<Eigen::Vector3d> in;
    for (const auto& p : points) {
      if (std::abs(best.distance(p)) < inlier_m) in.push_back(p);
    }
    if (in.size() < 3) break;
    best = fit_plane(in);
  }
  return best;
}

std::optional<double> vote(const std::vector<double>& values, double lo, double hi, double bin,
                           int min_support, int* support) {
  if (!(hi > lo) || values.empty()) return std::nullopt;
  const int bins = static_cast<int>(std::ceil((hi - lo) / bin));
  std::vector<int> hist(static_cast<std::size_t>(bins), 0);
  for (double v : values) {
    if (v < lo || v >= hi) continue;
    ++hist[static_cast<std::size_t>((v - lo) / bin)];
  }
  // Peak of the histogram smoothed over three bins (a value on a bin edge splits its votes).
  int best = -1, best_count = 0;
  for (int i = 0; i < bins; ++i) {
    const int c = hist[static_cast<std::size_t>(i)] +
                  (i > 0 ? hist[static_cast<std::size_t>(i - 1)] : 0) +
                  (i + 1 < bins ? hist[static_cast<std::size_t>(i + 1)] : 0);
    if (c > best_count) {
      best_count = c;
      best = i;
    }
  }
  if (best < 0 || best_count < min_support) return std::nullopt;
  const double centre = lo + (best + 0.5) * bin;
  double sum = 0.0;
  int n = 0;
  for (double v : values) {
    if (std::abs(v - centre) <= 1.5 * bin) {
      sum += v;
      ++n;
    }
  }
  if (support != nullptr) *support = n;
  return n > 0 ? std::optional(sum / n) : std::nullopt;
}

// A door's face turns about an axis at its panel's back face, a board `t` behind the face. The
// face's plane turned by `turn` meets the closed face's plane in a line outside the panel, by
// t tan(turn / 2) (1 cm at 60 deg for an 18 mm board); its back's plane, seen once the door
// turns past the camera's line of sight, inside, by t / tan(turn). From that line, the axis lies
// this far across the hinge towards the panel.
double axis_offset_from_line(double t, double turn, bool face_seen) {
  if (face_seen) return t * std::tan(0.5 * std::clamp(turn, 0.0, 1.5));
  return -t / std::tan(std::clamp(turn, 0.5, 1.5));  // at most 3.3 cm for 18 mm
}

double door_angle(const Eigen::Vector3d& p, const Eigen::Vector3d& h, const Eigen::Vector3d& a,
                  const Eigen::Vector3d& closed_dir, const Eigen::Vector3d& open_side,
                  double face_offset) {
  Eigen::Vector3d r = p - h;
  r -= a * a.dot(r);
  const double x = r.dot(closed_dir);
  const double y = r.dot(open_side);
  const double about_axis = std::atan2(y, x);
  if (face_offset == 0.0) return about_axis;
  // The face lies face_offset in front of the axis: a point of it at distance s along the
  // face from the axis's foot sits atan(offset / s) off the face's own angle. The panel's back
  // lies on the axis: a point of it (the camera, at the origin, on the back's side of the
  // panel) is at the panel's angle.
  const Eigen::Vector3d face_normal =
      -std::sin(about_axis) * closed_dir + std::cos(about_axis) * open_side;
  if (p.dot(face_normal) > 0.0) return about_axis;
  const double along = std::sqrt(std::max(1e-12, r.squaredNorm() - face_offset * face_offset));
  return about_axis - std::atan2(face_offset, along);
}

// 4-connected regions of `mask` on the grid.
std::vector<std::vector<int>> components(const std::vector<char>& mask, const Grid& g) {
  std::vector<std::vector<int>> all;
  std::vector<int> label(mask.size(), -1);
  std::vector<int> current;
  std::vector<int> stack;
  for (int start = 0; start < static_cast<int>(mask.size()); ++start) {
    if (!mask[static_cast<std::size_t>(start)] || label[static_cast<std::size_t>(start)] >= 0)
      continue;
    current.clear();
    stack.assign(1, start);
    label[static_cast<std::size_t>(start)] = start;
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      current.push_back(i);
      const int gu = i % g.cols, gv = i / g.cols;
      const int nb[4][2] = {{gu - 1, gv}, {gu + 1, gv}, {gu, gv - 1}, {gu, gv + 1}};
      for (const auto& q : nb) {
        if (q[0] < 0 || q[1] < 0 || q[0] >= g.cols || q[1] >= g.rows) continue;
        const int j = g.index(q[0], q[1]);
        if (mask[static_cast<std::size_t>(j)] && label[static_cast<std::size_t>(j)] < 0) {
          label[static_cast<std::size_t>(j)] = start;
          stack.push_back(j);
        }
      }
    }
    all.push_back(current);
  }
  return all;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * (v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

double handle_grip_out(const std::vector<double>& outs, const std::vector<double>& ys,
                       const std::vector<double>& zs) {
  const double front = percentile(outs, 0.9);
  std::vector<double> face_y, face_z;
  for (std::size_t i = 0; i < outs.size(); ++i) {
    if (outs[i] < front - 0.01) continue;
    face_y.push_back(ys[i]);
    face_z.push_back(zs[i]);
  }
  const double longest = std::max(percentile(face_y, 0.98) - percentile(face_y, 0.02),
                                  percentile(face_z, 0.98) - percentile(face_z, 0.02));
  if (longest < 0.045) return front;
  return std::max(0.0, front - 0.008);
}

// The extent of a front along one axis from its points' coordinates `along` it and `across` it:
// per 2 cm stretch across, the outermost points; then the 75th percentile of those outwards.
// Something in front of part of a side (the demonstrator's arm) shortens only the stretches it
// hides, and a few stray points beyond a side move only their own stretch.
std::pair<double, double> side_extent(const std::vector<double>& along,
                                      const std::vector<double>& across) {
  const double lo = percentile(along, 0.005), hi = percentile(along, 0.995);
  if (along.size() < 40) return {lo, hi};
  const double c0 = percentile(across, 0.005), c1 = percentile(across, 0.995);
  const double bin = 0.02;
  const int bins = std::clamp(static_cast<int>(std::ceil((c1 - c0) / bin)), 1, 400);
  std::vector<double> mins(static_cast<std::size_t>(bins), 1e9), maxs(mins.size(), -1e9);
  std::vector<int> count(mins.size(), 0);
  for (std::size_t i = 0; i < along.size(); ++i) {
    if (across[i] < c0 || across[i] > c1) continue;
    const auto b = static_cast<std::size_t>(std::clamp((across[i] - c0) / bin, 0.0, bins - 1.0));
    mins[b] = std::min(mins[b], along[i]);
    maxs[b] = std::max(maxs[b], along[i]);
    ++count[b];
  }
  std::vector<double> low, high;
  for (std::size_t b = 0; b < mins.size(); ++b) {
    if (count[b] < 3) continue;
    low.push_back(mins[b]);
    high.push_back(maxs[b]);
  }
  if (low.size() < 3) return {lo, hi};
  return {percentile(low, 0.25), percentile(high, 0.75)};
}

}  // namespace detail

namespace {

using detail::Plane;
using Clock = std::chrono::steady_clock;

using detail::components;
using detail::Grid;
using detail::percentile;
using detail::side_extent;

// Largest 4-connected region of `mask` on the grid.
std::vector<int> largest_component(const std::vector<char>& mask, const Grid& g) {
  std::vector<int> best;
  for (auto& c : components(mask, g)) {
    if (c.size() > best.size()) best = std::move(c);
  }
  return best;
}

// The largest region together with the other regions of at least a tenth of its size: a front
// the demonstrator's arm cuts in two is still one front (its pieces are inliers of one plane).
std::vector<int> main_regions(const std::vector<char>& mask, const Grid& g) {
  auto all = components(mask, g);
  std::size_t largest = 0;
  for (const auto& c : all) largest = std::max(largest, c.size());
  std::vector<int> out;
  for (const auto& c : all) {
    if (c.size() * 10 >= largest && c.size() >= 20) out.insert(out.end(), c.begin(), c.end());
  }
  return out;
}

// A person pulls a drawer at up to about 1 m/s; followed faster than this, the "front" is
// something else (pieces of a turning door, the arm) or it was lost and found again elsewhere.
constexpr double kMaxDrawerSpeed = 2.0;
// A front whose side was hidden in every frame (a lit drawer's, a dark front's) has a size that
// is only a lower bound: its confidence is multiplied by this, never up to a confident answer
// (on nine datasets, 1700 recordings, 12 of 14 such lit drawers were right; seed 23's sample
// 130, 7 cm too narrow, had confidence 0.6 with the lit drawers' factor 0.6 before).
constexpr double kHiddenSideFactor = 0.45;
// A handle placed where the demonstrator's hand held it (under the arm or hand in every frame
// that showed the part closed) is off by up to the hand's thickness, more than the 1 cm a grip
// allows: never a confident answer (on ten datasets, 1900 recordings, 3 of 7 such answers were
// right; seed 31's sample 117, 5 cm off, had confidence 0.50 with the factor 0.5 before).
constexpr double kHandPlacedHandleFactor = 0.45;
// The narrowest side a drawer's or door's front may have (the smallest fronts the simulator's
// presets draw are 8 cm across).
constexpr double kMinFrontSide = 0.03;

bool camera_moved(const DepthSequence& s, std::string& why) {
  const auto& p0 = s.tcp_poses.front();
  for (std::size_t k = 1; k < s.tcp_poses.size(); ++k) {
    const auto& p = s.tcp_poses[k];
    const double dt = std::hypot(p[0] - p0[0], p[1] - p0[1], p[2] - p0[2]);
    const double dr = std::hypot(p[3] - p0[3], p[4] - p0[4], p[5] - p0[5]);
    if (dt > 0.002 || dr > 0.0035) {
      std::ostringstream out;
      out << "camera moved during the recording: the capture pose of frame " << k << " is "
          << dt * 1000.0 << " mm / " << dr * 180.0 / M_PI
          << " deg from frame 0's; keep the robot still while the person demonstrates";
      why = out.str();
      return true;
    }
  }
  return false;
}

// Most of the view changed depth between the first and the last frame, but as a front that
// fills it does when pulled straight out: in the last frame the changed cells are one plane (80 %
// of them); in the reference, a plane parallel to it (within 2 degrees) at least 3 cm farther
// holds 40 % of them (the closed front) and nearly all the others lie behind the pulled-out one
// (what it now hides); the cells that kept their depth (within 1 cm, at least 2 % of the valid
// ones) are something else (80 % off the closed front's plane). A camera that moved would have
// moved those too.
bool pulled_front_fills_view(const DepthSequence& s, const std::vector<float>& reference,
                             const detail::Grid& g, double inlier_m) {
  const auto& in = s.intrinsics;
  const auto& last = s.depth_m.back();
  std::vector<Eigen::Vector3d> first_pts, last_pts, kept;
  int valid = 0;
  for (int gv = 0; gv < g.rows; ++gv) {
    for (int gu = 0; gu < g.cols; ++gu) {
      const int u = gu * g.step, v = gv * g.step;
      const std::size_t p = static_cast<std::size_t>(v) * s.width() + u;
      const float z0 = reference[p], z1 = last[p];
      if (!std::isfinite(z0)) continue;
      ++valid;
      if (!std::isfinite(z1)) continue;
      const Eigen::Vector3d ray((u - in.cx) / in.fx, (v - in.cy) / in.fy, 1.0);
      if (std::abs(z1 - z0) > 0.03f) {
        first_pts.push_back(ray * z0);
        last_pts.push_back(ray * z1);
      } else if (std::abs(z1 - z0) < 0.01f) {
        kept.push_back(ray * z0);
      }
    }
  }
  if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
    std::fprintf(stderr, "view changed: %zu changed, %zu kept of %d valid\n", first_pts.size(),
                 kept.size(), valid);
  }
  if (first_pts.size() < 100 || kept.size() * 50 < static_cast<std::size_t>(valid)) return false;
  std::mt19937 rng(7);  // its own draws: the detector's generator is left as it was
  const auto plane_of = [&](const std::vector<Eigen::Vector3d>& pts,
                            std::size_t tenths) -> std::optional<Plane> {
    auto pl = detail::ransac_plane(pts, inlier_m, 200, rng);
    if (!pl) return std::nullopt;
    std::size_t on = 0;
    for (const auto& q : pts) on += std::abs(pl->distance(q)) < inlier_m;
    if (on * 10 < pts.size() * tenths) return std::nullopt;
    if (pl->n.z() < 0) pl = Plane{-pl->n, -pl->d};  // facing away from the camera
    return pl;
  };
  const auto p0 = plane_of(first_pts, 4), p1 = plane_of(last_pts, 8);
  if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
    std::fprintf(stderr, "view changed: planes %d %d", p0 ? 1 : 0, p1 ? 1 : 0);
    if (p0 && p1) std::fprintf(stderr, " dot %.5f, %.3f -> %.3f", p0->n.dot(p1->n), p0->d, p1->d);
    std::fprintf(stderr, "\n");
  }
  if (!p0 || !p1) return false;
  if (p0->n.dot(p1->n) < std::cos(2.0 * M_PI / 180.0) || p0->d - p1->d < 0.03) return false;
  std::size_t behind = 0;
  for (const auto& q : first_pts) behind += p1->distance(q) > inlier_m;
  if (behind * 100 < first_pts.size() * 95) return false;
  std::size_t off = 0;
  for (const auto& q : kept) off += std::abs(p0->distance(q)) > 0.01;
  return off * 10 >= kept.size() * 8;
}

// A plane found among one frame's moved points, and its region (grid cells).
struct SeenPlane {
  int frame;
  Plane plane;
  std::vector<int> region;
};

struct Candidate {
  Hypothesis h;
  std::vector<int> region;  // grid cells of the front in the key frame
  Plane closed, open;
  int key_frame = 0;
  Eigen::Vector3d x_A, y_A, z_A;  // canonical axes (camera frame)
  Eigen::Vector3d centre0;        // front centre at the first state
  std::vector<double> states;
  Eigen::Vector3d hinge_point, hinge_axis, closed_dir, open_side;
  // Doors: from hinge_point (where the front's planes meet: the line the tracking turns the
  // front's face about) to the hinge's axis behind the face; the model reports the axis.
  Eigen::Vector3d hinge_to_axis = Eigen::Vector3d::Zero();
  double door_reach = 0.0, door_v0 = 0.0, door_v1 = 0.0;
  int track_frames = 0;  // frames in which this plane was found among the moved points
  std::vector<std::vector<int>> support;  // drawers: the front's cells in every frame
  bool truncated = false;                 // a side of the front never cleared the image border
  bool occluded = false;  // a side was hidden (by something in front of it) in every frame
  // Doors: the closed panel in the reference shows the measured size, clear of the image border
  // (its reach and its extent along the hinge agree with the measured ones within 1.5 cm).
  bool size_seen_closed = false;
  double track_turn_rad = 0.0;  // largest angle between the key plane and another of the track
  Plane other_state;            // that other plane
  double max_jump = 0.0;
  double jump_ratio = 0.0;  // the largest step between two frames over the largest state
  double key_offset = 0.0;  // the key plane's offset (its track member's d)
  int tracked_frames = 0;
  double first_closed_fraction = 0.0;         // drawers: see track_drawer
  std::vector<double> door_lows, door_highs;  // doors: the panel's extent along the hinge
  // Doors: the panel's reach in the frames that show its far edge, and per frame the panel's
  // cells at its angle.
  std::vector<double> door_clear_reaches;
  std::vector<std::vector<int>> door_cells;
  // Doors found by the hinge search (hinge_search): their closed plane, hinge and largest angle.
  std::optional<Plane> forced_closed;
  std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> forced_hinge;  // point, axis
  double forced_angle = 0.0;
  bool closed_found = false;                        // evaluate found the plane it closed onto
  double hinge_gap_m = 0.0, hinge_gap_max_m = 1.0;  // doors: the open panel's start, its limit
  double hinge_gap_seen_through = 1.0;  // of the gap's points seen, those behind the panel
  double max_speed = 0.0;        // drawers: the largest change of state between frames, per second
  bool force_prismatic = false;  // evaluate as a drawer whatever the track's planes turned
  double open_coverage = 0.0;    // drawers: the front's share of its key region while open
  double closed_angle = 0.0;     // between the key plane and the plane behind it in frame 0
  std::vector<double> normal_dev;  // drawers: per frame, its support's plane against the normal
  double open_normal_dev = 0.0;    // drawers: that angle while open (75th percentile, rad)
  // Doors from the hinge search: the share of the moved points in front of the face its
  // states account for (1 otherwise).
  double hinge_explained = 1.0;
  // The handle found was a patch joined to something standing out farther than a handle does
  // (the arm, the hand on it), and no frame showed it bare: its place is the hand's.
  bool handle_on_arm = false;
};

// The canonical front frame S_A as a 4x4 matrix: axes x_A, y_A, z_A and origin, camera frame.
Eigen::Matrix4d frame_matrix(const Eigen::Vector3d& x_A, const Eigen::Vector3d& y_A,
                             const Eigen::Vector3d& z_A, const Eigen::Vector3d& origin) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 1>(0, 0) = x_A;
  T.block<3, 1>(0, 1) = y_A;
  T.block<3, 1>(0, 2) = z_A;
  T.block<3, 1>(0, 3) = origin;
  return T;
}

// Seen far from its normal, a front's far edge lies at a grazing angle (little or no depth
// there) and its width is unreliable: measured on the simulated L515, success falls from about
// 70 % within 35 degrees to none beyond 55. Confidence follows.
void doubt_oblique_view(DetectionResult& r, const Eigen::Vector3d& x_A,
                        const Eigen::Vector3d& centre) {
  const double view_deg =
      std::acos(std::clamp(x_A.dot(centre.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
  if (view_deg <= 35.0) return;
  r.confidence *= std::max(0.2, 1.0 - 0.035 * (view_deg - 35.0));
  r.reason += "; seen " + std::to_string(static_cast<int>(std::lround(view_deg))) +
              " deg off its normal, so its size is less certain: record from more in front";
}

// A front cut by the image border: its size (and centre) are only lower bounds.
void doubt_cut(DetectionResult& r) {
  r.confidence *= 0.3;
  r.reason +=
      "; the front runs out of the image, so its width, height and centre are lower "
      "bounds: record from farther away";
}

class Detector {
 public:
  Detector(const DepthSequence& s, const DetectorOptions& o) : s_(s), o_(o), rng_(o.seed) {
    g_.step = std::max(1, o.grid_step_px);
    g_.cols = s.width() / g_.step;
    g_.rows = s.height() / g_.step;
    up_ = o.up_in_camera ? o.up_in_camera->normalized() : Eigen::Vector3d(0, -1, 0);
    // The scene before anything was opened: per pixel the farthest depth over the first fifth
    // of the recording (the person's arm reaches in then and would otherwise hide parts of the
    // closed front in frame 0).
    const std::size_t n = s.depth_m.front().size();
    const std::size_t last = std::max<std::size_t>(1, s.depth_m.size() / 5);
    reference_ = s.depth_m.front();
    for (std::size_t k = 1; k <= last && k < s.depth_m.size(); ++k) {
      const auto& d = s.depth_m[k];
      for (std::size_t i = 0; i < n; ++i) {
        if (std::isfinite(d[i]) && (!std::isfinite(reference_[i]) || d[i] > reference_[i])) {
          reference_[i] = d[i];
        }
      }
    }
    // Frames whose depth image came back (almost) empty say nothing about the part.
    std::vector<int> valid(s.depth_m.size(), 0);
    for (std::size_t k = 0; k < s.depth_m.size(); ++k) {
      for (std::size_t i = 0; i < n; i += 16) valid[k] += std::isfinite(s.depth_m[k][i]);
    }
    const int most = *std::max_element(valid.begin(), valid.end());
    blank_.assign(s.depth_m.size(), 0);
    for (std::size_t k = 1; k < s.depth_m.size(); ++k) blank_[k] = valid[k] * 20 < most;
  }

  DetectionResult run();

 private:
  DetectionResult run_lit();
  // The lit result, or a dark front's (detail::find_dark_front) where the lit path found
  // nothing or only something in front of the dark front.
  void consider_dark_front(DetectionResult& r);
  // The reference scene's point at a grid cell.
  std::optional<Eigen::Vector3d> ref_at(int cell) const {
    const int u = (cell % g_.cols) * g_.step, v = (cell / g_.cols) * g_.step;
    const float z = reference_[static_cast<std::size_t>(v) * s_.width() + u];
    if (!std::isfinite(z)) return std::nullopt;
    const auto& in = s_.intrinsics;
    return Eigen::Vector3d((u - in.cx) / in.fx * z, (v - in.cy) / in.fy * z, z);
  }
  std::optional<Eigen::Vector3d> at(int k, int cell) const {
    return detail::point_at(s_, k, (cell % g_.cols) * g_.step, (cell / g_.cols) * g_.step);
  }
  const std::vector<char>& moved_mask(int k) const;
  // States of frames without depth (a dropped depth image): between their neighbours'.
  void fill_blank_frames(std::vector<double>& states) const { fill_frames(states, blank_); }
  // States of the frames in `gaps` interpolated between the frames either side (the last
  // state held after the end).
  static void fill_frames(std::vector<double>& states, const std::vector<char>& gaps) {
    for (std::size_t k = 1; k < states.size(); ++k) {
      if (!gaps[k]) continue;
      std::size_t next = k;
      while (next < states.size() && gaps[next]) ++next;
      const double a = states[k - 1], b = next < states.size() ? states[next] : a;
      for (std::size_t j = k; j < next; ++j) {
        states[j] =
            a + (b - a) * static_cast<double>(j - k + 1) / static_cast<double>(next - k + 1);
      }
      k = next;
    }
  }
  void evaluate(Candidate& c) const;
  void track_drawer(Candidate& c) const;
  void track_door(Candidate& c) const;
  std::optional<double> closed_door_reach(const Candidate& c) const;
  std::size_t pixel_of(int cell) const {
    return static_cast<std::size_t>((cell / g_.cols) * g_.step) * s_.width() +
           static_cast<std::size_t>((cell % g_.cols) * g_.step);
  }
  // The closed door's place: the cells whose rays cross the closed panel (away from its edges),
  // the depth at which they do, and the depth's change per metre off the plane along the ray.
  // The same in every frame.
  struct PlaceCell {
    int cell;
    double z, z_per_m;
  };
  std::vector<PlaceCell> door_place(const Candidate& c) const {
    std::vector<PlaceCell> out;
    const auto& in = s_.intrinsics;
    for (int cell = 0; cell < g_.cols * g_.rows; ++cell) {
      const Eigen::Vector3d ray(((cell % g_.cols) * g_.step - in.cx) / in.fx,
                                ((cell / g_.cols) * g_.step - in.cy) / in.fy, 1.0);
      const double n_r = c.closed.n.dot(ray);
      if (std::abs(n_r) < 1e-9) continue;
      const double z = c.closed.d / n_r;
      if (z <= 0.0) continue;
      const Eigen::Vector3d q = ray * z - c.hinge_point;
      const double along = q.dot(c.hinge_axis), across = q.dot(c.closed_dir);
      if (along < c.door_v0 + 0.02 || along > c.door_v1 - 0.02) continue;
      if (across < 0.15 * c.door_reach || across > 0.9 * c.door_reach) continue;
      out.push_back({cell, z, 1.0 / std::abs(n_r)});
    }
    return out;
  }
  // The share of the closed door's place whose reference depth lies on the closed plane.
  double door_place_closed_fraction(const Candidate& c) const {
    const std::vector<PlaceCell> place = door_place(c);
    std::size_t on = 0, seen = 0;
    for (const PlaceCell& pc : place) {
      const float z = reference_[pixel_of(pc.cell)];
      if (!std::isfinite(z)) continue;
      ++seen;
      on += std::abs(z - pc.z) < o_.plane_inlier_m * pc.z_per_m;
    }
    return seen < place.size() / 2 || seen == 0
               ? 0.0
               : static_cast<double>(on) / static_cast<double>(seen);
  }
  // Whether two hypotheses are the same moving part: a door's pieces that the key frames cut
  // apart (the arm across the panel) turn about one line, reach as far from it and follow the
  // same angles; a drawer's lie in one plane and follow the same travel.
  static bool same_part(const Candidate& a, const Candidate& b) {
    if (a.h.cls != b.h.cls || a.states.size() != b.states.size() || a.states.empty()) return false;
    const bool door = a.h.cls == ArticulationClass::kDoor;
    if (!door && a.h.cls != ArticulationClass::kDrawer) return false;
    const double moved = door ? 0.05 : 0.02, agree = door ? 0.05 : 0.01;
    std::vector<double> diffs;
    for (std::size_t k = 0; k < a.states.size(); ++k) {
      if (std::max(a.states[k], b.states[k]) >= moved) {
        diffs.push_back(std::abs(a.states[k] - b.states[k]));
      }
    }
    if (diffs.size() < 3 || percentile(diffs, 0.5) > agree) return false;
    if (door) {
      const Eigen::Vector3d ax = a.hinge_axis.normalized();
      if (std::abs(ax.dot(b.hinge_axis.normalized())) < std::cos(3.0 * M_PI / 180.0)) return false;
      const Eigen::Vector3d d = b.hinge_point - a.hinge_point;
      return (d - ax * d.dot(ax)).norm() <= 0.02 && std::abs(a.door_reach - b.door_reach) <= 0.03 &&
             a.closed_dir.dot(b.closed_dir) >= 0.95;
    }
    return a.x_A.dot(b.x_A) >= std::cos(3.0 * M_PI / 180.0) &&
           std::abs(a.closed.distance(b.centre0)) <= 0.01;
  }
  // How far a door's hinge is from the nearer of vertical and horizontal-in-its-front (degrees).
  double hinge_tilt_deg(const Candidate& c) const {
    const Eigen::Vector3d a = c.hinge_axis.normalized();
    const double to_up = std::acos(std::clamp(std::abs(a.dot(up_)), 0.0, 1.0));
    const double to_level = std::asin(std::clamp(std::abs(a.dot(up_)), 0.0, 1.0));
    return std::min(to_up, to_level) * 180.0 / M_PI;
  }
  struct HingeFound {
    Eigen::Vector3d point, axis;
    int frame = 0;           // where the door was found at its largest angle
    double angle = 0.0;      // that angle
    std::vector<int> cells;  // the panel's cells there
    double explained = 0.0;  // share of the moved points in front of the face the door explains
    Eigen::Vector3d to_axis = Eigen::Vector3d::Zero();  // from `point` to the axis behind the face
  };
  std::optional<HingeFound> hinge_search(const Candidate& c) const;
  std::optional<std::pair<double, double>> closed_door_span(const Candidate& c) const;
  std::vector<int> closed_region(const Candidate& c, double v_lo, double v_hi, double x_lo,
                                 double x_hi, const std::function<bool(double x, double v)>& counts,
                                 std::vector<double>& xs, std::vector<double>& vs) const;
  bool at_image_border(int cell) const;  // within three grid cells of the image border
  std::optional<double> clear_door_reach(const Candidate& c, int k, double angle,
                                         const std::vector<std::pair<double, double>>& far) const;
  // `under_hand`: also look for the bare handle under the demonstrator's hand (the chosen
  // hypothesis; the others keep the first patch found, for the operator to accept).
  // `on_arm`, where given: whether the handle returned is a patch joined to the arm that no
  // frame showed bare.
  std::optional<Eigen::Vector3d> find_handle(const Candidate& c, bool under_hand = true,
                                             bool* on_arm = nullptr) const;
  // `to_axis`: from the line found (where the front's planes meet the closed one) to the
  // hinge's axis behind the front (see the definition).
  bool consensus_hinge(const Candidate& c, const Eigen::Vector3d& mean0, Eigen::Vector3d& point,
                       Eigen::Vector3d& axis, int& planes, Eigen::Vector3d& to_axis) const;

  const DepthSequence& s_;
  const DetectorOptions& o_;
  Grid g_;
  Eigen::Vector3d up_;
  mutable std::mt19937 rng_;
  std::vector<float> reference_;
  std::vector<SeenPlane> seen_;  // every frame's moving planes
  mutable std::vector<std::vector<char>> moved_cache_;
  std::vector<char> blank_;  // per frame: (almost) no depth at all
  bool camera_moved_ = false;
};

const std::vector<char>& Detector::moved_mask(int k) const {
  // Computed once per frame (the tracks ask for every frame's mask again and again).
  if (moved_cache_.size() != s_.depth_m.size()) moved_cache_.assign(s_.depth_m.size(), {});
  auto& m = moved_cache_[static_cast<std::size_t>(k)];
  if (!m.empty()) return m;
  m.assign(static_cast<std::size_t>(g_.cols * g_.rows), 0);
  const auto& d0 = reference_;
  const auto& dk = s_.depth_m[static_cast<std::size_t>(k)];
  for (int gv = 0; gv < g_.rows; ++gv) {
    for (int gu = 0; gu < g_.cols; ++gu) {
      const std::size_t p = static_cast<std::size_t>(gv * g_.step) * s_.width() + gu * g_.step;
      const float a = d0[p], b = dk[p];
      // Moved: came closer, or appeared where frame 0 had no depth (out of range behind it).
      if (std::isfinite(b) && (std::isfinite(a) ? a - b > o_.motion_threshold_m : true)) {
        m[static_cast<std::size_t>(g_.index(gu, gv))] = 1;
      }
    }
  }
  return m;
}

void Detector::track_drawer(Candidate& c) const {
  // Offset of the front along its normal in every frame, by vote among the frame's moved points
  // (the front gives one offset; the arm and the drawer's sides spread theirs). The closed
  // offset comes from the first frame where the front is seen moving: its pixels there still
  // overlap the closed footprint, and in frame 0 they show the closed front.
  const Eigen::Vector3d n = c.open.n;
  const double d_key = c.open.d;
  const int frames = static_cast<int>(s_.depth_m.size());
  std::vector<std::optional<double>> offset(static_cast<std::size_t>(frames));
  std::vector<std::vector<int>>& cells_at = c.support;
  cells_at.assign(static_cast<std::size_t>(frames), {});
  const int need = std::max(30, static_cast<int>(c.region.size() / 8));
  // A drawer front slides along its normal: across the normal it stays where the key frame
  // shows it. Only moved points within that footprint (and a margin) vote for its offset, so
  // that something passing by in front (parallel to the front, at its own offset) does not.
  Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  double lo1 = 0, hi1 = 0, lo2 = 0, hi2 = 0;
  constexpr double kGrow = 0.10;
  {
    std::vector<double> s1, s2;
    for (int cell : c.region) {
      if (const auto p = at(c.key_frame, cell)) {
        s1.push_back(e1.dot(*p));
        s2.push_back(e2.dot(*p));
      }
    }
    const double margin = 0.05;
    lo1 = percentile(s1, 0.01) - margin;
    hi1 = percentile(s1, 0.99) + margin;
    lo2 = percentile(s2, 0.01) - margin;
    hi2 = percentile(s2, 0.99) + margin;
  }
  // The closed front's offset: the nearest offset behind the open front that many of its
  // pixels see in the reference scene (farther back: the interior, a wall, the floor).
  double closed_guess = c.closed.d;
  {
    std::vector<double> behind;
    for (int cell : c.region) {
      if (const auto p = ref_at(cell)) behind.push_back(n.dot(*p));
    }
    const double lo = d_key + 0.02, bin = 0.004;
    const int bins = 150;
    std::vector<int> hist(bins, 0);
    for (double b : behind) {
      const int i = static_cast<int>((b - lo) / bin);
      if (b >= lo && i < bins) ++hist[static_cast<std::size_t>(i)];
    }
    const int need_closed = std::max(20, static_cast<int>(c.region.size() / 10));
    for (int i = 1; i + 1 < bins; ++i) {
      const auto u = static_cast<std::size_t>(i);
      if (hist[u - 1] + hist[u] + hist[u + 1] >= need_closed) {
        closed_guess = lo + (i + 0.5) * bin;
        break;
      }
    }
  }
  // Whether the front, last seen at frame `back` moving towards its closed offset as fast as
  // between its two last sightings, would be within 4 cm of closed (or past it) by frame k.
  const auto closing_by = [&](int back, int k) {
    const auto& last = offset[static_cast<std::size_t>(back)];
    if (!last) return false;
    for (int b2 = back - 1; b2 >= 1; --b2) {
      const auto& before = offset[static_cast<std::size_t>(b2)];
      if (!before) continue;
      const double speed = (*last - *before) / (back - b2);
      const double to_closed = closed_guess - *last;
      if (speed * to_closed <= 0.0 || std::abs(to_closed) < 1e-9) return false;
      return std::abs(speed) * (k - back) > std::abs(to_closed) - 0.04;
    }
    return false;
  };
  // Two passes: first following the front from its closed offset, continuously; if that finds
  // nothing, anywhere in the range.
  for (const bool strict : {true, false}) {
    std::fill(offset.begin(), offset.end(), std::nullopt);
    c.normal_dev.assign(static_cast<std::size_t>(frames), 0.0);
    for (auto& cl : cells_at) cl.clear();
    for (int k = 1; k < frames; ++k) {
      const std::vector<char>& m = moved_mask(k);
      std::vector<double> values, inside;
      std::vector<int> cells;
      for (int cell = 0; cell < static_cast<int>(m.size()); ++cell) {
        if (!m[static_cast<std::size_t>(cell)]) continue;
        if (const auto p = at(k, cell)) {
          values.push_back(n.dot(*p));
          cells.push_back(cell);
          const double t1 = e1.dot(*p), t2 = e2.dot(*p);
          if (t1 > lo1 && t1 < hi1 && t2 > lo2 && t2 < hi2) inside.push_back(values.back());
        }
      }
      // A front moves a few centimetres per frame: look near the last offset first, then in the
      // whole range.
      std::optional<double> v;
      bool seen_before = false;
      for (int back = k - 1; back >= 1 && !v; --back) {
        if (!offset[static_cast<std::size_t>(back)]) continue;
        const double prev = *offset[static_cast<std::size_t>(back)];
        // Pulled by hand, a front keeps its speed from one frame to the next: the window
        // reaches on in the direction it was moving (a box passing near its last offset must
        // not take over while the front has moved on beyond a fixed window).
        double ahead = 0.0;
        if (back == k - 1 && back >= 2 && offset[static_cast<std::size_t>(back - 1)]) {
          ahead = prev - *offset[static_cast<std::size_t>(back - 1)];
        }
        v = detail::vote(inside, prev - 0.08 + std::min(0.0, ahead),
                         prev + 0.08 + std::max(0.0, ahead), 0.004, need);
        // Lost for a while (occluded): it may have moved on, but not jumped.
        if (!v && strict) {
          // A front that was closed again opens from closed, whatever passes by meanwhile; so
          // does one lost while it was being pushed shut at a speed that brought it there (its
          // last centimetres no longer count as moved).
          const bool was_closed = std::abs(prev - closed_guess) < 0.04 || closing_by(back, k);
          const double reach = was_closed ? 0.15 : std::min(0.45, 0.15 * (k - back));
          v = detail::vote(inside, prev - reach, prev + reach, 0.004, need);
        }
        seen_before = true;
        break;
      }
      if (!v && strict && !seen_before) {
        // First seen: the front starts from its closed offset.
        v = detail::vote(inside, closed_guess - 0.15, closed_guess + 0.01, 0.004, need);
      }
      if (!v && !strict) v = detail::vote(inside, d_key - 0.45, d_key + 0.45, 0.004, need);
      if (v) {
        std::vector<int> support;
        std::vector<Eigen::Vector3d> pts;
        for (std::size_t i = 0; i < cells.size(); ++i) {
          if (std::abs(values[i] - *v) < o_.plane_inlier_m) {
            support.push_back(cells[i]);
            pts.push_back(*at(k, cells[i]));
          }
        }
        // The supporting points must be a patch of the front (spread in two directions across
        // the normal), not a slice through the arm that happens to lie at one offset.
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (const auto& p : pts) mean += p;
        mean /= static_cast<double>(pts.size());
        Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
        for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
        cov /= static_cast<double>(pts.size());
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
        const bool patch = std::abs(es.eigenvectors().col(0).dot(n)) > 0.95 &&
                           std::sqrt(std::max(0.0, es.eigenvalues()(1))) > 0.02;
        if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
          std::fprintf(stderr, "  drawer frame %d moved %zu offset %.3f support %zu patch %d\n", k,
                       values.size(), *v, pts.size(), patch ? 1 : 0);
        }
        if (patch) {
          offset[static_cast<std::size_t>(k)] = *v;
          // The front also lies where the reference saw something as near (the demonstrator's
          // arm resting there while the recording began): its cells on the plane, connected to
          // the moved ones and within the footprint, belong to it too.
          {
            std::vector<char> in(m.size(), 0);
            std::vector<int> queue = support;
            for (int cell : support) in[static_cast<std::size_t>(cell)] = 1;
            for (std::size_t qi = 0; qi < queue.size(); ++qi) {
              const int cell = queue[qi];
              const int gu = cell % g_.cols, gv = cell / g_.cols;
              const int nb[4][2] = {{gu + 1, gv}, {gu - 1, gv}, {gu, gv + 1}, {gu, gv - 1}};
              for (const auto& q : nb) {
                if (q[0] < 0 || q[1] < 0 || q[0] >= g_.cols || q[1] >= g_.rows) continue;
                const int nc = g_.index(q[0], q[1]);
                if (in[static_cast<std::size_t>(nc)]) continue;
                in[static_cast<std::size_t>(nc)] = 1;
                const auto p = at(k, nc);
                if (!p || std::abs(n.dot(*p) - *v) >= o_.plane_inlier_m) continue;
                // Up to 10 cm beyond the voting footprint where the reference saw something
                // nearer there (the key frame's region ends where the front never came nearer
                // than the reference's arm, and the front goes on), not a static surface that
                // happens to lie in the front's plane.
                const double t1 = e1.dot(*p), t2 = e2.dot(*p);
                if (t1 < lo1 - kGrow || t1 > hi1 + kGrow || t2 < lo2 - kGrow || t2 > hi2 + kGrow) {
                  continue;
                }
                if (t1 < lo1 || t1 > hi1 || t2 < lo2 || t2 > hi2) {
                  const auto r = ref_at(nc);
                  if (!r || r->z() > p->z() - o_.motion_threshold_m) continue;
                }
                queue.push_back(nc);
              }
            }
            support = std::move(queue);
          }
          cells_at[static_cast<std::size_t>(k)] = std::move(support);
          const Plane fit = detail::fit_plane(pts);
          c.normal_dev[static_cast<std::size_t>(k)] =
              std::acos(std::clamp(std::abs(fit.n.dot(n)), 0.0, 1.0));
        }
      }
    }
    if (std::any_of(offset.begin(), offset.end(), [](const auto& o) { return o.has_value(); })) {
      break;
    }
  }
  int first = -1;
  for (int k = 1; k < frames && first < 0; ++k) {
    if (offset[static_cast<std::size_t>(k)]) first = k;
  }
  double d0 = c.closed.d;
  if (first > 0) {
    std::vector<double> values;
    for (int cell : cells_at[static_cast<std::size_t>(first)]) {
      if (const auto p = ref_at(cell)) values.push_back(n.dot(*p));
    }
    const double df = *offset[static_cast<std::size_t>(first)];
    const int need0 = std::max(20, static_cast<int>(values.size() / 5));
    if (const auto v = detail::vote(values, df + 0.004, df + 0.25, 0.004, need0)) d0 = *v;
    // Where the front is first seen moving it still covers its closed footprint: how much of it
    // saw the closed front there in the reference (the whole key region may not: in oblique
    // views the open front hides the scene beside and behind its footprint).
    int on = 0;
    for (double val : values) on += std::abs(val - d0) < o_.plane_inlier_m;
    c.first_closed_fraction =
        values.empty() ? 0.0 : static_cast<double>(on) / static_cast<double>(values.size());
  }
  c.closed = {n, d0};
  c.states.assign(static_cast<std::size_t>(frames), 0.0);
  c.tracked_frames = 1;
  for (int k = 1; k < frames; ++k) {
    if (offset[static_cast<std::size_t>(k)]) {
      c.states[static_cast<std::size_t>(k)] = d0 - *offset[static_cast<std::size_t>(k)];
      ++c.tracked_frames;
    } else if (first < 0 || k < first) {
      c.states[static_cast<std::size_t>(k)] = 0.0;  // not moved yet
      ++c.tracked_frames;
    } else if (blank_[static_cast<std::size_t>(k)]) {
      c.states[static_cast<std::size_t>(k)] = c.states[static_cast<std::size_t>(k - 1)];
      ++c.tracked_frames;  // no depth in this frame: filled in below
    } else {
      // Moved points lost (closed again: nothing moved any more, or occluded): no motion left
      // means closed; otherwise the last value holds.
      // A front within the motion threshold of closed is not seen as moved any more.
      // So is one lost while it was being pushed shut fast enough to be there by now, whatever
      // else moves in the view.
      const std::vector<char>& m = moved_mask(k);
      int last_seen = k - 1;
      while (last_seen > 0 && !offset[static_cast<std::size_t>(last_seen)]) --last_seen;
      const bool still = std::count(m.begin(), m.end(), 1) < o_.min_moving_points ||
                         c.states[static_cast<std::size_t>(k - 1)] < 2.5 * o_.motion_threshold_m ||
                         (last_seen > 0 && closing_by(last_seen, k));
      c.states[static_cast<std::size_t>(k)] =
          still ? 0.0 : c.states[static_cast<std::size_t>(k - 1)];
      if (still) ++c.tracked_frames;
    }
  }
  fill_blank_frames(c.states);
  c.max_jump = 0.0;
  c.max_speed = 0.0;
  for (std::size_t k = 1; k < c.states.size(); ++k) {
    const double step = std::abs(c.states[k] - c.states[k - 1]);
    c.max_jump = std::max(c.max_jump, step);
    double dt = 0.1;
    if (s_.timestamps_s.size() == c.states.size()) {
      const double t = s_.timestamps_s[k] - s_.timestamps_s[k - 1];
      if (std::isfinite(t) && t > 1e-3) dt = t;
    }
    c.max_speed = std::max(c.max_speed, step / dt);
  }
  // How much of the key region the front covers while it is well open: a front that slides
  // keeps its whole face at one offset; a door's turning panel has only a strip at any offset.
  {
    const double peak = *std::max_element(c.states.begin(), c.states.end());
    std::vector<double> cover, dev;
    for (std::size_t k = 1; k < c.states.size(); ++k) {
      if (peak <= 0.0 || c.states[k] < 0.5 * peak || c.support[k].empty()) continue;
      cover.push_back(static_cast<double>(c.support[k].size()) /
                      static_cast<double>(std::max<std::size_t>(1, c.region.size())));
      dev.push_back(c.normal_dev[k]);
    }
    c.open_coverage = cover.empty() ? 0.0 : percentile(cover, 0.5);
    c.open_normal_dev = dev.empty() ? M_PI / 2 : percentile(dev, 0.75);
  }
}

void Detector::track_door(Candidate& c) const {
  // Angle of frame k: the moved points inside the door's swept volume vote for their angle
  // about the hinge (the panel gives one angle, the arm scattered ones); few moved points there
  // means closed.
  c.states.assign(s_.depth_m.size(), 0.0);
  c.door_cells.assign(s_.depth_m.size(), {});
  c.tracked_frames = 1;
  // Frames whose angle is not known (no depth, or the panel not found while the door is open):
  // interpolated between the frames either side.
  std::vector<char> gaps = blank_;
  // Seeing behind the closed panel's place (the face it closes onto, 1-2 cm behind it, or into
  // the cabinet) means the door is open, wherever its panel is (out of the image, edge-on,
  // behind the arm). The camera is on the front side.
  const std::vector<PlaceCell> through = door_place(c);
  const auto sees_behind = [&](int k) {
    int behind = 0;
    const auto& depth = s_.depth_m[static_cast<std::size_t>(k)];
    for (const PlaceCell& pc : through) {
      const float z = depth[pixel_of(pc.cell)];
      behind += std::isfinite(z) && z > pc.z + 0.01 * pc.z_per_m;  // 1 cm behind the plane
    }
    return behind;
  };
  // The share of the door's place that shows the closed plane (within 1 cm) in frame k.
  const auto shows_closed = [&](int k) {
    if (through.empty()) return 0.0;
    int on = 0;
    const auto& depth = s_.depth_m[static_cast<std::size_t>(k)];
    for (const PlaceCell& pc : through) {
      const float z = depth[pixel_of(pc.cell)];
      on += std::isfinite(z) && std::abs(z - pc.z) < 0.01 * pc.z_per_m;
    }
    return static_cast<double>(on) / static_cast<double>(through.size());
  };
  // Only where the reference, with the door closed, shows nothing there (else this is not the
  // place the candidate's door closes onto).
  const int need_all = std::max(20, static_cast<int>(c.region.size() / 20));
  const bool shut_in_reference = sees_behind(0) < need_all / 2;
  for (std::size_t k = 1; k < s_.depth_m.size(); ++k) {
    if (blank_[k]) {
      c.states[k] = c.states[k - 1];  // no depth in this frame: filled in below
      ++c.tracked_frames;
      continue;
    }
    // Most of the door's place showing the closed panel, and nothing behind it: closed, whatever
    // angle the arm's points in front of it would vote for (the arm leaving a door just shut).
    if (shut_in_reference && shows_closed(static_cast<int>(k)) >= 0.5 &&
        sees_behind(static_cast<int>(k)) < need_all) {
      c.states[k] = 0.0;
      ++c.tracked_frames;
      continue;
    }
    const std::vector<char>& m = moved_mask(static_cast<int>(k));
    std::vector<double> angles;
    std::vector<Eigen::Vector3d> points;
    // The moved points in the door's band along the hinge, within `limit` times its reach:
    // (angle, distance from the hinge, point).
    const auto gather = [&](double from_m, double limit, const auto& take) {
      for (int cell = 0; cell < static_cast<int>(m.size()); ++cell) {
        if (!m[static_cast<std::size_t>(cell)]) continue;
        const auto p = at(static_cast<int>(k), cell);
        if (!p) continue;
        const Eigen::Vector3d q = *p - c.hinge_point;
        const double along = q.dot(c.hinge_axis);
        if (along < c.door_v0 || along > c.door_v1) continue;
        const double dist = (q - c.hinge_axis * along).norm();
        if (dist < from_m || dist > limit * c.door_reach) continue;
        take(detail::door_angle(*p, c.hinge_point, c.hinge_axis, c.closed_dir, c.open_side), dist,
             *p, cell);
      }
    };
    // Near the hinge the panel barely moves and its points' angles scatter: not in the vote.
    std::vector<std::pair<double, double>> near;  // (angle, distance from the hinge)
    std::vector<int> cells;
    gather(0.02, 1.05, [&](double angle, double dist, const Eigen::Vector3d& p, int cell) {
      near.emplace_back(angle, dist);
      cells.push_back(cell);
      if (dist < 0.3 * c.door_reach) return;
      angles.push_back(angle);
      points.push_back(p);
    });
    // The points at a voted angle must be a patch of the panel (spread across the hinge's
    // half-plane, which contains the hinge direction), not a slice through the arm.
    const auto is_panel = [&](double angle) {
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      std::vector<Eigen::Vector3d> on;
      for (std::size_t i = 0; i < angles.size(); ++i) {
        if (std::abs(angles[i] - angle) < 0.015) on.push_back(points[i]);
      }
      if (on.size() < 10) return false;
      for (const auto& p : on) mean += p;
      mean /= static_cast<double>(on.size());
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (const auto& p : on) cov += (p - mean) * (p - mean).transpose();
      cov /= static_cast<double>(on.size());
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
      return std::abs(es.eigenvectors().col(0).dot(c.hinge_axis)) < 0.3 &&
             std::sqrt(std::max(0.0, es.eigenvalues()(1))) > 0.02;
    };
    const int need = need_all;
    // A door turns little from one frame to the next: look near the last angle first, and only
    // then anywhere (the arm in the door's volume gives scattered angles of its own).
    const double prev = c.states[k - 1];
    auto v = detail::vote(angles, std::max(0.0, prev - 0.35), prev + 0.35, 0.01, need);
    if (v && !is_panel(*v)) v.reset();
    // A closed door opens from closed (the arm reaching in before it does shows any angle).
    if (!v && prev < 0.1) v = detail::vote(angles, 0.0, 0.6, 0.01, need);
    if (!v && prev >= 0.1) v = detail::vote(angles, 0.0, 3.2, 0.01, need);
    if (v && !is_panel(*v)) v.reset();
    if (v) {
      c.states[k] = *v;
      ++c.tracked_frames;
      // The panel's extent along the hinge in this frame: its moved points at this angle, from
      // the key frame's band outwards in 1 cm bins (the key frame may have shown only a strip
      // of it, the rest behind the arm or joined to another plane), across gaps of up to 12 cm
      // (the arm across the panel). Only well open (0.15 rad): nearly closed, the panel is
      // hard to tell from the face beside it.
      {
        const double wide = 0.6, bin = 0.01;
        const int bins = static_cast<int>((c.door_v1 - c.door_v0 + 2 * wide) / bin) + 1;
        std::vector<int> hist(static_cast<std::size_t>(bins), 0);
        // Per bin the nearest and farthest of its points from the hinge (see panel_bin).
        std::vector<double> r_lo(static_cast<std::size_t>(bins), 1e9),
            r_hi(static_cast<std::size_t>(bins), -1e9);
        const auto count = [&](double along, double r) {
          const int b = static_cast<int>((along - c.door_v0 + wide) / bin);
          if (b < 0 || b >= bins) return;
          ++hist[static_cast<std::size_t>(b)];
          r_lo[static_cast<std::size_t>(b)] = std::min(r_lo[static_cast<std::size_t>(b)], r);
          r_hi[static_cast<std::size_t>(b)] = std::max(r_hi[static_cast<std::size_t>(b)], r);
        };
        for (std::size_t i = 0; i < angles.size(); ++i) {
          const Eigen::Vector3d q = points[i] - c.hinge_point;
          const double along = q.dot(c.hinge_axis);
          const double r = (q - c.hinge_axis * along).norm();
          if (std::abs(angles[i] - *v) * r <= 0.01) count(along, r);
        }
        // Beside the band: within 1 cm of the panel's plane at this angle.
        const Eigen::Vector3d dir = std::cos(*v) * c.closed_dir + std::sin(*v) * c.open_side;
        const Eigen::Vector3d off = -std::sin(*v) * c.closed_dir + std::cos(*v) * c.open_side;
        for (int cell = 0; cell < static_cast<int>(m.size()); ++cell) {
          if (!m[static_cast<std::size_t>(cell)]) continue;
          const auto p = at(static_cast<int>(k), cell);
          if (!p) continue;
          const Eigen::Vector3d q = *p - c.hinge_point;
          const double along = q.dot(c.hinge_axis);
          if ((along >= c.door_v0 && along <= c.door_v1) || std::abs(q.dot(off)) > 0.01) continue;
          const double out = q.dot(dir);
          if (out >= 0.3 * c.door_reach && out <= 1.05 * c.door_reach) count(along, out);
        }
        const int b0 = static_cast<int>(wide / bin), b1 = bins - 1 - b0;
        std::vector<int> core(hist.begin() + b0, hist.begin() + b1 + 1);
        int total = std::accumulate(core.begin(), core.end(), 0);
        if (total >= need && !core.empty() && *v >= 0.15) {
          std::nth_element(core.begin(), core.begin() + core.size() / 2, core.end());
          const int dense = std::max(3, core[core.size() / 2] / 4);
          const int max_gap = 12;
          int lo = b0, hi = b1;
          for (int b = b0 - 1, gap = 0; b >= 0 && gap <= max_gap; --b) {
            if (hist[static_cast<std::size_t>(b)] >= dense)
              lo = b, gap = 0;
            else
              ++gap;
          }
          for (int b = b1 + 1, gap = 0; b < bins && gap <= max_gap; ++b) {
            if (hist[static_cast<std::size_t>(b)] >= dense)
              hi = b, gap = 0;
            else
              ++gap;
          }
          // Within the band, a sparse bin whose points lie along one line (within 5 cm of one
          // distance from the hinge) is the hand holding the panel's far edge beside the panel,
          // which the key frame's plane took in.
          const auto panel_bin = [&](int b) {
            const auto i = static_cast<std::size_t>(b);
            return hist[i] >= dense && (r_hi[i] - r_lo[i] >= 0.05 || hist[i] >= 2 * dense);
          };
          // Within the key band the panel's own extent (the band's ends may be empty).
          if (lo == b0) {
            while (lo < hi && !panel_bin(lo)) ++lo;
          }
          if (hi == b1) {
            while (hi > lo && !panel_bin(hi)) --hi;
          }
          c.door_lows.push_back(c.door_v0 - wide + lo * bin);
          c.door_highs.push_back(c.door_v0 - wide + (hi + 1) * bin);
        }
      }
      // The panel's cells: within 1.2 cm of its plane at that angle.
      for (std::size_t i = 0; i < near.size(); ++i) {
        if (std::abs(near[i].first - *v) * near[i].second < 0.012) {
          c.door_cells[k].push_back(cells[i]);
        }
      }
      // Beyond the reach the key frame showed (its far edge may have been out of the image or
      // hidden there): the panel's own continuation. Near closed, the far edge stands too
      // little in front of the face to be told apart from it.
      if (std::sin(*v) * c.door_reach >= 0.05) {
        std::vector<std::pair<double, double>> far;  // (angle, distance from the hinge)
        gather(0.3 * c.door_reach, 2.5,
               [&](double angle, double dist, const Eigen::Vector3d&, int) {
                 far.emplace_back(angle, dist);
               });
        if (const auto reach = clear_door_reach(c, static_cast<int>(k), *v, far)) {
          c.door_clear_reaches.push_back(*reach);
        }
      }
    } else if (shut_in_reference && sees_behind(static_cast<int>(k)) >= need) {
      c.states[k] = c.states[k - 1];  // open, but the panel was not found: filled in below
      gaps[k] = 1;
    } else if (static_cast<int>(angles.size()) < need) {
      c.states[k] = 0.0;  // nothing in the door's volume moved, and its place is shut: closed
      ++c.tracked_frames;
    } else {
      c.states[k] = c.states[k - 1];
    }
    if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
      std::fprintf(stderr,
                   "door frame %zu: %zu angles, %d behind, %.2f of %zu closed, need %d -> "
                   "%.3f%s%s\n",
                   k, angles.size(), sees_behind(static_cast<int>(k)),
                   shows_closed(static_cast<int>(k)), through.size(), need, c.states[k],
                   gaps[k] ? " (gap)" : "", shut_in_reference ? "" : " (place not shut at 0)");
    }
  }
  fill_frames(c.states, gaps);
  c.max_jump = 0.0;
  for (std::size_t k = 1; k < c.states.size(); ++k) {
    c.max_jump = std::max(c.max_jump, std::abs(c.states[k] - c.states[k - 1]));
  }
}

std::optional<Detector::HingeFound> Detector::hinge_search(const Candidate& c) const {
  // A door turns about a line in its closed plane, along "up": in every frame its panel's
  // points lie on one ray from that line, seen along it. For each position of the line across
  // the candidate (1 cm steps, then 2 mm) and each side the panel may lie on, the moved points
  // in front of the closed plane are binned by their angle about it; the frames' peaks add up.
  // The arm's points scatter over the angles, a panel's do not. Only vertical hinges: a flap's
  // horizontal one scores as well on the arm's points moving up and down in front of a door
  // (the tracked planes still find flaps).
  const Plane& pl = c.closed;
  std::vector<Eigen::Vector3d> p0;
  for (int cell : c.region) {
    if (const auto p = ref_at(cell)) p0.push_back(*p);
  }
  if (p0.size() < 50) return std::nullopt;
  Eigen::Vector3d o = Eigen::Vector3d::Zero();
  for (const auto& p : p0) o += p;
  o /= static_cast<double>(p0.size());
  o -= pl.n * pl.distance(o);
  const Eigen::Vector3d x_A = pl.n;
  Eigen::Vector3d z_A = up_ - x_A * x_A.dot(up_);
  if (z_A.norm() < 0.3) return std::nullopt;
  z_A.normalize();
  const Eigen::Vector3d y_A = z_A.cross(x_A);
  // Per frame, the moved points in front of the plane (at most 600, evenly).
  struct Pt {
    double along_y, along_z, out;
    int cell;
  };
  const int frames = static_cast<int>(s_.depth_m.size());
  std::vector<std::vector<Pt>> pts(static_cast<std::size_t>(frames));
  std::size_t total = 0;
  for (int k = 1; k < frames; ++k) {
    if (blank_[static_cast<std::size_t>(k)]) continue;
    const auto& m = moved_mask(k);
    std::vector<int> cells;
    for (int cell = 0; cell < static_cast<int>(m.size()); ++cell) {
      if (m[static_cast<std::size_t>(cell)]) cells.push_back(cell);
    }
    const std::size_t stride = std::max<std::size_t>(1, cells.size() / 600);
    for (std::size_t i = 0; i < cells.size(); i += stride) {
      const auto p = at(k, cells[i]);
      if (!p) continue;
      const Eigen::Vector3d q = *p - o;
      const double out = -q.dot(x_A);
      if (out < 0.015 || out > 1.5) continue;
      pts[static_cast<std::size_t>(k)].push_back({q.dot(y_A), q.dot(z_A), out, cells[i]});
    }
    total += pts[static_cast<std::size_t>(k)].size();
  }
  if (total < 200) return std::nullopt;
  // The candidate's extent across its plane (in the reference).
  std::vector<double> ys, zs;
  for (const auto& p : p0) {
    ys.push_back((p - o).dot(y_A));
    zs.push_back((p - o).dot(z_A));
  }
  const double bin = 0.02;
  const int bins = static_cast<int>(std::ceil(1.9 / bin));
  // Along the line, the candidate's extent and 10 cm more.
  const double z_lo = percentile(zs, 0.02) - 0.1, z_hi = percentile(zs, 0.98) + 0.1;
  struct Best {
    double score = 0.0, eta = 0.0, sense = 1.0;
  } best;
  const auto score_of = [&](double eta, double sense, std::vector<std::pair<double, int>>* peaks) {
    double score = 0.0;
    std::vector<int> hist(static_cast<std::size_t>(bins));
    std::vector<double> radii;
    double last = 0.0;
    int k_last = 0;
    // A point's distance from the line and angle about it, where it takes part in the vote
    // (within the band along the line, away from it, in front of the plane).
    const auto polar = [&](const Pt& p, double& r, double& phi) {
      if (p.along_z < z_lo || p.along_z > z_hi) return false;
      const double across = sense * (p.along_y - eta);
      r = std::hypot(across, p.out);
      if (r < 0.08) return false;
      phi = std::atan2(p.out, across);
      return phi >= 0.02 && phi < 1.9;
    };
    for (int k = 1; k < frames; ++k) {
      std::fill(hist.begin(), hist.end(), 0);
      double r = 0.0, phi = 0.0;
      for (const Pt& p : pts[static_cast<std::size_t>(k)]) {
        if (polar(p, r, phi)) ++hist[static_cast<std::size_t>(phi / bin)];
      }
      // A door opens from closed and turns at most about 20 degrees from one frame to the
      // next: the peak is looked for near the angle last found, at first near closed (the arm
      // reaching in before the door moves lies at any angle).
      const double reach_rad = 0.35 * (k_last == 0 ? 1 : k - k_last);
      const int i_lo = std::max(1, static_cast<int>((last - reach_rad) / bin));
      const int i_hi = std::min(bins - 2, static_cast<int>((last + reach_rad) / bin));
      int peak = 0, at_bin = 0;
      for (int i = i_lo; i <= i_hi; ++i) {
        const int v = hist[static_cast<std::size_t>(i - 1)] + hist[static_cast<std::size_t>(i)] +
                      hist[static_cast<std::size_t>(i + 1)];
        if (v > peak) {
          peak = v;
          at_bin = i;
        }
      }
      // A panel's points at its angle run out from near the line; a compact patch (a door's
      // edge seen edge-on, the hand) lies at one angle seen from any line far enough away.
      if (peak >= 15) {
        radii.clear();
        for (const Pt& p : pts[static_cast<std::size_t>(k)]) {
          if (polar(p, r, phi) && std::abs(static_cast<int>(phi / bin) - at_bin) <= 1) {
            radii.push_back(r);
          }
        }
        if (percentile(radii, 0.1) > 0.6 * percentile(radii, 0.9)) peak = 0;
      }
      if (peaks) peaks->emplace_back(peak >= 15 ? (at_bin + 0.5) * bin : -1.0, peak);
      if (peak >= 15) {
        score += peak;
        last = (at_bin + 0.5) * bin;
        k_last = k;
      }
    }
    return score;
  };
  const double lo = percentile(ys, 0.02) - 0.15, hi = percentile(ys, 0.98) + 0.15;
  for (const double sense : {1.0, -1.0}) {
    for (double eta = lo; eta <= hi; eta += 0.01) {
      const double sc = score_of(eta, sense, nullptr);
      if (sc > best.score) best = {sc, eta, sense};
    }
  }
  if (best.score <= 0.0) return std::nullopt;
  for (double eta = best.eta - 0.01; eta <= best.eta + 0.01; eta += 0.002) {
    const double sc = score_of(eta, best.sense, nullptr);
    if (sc > best.score) best.score = sc, best.eta = eta;
  }
  // Where the face showed the cabinet's inside (3 cm deeper, in two frames or more) behind a
  // cell of the closed plane, that cell was the door's: the door lies on the hinge's side of
  // it. A panel that turns away from the camera is soon seen edge-on, and then the arm and the
  // inside score best about a line inside the door's place; the few frames that show the
  // panel's own line cross the plane further out. That crossing is taken though it lies more
  // than 10 cm from the line scored best when the cells seen through lie past the line scored
  // best (at least 50 of them, a tenth of all) and hardly (a quarter as many) past the
  // crossing.
  std::vector<double> revealed_y;  // along y_A
  bool revealed_read = false;
  const auto revealed_past = [&](double from, double to) {
    if (!revealed_read) {
      revealed_read = true;
      for (int cell = 0; cell < g_.cols * g_.rows; ++cell) {
        const auto p = ref_at(cell);
        if (!p || std::abs(pl.distance(*p)) > 0.008) continue;
        const Eigen::Vector3d q = *p - o;
        if (q.dot(z_A) < z_lo || q.dot(z_A) > z_hi) continue;
        int deeper = 0;
        for (int k = 1; k < frames && deeper < 2; ++k) {
          const float z = s_.depth_m[static_cast<std::size_t>(k)][pixel_of(cell)];
          deeper += std::isfinite(z) && z > p->z() + 0.03;
        }
        if (deeper >= 2) revealed_y.push_back(q.dot(y_A));
      }
    }
    const auto past = [&](double eta) {
      std::size_t n = 0;
      for (const double y : revealed_y) n += best.sense * (y - eta) < -0.03;
      return n;
    };
    const std::size_t from_n = past(from), to_n = past(to);
    if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
      std::fprintf(stderr, "hinge search: %zu cells seen through, %zu past %.3f, %zu past %.3f\n",
                   revealed_y.size(), from_n, from, to_n, to);
    }
    return from_n >= std::max<std::size_t>(50, revealed_y.size() / 10) && 4 * to_n <= from_n;
  };
  // Binned by angle, a line a few centimetres beside the hinge scores almost as well when the
  // door turned little (the points near the hinge barely moved and are not among the moved
  // ones). The door's states meet at the hinge: each frame's panel points (within 2.5 cm of
  // its ray) are fitted by a line of their own, and where those lines cross the closed plane,
  // weighted by how steeply they do, is the hinge.
  double line_turn = -1.0;  // the angle of the panel whose line crosses at best.eta
  for (int iter = 0; iter < 2; ++iter) {
    std::vector<std::pair<double, int>> peaks;
    score_of(best.eta, best.sense, &peaks);
    std::vector<std::tuple<double, double, double>> crossings;  // (along y_A, weight, angle)
    for (int k = 1; k < frames; ++k) {
      const double a = peaks[static_cast<std::size_t>(k - 1)].first;
      if (a <= 0.0) continue;
      std::vector<Eigen::Vector2d> on;  // (along y_A, out), all the frame's moved cells
      const auto& m = moved_mask(k);
      for (int cell = 0; cell < static_cast<int>(m.size()); ++cell) {
        if (!m[static_cast<std::size_t>(cell)]) continue;
        const auto p = at(k, cell);
        if (!p) continue;
        const Eigen::Vector3d q = *p - o;
        const double along_z = q.dot(z_A), out = -q.dot(x_A);
        if (along_z < z_lo || along_z > z_hi) continue;
        const double across = best.sense * (q.dot(y_A) - best.eta);
        if (across * std::cos(a) + out * std::sin(a) < 0.05) continue;
        if (std::abs(-across * std::sin(a) + out * std::cos(a)) < 0.025) {
          on.emplace_back(q.dot(y_A), out);
        }
      }
      if (on.size() < 30) continue;
      // The line most of them lie on within 5 mm (mixed depth at the panel's edges and the
      // handle lie off it), then fitted to those.
      Eigen::Vector2d mean, dir;
      double share = 0.0;
      {
        std::mt19937 draw(static_cast<unsigned>(k));
        std::uniform_int_distribution<std::size_t> pick(0, on.size() - 1);
        std::size_t most = 0;
        Eigen::Vector2d best_p = on.front(), best_n(0.0, 1.0);
        for (int trial = 0; trial < 80; ++trial) {
          const Eigen::Vector2d a0 = on[pick(draw)], a1 = on[pick(draw)];
          if ((a1 - a0).norm() < 0.05) continue;
          const Eigen::Vector2d d = (a1 - a0).normalized(), nrm(-d.y(), d.x());
          std::size_t n = 0;
          for (const auto& q : on) n += std::abs((q - a0).dot(nrm)) < 0.005;
          if (n > most) most = n, best_p = a0, best_n = nrm;
        }
        std::vector<Eigen::Vector2d> kept;
        for (const auto& q : on) {
          if (std::abs((q - best_p).dot(best_n)) < 0.005) kept.push_back(q);
        }
        share = static_cast<double>(kept.size()) / static_cast<double>(on.size());
        on.swap(kept);
        mean = Eigen::Vector2d::Zero();
        for (const auto& q : on) mean += q;
        mean /= static_cast<double>(std::max<std::size_t>(1, on.size()));
        Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
        for (const auto& q : on) cov += (q - mean) * (q - mean).transpose();
        dir = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvectors().col(1);
      }
      // A panel is a line (most of the points near its ray lie within 5 mm of one); the arm's
      // section, an arc, is not (at most about half of them).
      if (on.size() < 30 || share < 0.65 || std::abs(dir.y()) < 0.05) continue;
      const double crossing = mean.x() - mean.y() * dir.x() / dir.y();
      if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
        std::fprintf(stderr, "  frame %d: %zu points (%.2f), line at %.3f rad crosses at %.3f\n", k,
                     on.size(), share, std::atan2(std::abs(dir.y()), std::abs(dir.x())), crossing);
      }
      crossings.emplace_back(crossing, static_cast<double>(on.size()) * dir.y() * dir.y(),
                             std::atan2(std::abs(dir.y()), std::abs(dir.x())));
    }
    if (crossings.empty()) break;
    std::sort(crossings.begin(), crossings.end());
    double half = 0.0, acc = 0.0;
    for (const auto& [y, w, turn] : crossings) half += 0.5 * w;
    double eta = std::get<0>(crossings.front()), eta_turn = std::get<2>(crossings.front());
    for (const auto& [y, w, turn] : crossings) {
      acc += w;
      eta = y;
      eta_turn = turn;
      if (acc >= half) break;
    }
    if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
      std::fprintf(stderr, "hinge search: %zu frames' lines cross at %.3f (was %.3f)\n",
                   crossings.size(), eta, best.eta);
    }
    if (std::abs(eta - best.eta) > 0.1 && !revealed_past(best.eta, eta)) break;
    best.eta = eta;
    line_turn = eta_turn;
  }
  std::vector<std::pair<double, int>> peaks;  // per frame from 1: (angle or -1, support)
  best.score = score_of(best.eta, best.sense, &peaks);
  HingeFound f;
  f.axis = z_A;
  f.point = o + y_A * best.eta;
  f.explained = best.score / static_cast<double>(total);
  // The panel's cells at an angle in a frame (within 1.5 cm of its plane) and their distances
  // from the line.
  const auto panel_cells = [&](int k, double angle, std::vector<double>& radii) {
    std::vector<int> cells;
    radii.clear();
    const auto& m = moved_mask(k);
    for (int cell = 0; cell < static_cast<int>(m.size()); ++cell) {
      if (!m[static_cast<std::size_t>(cell)]) continue;
      const auto p = at(k, cell);
      if (!p) continue;
      const Eigen::Vector3d q = *p - f.point;
      const double across = best.sense * q.dot(y_A), out = -q.dot(x_A);
      const double r = std::hypot(across, out);
      if (r < 0.03) continue;
      if (std::abs(std::atan2(out, across) - angle) * r < 0.015) {
        cells.push_back(cell);
        radii.push_back(r);
      }
    }
    return cells;
  };
  // The largest angle: among the well-supported frames (a few of the arm's points at one angle
  // in a frame with the door closed are not the door). The key frame: the best-supported of
  // them whose cells run in to near the line (the upper arm beside a door edge-on to the
  // camera can outnumber the panel's strip, far from the hinge); else the best-supported.
  int most = 0;
  for (const auto& [a, n] : peaks) {
    if (a > 0.0) most = std::max(most, n);
  }
  f.angle = -1.0;
  std::vector<int> well;
  for (int k = 1; k < frames; ++k) {
    const auto [a, n] = peaks[static_cast<std::size_t>(k - 1)];
    if (a <= 0.0 || 2 * n < most) continue;
    well.push_back(k);
    f.angle = std::max(f.angle, a);
  }
  if (f.angle <= 0.0 || well.empty()) return std::nullopt;
  // The axis lies a board behind the face, off the line by axis_offset_from_line for the
  // panel whose line placed it (the scored line, where no panel's line moved it: the median
  // well-supported angle), seen on its face when the camera lies on its face's side.
  if (line_turn <= 0.0) {
    std::vector<double> turns;
    for (int k : well) turns.push_back(peaks[static_cast<std::size_t>(k - 1)].first);
    line_turn = percentile(turns, 0.5);
  }
  {
    const Eigen::Vector3d cam = -o;  // the camera, from o
    const double across_cam = best.sense * (cam.dot(y_A) - best.eta), out_cam = -cam.dot(x_A);
    const bool face = -across_cam * std::sin(line_turn) + out_cam * std::cos(line_turn) > 0.0;
    f.to_axis =
        o_.door_thickness_m * x_A +
        best.sense * y_A * detail::axis_offset_from_line(o_.door_thickness_m, line_turn, face);
  }
  std::stable_sort(well.begin(), well.end(), [&](int x, int y) {
    return peaks[static_cast<std::size_t>(x - 1)].second >
           peaks[static_cast<std::size_t>(y - 1)].second;
  });
  std::vector<double> radii;
  for (int k : well) {
    std::vector<int> cells = panel_cells(k, peaks[static_cast<std::size_t>(k - 1)].first, radii);
    if (f.frame == 0) {
      f.frame = k;
      f.cells = cells;
    }
    if (radii.size() >= 20 &&
        percentile(radii, 0.05) <= std::max(0.12, 0.3 * percentile(radii, 0.95))) {
      f.frame = k;
      f.cells = std::move(cells);
      break;
    }
  }
  if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
    std::fprintf(stderr,
                 "hinge search: hinge at %.3f (side %+.0f), explains %.2f of %zu points; "
                 "largest angle %.3f in frame %d, %zu cells; point %.3f %.3f %.3f axis %.3f %.3f "
                 "%.3f\n",
                 best.eta, best.sense, f.explained, total, f.angle, f.frame, f.cells.size(),
                 f.point.x(), f.point.y(), f.point.z(), f.axis.x(), f.axis.y(), f.axis.z());
  }
  return f;
}

std::vector<int> Detector::closed_region(const Candidate& c, double v_lo, double v_hi, double x_lo,
                                         double x_hi,
                                         const std::function<bool(double x, double v)>& counts,
                                         std::vector<double>& xs, std::vector<double>& vs) const {
  // The reference's cells on the closed door's plane with v along the hinge and x from it
  // inside the window; of their connected regions, the one with the most cells `counts`.
  const int n = g_.cols * g_.rows;
  std::vector<char> mask(static_cast<std::size_t>(n), 0);
  xs.assign(static_cast<std::size_t>(n), 0.0);
  vs.assign(static_cast<std::size_t>(n), 0.0);
  for (int cell = 0; cell < n; ++cell) {
    const auto p = ref_at(cell);
    if (!p || std::abs(c.closed.distance(*p)) > 0.008) continue;
    const Eigen::Vector3d q = *p - c.hinge_point;
    const double v = q.dot(c.hinge_axis), x = q.dot(c.closed_dir);
    if (v < v_lo || v > v_hi || x < x_lo || x > x_hi) continue;
    mask[static_cast<std::size_t>(cell)] = 1;
    xs[static_cast<std::size_t>(cell)] = x;
    vs[static_cast<std::size_t>(cell)] = v;
  }
  std::vector<int> best;
  int best_count = 0;
  for (auto& comp : components(mask, g_)) {
    int count = 0;
    for (int cell : comp) {
      count += counts(xs[static_cast<std::size_t>(cell)], vs[static_cast<std::size_t>(cell)]);
    }
    if (count > best_count) {
      best_count = count;
      best = std::move(comp);
    }
  }
  return best;
}

bool Detector::at_image_border(int cell) const {
  const int gu = cell % g_.cols, gv = cell / g_.cols;
  return gu <= 2 || gv <= 2 || gu >= g_.cols - 3 || gv >= g_.rows - 3;
}

std::optional<std::pair<double, double>> Detector::closed_door_span(const Candidate& c) const {
  // The closed door's extent along the hinge in the reference: its plane's cells between the
  // hinge and its reach, in a band 5 cm wider than the open panel showed, connected to those
  // inside that band.
  std::vector<double> xs, vs;
  const std::vector<int> best = closed_region(
      c, c.door_v0 - 0.05, c.door_v1 + 0.05, 0.02, c.door_reach - 0.02,
      [&](double, double v) { return v > c.door_v0 + 0.01 && v < c.door_v1 - 0.01; }, xs, vs);
  if (best.size() < 100) return std::nullopt;
  std::vector<double> along, across;
  for (int cell : best) {
    along.push_back(vs[static_cast<std::size_t>(cell)]);
    across.push_back(xs[static_cast<std::size_t>(cell)]);
  }
  const auto span = side_extent(along, across);
  for (int cell : best) {
    const double v = vs[static_cast<std::size_t>(cell)];
    if (at_image_border(cell) && (v < span.first + 0.02 || v > span.second - 0.02)) {
      return std::nullopt;
    }
  }
  if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
    std::fprintf(stderr, "door closed in the reference along the hinge: %.3f..%.3f\n", span.first,
                 span.second);
  }
  return span;
}

std::optional<double> Detector::closed_door_reach(const Candidate& c) const {
  // Before it opens, the door is a panel in front of the cabinet's face (or with a seam around
  // it): the reference cells on its plane, in the band the panel covers along the hinge,
  // connected to the part next to the hinge. The demonstrator's hand reaches it later.
  const double lo = c.door_v0 + 0.01, hi = c.door_v1 - 0.01;
  if (hi - lo < 0.03) return std::nullopt;
  const double near_hinge = std::min(0.3 * c.door_reach, 0.15);
  std::vector<double> xs, vs;
  const std::vector<int> best = closed_region(
      c, lo, hi, -0.05, 2.0, [&](double x, double) { return x < near_hinge; }, xs, vs);
  if (best.size() < 100) return std::nullopt;
  std::vector<double> along, across;
  for (int cell : best) {
    along.push_back(xs[static_cast<std::size_t>(cell)]);
    across.push_back(vs[static_cast<std::size_t>(cell)]);
  }
  const double reach = side_extent(along, across).second;
  // A far edge at the image border may go on beyond it.
  for (int cell : best) {
    if (at_image_border(cell) && xs[static_cast<std::size_t>(cell)] > reach - 0.02) {
      return std::nullopt;
    }
  }
  if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
    std::fprintf(stderr, "door closed in the reference: %zu cells, reach %.3f\n", best.size(),
                 reach);
  }
  return reach;
}

std::optional<double> Detector::clear_door_reach(
    const Candidate& c, int k, double angle,
    const std::vector<std::pair<double, double>>& far) const {
  // The panel's points at its angle, by distance from the hinge in 1 cm bins: the panel runs
  // outwards without a gap to its far edge (the arm beyond it at the same angle does not join).
  const double bin = 0.01;
  const double start = 0.3 * c.door_reach, stop = 2.5 * c.door_reach;
  const int bins = static_cast<int>(std::ceil((stop - start) / bin));
  if (bins < 5) return std::nullopt;
  std::vector<int> hist(static_cast<std::size_t>(bins), 0);
  for (const auto& [a, d] : far) {
    if (std::abs(a - angle) < 0.03 && d >= start && d < stop) {
      ++hist[static_cast<std::size_t>((d - start) / bin)];
    }
  }
  int filled = 0, total = 0;
  for (int i = 0; i < bins && start + i * bin < c.door_reach; ++i) {
    total += hist[static_cast<std::size_t>(i)];
    ++filled;
  }
  if (filled == 0 || total < 20) return std::nullopt;
  const int dense = std::max(2, total / filled / 12);
  int last = -1, gap = 0;
  for (int i = 0; i < bins; ++i) {
    if (hist[static_cast<std::size_t>(i)] >= dense) {
      last = i;
      gap = 0;
    } else if (last >= 0 && ++gap > 2) {
      break;
    }
  }
  if (last < 0) return std::nullopt;
  const double reach = start + (last + 1) * bin;
  if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
    std::fprintf(stderr, "door frame %d reach bins from %.3f (dense %d):", k, start, dense);
    for (int i = 0; i < bins && i < last + 12; ++i) std::fprintf(stderr, " %d", hist[i]);
    std::fprintf(stderr, "\n");
  }
  // The far edge is seen where the scene just beyond it lies behind the panel: out of the
  // image, without depth or with something nearer there, the panel may go on.
  const Eigen::Vector3d dir = c.closed_dir * std::cos(angle) + c.open_side * std::sin(angle);
  const auto& in = s_.intrinsics;
  const auto& depth = s_.depth_m[static_cast<std::size_t>(k)];
  const double margin = 3.0 * g_.step;
  int seen = 0, clear = 0;
  for (int j = 1; j < 8; ++j) {
    const Eigen::Vector3d p = c.hinge_point + dir * (reach + 0.015) +
                              c.hinge_axis * (c.door_v0 + (c.door_v1 - c.door_v0) * j / 8.0);
    if (p.z() <= 0.05) return std::nullopt;
    const double u = in.fx * p.x() / p.z() + in.cx, v = in.fy * p.y() / p.z() + in.cy;
    if (u < margin || v < margin || u > s_.width() - 1 - margin || v > s_.height() - 1 - margin) {
      return std::nullopt;  // the edge runs out of the image
    }
    ++seen;
    const float z = depth[static_cast<std::size_t>(std::lround(v)) * s_.width() +
                          static_cast<std::size_t>(std::lround(u))];
    clear += std::isfinite(z) && z > p.z() + 0.02;
  }
  if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
    std::fprintf(stderr, "door frame %d angle %.3f reach %.3f edge clear %d of %d\n", k, angle,
                 reach, clear, seen);
  }
  if (seen < 4 || 4 * clear < 3 * seen) return std::nullopt;
  return reach;
}

bool Detector::consensus_hinge(const Candidate& c, const Eigen::Vector3d& mean0,
                               Eigen::Vector3d& point, Eigen::Vector3d& axis, int& planes,
                               Eigen::Vector3d& to_axis) const {
  to_axis = Eigen::Vector3d::Zero();
  // Every moving plane turned from the closed one meets it in a line. The door's planes (in any
  // frame, whichever track they fell into: a fast door turns more than a track follows between
  // two frames) meet it in nearly the same line, the hinge; the arm's faces in scattered ones.
  struct Line {
    Eigen::Vector3d a, p;
    double w;
    int frame;
    Plane plane;  // the turned front's, facing away from the camera
  };
  std::vector<Line> lines;
  const Plane& p0 = c.closed;
  const std::size_t min_size =
      std::max<std::size_t>(static_cast<std::size_t>(o_.min_moving_points), c.region.size() / 6);
  for (const SeenPlane& sp : seen_) {
    if (sp.region.size() < min_size) continue;
    const double sin_turn = p0.n.cross(sp.plane.n).norm();
    // Nearly parallel planes meet far off and badly; beyond ~85 degrees the panel is edge-on.
    if (sin_turn < std::sin(10.0 * M_PI / 180.0) || std::abs(p0.n.dot(sp.plane.n)) < 0.09) continue;
    const Eigen::Vector3d a = p0.n.cross(sp.plane.n).normalized();
    Eigen::Matrix3d M;
    M.row(0) = p0.n.transpose();
    M.row(1) = sp.plane.n.transpose();
    M.row(2) = a.transpose();
    const Eigen::Vector3d x =
        M.colPivHouseholderQr().solve(Eigen::Vector3d(p0.d, sp.plane.d, a.dot(mean0)));
    if (!x.allFinite()) continue;
    Plane turned = sp.plane;
    if (turned.d < 0) turned = {-turned.n, -turned.d};
    lines.push_back(
        {a, x, std::sqrt(static_cast<double>(sp.region.size())) * sin_turn, sp.frame, turned});
  }
  if (lines.size() < 2) return false;
  const double cos_tol = std::cos(4.0 * M_PI / 180.0);
  const double dist_tol = 0.03;
  const auto agrees = [&](const Line& l, const Line& m) {
    if (std::abs(l.a.dot(m.a)) < cos_tol) return false;
    Eigen::Vector3d d = m.p - l.p;
    d -= l.a * l.a.dot(d);
    return d.norm() < dist_tol;
  };
  std::size_t best = 0;
  double best_w = -1.0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    double w = 0.0;
    for (const Line& m : lines) w += agrees(lines[i], m) ? m.w : 0.0;
    if (w > best_w) {
      best_w = w;
      best = i;
    }
  }
  Eigen::Vector3d a_sum = Eigen::Vector3d::Zero(), p_sum = Eigen::Vector3d::Zero();
  double w_sum = 0.0;
  std::set<int> frames;
  planes = 0;
  for (const Line& m : lines) {
    if (!agrees(lines[best], m)) continue;
    a_sum += (m.a.dot(lines[best].a) < 0 ? -m.a : m.a) * m.w;
    p_sum += m.p * m.w;
    w_sum += m.w;
    frames.insert(m.frame);
    ++planes;
  }
  if (frames.size() < 2 || w_sum <= 0.0) return false;
  axis = (a_sum - p0.n * p0.n.dot(a_sum)).normalized();  // in the closed plane
  point = p_sum / w_sum;
  // The hinge's axis lies at the panel's back face, a board's thickness behind its face: the
  // line where a state's plane meets the closed one is off the axis (axis_offset_from_line).
  // The planes' angles differ too little to measure the thickness (their offsets' errors pass
  // into it): DetectorOptions::door_thickness_m (the common 18 mm board) is taken; the axis
  // lies that far behind the face and, across, by the lines' weighted mean offset.
  {
    const double t = o_.door_thickness_m;
    const Eigen::Vector3d n0 = p0.n.normalized();
    Eigen::Vector3d toward = Eigen::Vector3d::Zero();  // across the hinge, towards the panel
    double offset_sum = 0.0, tw = 0.0;
    for (const Line& m : lines) {
      if (!agrees(lines[best], m)) continue;
      // Facing away from the camera, a plane of the panel's face is the closed face's turned
      // (their normals within 90 degrees), a plane of its back the opposite.
      const double cos_turn = m.plane.n.dot(n0);
      const bool face = cos_turn > 0.0;
      const Eigen::Vector3d lean = m.plane.n - n0 * cos_turn;  // towards the panel for its face
      toward += m.w * (face ? lean : Eigen::Vector3d(-lean));
      offset_sum += m.w * detail::axis_offset_from_line(
                              t, std::acos(std::min(1.0, std::abs(cos_turn))), face);
      tw += m.w;
    }
    toward -= axis * axis.dot(toward);
    if (tw > 0.0 && toward.norm() > 1e-9) {
      to_axis = t * n0 + toward.normalized() * (offset_sum / tw);
    }
    if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
      std::fprintf(stderr, "hinge axis: %.4f in from the planes' line (%d planes)\n",
                   tw > 0.0 ? offset_sum / tw : 0.0, planes);
    }
  }
  return true;
}

std::optional<Eigen::Vector3d> Detector::find_handle(const Candidate& c, bool under_hand,
                                                     bool* on_arm) const {
  if (on_arm) *on_arm = false;
  // Points standing 1-8 cm out of the front, inside its outline. The first frame is tried first
  // (the arm reaches the handle later; doors: the reference before it), then the key frame,
  // then the others from the last, each moved back to the closed state (drawers by their
  // offset, doors turned about the hinge): the demonstrator's arm may hang in front of the
  // handle at the start. A patch larger than a handle (the hand on it, the arm) is not taken.
  const double hw = 0.5 * c.h.width_m - 0.005, hh = 0.5 * c.h.height_m - 0.005;
  const int frames = static_cast<int>(s_.depth_m.size());
  const bool door = c.h.cls == ArticulationClass::kDoor;
  // Doors: the reference (-1: the arm that reached in during the first fifth of the recording
  // is gone from it where the door showed behind it), then the frames turned back about the
  // hinge by their angle.
  std::vector<int> order{0, c.key_frame};
  if (door) order.insert(order.begin(), -1);
  for (int k = frames - 1; k >= 1; --k) {
    if (k != c.key_frame) order.push_back(k);
  }
  // Doors: the rotation that takes the closed panel to frame k's.
  const double sense =
      door ? (c.hinge_axis.cross(c.closed_dir).dot(c.open_side) < 0 ? -1.0 : 1.0) : 1.0;
  struct Found {
    Eigen::Vector3d centre, grip;  // as a bar's centre (compared), where it is gripped
    double ext_y, ext_z;
    std::size_t cells;
    int frame;
    bool joined;  // beside cells standing out farther than 8 cm: a section of the arm or hand
  };
  std::vector<Found> found;
  // Once a patch is found, the frames with the part closed are searched for the bare handle
  // behind it (below).
  const double closed_state = door ? 0.005 : 0.003;
  int closed_searched = 0;  // at most 6 of them (time)
  for (int k : order) {
    if (k >= 0 && blank_[static_cast<std::size_t>(k)]) continue;
    const double state = k > 0 ? c.states[static_cast<std::size_t>(k)] : 0.0;
    if (!found.empty() && (!under_hand || state > closed_state || ++closed_searched > 6)) continue;
    const Eigen::Vector3d shift = door ? Eigen::Vector3d::Zero() : Eigen::Vector3d(c.x_A * state);
    const Eigen::Matrix3d back =
        Eigen::AngleAxisd(door ? -sense * state : 0.0, c.hinge_axis.normalized())
            .toRotationMatrix();
    const auto point = [&](int cell) -> std::optional<Eigen::Vector3d> {
      const auto p = k < 0 ? ref_at(cell) : at(k, cell);
      if (!p) return std::nullopt;
      if (!door) return Eigen::Vector3d(*p + shift);
      return Eigen::Vector3d(c.hinge_point + back * (*p - c.hinge_point));
    };
    // Only the part of the image the searched volume (the outline, 1-8 cm out) projects into
    // in this frame.
    int u0 = 0, v0 = 0, u1 = g_.cols - 1, v1 = g_.rows - 1;
    {
      const auto& in = s_.intrinsics;
      double umin = 1e9, vmin = 1e9, umax = -1e9, vmax = -1e9;
      bool behind_camera = false;
      for (const double sy : {-1.0, 1.0}) {
        for (const double sz : {-1.0, 1.0}) {
          for (const double out : {0.01, 0.08}) {
            const Eigen::Vector3d closed =
                c.centre0 + c.y_A * (sy * hw) + c.z_A * (sz * hh) - c.x_A * out;
            const Eigen::Vector3d p =
                door ? Eigen::Vector3d(c.hinge_point + back.transpose() * (closed - c.hinge_point))
                     : Eigen::Vector3d(closed - shift);
            if (p.z() <= 0.05) behind_camera = true;
            if (behind_camera) continue;
            const double u = in.fx * p.x() / p.z() + in.cx, v = in.fy * p.y() / p.z() + in.cy;
            umin = std::min(umin, u);
            umax = std::max(umax, u);
            vmin = std::min(vmin, v);
            vmax = std::max(vmax, v);
          }
        }
      }
      if (!behind_camera) {
        u0 = std::clamp(static_cast<int>(std::floor(umin / g_.step)) - 2, 0, g_.cols - 1);
        u1 = std::clamp(static_cast<int>(std::ceil(umax / g_.step)) + 2, 0, g_.cols - 1);
        v0 = std::clamp(static_cast<int>(std::floor(vmin / g_.step)) - 2, 0, g_.rows - 1);
        v1 = std::clamp(static_cast<int>(std::ceil(vmax / g_.step)) + 2, 0, g_.rows - 1);
        if (umax < 0 || vmax < 0 || umin / g_.step > g_.cols || vmin / g_.step > g_.rows) continue;
      }
    }
    Grid box;
    box.step = g_.step;
    box.cols = u1 - u0 + 1;
    box.rows = v1 - v0 + 1;
    std::vector<char> mask(static_cast<std::size_t>(box.cols * box.rows), 0);
    const auto global = [&](int local) {
      return g_.index(u0 + local % box.cols, v0 + local / box.cols);
    };
    int count = 0;
    for (int gv = v0; gv <= v1; ++gv) {
      for (int gu = u0; gu <= u1; ++gu) {
        const int cell = g_.index(gu, gv);
        const auto p = point(cell);
        if (!p) continue;
        const Eigen::Vector3d q = *p - c.centre0;
        const double out = -q.dot(c.x_A);
        if (out < 0.01 || out > 0.08) continue;
        if (std::abs(q.dot(c.y_A)) > hw || std::abs(q.dot(c.z_A)) > hh) continue;
        mask[static_cast<std::size_t>(box.index(gu - u0, gv - v0))] = 1;
        ++count;
      }
    }
    if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
      std::fprintf(stderr, "handle search in frame %d: %d points 1-8 cm out of the front\n", k,
                   count);
    }
    if (count < 6) continue;
    std::vector<int> comp = largest_component(mask, box);
    if (comp.size() < 6) continue;
    // A handle stands free of the front around it; the arm crossing the searched slab, or the
    // hand on the handle, runs on out of it towards the camera.
    int joined = 0;
    for (const int local : comp) {
      const int lu = local % box.cols, lv = local / box.cols;
      bool beside = false;
      for (const auto& [du, dv] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const int nu = lu + du, nv = lv + dv;
        if (beside || nu < 0 || nv < 0 || nu >= box.cols || nv >= box.rows) continue;
        const auto q = point(global(box.index(nu, nv)));
        beside = q && -(*q - c.centre0).dot(c.x_A) > 0.08;
      }
      joined += beside;
    }
    for (int& cell : comp) cell = global(cell);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    std::vector<double> outs, ys, zs;
    for (int cell : comp) {
      const Eigen::Vector3d q = *point(cell);
      sum += q;
      outs.push_back(-(q - c.centre0).dot(c.x_A));
      ys.push_back((q - c.centre0).dot(c.y_A));
      zs.push_back((q - c.centre0).dot(c.z_A));
    }
    // A handle is at most a bar: long one way, a few centimetres the other.
    const double ext_y = percentile(ys, 0.98) - percentile(ys, 0.02);
    const double ext_z = percentile(zs, 0.98) - percentile(zs, 0.02);
    if (std::min(ext_y, ext_z) > 0.06 || std::max(ext_y, ext_z) > 0.4) continue;
    Eigen::Vector3d centre = sum / static_cast<double>(comp.size());
    // The visible surface is the handle's front: a bar is gripped about half its thickness
    // behind it, where the patches are compared below; a knob at it (`grip`).
    const double along = -(centre - c.centre0).dot(c.x_A);
    const double front = percentile(outs, 0.9);
    centre += c.x_A * (along - std::max(0.0, front - 0.008));
    const Eigen::Vector3d grip =
        centre + c.x_A * (std::max(0.0, front - 0.008) - detail::handle_grip_out(outs, ys, zs));
    found.push_back({centre, grip, ext_y, ext_z, comp.size(), k, joined >= 3});
  }
  if (found.empty()) return std::nullopt;
  // A patch less than 1.5 cm long is no whole handle (a knob is 3 cm across, a bar longer):
  // a sliver of one beside the arm that hides the rest. The first handle-sized patch found in
  // a frame with the part closed stands in for it.
  if (std::max(found.front().ext_y, found.front().ext_z) < 0.015) {
    const auto whole = std::find_if(found.begin() + 1, found.end(), [&](const Found& f) {
      return std::max(f.ext_y, f.ext_z) >= 0.015 &&
             (f.frame <= 0 || c.states[static_cast<std::size_t>(f.frame)] <= closed_state);
    });
    if (whole != found.end()) std::rotate(found.begin(), whole, whole + 1);
  }
  // The demonstrator's hand on the handle stands in front of it: where the first patch was the
  // hand (the handle under it in every frame before), frames that show the bare handle see a
  // patch at the same height, nearer the front. Two or more of them, agreeing, are the handle.
  const auto in_front = [&](const Eigen::Vector3d& p) { return -(p - c.centre0).dot(c.x_A); };
  const auto height = [&](const Eigen::Vector3d& p) { return (p - c.centre0).dot(c.z_A); };
  const auto across = [&](const Eigen::Vector3d& p) { return (p - c.centre0).dot(c.y_A); };
  const Found& first = found.front();
  std::vector<const Found*> behind;
  // Only frames with the part closed: moved back by a state a little off, a patch moves too.
  const auto closed_frame = [&](const Found& f) {
    return f.frame <= 0 || c.states[static_cast<std::size_t>(f.frame)] <= closed_state;
  };
  // A patch joined to the arm is the hand's, or the arm's crossing the slab, unless a frame
  // with the part closed showed one standing free as far out and at its height (the arm beside
  // the handle; another stretch of a bar the arm moved off).
  const bool first_on_arm =
      first.joined && std::none_of(found.begin() + 1, found.end(), [&](const Found& f) {
        return closed_frame(f) && !f.joined &&
               std::abs(in_front(f.centre) - in_front(first.centre)) < 0.01 &&
               std::abs(height(f.centre) - height(first.centre)) < 0.015;
      });
  for (const Found& f : found) {
    if (&f == &first || !closed_frame(f)) continue;
    // Behind a patch on the arm, only a patch standing free, 1.5 cm long or more (no sliver
    // of one), is the handle. The two overlap across the front (a few fingers in front of a
    // bar cover a stretch of it, not its middle).
    if (first_on_arm && (f.joined || std::max(f.ext_y, f.ext_z) < 0.015)) continue;
    if (in_front(f.centre) < in_front(first.centre) - 0.01 &&
        std::abs(height(f.centre) - height(first.centre)) < 0.015 &&
        std::abs(across(f.centre) - across(first.centre)) < 0.5 * (first.ext_y + f.ext_y) + 0.03) {
      behind.push_back(&f);
    }
  }
  if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
    for (const auto& f : found) {
      const Eigen::Vector3d q = f.centre - c.centre0;
      std::fprintf(stderr, "  handle frame %d: at %.3f %.3f %.3f ext %.3f x %.3f (%zu cells)%s\n",
                   f.frame, q.dot(c.x_A), q.dot(c.y_A), q.dot(c.z_A), f.ext_y, f.ext_z, f.cells,
                   f.joined ? " joined to the arm" : "");
    }
  }
  // The largest group of them that agree within 6 mm out of the front and 1 cm in height.
  // Behind a first patch that stands free (the hand held still on the handle may) two agreeing
  // frames, with a fifth of its cells, are needed; behind one joined to the arm that runs on
  // towards the camera, one frame's free patch is the handle seen past it.
  const std::size_t frames_needed = first_on_arm ? 1 : 2;
  std::vector<const Found*> best;
  std::size_t best_cells = 0;
  for (const Found* f : behind) {
    std::vector<const Found*> group;
    std::size_t cells = 0;
    for (const Found* g : behind) {
      if (std::abs(in_front(g->centre) - in_front(f->centre)) < 0.006 &&
          std::abs(height(g->centre) - height(f->centre)) < 0.01) {
        group.push_back(g);
        cells += g->cells;
      }
    }
    if (group.size() >= frames_needed && cells > best_cells) {
      best_cells = cells;
      best = std::move(group);
    }
  }
  if (best.empty() || (!first_on_arm && 5 * best_cells < first.cells)) {
    if (on_arm) *on_arm = first_on_arm;
    return first.grip;
  }
  std::vector<double> xs, ys, zs;
  for (const Found* f : best) {
    xs.push_back(f->grip.x());
    ys.push_back(f->grip.y());
    zs.push_back(f->grip.z());
  }
  return Eigen::Vector3d(percentile(xs, 0.5), percentile(ys, 0.5), percentile(zs, 0.5));
}

void Detector::evaluate(Candidate& c) const {
  // The candidate's pixels in frame 0 (closed) and in the key frame (open).
  std::vector<Eigen::Vector3d> p0, pk;
  for (int cell : c.region) {
    if (const auto p = ref_at(cell)) p0.push_back(*p);
    if (const auto p = at(c.key_frame, cell)) pk.push_back(*p);
  }
  c.h.moving_points = static_cast<int>(c.region.size());
  c.open = detail::fit_plane(pk);
  if (c.open.n.z() < 0) c.open = {-c.open.n, -c.open.d};
  // The closed part is the nearest plane behind the open one: in frame 0 these pixels see the
  // closed front (or door), and beyond its outline the cabinet face, the interior or a wall
  // farther back. Planes are taken one after another from the frame-0 points; the first one
  // (nearest the open plane) with enough support wins.
  std::optional<Plane> closed;
  {
    std::vector<Eigen::Vector3d> rest = p0;
    double nearest = 1e9;
    for (int i = 0; i < 3 && rest.size() >= 30; ++i) {
      const auto pl = detail::ransac_plane(rest, o_.plane_inlier_m, 120, rng_);
      if (!pl) break;
      std::vector<Eigen::Vector3d> keep;
      std::size_t support = 0;
      double behind = 0.0;
      for (const auto& p : rest) {
        if (std::abs(pl->distance(p)) < o_.plane_inlier_m) {
          ++support;
          behind += c.open.distance(p);
        } else {
          keep.push_back(p);
        }
      }
      if (support < std::max<std::size_t>(30, p0.size() / 8)) break;
      behind /= static_cast<double>(support);
      if (behind > -0.01 && behind < nearest) {
        nearest = behind;
        closed = *pl;
      }
      rest.swap(keep);
    }
    // A drawer's closed front is parallel to its open one: the nearest slab of points parallel
    // to the open plane behind it, with a sixteenth of the points, is a plane too. Seen from
    // below or above, the open front covers mostly what lay beyond the closed one, and a plane
    // fitted freely to those few points tilts towards the farther scene.
    std::vector<std::pair<double, std::size_t>> along;
    for (std::size_t i = 0; i < p0.size(); ++i) along.emplace_back(c.open.distance(p0[i]), i);
    std::sort(along.begin(), along.end());
    const std::size_t need = std::max<std::size_t>(30, p0.size() / 16);
    for (std::size_t a = 0, b = 0; a < along.size(); ++a) {
      if (along[a].first < 0.02) continue;
      if (along[a].first > nearest - 0.05) break;  // no nearer than the plane found
      b = std::max(b, a);
      while (b < along.size() && along[b].first < along[a].first + 2.0 * o_.plane_inlier_m) ++b;
      if (b - a < need) continue;
      // A plane, not a slice of one tilted to the open plane (a door's): fewer points 2-4 cm
      // beside the slab either way than in it.
      const double t0 = along[a].first, t1 = along[b - 1].first;
      std::size_t beside = 0;
      for (const auto& [t, i] : along) {
        beside += (t >= t0 - 0.04 && t < t0 - 0.02) || (t > t1 + 0.02 && t <= t1 + 0.04);
      }
      std::vector<Eigen::Vector3d> slab;
      for (std::size_t j = a; j < b; ++j) slab.push_back(p0[along[j].second]);
      const Plane pl = detail::fit_plane(slab);
      if (beside * 2 < slab.size() && std::abs(pl.n.dot(c.open.n)) > 0.9986) {  // within 3 deg
        if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
          std::fprintf(stderr,
                       "closed plane parallel to the open one, %.3f behind it: %zu points\n",
                       along[a].first, slab.size());
        }
        closed = pl;
      }
      break;
    }
  }
  if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
    std::vector<int> hist(40, 0);
    for (const auto& p : p0) {
      const double t = c.open.distance(p);
      if (t >= -0.1 && t < 0.9) ++hist[static_cast<std::size_t>((t + 0.1) / 0.025)];
    }
    std::fprintf(stderr, "key %d region %zu p0 %zu behind-hist(-0.1..0.9 by 2.5cm):", c.key_frame,
                 c.region.size(), p0.size());
    for (int v : hist) std::fprintf(stderr, " %d", v);
    std::fprintf(stderr, "\n");
  }
  if (c.forced_closed) closed = *c.forced_closed;
  if (!closed) {
    c.h.verdict = "no plane behind the moving plane in the first frame (nothing it closed onto)";
    return;
  }
  c.closed = *closed;
  if (c.closed.n.z() < 0) c.closed = {-c.closed.n, -c.closed.d};
  c.closed_found = true;
  std::size_t closed_in = 0;
  for (const auto& p : p0) closed_in += std::abs(c.closed.distance(p)) < o_.plane_inlier_m;
  double closed_fraction = static_cast<double>(closed_in) / static_cast<double>(p0.size());
  if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
    std::fprintf(stderr,
                 "closed plane n %.3f %.3f %.3f d %.3f%s: %zu of %zu reference points on it\n",
                 c.closed.n.x(), c.closed.n.y(), c.closed.n.z(), c.closed.d,
                 c.forced_closed ? " (forced)" : "", closed_in, p0.size());
  }
  // Drawer or door: did the plane keep its orientation over its track, or turn?
  const double closed_angle = std::acos(std::clamp(c.closed.n.dot(c.open.n), -1.0, 1.0));
  c.closed_angle = closed_angle;
  const double angle =
      c.forced_hinge ? std::max(c.forced_angle, closed_angle)
                     : std::max(c.track_turn_rad, c.track_turn_rad > 0.14 ? closed_angle : 0.0);
  c.x_A = c.closed.n;
  // Canonical in-plane axes from "up".
  Eigen::Vector3d z = up_ - c.x_A * c.x_A.dot(up_);
  if (z.norm() < 0.3) {
    c.h.verdict = "the moving plane is horizontal (a lid or a shelf?): not a front";
    return;
  }
  c.z_A = z.normalized();
  c.y_A = c.z_A.cross(c.x_A);

  if ((angle < 0.07 || c.force_prismatic) && !c.forced_hinge) {
    // Prismatic: the front keeps its orientation and slides along its normal. Its offset along
    // the normal is followed frame by frame (in oblique views the open front no longer covers
    // its closed footprint, so the same pixels cannot be compared with frame 0).
    c.h.cls = ArticulationClass::kDrawer;
    track_drawer(c);
    // The front slides along its own normal: the open plane's (many points, and a drawer's)
    // rather than that of whatever plane the reference showed behind it.
    c.x_A = c.closed.n;
    c.z_A = (up_ - c.x_A * c.x_A.dot(up_)).normalized();
    c.y_A = c.z_A.cross(c.x_A);
    c.h.travel_m = *std::max_element(c.states.begin(), c.states.end());
    if (c.h.travel_m < o_.min_travel_m) {
      c.h.verdict = "moved only " + std::to_string(c.h.travel_m) + " m along its normal";
      c.h.cls = ArticulationClass::kUnknown;
      return;
    }
    // Extents in the open plane (all of the front is visible there), then back to frame 0.
    std::vector<double> ys, zs;
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();
    for (const auto& p : pk) origin += p;
    origin /= static_cast<double>(pk.size());
    for (const auto& p : pk) {
      if (std::abs(c.open.distance(p)) > o_.plane_inlier_m) continue;
      ys.push_back((p - origin).dot(c.y_A));
      zs.push_back((p - origin).dot(c.z_A));
    }
    if (ys.size() < 20) {
      c.h.verdict = "too few points on the moving plane";
      c.h.cls = ArticulationClass::kUnknown;
      return;
    }
    double y0 = percentile(ys, 0.002), y1 = percentile(ys, 0.998);
    double z0 = percentile(zs, 0.002), z1 = percentile(zs, 0.998);
    // An edge the image border cuts in the key frame may be inside the image in another frame
    // (the front moves across the image as it opens): each side's extent comes from the frames
    // where that side is clear of the border, shifted back to the key frame's state.
    {
      const auto near_border = [&](int cell) {
        const int gu = cell % g_.cols, gv = cell / g_.cols;
        return gu <= 1 || gv <= 1 || gu >= g_.cols - 2 || gv >= g_.rows - 2;
      };
      std::array<std::vector<double>, 4> side;         // y-, y+, z-, z+: frames clear of the border
      std::array<std::vector<double>, 4> hidden_side;  // clear of the border, maybe occluded
      std::array<std::vector<double>, 4> faded_side;   // no depth just beyond it
      // Per frame, the front's extent across it (low, high) along y_A and z_A where neither
      // side is cut by the image border: a drawer's front keeps its place across its face.
      std::array<std::vector<std::pair<double, double>>, 2> across;
      c.truncated = false;
      for (std::size_t k = 0; k < c.support.size(); ++k) {
        const auto& cells = c.support[k];
        if (cells.size() < 200) continue;
        const Eigen::Vector3d shift = c.x_A * (c.states[k] - (c.closed.d - c.open.d));
        std::vector<double> yk, zk;
        std::array<bool, 4> cut{};
        std::vector<std::pair<double, int>> by_y, by_z;
        for (int cell : cells) {
          const Eigen::Vector3d q = *at(static_cast<int>(k), cell) + shift - origin;
          yk.push_back(q.dot(c.y_A));
          zk.push_back(q.dot(c.z_A));
        }
        const auto [a0, a1] = side_extent(yk, zk);
        const auto [b0, b1] = side_extent(zk, yk);
        for (std::size_t i = 0; i < cells.size(); ++i) {
          if (!near_border(cells[i])) continue;
          if (yk[i] < a0 + 0.01) cut[0] = true;
          if (yk[i] > a1 - 0.01) cut[1] = true;
          if (zk[i] < b0 + 0.01) cut[2] = true;
          if (zk[i] > b1 - 0.01) cut[3] = true;
        }
        // A side is also cut where its edge, at the extent measured, leaves the image (or comes
        // near its border) anywhere along its length: the front's corner may run out of the
        // image while the rest of that edge is in view, and the visible part then ends short.
        {
          double off = 0.0;
          for (int cell : cells) off += c.x_A.dot(*at(static_cast<int>(k), cell));
          off /= static_cast<double>(cells.size());
          const Eigen::Vector3d base = origin - shift;
          const auto on_plane = [&](double along_y, double along_z) {
            Eigen::Vector3d p = base + along_y * c.y_A + along_z * c.z_A;
            return Eigen::Vector3d(p + c.x_A * (off - c.x_A.dot(p)));
          };
          const auto& in = s_.intrinsics;
          const double m = 3.0 * g_.step;
          const auto outside = [&](const Eigen::Vector3d& p) {
            if (p.z() <= 0.05) return true;
            const double u = in.fx * p.x() / p.z() + in.cx, v = in.fy * p.y() / p.z() + in.cy;
            return u < m || v < m || u > s_.width() - 1 - m || v > s_.height() - 1 - m;
          };
          for (int j = 0; j <= 8; ++j) {
            const double ty = a0 + (a1 - a0) * j / 8.0, tz = b0 + (b1 - b0) * j / 8.0;
            if (outside(on_plane(a0, tz))) cut[0] = true;
            if (outside(on_plane(a1, tz))) cut[1] = true;
            if (outside(on_plane(ty, b0))) cut[2] = true;
            if (outside(on_plane(ty, b1))) cut[3] = true;
          }
        }
        // A side is only seen where the scene just beyond it lies behind the front: something
        // in front of the front there (the demonstrator's arm, a passing object) may hide its
        // edge. Points nearer the camera than the front are taken along their ray onto the
        // front's plane; a few of them just outside a side make that side occluded.
        std::array<bool, 4> hidden{};
        {
          double offset_k = 0.0;
          for (int cell : cells) offset_k += c.x_A.dot(*at(static_cast<int>(k), cell));
          offset_k /= static_cast<double>(cells.size());
          // Per side, which 2 cm stretches along it have something in front just beyond it.
          const double bin = 0.02;
          const int ny = std::max(1, static_cast<int>(std::ceil((a1 - a0) / bin)));
          const int nz = std::max(1, static_cast<int>(std::ceil((b1 - b0) / bin)));
          std::array<std::vector<char>, 4> covered{
              std::vector<char>(static_cast<std::size_t>(nz), 0),
              std::vector<char>(static_cast<std::size_t>(nz), 0),
              std::vector<char>(static_cast<std::size_t>(ny), 0),
              std::vector<char>(static_cast<std::size_t>(ny), 0)};
          // Anything nearer the camera than the front there hides the space beyond its edge,
          // whether it moved there or stood there from the start (the demonstrator's arm in
          // the same place as in the reference, a static object in front of the cabinet).
          for (int cell = 0; cell < g_.cols * g_.rows; ++cell) {
            const auto p = at(static_cast<int>(k), cell);
            if (!p) continue;
            const double np = c.x_A.dot(*p);
            if (np > offset_k - 0.02 || np < 0.05) continue;
            const Eigen::Vector3d q = *p * (offset_k / np) + shift - origin;
            const double qy = q.dot(c.y_A), qz = q.dot(c.z_A);
            const bool in_z = qz > b0 && qz<b1, in_y = qy> a0 && qy < a1;
            const auto iz = static_cast<std::size_t>(std::clamp((qz - b0) / bin, 0.0, nz - 1.0));
            const auto iy = static_cast<std::size_t>(std::clamp((qy - a0) / bin, 0.0, ny - 1.0));
            if (in_z && qy < a0 + 0.01 && qy > a0 - 0.04) covered[0][iz] = 1;
            if (in_z && qy > a1 - 0.01 && qy < a1 + 0.04) covered[1][iz] = 1;
            if (in_y && qz < b0 + 0.01 && qz > b0 - 0.04) covered[2][iy] = 1;
            if (in_y && qz > b1 - 0.01 && qz < b1 + 0.04) covered[3][iy] = 1;
          }
          // Hidden when most of the side is: a partly hidden side still shows its extent.
          for (int i = 0; i < 4; ++i) {
            const auto& cv = covered[static_cast<std::size_t>(i)];
            hidden[static_cast<std::size_t>(i)] =
                2 * std::count(cv.begin(), cv.end(), 1) > static_cast<std::ptrdiff_t>(cv.size());
          }
        }
        // A side with no depth just beyond it may go on there: seen at a grazing angle, the
        // far part of an oblique front returns no depth once it comes near the camera (and its
        // measured extent shrinks frame by frame), or nothing lies behind the edge at all.
        std::array<bool, 4> faded{};
        {
          double off = 0.0;
          for (int cell : cells) off += c.x_A.dot(*at(static_cast<int>(k), cell));
          off /= static_cast<double>(cells.size());
          const Eigen::Vector3d base = origin - shift;
          const auto& in = s_.intrinsics;
          const auto& depth = s_.depth_m[k];
          // 1 = no depth there, 0 = depth, -1 = outside the image.
          const auto missing = [&](double along_y, double along_z) {
            Eigen::Vector3d p = base + along_y * c.y_A + along_z * c.z_A;
            p += c.x_A * (off - c.x_A.dot(p));
            if (p.z() <= 0.05) return -1;
            const int u = static_cast<int>(std::lround(in.fx * p.x() / p.z() + in.cx));
            const int vv = static_cast<int>(std::lround(in.fy * p.y() / p.z() + in.cy));
            if (u < 0 || vv < 0 || u >= s_.width() || vv >= s_.height()) return -1;
            return std::isfinite(depth[static_cast<std::size_t>(vv) * s_.width() + u]) ? 0 : 1;
          };
          std::array<int, 4> none{}, seen{};
          for (int j = 1; j < 8; ++j) {
            const double ty = a0 + (a1 - a0) * j / 8.0, tz = b0 + (b1 - b0) * j / 8.0;
            const int m[4] = {missing(a0 - 0.015, tz), missing(a1 + 0.015, tz),
                              missing(ty, b0 - 0.015), missing(ty, b1 + 0.015)};
            for (int i = 0; i < 4; ++i) {
              if (m[i] < 0) continue;
              ++seen[static_cast<std::size_t>(i)];
              none[static_cast<std::size_t>(i)] += m[i];
            }
          }
          for (std::size_t i = 0; i < 4; ++i) faded[i] = seen[i] > 0 && 2 * none[i] > seen[i];
        }
        const std::array<double, 4> v{a0, a1, b0, b1};
        for (std::size_t ax = 0; ax < 2; ++ax) {
          if (!cut[2 * ax] && !cut[2 * ax + 1]) across[ax].emplace_back(v[2 * ax], v[2 * ax + 1]);
        }
        if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
          std::fprintf(stderr, "  sides frame %zu: y %.3f..%.3f (%d%d) z %.3f..%.3f (%d%d) n %zu\n",
                       k, a0, a1, cut[0] + 2 * hidden[0] + 4 * faded[0],
                       cut[1] + 2 * hidden[1] + 4 * faded[1], b0, b1,
                       cut[2] + 2 * hidden[2] + 4 * faded[2], cut[3] + 2 * hidden[3] + 4 * faded[3],
                       cells.size());
        }
        for (int i = 0; i < 4; ++i) {
          const auto si = static_cast<std::size_t>(i);
          if (cut[si]) continue;
          (hidden[si] ? hidden_side[si] : faded[si] ? faded_side[si] : side[si]).push_back(v[si]);
        }
      }
      // Something carried past the cabinet (seed 23, sample 16: a box moving across a dark
      // door, 5 cm across and 8 mm nearer in each frame) moves across its own face: in the frames
      // that show its full extent that way (within 2 cm of the median), it keeps its size and its
      // centre moves. An arm hiding part of a drawer's front changes the extent, not just the
      // centre.
      for (std::size_t ax = 0; ax < 2; ++ax) {
        const auto& ext = across[ax];
        std::vector<double> sizes;
        for (const auto& [lo, hi] : ext) sizes.push_back(hi - lo);
        if (sizes.size() < 3) continue;
        const double size = percentile(sizes, 0.5);
        double c_lo = 1e9, c_hi = -1e9;
        int full = 0;
        for (const auto& [lo, hi] : ext) {
          if (std::abs(hi - lo - size) > 0.02) continue;
          ++full;
          c_lo = std::min(c_lo, 0.5 * (lo + hi));
          c_hi = std::max(c_hi, 0.5 * (lo + hi));
        }
        if (full >= 3 && c_hi - c_lo > o_.max_sideways_slide_m) {
          c.h.verdict = "moved " + std::to_string(c_hi - c_lo) +
                        " m across its own face while it moved out: something carried past, "
                        "not a drawer";
          c.h.cls = ArticulationClass::kUnknown;
          return;
        }
      }
      // The largest group of a side's extents within 1 cm of each other that holds a clear
      // frame (`clear`; `bounds`: frames without depth beyond the side): its middle extent, its
      // first and last, how many it holds of how many.
      const auto agreeing = [](const std::vector<double>& clear,
                               const std::vector<double>& bounds) {
        std::vector<std::pair<double, bool>> e;  // (extent, clear)
        for (double v : clear) e.emplace_back(v, true);
        for (double v : bounds) e.emplace_back(v, false);
        std::sort(e.begin(), e.end());
        std::size_t best_lo = 0, best_n = 0;
        for (std::size_t lo = 0, hi = 0; lo < e.size(); ++lo) {
          hi = std::max(hi, lo);
          while (hi + 1 < e.size() && e[hi + 1].first - e[lo].first <= 0.01) ++hi;
          bool has_clear = false;
          for (std::size_t j = lo; j <= hi; ++j) has_clear = has_clear || e[j].second;
          if (has_clear && hi - lo + 1 > best_n) {
            best_n = hi - lo + 1;
            best_lo = lo;
          }
        }
        struct Group {
          double edge, first, last;
          std::size_t n, of;
        };
        if (best_n == 0) return Group{0.0, 0.0, 0.0, 0, e.size()};
        return Group{e[best_lo + best_n / 2].first, e[best_lo].first, e[best_lo + best_n - 1].first,
                     best_n, e.size()};
      };
      // The median over the frames: one frame's outliers (the arm at the front's offset) or
      // an occlusion does not move an edge.
      const std::array<double*, 4> out{&y0, &y1, &z0, &z1};
      for (int i = 0; i < 4; ++i) {
        auto& vals = side[static_cast<std::size_t>(i)];
        const auto& maybe = hidden_side[static_cast<std::size_t>(i)];
        const auto& faint = faded_side[static_cast<std::size_t>(i)];
        if (!vals.empty()) {
          *out[static_cast<std::size_t>(i)] = percentile(vals, 0.5);
          // Half the clear frames or more ending within 1 cm of each other are the edge, even
          // where the rest spread out beyond it and the median falls between (seed 31, sample
          // 30: with the drawer fully out, its region grew along a neighbour by 5 cm a frame
          // in six of twelve frames, and the median was 1 cm past the edge the other six
          // showed). A front keeps its size.
          if (vals.size() >= 4) {
            const auto g = agreeing(vals, {});
            const double e = *out[static_cast<std::size_t>(i)];
            if (2 * g.n >= g.of && (e < g.first || e > g.last)) {
              *out[static_cast<std::size_t>(i)] = g.edge;
            }
          }
          // The frames with no depth just beyond the side count too, outwards only (each shows
          // the front reaching at least that far), where their group holds a clear frame: seed
          // 3, sample 79, one clear and two such frames ended within 5 mm of each other 8 cm
          // beyond two clear frames of the open drawer that ended short.
          if (!faint.empty() && vals.size() + faint.size() >= 4) {
            const auto g = agreeing(vals, faint);
            const double e = *out[static_cast<std::size_t>(i)];
            if (2 * g.n >= g.of && (i % 2 == 0 ? g.edge < e : g.edge > e) &&
                (e < g.first || e > g.last)) {
              *out[static_cast<std::size_t>(i)] = g.edge;
            }
          }
          // Three frames or more without depth beyond the side that end within 1 cm of each
          // other beyond a lone clear frame: the front reaches at least there (seed 29, sample
          // 107: one clear frame 27 cm short of the three early ones that showed all of it).
          if (vals.size() == 1 && faint.size() >= 3) {
            std::vector<double> f = faint;
            std::sort(f.begin(), f.end());
            if (i % 2 == 1) std::reverse(f.begin(), f.end());  // outermost first
            const double e = *out[static_cast<std::size_t>(i)];
            for (std::size_t j = 0; j + 2 < f.size(); ++j) {
              if (std::abs(f[j + 2] - f[j]) > 0.01) continue;
              if (i % 2 == 0 ? f[j + 1] < e : f[j + 1] > e) {
                *out[static_cast<std::size_t>(i)] = f[j + 1];
              }
              break;
            }
          }
          // Two clear frames that disagree by more than 2 cm have no median: the one the
          // frames with something beyond the side end at too (within 5 mm, three or more of
          // them) is the edge. An object at the front's depth beside its edge in one frame
          // (seed 37, sample 170: a box under the front, 7.5 cm) lengthens that frame's side;
          // an occluder does not end the side at one place frame after frame.
          if (vals.size() == 2 && std::abs(vals[0] - vals[1]) > 0.02 && maybe.size() >= 3) {
            std::array<int, 2> agree{};
            for (std::size_t j = 0; j < 2; ++j) {
              for (double h : maybe) agree[j] += std::abs(h - vals[j]) <= 0.005 ? 1 : 0;
            }
            const std::size_t best = agree[1] > agree[0] ? 1 : 0;
            if (agree[best] >= 3 && agree[1 - best] == 0) {
              *out[static_cast<std::size_t>(i)] = vals[best];
            }
          }
          // Where nothing with depth lies beyond the side, its extent is a lower bound: the
          // median of those frames, if they are most and it is farther out, wins (the arm in
          // front of part of the side in the few frames that show depth beyond it).
          if (faint.size() > vals.size()) {
            const double f = percentile(faint, 0.5);
            double& e = *out[static_cast<std::size_t>(i)];
            e = i % 2 == 0 ? std::min(e, f) : std::max(e, f);
          }
        } else if (!faint.empty()) {
          // No depth beyond it in every frame it was not hidden in (nothing behind the edge,
          // or the front going on without depth): the outermost extent seen, the frames that
          // hid it included (each is a lower bound).
          std::vector<double> bound = faint;
          bound.insert(bound.end(), maybe.begin(), maybe.end());
          *out[static_cast<std::size_t>(i)] = i % 2 == 0
                                                  ? *std::min_element(bound.begin(), bound.end())
                                                  : *std::max_element(bound.begin(), bound.end());
        } else if (!maybe.empty()) {
          // Occluded in every frame: the outermost extent seen is the best (a lower) bound.
          *out[static_cast<std::size_t>(i)] = i % 2 == 0
                                                  ? *std::min_element(maybe.begin(), maybe.end())
                                                  : *std::max_element(maybe.begin(), maybe.end());
          c.occluded = true;
        } else {
          c.truncated = true;
        }
      }
    }
    // The outermost samples sit up to one grid step inside the true edge.
    const double pad = g_.step * origin.z() / s_.intrinsics.fx * 0.5;
    c.h.width_m = y1 - y0 + 2 * pad;
    c.h.height_m = z1 - z0 + 2 * pad;
    Eigen::Vector3d centre = origin + c.y_A * 0.5 * (y0 + y1) + c.z_A * 0.5 * (z0 + z1);
    centre -= c.x_A * c.open.distance(centre);  // onto the open plane
    centre += c.x_A * (c.closed.d - c.open.d);  // back to the closed state
    c.centre0 = centre;
  } else if (angle > o_.min_angle_rad || c.forced_hinge) {
    // Revolute: the hinge is the line any two states of the door share. The closed plane is
    // frame 0's when it contains the hinge direction the track shows, else the track's other
    // state stands in for it.
    Eigen::Vector3d mean0 = Eigen::Vector3d::Zero();
    for (const auto& p : p0) mean0 += p;
    mean0 /= static_cast<double>(p0.size());
    Eigen::Vector3d a, h;
    int hinge_planes = 0;
    if (c.forced_hinge) {
      h = c.forced_hinge->first;
      a = c.forced_hinge->second;
    } else if (!consensus_hinge(c, mean0, h, a, hinge_planes, c.hinge_to_axis)) {
      a = c.other_state.n.cross(c.open.n).normalized();
      if (std::abs(c.closed.n.dot(a)) > 0.09 || closed_angle < o_.min_angle_rad) {
        c.closed = c.other_state;
        if (c.closed.n.z() < 0) c.closed = {-c.closed.n, -c.closed.d};
      }
      a = c.closed.n.cross(c.open.n);
      a.normalize();
      // A point on both planes: solve n0.x = d0, n1.x = d1, a.x = a.(centroid of the region).
      Eigen::Matrix3d M;
      M.row(0) = c.closed.n.transpose();
      M.row(1) = c.open.n.transpose();
      M.row(2) = a.transpose();
      h = M.colPivHouseholderQr().solve(Eigen::Vector3d(c.closed.d, c.open.d, a.dot(mean0)));
    }
    c.hinge_point = h;
    c.hinge_axis = a;
    if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
      std::fprintf(stderr, "hinge point %.3f %.3f %.3f axis %.3f %.3f %.3f (%d planes)\n", h.x(),
                   h.y(), h.z(), a.x(), a.y(), a.z(), hinge_planes);
    }
    // The open panel (all of it moved, so all of it is in the region): its extent from the hinge
    // and along it, then turned back into the closed plane.
    Eigen::Vector3d meank = Eigen::Vector3d::Zero();
    for (const auto& p : pk) meank += p;
    meank /= static_cast<double>(pk.size());
    Eigen::Vector3d open_dir = meank - h;
    open_dir -= a * a.dot(open_dir);
    if (open_dir.norm() < 1e-6) {
      c.h.verdict = "the hinge passes through the moving plane's centre";
      return;
    }
    open_dir.normalize();
    Eigen::Vector3d closed_dir = a.cross(c.closed.n).normalized();
    if (closed_dir.dot(open_dir) < 0) closed_dir = -closed_dir;
    c.closed_dir = closed_dir;
    c.open_side = -c.closed.n;  // a door opens towards the viewer
    std::vector<double> xs, vs;
    for (const auto& p : pk) {
      if (std::abs(c.open.distance(p)) > o_.plane_inlier_m) continue;
      xs.push_back((p - h).dot(open_dir));
      vs.push_back((p - h).dot(a));
    }
    if (xs.size() < 20) {
      c.h.verdict = "too few points on the moving plane";
      return;
    }
    c.h.angle_rad = angle;
    c.h.cls = ArticulationClass::kDoor;
    const double pad = g_.step * meank.z() / s_.intrinsics.fx * 0.5;
    double reach = percentile(xs, 0.998) + pad;
    double v0 = percentile(vs, 0.002) - pad, v1 = percentile(vs, 0.998) + pad;
    // The closed door's footprint: pixels that saw the closed plane in the reference and later
    // saw farther (the door swung away from in front of them).
    {
      std::vector<double> fx;
      std::vector<char> receded(static_cast<std::size_t>(g_.cols * g_.rows), 0);
      for (std::size_t k = 1; k < s_.depth_m.size(); ++k) {
        const auto& dk = s_.depth_m[k];
        for (int cell = 0; cell < g_.cols * g_.rows; ++cell) {
          const std::size_t px = static_cast<std::size_t>((cell / g_.cols) * g_.step) * s_.width() +
                                 static_cast<std::size_t>((cell % g_.cols) * g_.step);
          const float r0 = reference_[px], zk = dk[px];
          if (std::isfinite(r0) && std::isfinite(zk) && zk - r0 > o_.motion_threshold_m) {
            receded[static_cast<std::size_t>(cell)] = 1;
          }
        }
      }
      for (int cell = 0; cell < g_.cols * g_.rows; ++cell) {
        if (!receded[static_cast<std::size_t>(cell)]) continue;
        const auto p = ref_at(cell);
        if (!p || std::abs(c.closed.distance(*p)) > 0.01) continue;
        const double along = (*p - h).dot(a);
        if (along < v0 - 0.02 || along > v1 + 0.02) continue;  // beside the door
        fx.push_back((*p - h).dot(closed_dir));
      }
      // Its far edge is the door's reach where enough of it was uncovered: the open panel may
      // run out of the image or merge with a plane beside it, the footprint does not.
      const std::size_t need_fp = std::max<std::size_t>(60, c.region.size() / 50);
      if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
        std::fprintf(stderr,
                     "door extent: open reach %.3f v %.3f..%.3f; footprint %zu reach %.3f\n", reach,
                     v0, v1, fx.size(), fx.empty() ? 0.0 : percentile(fx, 0.995));
      }
      if (fx.size() >= need_fp) {
        reach = percentile(fx, 0.995) + pad;
      } else {
        // The reach is the open panel's: its far edge is seen only where the scene just beyond
        // it lies behind the panel. Missing depth or something nearer there (the arm passing
        // close to the camera) may hide the rest of the panel.
        const auto& in = s_.intrinsics;
        const auto& depth = s_.depth_m[static_cast<std::size_t>(c.key_frame)];
        int seen = 0, unseen = 0;
        for (int j = 1; j < 8; ++j) {
          const Eigen::Vector3d p = h + open_dir * (reach + 0.015) + a * (v0 + (v1 - v0) * j / 8.0);
          if (p.z() <= 0.05) continue;
          const int u = static_cast<int>(std::lround(in.fx * p.x() / p.z() + in.cx));
          const int vv = static_cast<int>(std::lround(in.fy * p.y() / p.z() + in.cy));
          if (u < 0 || vv < 0 || u >= s_.width() || vv >= s_.height()) continue;
          ++seen;
          const float zd = depth[static_cast<std::size_t>(vv) * s_.width() + u];
          unseen += !std::isfinite(zd) || zd < p.z() - 0.03;
        }
        c.occluded = seen > 0 && 2 * unseen > seen;
      }
    }
    // The open panel starts at its hinge: only the pixels too near it to move 1.5 cm are
    // missing there. A panel that starts far from the line is not turning about it.
    c.hinge_gap_m = percentile(xs, 0.01);
    c.hinge_gap_max_m = 0.05 + 0.03 / std::max(0.1, std::sin(angle));
    if (c.hinge_gap_m > 1.5 * c.hinge_gap_max_m) {
      // Between the hinge and where the panel's points start, the panel may only have gone
      // unseen: no depth there (a face seen at a grazing angle or too near the sensor) or
      // something in front of it (the arm). Only a gap the camera saw through, to something
      // behind the panel's plane, says that the panel does not reach the line.
      const auto& in = s_.intrinsics;
      const auto& depth = s_.depth_m[static_cast<std::size_t>(c.key_frame)];
      int through = 0, judged = 0;
      for (double t = c.hinge_gap_max_m; t < c.hinge_gap_m - 0.02; t += 0.02) {
        for (int j = 1; j < 8; ++j) {
          const Eigen::Vector3d p = h + open_dir * t + a * (v0 + (v1 - v0) * j / 8.0);
          if (p.z() <= 0.05) continue;
          const int u = static_cast<int>(std::lround(in.fx * p.x() / p.z() + in.cx));
          const int vv = static_cast<int>(std::lround(in.fy * p.y() / p.z() + in.cy));
          if (u < 0 || vv < 0 || u >= s_.width() || vv >= s_.height()) continue;
          const float zd = depth[static_cast<std::size_t>(vv) * s_.width() + u];
          if (!std::isfinite(zd) || zd < p.z() - 0.03) continue;  // unseen there
          ++judged;
          through += zd > p.z() + 0.03;
        }
      }
      c.hinge_gap_seen_through =
          judged == 0 ? 0.0 : static_cast<double>(through) / static_cast<double>(judged);
      if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
        std::fprintf(stderr, "door gap to the hinge: seen through at %d of %d judged points\n",
                     through, judged);
      }
    }
    if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
      std::fprintf(stderr, "door panel starts %.3f from the hinge (at most %.3f)\n", c.hinge_gap_m,
                   c.hinge_gap_max_m);
    }
    // The door runs from the hinge (pixels near it barely move) to its far edge.
    const bool axis_vertical = std::abs(a.dot(up_)) > 0.7;
    c.h.width_m = axis_vertical ? reach : v1 - v0;
    c.h.height_m = axis_vertical ? v1 - v0 : reach;
    c.door_reach = reach;
    c.door_v0 = v0;
    c.door_v1 = v1;
    track_door(c);
    // Along the hinge, the key frame's panel may have merged with a plane beside it at that
    // angle: the extent over the frames where the panel was found holds.
    if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
      std::fprintf(stderr, "door along: key %.3f..%.3f frames:", v0, v1);
      for (std::size_t i = 0; i < c.door_lows.size(); ++i)
        std::fprintf(stderr, " %.3f..%.3f", c.door_lows[i], c.door_highs[i]);
      std::fprintf(stderr, "\n");
    }
    if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
      std::fprintf(stderr, "door reach %.3f; with a clear far edge:", reach);
      for (double r : c.door_clear_reaches) std::fprintf(stderr, " %.3f", r);
      std::fprintf(stderr, "\n");
    }
    {
      // The key frame may have had the panel's far edge out of the image or behind the arm.
      // The closed door in the reference shows all of it unless the arm was already in front;
      // the frames that show the open panel's far edge against the scene behind it measure it
      // too and say whether the closed panel ran on into a face flush with it.
      const auto closed_reach = closed_door_reach(c);
      std::optional<double> clear;
      if (c.door_clear_reaches.size() >= 2) clear = percentile(c.door_clear_reaches, 0.5);
      std::optional<double> better;
      if (closed_reach && *closed_reach + pad > reach - 0.02 &&
          (!clear || *closed_reach < *clear + 0.03)) {
        better = *closed_reach;
      } else if (clear) {
        better = *clear;
      }
      if (better) {
        // The reference's outermost cells lie within half a grid step of the edge.
        reach = *better + (better == closed_reach ? 0.0 : pad);
        c.occluded = false;
        (axis_vertical ? c.h.width_m : c.h.height_m) = reach;
        c.door_reach = reach;
      }
    }
    if (c.door_lows.size() >= 3) {
      // Frames where part of the panel is hidden or out of view show less of it: the more
      // extended quartile.
      const double lo = percentile(c.door_lows, 0.25) - pad;
      const double hi = percentile(c.door_highs, 0.75) + pad;
      if (hi - lo < v1 - v0 - 0.01) {
        v0 = std::max(v0, lo);
        v1 = std::min(v1, hi);
      } else {
        // Or more, by over 2 cm where two thirds of the frames show it: the key frame showed
        // only a strip of the panel (a hand at the panel's edge shows in fewer).
        const double lo_most = percentile(c.door_lows, 2.0 / 3.0) - pad;
        const double hi_most = percentile(c.door_highs, 1.0 / 3.0) + pad;
        if (lo_most < v0 - 0.02) v0 = lo_most;
        if (hi_most > v1 + 0.02) v1 = hi_most;
      }
      c.door_v0 = v0;
      c.door_v1 = v1;
      (axis_vertical ? c.h.height_m : c.h.width_m) = v1 - v0;
    }
    // The open panel may show less of itself along the hinge than the closed door did (an edge
    // seen at a grazing angle, or without depth beyond it). A few centimetres more there are
    // the door's; much more is a neighbour joined to it.
    // A side that runs to the band's limit is joined to something beside the door.
    // Followed open in only two frames, the panel's extent there still settles a side of the
    // key frame's that ran on 3 cm or more past it where the closed door in the reference ends
    // with it (the key frame's plane ran on into something below or above the door).
    if (c.door_lows.size() == 2) {
      if (const auto span = closed_door_span(c)) {
        const double lo = std::min(c.door_lows[0], c.door_lows[1]) - pad;
        const double hi = std::max(c.door_highs[0], c.door_highs[1]) + pad;
        if (v0 < lo - 0.03 && std::abs(lo - span->first) < 0.02) v0 = span->first;
        if (v1 > hi + 0.03 && std::abs(hi - span->second) < 0.02) v1 = span->second;
        c.door_v0 = v0;
        c.door_v1 = v1;
        (axis_vertical ? c.h.height_m : c.h.width_m) = v1 - v0;
      }
    }
    // A side of the closed door in the reference that two open frames or more show the panel
    // reach too (within 1 cm) is the door's, however far past the key band: a neighbour joined
    // to the closed door does not turn with the panel (seed 13, sample 70: the arm across the
    // key frame's panel cut 5 cm off its height).
    if (c.door_lows.size() >= 3) {
      if (const auto span = closed_door_span(c)) {
        const auto agree = [](const std::vector<double>& ends, double at) {
          return std::count_if(ends.begin(), ends.end(),
                               [&](double e) { return std::abs(e - at) < 0.01; }) >= 2;
        };
        if (span->first < v0 - 0.01 && agree(c.door_lows, span->first)) v0 = span->first;
        if (span->second > v1 + 0.01 && agree(c.door_highs, span->second)) v1 = span->second;
        // Short of the key band by over 1 cm where most open frames end with it too: the key
        // frame's panel ran on into something beside the door (seed 17, sample 113: 5 cm more
        // below a low, wide door).
        const auto most = [](const std::vector<double>& ends, double at) {
          return 2 * std::count_if(ends.begin(), ends.end(),
                                   [&](double e) { return std::abs(e - at) < 0.01; }) >
                 static_cast<std::ptrdiff_t>(ends.size());
        };
        if (span->first > v0 + 0.01 && span->first < v1 && most(c.door_lows, span->first)) {
          v0 = span->first;
        }
        if (span->second < v1 - 0.01 && span->second > v0 && most(c.door_highs, span->second)) {
          v1 = span->second;
        }
        c.door_v0 = v0;
        c.door_v1 = v1;
        (axis_vertical ? c.h.height_m : c.h.width_m) = v1 - v0;
      }
    }
    if (const auto span = closed_door_span(c)) {
      const double limit_lo = c.door_v0 - 0.05, limit_hi = c.door_v1 + 0.05;
      const double more_lo = v0 - span->first, more_hi = span->second - v1;
      if (span->first > limit_lo + 0.01 && more_lo > 0.01 && more_lo < 0.04) v0 = span->first;
      if (span->second < limit_hi - 0.01 && more_hi > 0.01 && more_hi < 0.04) v1 = span->second;
      c.door_v0 = v0;
      c.door_v1 = v1;
      (axis_vertical ? c.h.height_m : c.h.width_m) = v1 - v0;
    }
    c.centre0 = h + c.closed_dir * 0.5 * reach + a * 0.5 * (v0 + v1);
    c.centre0 -= c.x_A * c.closed.distance(c.centre0);
    {
      // The open panel may run out of the image while the closed one, in the reference, shows
      // the whole door: then the size is measured, not a lower bound.
      const auto closed_reach = closed_door_reach(c);
      const auto span = closed_door_span(c);
      c.size_seen_closed = closed_reach && span && std::abs(*closed_reach - reach) < 0.015 &&
                           std::abs(span->first - v0) < 0.015 &&
                           std::abs(span->second - v1) < 0.015;
    }
  } else {
    c.h.verdict =
        "the moving plane neither translated along its normal nor turned about an "
        "axis (turned " +
        std::to_string(angle * 180.0 / M_PI) + " deg)";
    return;
  }
  if (c.h.cls == ArticulationClass::kDrawer) {
    closed_fraction = std::max(closed_fraction, c.first_closed_fraction);
  } else {
    // Seen far off its normal, the open panel covers pixels beside the door's outline: the
    // closed door is where its place shows the closed plane in the first frame.
    closed_fraction = std::max(closed_fraction, door_place_closed_fraction(c));
  }
  c.h.centre_C = c.centre0;
  c.h.normal_C = c.x_A;
  // Score: support x a continuous, monotone-then-back motion that reaches the measured travel.
  const double full = c.h.cls == ArticulationClass::kDrawer ? c.h.travel_m : c.h.angle_rad;
  const double peak = *std::max_element(c.states.begin(), c.states.end());
  // A jump is judged against the largest state the track reached.
  const double jump_ratio = std::max(full, peak) > 0 ? c.max_jump / std::max(full, peak) : 1.0;
  c.jump_ratio = jump_ratio;
  const double reach = full > 0 ? std::clamp(peak / full, 0.0, 1.0) : 0.0;
  const double tracked =
      static_cast<double>(c.tracked_frames) / static_cast<double>(c.states.size());
  if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
    std::fprintf(stderr, "candidate %s key %d states:", to_string(c.h.cls).c_str(), c.key_frame);
    for (double v : c.states) std::fprintf(stderr, " %.3f", v);
    std::fprintf(stderr, "\n");
  }
  c.h.score = std::sqrt(static_cast<double>(c.region.size())) * closed_fraction * reach * tracked *
              std::sqrt(static_cast<double>(std::max(1, c.track_frames))) *
              (jump_ratio > 0.6 ? 0.2 : 1.0);
  const double least = c.h.cls == ArticulationClass::kDrawer ? o_.min_travel_m : o_.min_angle_rad;
  if (peak < least) {
    // Its plane turned (or slid) between the track's members, but followed frame by frame the
    // part never opened as far as a part must: the turn was something else's (the arm's faces
    // linked into the track), or the part's motion is another track's (seed 11, sample 187: a
    // door hinged at its free edge, followed to 5 deg while its place showed the inside).
    c.h.verdict = "followed frame by frame it never opened as far as a part must (largest state " +
                  std::to_string(peak) + ", at least " + std::to_string(least) +
                  "): not the part that opened";
  } else if (jump_ratio > 0.6) {
    c.h.verdict = "moved in a jump of " + std::to_string(c.max_jump) +
                  " between two frames: something passing by, not a part being opened";
  } else if (c.h.cls == ArticulationClass::kDrawer && c.max_speed > kMaxDrawerSpeed) {
    c.h.score *= 0.2;
    c.h.verdict = "moved " + std::to_string(c.max_jump) + " m between two frames (" +
                  std::to_string(c.max_speed) +
                  " m/s), faster than a hand opens a drawer: not a front followed continuously";
  } else if (std::min(c.h.width_m, c.h.height_m) < kMinFrontSide) {
    // A plane a few millimetres across that slid out and back is an edge (the top of a drawer's
    // box, a shelf's lip), not a front (sample 1310 of seed 2026: 34 cm x 9 mm).
    c.h.verdict = "its front would be " + std::to_string(std::lround(c.h.width_m * 1000.0)) +
                  " x " + std::to_string(std::lround(c.h.height_m * 1000.0)) +
                  " mm: an edge, not a front";
  } else if (closed_fraction < 0.2) {
    c.h.verdict = "its pixels in the first frame are not one plane (not a closed front)";
  } else if (const double tilt = hinge_tilt_deg(c);
             c.h.cls == ArticulationClass::kDoor && o_.up_in_camera && tilt > 15.0) {
    // Hinges are vertical (doors) or horizontal (flaps); the capture pose says where up is.
    c.h.verdict = "its hinge is " + std::to_string(static_cast<int>(std::lround(tilt))) +
                  " deg from both vertical and horizontal: not a door's";
  } else if (c.h.cls == ArticulationClass::kDoor && c.hinge_gap_m > 1.5 * c.hinge_gap_max_m &&
             c.hinge_gap_seen_through > 0.3) {
    c.h.verdict = "its open panel starts " + std::to_string(c.hinge_gap_m) +
                  " m from the line its states share: not a door turning about it";
  } else if (c.h.cls == ArticulationClass::kDoor) {
    // The angle followed about the hinge must be the key plane's turn from the closed one: a
    // hinge in the wrong place (or planes of something else) gives another.
    const double key_turn = std::acos(std::clamp(std::abs(c.closed.n.dot(c.open.n)), 0.0, 1.0));
    const double key_state = c.states[static_cast<std::size_t>(c.key_frame)];
    if (std::abs(key_state - key_turn) > std::max(0.1, 0.25 * key_turn)) {
      c.h.verdict = "its angle about the hinge in frame " + std::to_string(c.key_frame) + " (" +
                    std::to_string(key_state * 180.0 / M_PI) +
                    " deg) is not its plane's turn from the closed door (" +
                    std::to_string(key_turn * 180.0 / M_PI) + " deg): no hinge explains it";
    }
  }
}

DetectionResult Detector::run() {
  const auto t0 = Clock::now();
  DetectionResult r = run_lit();
  if (!camera_moved_) consider_dark_front(r);
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

void Detector::consider_dark_front(DetectionResult& r) {
  const auto t0 = Clock::now();
  std::optional<Eigen::Vector3d> lit_centre;
  if (r.cls != ArticulationClass::kUnknown) lit_centre = r.T_C_A.block<3, 1>(0, 3);
  detail::DarkFront dark = detail::find_dark_front(s_, reference_, g_, up_, o_, rng_, lit_centre);
  if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
    std::fprintf(stderr, "dark front search: %.3f s\n",
                 std::chrono::duration<double>(Clock::now() - t0).count());
  }
  if (!dark.looked) return;  // no dark region with anything standing out of it
  Hypothesis h;
  h.cls = !dark.found ? ArticulationClass::kUnknown
          : dark.door ? ArticulationClass::kDoor
                      : ArticulationClass::kDrawer;
  h.moving_points = dark.handle_cells;
  h.travel_m = dark.travel_m;
  h.width_m = dark.width_m;
  h.height_m = dark.height_m;
  h.centre_C = dark.centre0;
  h.normal_C = dark.x_A;
  if (dark.found) {
    h.T_C_A = frame_matrix(dark.x_A, dark.y_A, dark.z_A, dark.centre0);
    h.states = dark.states;
    h.handle_C = dark.handle_C;
    h.front_without_depth = true;
    h.front_thickness_m = o_.dark_front_thickness_m;
    h.dark_neighbours = dark.seams;
    if (dark.door) {
      h.hinge_point_C = dark.hinge_point;
      h.hinge_axis_C = dark.hinge_axis;
      h.angle_rad = dark.travel_m;
    }
  }
  bool take = false;
  if (dark.found) {
    take = r.cls == ArticulationClass::kUnknown;
    if (!take) {
      // The lit path's front inside the dark front's outline is something in front of it (the
      // demonstrator's arm and hand).
      const Eigen::Vector3d c = r.T_C_A.block<3, 1>(0, 3);
      const auto& in = s_.intrinsics;
      const int u = static_cast<int>(std::lround(in.fx * c.x() / c.z() + in.cx)) / g_.step;
      const int v = static_cast<int>(std::lround(in.fy * c.y() / c.z() + in.cy)) / g_.step;
      take = c.z() > 0 && u >= 0 && v >= 0 && u < g_.cols && v < g_.rows &&
             dark.region[static_cast<std::size_t>(g_.index(u, v))];
      // Or, where the arm hid that part of the outline in the reference, in front of the dark
      // front (5 cm or more nearer along its ray) and seen inside the front's extent.
      const double facing = dark.x_A.dot(c);
      if (!take && c.z() > 0 && std::abs(facing) > 1e-9) {
        const double s = dark.x_A.dot(dark.centre0) / facing;
        const Eigen::Vector3d hit = c * s;
        const Eigen::Vector3d q = hit - dark.centre0;
        take = (s - 1.0) * c.norm() >= 0.05 && std::abs(q.dot(dark.y_A)) <= 0.5 * dark.width_m &&
               std::abs(q.dot(dark.z_A)) <= 0.5 * dark.height_m;
      }
      std::string why_not = take ? "lies inside the outline of a dark front whose handle "
                                   "opened: something in front of it"
                                 : "";
      // Or askew of the cabinet's face around the dark front by 20 deg or more, where the dark
      // front is a drawer whose handle slid along that face's normal by no more than a drawer
      // runs: one part opened, a front of this cabinet lies in its face, and the lit one is
      // the arm. (A dark door's turning silhouette is a weaker sign: the arm's swing makes
      // one too, seed 11 sample 178.)
      const Eigen::Vector3d lit_normal = r.T_C_A.block<3, 1>(0, 0).normalized();
      const double askew = std::acos(std::clamp(std::abs(lit_normal.dot(dark.x_A)), 0.0, 1.0));
      if (!take && askew >= 20.0 * M_PI / 180.0 && !dark.door && dark.travel_m <= 0.8) {
        take = true;
        why_not = "lies " + std::to_string(std::lround(askew * 180.0 / M_PI)) +
                  " deg askew of the cabinet's face around a dark drawer whose handle slid out "
                  "along that face's normal: not a front of it (the arm)";
      }
      if (take) {
        for (auto& other : r.hypotheses) {
          if (other.verdict == "chosen") other.verdict = why_not;
        }
      }
    }
  }
  h.verdict =
      take ? "chosen"
           : (dark.found ? "a dark front opened, but a lit front elsewhere was chosen" : dark.why);
  r.hypotheses.insert(r.hypotheses.begin(), h);
  if (!take) {
    if (r.cls == ArticulationClass::kUnknown && !dark.why.empty()) r.reason += "; " + dark.why;
    if (dark.found && r.cls != ArticulationClass::kUnknown) {
      // Two parts seem to have opened, the lit one chosen and a dark front elsewhere whose
      // handle moved too: one of them is the demonstrator's arm, and nothing here tells
      // which for sure.
      r.confidence *= 0.3;
      r.reason +=
          "; a front without depth elsewhere opened too (its handle moved): one of the two is "
          "the demonstrator's arm, so this answer is doubtful";
    }
    return;
  }
  r.cls = dark.door ? ArticulationClass::kDoor : ArticulationClass::kDrawer;
  r.width_m = dark.width_m;
  r.height_m = dark.height_m;
  r.T_C_A = frame_matrix(dark.x_A, dark.y_A, dark.z_A, dark.centre0);
  r.opening_direction_C = -dark.x_A;
  r.states_m.clear();
  r.states_rad.clear();
  r.hinge_point_C.reset();
  r.hinge_axis_C.reset();
  if (dark.door) {
    r.states_rad = dark.states;
    r.hinge_point_C = dark.hinge_point;
    r.hinge_axis_C = dark.hinge_axis;
  } else {
    r.states_m = dark.states;
  }
  r.handle_C = dark.handle_C;
  r.front_without_depth = true;
  r.front_thickness_m = o_.dark_front_thickness_m;
  r.dark_neighbours = dark.seams;
  r.reason = dark.door
                 ? "a front without depth (dark to the sensor) that turned " +
                       fixed(dark.travel_m * 180.0 / M_PI, 1) +
                       " deg about a hinge at one side of its outline: revolute (" +
                       dark.door_note + "; outline from the hole it leaves in the depth image)"
                 : "a front without depth (dark to the sensor) whose handle moved " +
                       std::to_string(dark.travel_m) +
                       " m along the normal of the cabinet's face around it: prismatic "
                       "(outline from the hole it leaves in the depth image)";
  r.confidence = 0.85;
  doubt_oblique_view(r, dark.x_A, dark.centre0);
  if (!r.handle_C) {
    r.confidence *= 0.5;
    r.reason += "; its handle is not inside the outline";
  }
  if (dark.hidden && !dark.cut) {
    r.confidence *= kHiddenSideFactor;
    r.reason +=
        "; a side of the front was hidden behind something nearer the camera, so its size is a "
        "lower bound";
  }
  if (dark.cut) doubt_cut(r);
  if (dark.revealed) {
    r.confidence *= 0.5;
    r.reason +=
        "; its hinge side was not seen, only placed where the turning panel's silhouette fits "
        "best: less certain";
  }
  if (dark.sides_from_motion > 0) {
    r.confidence *= 0.5;
    r.reason += "; no gap showed between it and the dark front(s) beside it: " +
                std::string(dark.sides_from_motion > 1 ? "those sides were" : "that side was") +
                " placed where its pulled-out silhouette fits the open frames best, less certain "
                "than a gap seen";
  }
}

DetectionResult Detector::run_lit() {
  DetectionResult r;
  const auto t0 = Clock::now();
  const int frames = static_cast<int>(s_.depth_m.size());
  std::string why;
  if (camera_moved(s_, why)) {
    camera_moved_ = true;
    r.reason = why;
    return r;
  }
  // Per frame: moved points, and how many of them the largest moving plane holds.
  int total_valid = 0, changed_any = 0;
  {
    const auto& d0 = reference_;
    const auto& dl = s_.depth_m.back();
    int both = 0;
    for (int gv = 0; gv < g_.rows; ++gv) {
      for (int gu = 0; gu < g_.cols; ++gu) {
        const std::size_t p = static_cast<std::size_t>(gv * g_.step) * s_.width() + gu * g_.step;
        total_valid += std::isfinite(d0[p]);
        if (std::isfinite(d0[p]) && std::isfinite(dl[p])) {
          ++both;
          changed_any += std::abs(d0[p] - dl[p]) > 0.03f;
        }
      }
    }
    if (both < total_valid / 4) changed_any = both;  // most of the view vanished: see below
    total_valid = std::max(total_valid, 1);
    if (changed_any > total_valid * 85 / 100 &&
        !pulled_front_fills_view(s_, reference_, g_, o_.plane_inlier_m)) {
      total_valid = -total_valid;  // camera moved
    }
  }
  if (total_valid < 0) {
    camera_moved_ = true;
    r.reason =
        "camera moved: most of the image changed depth between the first and the last "
        "frame although the capture pose did not change";
    return r;
  }
  if (total_valid < g_.cols * g_.rows / 20) {
    r.reason = "too few valid depth pixels (" + std::to_string(total_valid) +
               " of the sampled grid) before the part moved: is the camera too close, or the "
               "scene dark to the depth sensor?";
    return r;
  }
  // Planes among each frame's moved points (up to three per frame, largest first).
  std::vector<SeenPlane>& seen = seen_;
  seen.clear();
  for (int k = 1; k < frames; ++k) {
    std::vector<char> remaining = moved_mask(k);
    for (int h = 0; h < 3; ++h) {
      std::vector<int> cells;
      for (int i = 0; i < static_cast<int>(remaining.size()); ++i) {
        if (remaining[static_cast<std::size_t>(i)]) cells.push_back(i);
      }
      if (static_cast<int>(cells.size()) < o_.min_moving_points) break;
      std::vector<Eigen::Vector3d> pts;
      const std::size_t stride = std::max<std::size_t>(1, cells.size() / 1500);
      for (std::size_t i = 0; i < cells.size(); i += stride) pts.push_back(*at(k, cells[i]));
      auto pl = detail::ransac_plane(pts, o_.plane_inlier_m, 60, rng_);
      if (!pl) break;
      if (pl->n.z() < 0) *pl = {-pl->n, -pl->d};
      std::vector<char> inl(remaining.size(), 0);
      for (int cell : cells) {
        if (std::abs(pl->distance(*at(k, cell))) < o_.plane_inlier_m) {
          inl[static_cast<std::size_t>(cell)] = 1;
        }
      }
      std::vector<int> region = main_regions(inl, g_);
      for (int cell : cells) {
        if (inl[static_cast<std::size_t>(cell)]) remaining[static_cast<std::size_t>(cell)] = 0;
      }
      if (static_cast<int>(region.size()) < o_.min_moving_points) continue;
      seen.push_back({k, *pl, std::move(region)});
    }
  }
  if (seen.empty()) {
    r.reason = "nothing moved: no plane of at least " + std::to_string(o_.min_moving_points) +
               " sampled points came towards the camera during the recording";
    r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return r;
  }
  // Tracks: planes of similar orientation in several frames. A front keeps its orientation
  // (a drawer) or turns steadily (a door: consecutive frames stay close); the demonstrator's
  // arm shows a different set of faces in every frame. Greedy clustering by normal, linking a
  // plane to a track whose latest plane is within 8 degrees.
  struct Track {
    std::vector<int> members;  // indices into seen
    Eigen::Vector3d last_normal;
    std::set<int> frames;
  };
  std::vector<Track> tracks;
  std::vector<int> order(seen.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int x, int y) {
    return seen[static_cast<std::size_t>(x)].frame < seen[static_cast<std::size_t>(y)].frame;
  });
  for (int i : order) {
    const SeenPlane& sp = seen[static_cast<std::size_t>(i)];
    Track* best_track = nullptr;
    double best_dot = std::cos(12.0 * M_PI / 180.0);
    for (Track& t : tracks) {
      if (t.frames.count(sp.frame) != 0) continue;
      const double d = t.last_normal.dot(sp.plane.n);
      if (d > best_dot) {
        best_dot = d;
        best_track = &t;
      }
    }
    if (best_track == nullptr) {
      tracks.push_back({{i}, sp.plane.n, {sp.frame}});
    } else {
      best_track->members.push_back(i);
      best_track->last_normal = sp.plane.n;
      best_track->frames.insert(sp.frame);
    }
  }
  const auto track_weight = [&](const Track& t) {
    std::size_t biggest = 0;
    for (int m : t.members)
      biggest = std::max(biggest, seen[static_cast<std::size_t>(m)].region.size());
    return static_cast<double>(t.frames.size()) * std::sqrt(static_cast<double>(biggest));
  };
  std::sort(tracks.begin(), tracks.end(),
            [&](const Track& x, const Track& y) { return track_weight(x) > track_weight(y); });
  std::vector<Candidate> candidates;
  // Candidates that failed a check, for the hinge search below: as set up, as first evaluated,
  // and where they stand in `candidates`.
  struct Rescue {
    Candidate fresh, first_try;
    std::size_t index;
    bool doubted_drawer = false;  // a valid drawer, just short of a jump
  };
  std::vector<Rescue> rescues;
  const auto valid = [](const Candidate& x) {
    return x.h.verdict.empty() && x.h.cls != ArticulationClass::kUnknown;
  };
  // A candidate set up from some of a track's members: keyed where its plane is largest.
  const auto setup = [&](const std::vector<int>& members) {
    std::set<int> frames_of;
    for (int m : members) frames_of.insert(seen[static_cast<std::size_t>(m)].frame);
    // The track's key frame: where its plane is largest.
    int key_member = members.front();
    for (int m : members) {
      if (seen[static_cast<std::size_t>(m)].region.size() >
          seen[static_cast<std::size_t>(key_member)].region.size()) {
        key_member = m;
      }
    }
    Candidate c;
    c.key_frame = seen[static_cast<std::size_t>(key_member)].frame;
    c.region = seen[static_cast<std::size_t>(key_member)].region;
    c.key_offset = seen[static_cast<std::size_t>(key_member)].plane.d;
    c.track_frames = static_cast<int>(frames_of.size());
    // How far the plane turned over the track, and the member that turned most from the key
    // plane (for a door: another state sharing the hinge).
    const Plane& key_plane = seen[static_cast<std::size_t>(key_member)].plane;
    const std::size_t key_size = seen[static_cast<std::size_t>(key_member)].region.size();
    for (int m : members) {
      // Small members (a face of the arm linked into the track) say nothing about a turn.
      if (seen[static_cast<std::size_t>(m)].region.size() * 10 < key_size * 3) continue;
      const Plane& pm = seen[static_cast<std::size_t>(m)].plane;
      const double turn = std::acos(std::clamp(pm.n.dot(key_plane.n), -1.0, 1.0));
      if (turn > c.track_turn_rad) {
        c.track_turn_rad = turn;
        c.other_state = pm;
      }
    }
    return c;
  };
  std::vector<Candidate> apart;  // tracks' members away from a refused key plane (below)
  for (std::size_t t = 0; t < tracks.size() && t < 4; ++t) {
    Candidate c = setup(tracks[t].members);
    Candidate as_drawer = c;
    Candidate fresh = c;
    evaluate(c);
    // As first evaluated, for the hinge search (only a candidate that failed a check needs it).
    std::optional<Candidate> first_try;
    if (!c.h.verdict.empty() && c.closed_found) first_try = c;
    if (c.h.cls == ArticulationClass::kDoor && !c.states.empty()) {
      // The track's largest plane need not be the door at its widest: the key frame may show it
      // nearly closed, merged with the face, or the arm (or only a strip of the panel at its
      // free edge, with the hand on it: a plane that does not reach the hinge). Evaluated again
      // from the frame the door was followed to its largest angle, with the panel's cells there.
      const auto most = std::max_element(c.states.begin(), c.states.end());
      const int k_open = static_cast<int>(most - c.states.begin());
      const double key_state = c.states[static_cast<std::size_t>(c.key_frame)];
      const bool short_of_hinge = c.hinge_gap_m > 1.5 * c.hinge_gap_max_m;
      if (k_open != c.key_frame && *most >= 0.2 && (key_state < 0.7 * *most || short_of_hinge) &&
          static_cast<int>(c.door_cells[static_cast<std::size_t>(k_open)].size()) >=
              o_.min_moving_points) {
        Candidate again = fresh;
        again.key_frame = k_open;
        again.region = c.door_cells[static_cast<std::size_t>(k_open)];
        again.track_turn_rad = std::max(c.track_turn_rad, *most);
        again.other_state = c.closed;
        // The door turned from the closed plane found first (its angles were measured from
        // it); behind the open panel's cells the reference may show another surface (the wall
        // beside the cabinet: seed 2026, sample 53, 33 deg off).
        if (c.closed_found) again.forced_closed = c.closed;
        evaluate(again);
        if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
          std::fprintf(stderr, "door keyed again at frame %d: %s %s score %.1f (was %s %.1f)\n",
                       k_open, to_string(again.h.cls).c_str(), again.h.verdict.c_str(),
                       again.h.score, c.h.verdict.c_str(), c.h.score);
        }
        const bool was_ok = c.h.verdict.empty();
        // (Keyed again only because the key plane fell short of the hinge: only in place of a
        // refused candidate.)
        const bool rekey_for_open = key_state < 0.7 * *most;
        // Its first key plane was not the panel: of two candidates for one door, the other is
        // the surer.
        if (!rekey_for_open) again.h.score *= 0.5;
        if (again.h.cls == ArticulationClass::kDoor && again.h.verdict.empty() &&
            (!was_ok || (rekey_for_open && again.h.score > c.h.score))) {
          c = std::move(again);
        }
      }
    }
    if (c.h.cls != ArticulationClass::kDrawer && c.closed_angle < 0.07) {
      // Planes of the arm linked into a front's track can make a sliding front look as if it
      // turned. Followed as a drawer, a front that slides keeps most of its face at one offset
      // while open, continuously and without jumps; a turning door cannot.
      as_drawer.force_prismatic = true;
      evaluate(as_drawer);
      const bool door_ok = c.h.cls == ArticulationClass::kDoor && c.h.verdict.empty();
      const bool slides =
          as_drawer.h.cls == ArticulationClass::kDrawer && as_drawer.h.verdict.empty() &&
          as_drawer.open_coverage >= (door_ok ? 0.6 : 0.5) && as_drawer.open_normal_dev < 0.035;
      if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
        std::fprintf(stderr,
                     "as a drawer: %s coverage %.2f normal %.1f deg score %.1f (door %d score "
                     "%.1f)\n",
                     as_drawer.h.verdict.c_str(), as_drawer.open_coverage,
                     as_drawer.open_normal_dev * 180.0 / M_PI, as_drawer.h.score, door_ok ? 1 : 0,
                     c.h.score);
      }
      if (slides && (!door_ok || as_drawer.h.score >= 2.0 * c.h.score)) c = std::move(as_drawer);
    }
    // A drawer that covered over half its travel in one step between two frames (just short of
    // "a jump") may be a door's turning panel followed as a drawer: its hinge is searched for
    // too, and a door found there that scores higher takes its place.
    const bool near_jump = c.h.verdict.empty() && c.h.cls == ArticulationClass::kDrawer &&
                           c.jump_ratio > 0.5 && c.closed_found;
    if (near_jump) first_try = c;
    if ((!c.h.verdict.empty() || near_jump) && first_try) {
      rescues.push_back({std::move(fresh), std::move(*first_try), candidates.size(), near_jump});
    }
    if (!c.h.verdict.empty()) {
      // Linked by orientation alone, a track may hold two surfaces: the demonstrator's forearm
      // held parallel to the front at the start and the end (its plane the track's largest) and
      // the front sliding between. Where at most a third of the track's members lie within
      // 20 cm of the refused key plane's offset, the others (three or more) are keyed on their
      // own, drawing from a copy of the generator so that the candidates after them see the
      // draws they would have seen.
      std::vector<int> others;
      for (int m : tracks[t].members) {
        if (std::abs(seen[static_cast<std::size_t>(m)].plane.d - c.key_offset) > 0.2) {
          others.push_back(m);
        }
      }
      const std::size_t near_key = tracks[t].members.size() - others.size();
      if (others.size() >= 3 && 3 * near_key <= tracks[t].members.size()) {
        const std::mt19937 saved = rng_;
        Candidate alt = setup(others);
        evaluate(alt);
        rng_ = saved;
        if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
          std::fprintf(stderr, "the track's members away from its key plane: %s %s score %.1f\n",
                       to_string(alt.h.cls).c_str(), alt.h.verdict.c_str(), alt.h.score);
        }
        if (valid(alt)) apart.push_back(std::move(alt));
      }
    }
    candidates.push_back(std::move(c));
  }
  for (Candidate& alt : apart) candidates.push_back(std::move(alt));
  const bool none_valid = std::none_of(candidates.begin(), candidates.end(), valid);
  if (none_valid || std::any_of(rescues.begin(), rescues.end(),
                                [](const Rescue& x) { return x.doubted_drawer; })) {
    // No valid part as tracked (a jump, a hinge that explains nothing, too little turn):
    // perhaps a door whose planes the tracks cut apart. Its hinge searched for directly, each
    // candidate is evaluated again from the frame the door turned most, and kept when it passes
    // every check (in place of a doubted drawer: when it also scores higher). A doubted drawer
    // has the others searched too: the door may be the track another candidate failed on.
    for (const Rescue& rescue : rescues) {
      const auto hinge = hinge_search(rescue.first_try);
      if (!hinge || hinge->explained < 0.05 || hinge->angle < o_.min_angle_rad ||
          static_cast<int>(hinge->cells.size()) < o_.min_moving_points) {
        continue;
      }
      Candidate again = rescue.fresh;
      again.key_frame = hinge->frame;
      again.region = hinge->cells;
      again.forced_closed = rescue.first_try.closed;
      again.forced_hinge = std::make_pair(hinge->point, hinge->axis);
      again.hinge_to_axis = hinge->to_axis;
      again.forced_angle = hinge->angle;
      again.hinge_explained = hinge->explained;
      evaluate(again);
      if (std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr) {
        std::fprintf(stderr, "door from the hinge search: %s %s score %.1f\n",
                     to_string(again.h.cls).c_str(), again.h.verdict.c_str(), again.h.score);
      }
      if (valid(again) && again.h.cls == ArticulationClass::kDoor &&
          (!rescue.doubted_drawer || again.h.score > candidates[rescue.index].h.score)) {
        candidates[rescue.index] = std::move(again);
      }
    }
  }
  // The best-scored candidate without a reason against it wins: one that failed a check (a
  // jump, a hinge that explains nothing) does not hide a valid one behind it.
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    const bool va = a.h.verdict.empty() && a.h.cls != ArticulationClass::kUnknown;
    const bool vb = b.h.verdict.empty() && b.h.cls != ArticulationClass::kUnknown;
    if (va != vb) return va;
    return a.h.score > b.h.score;
  });
  // Pieces of the chosen part (the arm across a door may cut its plane into strips, each a
  // track) are not rivals: the confidence's runner-up is the best other part.
  std::vector<char> same(candidates.size(), 0);
  if (!candidates.empty() && valid(candidates.front())) {
    for (std::size_t i = 1; i < candidates.size(); ++i) {
      same[i] = valid(candidates[i]) && same_part(candidates.front(), candidates[i]);
    }
  }
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    Candidate& c = candidates[i];
    if (!c.h.verdict.empty()) continue;
    c.h.verdict = i == 0    ? "chosen"
                  : same[i] ? "the same moving part as the chosen one (its plane and motion agree)"
                            : "lower score than the chosen one";
  }
  // Each drawer or door hypothesis carries the model it would be (the operator may accept it).
  for (Candidate& c : candidates) {
    if (c.h.cls == ArticulationClass::kUnknown || c.states.empty()) continue;
    c.h.T_C_A = frame_matrix(c.x_A, c.y_A, c.z_A, c.centre0);
    c.h.states = c.states;
    if (c.h.cls == ArticulationClass::kDoor) {
      c.h.hinge_point_C = c.hinge_point;
      c.h.hinge_axis_C = c.hinge_axis;
    }
    c.h.handle_C = find_handle(c, &c == &candidates.front(), &c.handle_on_arm);
    // A door measured from the line its face turns about runs past its hinge by the
    // difference between that line and the axis: its size across the hinge ends at the axis,
    // and the model's hinge is the axis.
    if (c.h.cls == ArticulationClass::kDoor && c.hinge_to_axis.squaredNorm() > 0.0) {
      const double inset = c.hinge_to_axis.dot(c.closed_dir);
      const bool axis_vertical = std::abs(c.hinge_axis.dot(up_)) > 0.7;
      (axis_vertical ? c.h.width_m : c.h.height_m) -= inset;
      c.centre0 += c.closed_dir * (0.5 * inset);
      c.hinge_point += c.hinge_to_axis;
      c.hinge_to_axis.setZero();
      c.h.T_C_A = frame_matrix(c.x_A, c.y_A, c.z_A, c.centre0);
      c.h.hinge_point_C = c.hinge_point;
    }
    // The hinge's point is the one beside the front's centre: where the planes' lines put it
    // (the mean of the moving points, or the key plane's line) may lie far along the axis, and
    // an axis a few degrees off then misplaces the hinge there by centimetres (seed 37, sample
    // 34: 0.77 m along a 3.4 deg tilt, 5.2 cm across the front).
    if (c.h.cls == ArticulationClass::kDoor && c.hinge_axis.squaredNorm() > 0.0) {
      const Eigen::Vector3d a = c.hinge_axis.normalized();
      c.hinge_point += a * a.dot(c.centre0 - c.hinge_point);
      c.h.hinge_point_C = c.hinge_point;
    }
  }
  for (const auto& c : candidates) r.hypotheses.push_back(c.h);
  const Candidate* best = candidates.empty() ? nullptr : &candidates.front();
  if (!best || best->h.verdict != "chosen" || best->h.cls == ArticulationClass::kUnknown) {
    r.reason = best ? "no articulated part: " + best->h.verdict
                    : "motion not articulated: the moving points hold no plane";
    r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return r;
  }
  const Candidate& c = *best;
  r.cls = c.h.cls;
  r.width_m = c.h.width_m;
  r.height_m = c.h.height_m;
  r.T_C_A = frame_matrix(c.x_A, c.y_A, c.z_A, c.centre0);
  r.opening_direction_C = -c.x_A;
  if (c.h.cls == ArticulationClass::kDrawer) {
    r.states_m = c.states;
    r.reason = "a plane of " + std::to_string(c.region.size()) + " sampled points moved " +
               std::to_string(c.h.travel_m) + " m along its normal and back: prismatic";
  } else {
    r.states_rad = c.states;
    r.hinge_point_C = c.hinge_point;
    r.hinge_axis_C = c.hinge_axis;
    r.reason = "a plane of " + std::to_string(c.region.size()) + " sampled points turned " +
               std::to_string(c.h.angle_rad * 180.0 / M_PI) + " deg about an axis: revolute";
  }
  r.handle_C = c.h.handle_C;
  // Confidence: the score's factors, and how far ahead of the runner-up it is.
  double second = 0.0;
  for (std::size_t i = 1; i < candidates.size(); ++i) {
    if (!same[i]) second = std::max(second, candidates[i].h.score);
  }
  const double margin = c.h.score > 0 ? 1.0 - second / c.h.score : 0.0;
  const double size_term = std::min(1.0, static_cast<double>(c.region.size()) / 400.0);
  r.confidence = std::clamp(size_term * (0.5 + 0.5 * margin), 0.0, 1.0);
  doubt_oblique_view(r, c.x_A, c.centre0);
  // A front cut by the image border: its size (and centre) are only lower bounds.
  int at_border = 0;
  for (int cell : c.region) {
    const int gu = cell % g_.cols, gv = cell / g_.cols;
    at_border += gu <= 1 || gv <= 1 || gu >= g_.cols - 2 || gv >= g_.rows - 2;
  }
  const bool cut = c.h.cls == ArticulationClass::kDrawer
                       ? c.truncated
                       : at_border * 100 > static_cast<int>(c.region.size()) && !c.size_seen_closed;
  if (c.h.cls == ArticulationClass::kDrawer && c.occluded && !cut) {
    r.confidence *= kHiddenSideFactor;
    r.reason +=
        "; a side of the front was hidden behind something nearer the camera in every frame, so "
        "its size is a lower bound";
  }
  if (c.h.cls == ArticulationClass::kDoor && c.occluded && !cut) {
    r.confidence *= 0.5;
    r.reason +=
        "; the open door's far edge lies against missing depth or something nearer the camera, "
        "so its reach from the hinge is a lower bound";
  }
  if (cut) doubt_cut(r);
  if (c.handle_on_arm) {
    r.confidence *= kHandPlacedHandleFactor;
    r.reason +=
        "; its handle was under the demonstrator's arm or hand in every frame that showed it "
        "closed: its place is the hand's, off by up to the hand's thickness";
  }
  // A door whose states account for little of what moved in front of the face (its panel seen
  // in a few frames only, edge-on after them, or the arm taken for a panel): worth a second
  // look.
  if (c.h.cls == ArticulationClass::kDoor && c.hinge_explained < 0.3) {
    r.confidence *= std::max(0.2, std::pow(c.hinge_explained / 0.3, 2.0));
    r.reason += "; its turn about the hinge accounts for only " +
                std::to_string(static_cast<int>(std::lround(100.0 * c.hinge_explained))) +
                " % of what moved in front of the face (the rest is the arm or another part), "
                "so it is less certain: record again from where more of the panel is seen";
  }
  // A drawer pulled by hand speeds up and slows down over several frames; a track that covers
  // most of its travel in one step between two frames, standing still in the steps either
  // side of it, is more likely something passing in front or the track switching surfaces.
  if (c.h.cls == ArticulationClass::kDrawer && c.states.size() >= 8 && c.h.travel_m > 0.0) {
    std::size_t at = 1;
    const auto step = [&](std::size_t k) {
      return k >= 1 && k < c.states.size() ? std::abs(c.states[k] - c.states[k - 1]) : 0.0;
    };
    for (std::size_t k = 2; k < c.states.size(); ++k) {
      if (step(k) > step(at)) at = k;
    }
    const double big = step(at);
    if (big > 0.4 * c.h.travel_m && step(at - 1) < 0.25 * big && step(at + 1) < 0.25 * big) {
      r.confidence *= 0.5;
      r.reason += "; it covered " + std::to_string(static_cast<int>(100.0 * big / c.h.travel_m)) +
                  " % of its travel in one step between two frames, still before and after (a "
                  "part pulled by hand speeds up and slows down): record again";
    }
  }
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

}  // namespace

DetectionResult accept_hypothesis(const DetectionResult& detection, int index) {
  const int n = static_cast<int>(detection.hypotheses.size());
  if (index < 0 || index >= n) {
    throw std::invalid_argument("hypothesis " + std::to_string(index) +
                                " does not exist: the detection has " + std::to_string(n) +
                                " (0.." + std::to_string(n - 1) + ")");
  }
  const Hypothesis& h = detection.hypotheses[static_cast<std::size_t>(index)];
  const std::string name = "hypothesis " + std::to_string(index);
  if (h.cls == ArticulationClass::kUnknown) {
    throw std::invalid_argument(name + " is not a drawer or a door (" + h.verdict +
                                "): there is no model to accept");
  }
  if (!(h.width_m > 0 && h.height_m > 0) || h.states.empty()) {
    throw std::invalid_argument(name + " has no size or no states: detect again to accept it");
  }
  if (h.cls == ArticulationClass::kDoor && !(h.hinge_point_C && h.hinge_axis_C)) {
    throw std::invalid_argument(name + " is a door without a hinge: detect again to accept it");
  }
  DetectionResult m;
  m.cls = h.cls;
  m.T_C_A = h.T_C_A;
  m.width_m = h.width_m;
  m.height_m = h.height_m;
  m.opening_direction_C = -h.T_C_A.block<3, 1>(0, 0);
  if (h.cls == ArticulationClass::kDrawer) {
    m.states_m = h.states;
  } else {
    m.states_rad = h.states;
    m.hinge_point_C = h.hinge_point_C;
    m.hinge_axis_C = h.hinge_axis_C;
  }
  m.handle_C = h.handle_C;
  m.front_without_depth = h.front_without_depth;
  m.front_thickness_m = h.front_thickness_m;
  m.dark_neighbours = h.dark_neighbours;
  m.confidence = 1.0;
  m.reason = "accepted by the operator: " + name + " (" + to_string(h.cls) + ", score " +
             std::to_string(h.score).substr(0, 6) + ") in place of the detector's choice (" +
             to_string(detection.cls) + ": " + detection.reason + ")";
  m.hypotheses = detection.hypotheses;
  for (int i = 0; i < n; ++i) {
    Hypothesis& other = m.hypotheses[static_cast<std::size_t>(i)];
    if (i == index) {
      other.verdict = "accepted by the operator";
    } else if (other.verdict == "chosen") {
      other.verdict = "the detector's choice, set aside by the operator";
    }
  }
  m.seconds = detection.seconds;
  m.accepted_hypothesis = index;
  return m;
}

DetectionResult detect(const DepthSequence& sequence, const DetectorOptions& options) {
  if (sequence.depth_m.size() < 2 || sequence.depth_m.size() != sequence.tcp_poses.size()) {
    throw std::invalid_argument("detect: the sequence needs at least 2 frames with poses");
  }
  Detector d(sequence, options);
  return d.run();
}

}  // namespace drawerbench::vision
