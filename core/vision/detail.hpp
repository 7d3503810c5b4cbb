#pragma once

// Helpers shared by the detector, the state estimator and the PLY export (not a public API).
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "core/vision/detector.hpp"

namespace drawerbench::vision::detail {

// A plane n.p = d with |n| = 1.
struct Plane {
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  double d = 0.0;
  double distance(const Eigen::Vector3d& p) const { return n.dot(p) - d; }
};

// The 3D point of pixel (u, v) in frame k, or nullopt without depth.
inline std::optional<Eigen::Vector3d> point_at(const DepthSequence& s, int k, int u, int v) {
  const float z =
      s.depth_m[static_cast<std::size_t>(k)][static_cast<std::size_t>(v) * s.width() + u];
  if (!std::isfinite(z)) return std::nullopt;
  const auto& in = s.intrinsics;
  return Eigen::Vector3d((u - in.cx) / in.fx * z, (v - in.cy) / in.fy * z, z);
}

// Least-squares plane through points (the smallest eigenvector of their covariance).
Plane fit_plane(const std::vector<Eigen::Vector3d>& points);

// RANSAC: the plane with the most points within `inlier_m`, refined by least squares on its
// inliers. Empty when fewer than 3 points.
std::optional<Plane> ransac_plane(const std::vector<Eigen::Vector3d>& points, double inlier_m,
                                  int iterations, std::mt19937& rng);

// The value with the most support among `values` (bins of `bin` wide between lo and hi, then
// the mean within one bin of the peak); nullopt with fewer than min_support values in the peak.
std::optional<double> vote(const std::vector<double>& values, double lo, double hi, double bin,
                           int min_support, int* support = nullptr);

// Doors: from the line where a state's plane (the panel's face, or its back when `face_seen`
// is false) turned by `turn` meets the closed face's plane, to the axis a board `t` behind the
// face, across the hinge (positive: towards the panel).
double axis_offset_from_line(double t, double turn, bool face_seen);

// Angle of point p about the hinge (point h, unit axis a), measured from the closed door's
// in-plane direction `closed_dir` (unit, orthogonal to a), positive towards `open_side`.
// `face_offset`: how far the door's face lies in front of the axis (towards the open side when
// closed; a hinge at the panel's back face): a point of the face is then measured as the face's
// angle, not its own about the axis; a point the camera (at the origin) sees on the panel's
// back, which holds the axis, as its own.
double door_angle(const Eigen::Vector3d& p, const Eigen::Vector3d& h, const Eigen::Vector3d& a,
                  const Eigen::Vector3d& closed_dir, const Eigen::Vector3d& open_side,
                  double face_offset = 0.0);

// The detector's sampling grid: every `step`-th pixel, `cols` x `rows` cells.
struct Grid {
  int step = 2;
  int cols = 0, rows = 0;
  int index(int gu, int gv) const { return gv * cols + gu; }
};

// 4-connected regions of `mask` on the grid.
std::vector<std::vector<int>> components(const std::vector<char>& mask, const Grid& g);

// The q-quantile (0..1) of v (nearest rank); 0 for an empty v.
double percentile(std::vector<double> v, double q);

// How far out of the front a handle is gripped, from how far its visible points stand out of it
// (`outs`) and where they lie across the front (`ys`, `zs`, same order): a bar about its axis,
// half its thickness (~6 mm) behind its outermost points; a knob (its face at most 4.5 cm
// across) at its end face, where its standoff is measured. Bar or knob is told by the face
// alone, the points within 1 cm of the outermost: seen from the side, the pixels mixed between
// a knob's edge and the front behind it run on across the front along the rays (seed 23,
// sample 24: a 3 cm knob 5.6 cm across at 42 degrees, gripped 8 mm too deep as a bar).
double handle_grip_out(const std::vector<double>& outs, const std::vector<double>& ys,
                       const std::vector<double>& zs);

// The extent (low, high) of a front along one axis from its points' coordinates `along` it and
// `across` it: per 2 cm stretch across, the outermost points, then the 75th percentile of those
// outwards (something hiding part of a side shortens only the stretches it hides).
std::pair<double, double> side_extent(const std::vector<double>& along,
                                      const std::vector<double>& across);

// A drawer whose front returns no depth (dark to the sensor), found from the hole it leaves in
// the depth image, the cabinet's face around it and its handle moving inside it (dark_front.cpp).
struct DarkFront {
  bool looked = false;  // a dark region with something standing out of it was there
  bool found = false;
  std::string why;  // when not found
  Eigen::Vector3d x_A = Eigen::Vector3d::UnitZ(), y_A = Eigen::Vector3d::UnitX(),
                  z_A = Eigen::Vector3d::UnitY();
  Eigen::Vector3d centre0 = Eigen::Vector3d::Zero();  // the front's outer face, first state
  double width_m = 0.0, height_m = 0.0, travel_m = 0.0;
  std::vector<double> states;  // opening per frame
  std::optional<Eigen::Vector3d> handle_C;
  std::vector<char> region;  // grid cells of the closed front's outline
  bool cut = false;          // a side runs out of the image
  bool hidden = false;       // a side is hidden behind something nearer the camera
  DarkNeighbours seams{};    // sides bounded by a gap to another dark front
  // Of those, the sides towards a neighbour's handle set by the front's motion alone (no gap
  // showed): where its pulled-out silhouette fits the open frames best.
  int sides_from_motion = 0;
  int handle_cells = 0;
  // A dark door (its panel's silhouette turned about a hinge at one side of the outline explains
  // the recording clearly better than a drawer's): states are angles (rad) then.
  bool door = false;
  Eigen::Vector3d hinge_point = Eigen::Vector3d::Zero(), hinge_axis = Eigen::Vector3d::UnitZ();
  std::string door_note;  // how the door won over the drawer, for the reason
  // Found by what its turn revealed of the cabinet's face (no handle moved as a drawer's, or the
  // hole could not be its outline): its hinge side placed by the silhouette fit alone.
  bool revealed = false;
};
// A dark front as a box: its outer face's centre (closed), axes, size and thickness.
struct DarkFrontBox {
  Eigen::Vector3d centre0, x_A, y_A, z_A;
  double width = 0.0, height = 0.0, thickness = 0.018;
  DarkNeighbours dark_neighbours{};  // beyond these sides, dark pixels may be a neighbour's
};
// The opening (lo..hi, 4 mm steps) whose silhouette of the box explains frame k's depth best:
// nothing behind the front inside it, nothing dark outside the volume it swept where the scene
// has depth (the reference scene's pixels if given) and not beyond a side with a dark
// neighbour. error_cells < 0 when nothing was tried.
struct SilhouetteFit {
  double state = 0.0;
  long error_cells = -1;
  int perimeter_cells = 0;  // of the closed front's silhouette, for a confidence
  // Of those, inside the image and on a side without a dark neighbour: where an opening shows.
  int clear_perimeter_cells = 0;
  long runner_up_error_cells = -1;  // the best misfit 2 cm or more from `state` (-1: none)
  long closed_error_cells = -1;     // fit_dark_motion: the closed front's misfit
};
SilhouetteFit fit_dark_silhouette(const DepthSequence& s, int k, const Grid& g,
                                  const DarkFrontBox& box, double lo, double hi,
                                  const std::vector<float>* reference);
// How a dark front moves: a drawer pulled out along -x_A (state in metres), or a door turned
// about its hinge (a point on the line and the unit axis about which a positive turn opens it;
// state in radians).
struct DarkMotion {
  bool door = false;
  Eigen::Vector3d hinge_point = Eigen::Vector3d::Zero(), hinge_axis = Eigen::Vector3d::UnitZ();
};
// One frame's evidence for a dark front's silhouette, on every second grid cell each way: the
// points with depth, and the cells without depth where the front would have to be (dark where
// the scene had depth in the reference, if given, or where the closed front stood: the cabinet's
// face shows there once the front moves away), not beyond a side with a dark neighbour. Cells
// without depth brighter than grey_max in `grey` (frame k's grey, if given) are left out:
// something too near the sensor (the demonstrator's arm), not the front.
struct DarkFrameCells {
  bool valid = false;
  int step = 4, cols = 0, rows = 0;
  std::vector<Eigen::Vector3d> depth;  // per cell (row-major); has_depth says where
  std::vector<char> has_depth;
  std::vector<Eigen::Vector2d> dark_wrong;  // pixel positions
};
DarkFrameCells dark_frame_cells(const DepthSequence& s, int k, const Grid& g,
                                const DarkFrontBox& box, const std::vector<float>* reference,
                                const std::vector<std::uint8_t>* grey, int grey_max);
// The state (lo..hi: doors in 0.09 rad then 0.015 rad steps, drawers 2 cm then 4 mm; the range
// ends where the front would pass the camera) whose silhouette of the moved box explains the
// frame best: no depth inside it that is not clearly in front of it (the front returns none),
// no dark cell outside it (a drawer's: the box it pulled out). closed_error_cells is the closed
// front's misfit (what the motion explains).
SilhouetteFit fit_dark_motion(const DepthSequence& s, const DarkFrameCells& cells,
                              const DarkFrontBox& box, const DarkMotion& motion, double lo,
                              double hi);
// `lit_centre`: the front the lit path chose, if any. A dark front whose outline does not hold
// it would not be taken over it, so it is not weighed as a door (which costs a silhouette fit
// per frame and hypothesis).
DarkFront find_dark_front(const DepthSequence& s, const std::vector<float>& reference,
                          const Grid& g, const Eigen::Vector3d& up, const DetectorOptions& o,
                          std::mt19937& rng, const std::optional<Eigen::Vector3d>& lit_centre);

}  // namespace drawerbench::vision::detail
