// Fronts that return no depth: dark to the depth sensor (black lacquer, dark stain), their
// pixels come back empty, so the moving-plane tracking of detector.cpp has nothing to follow.
// What is left is enough for a drawer:
//
// 1. The front leaves a hole in the reference depth image (its outline), with the cabinet's face
//    around it (the rim) and its handle inside it (an island of depth standing out of the face).
// 2. The rim gives the plane of the cabinet's face: the opening axis is its normal.
// 3. Each island is followed through the recording by voting for its displacement along that
//    normal (its points moved by the offset must land on the depth of the frame). The handle of
//    the part that opens moves; the handles of closed neighbours stay.
// 4. The outline's rays meet the cabinet's face (where the front's back edges show, the sides
//    the camera sees) and the plane of the front's face (where its front edges show, the sides
//    it does not see). The true edge of each side is the nearer of the two (each plane puts the
//    other kind of edge too far out), so the size needs only the front's thickness, which
//    overlay fronts share (DetectorOptions::dark_front_thickness_m).
//
// 5. Stacked dark fronts leave one hole: the gaps between them show only in colour, as lines a
//    little darker than the fronts (find_seams, on the grey of the closed frames). The nearest
//    seams on either side of the moving handle bound its front.
//
// A hole that still holds the handles of other fronts (gaps too dark to see, or no colour)
// cannot be split into fronts: that is said, not guessed. A handle that moves but not along the
// face's normal (a dark door) is said too.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>

#include "core/vision/detail.hpp"

namespace drawerbench::vision::detail {

namespace {

constexpr double kMaxDrawerSpeed = 2.0;  // m/s, as in detector.cpp
// Depth sensors drop the pixels next to a large depth step (mixed pixels): the open front's
// silhouette looks this much larger than it is against the scene behind it.
constexpr double kEdgeDropoutPx = 2.0;

std::string metres(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

bool debug() { return std::getenv("DRAWERBENCH_DEBUG_DETECT") != nullptr; }

struct Island {
  std::vector<int> cells;
  std::vector<Eigen::Vector3d> points;  // reference scene
  std::vector<double> states;           // per frame, NaN where not found
  int found_frames = 0;
  double travel = 0.0;
  double max_speed = 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
};

// How many of the points, moved by `shift`, land on frame k's depth (within 1 cm).
int matches(const DepthSequence& s, int k, const std::vector<Eigen::Vector3d>& pts,
            const Eigen::Vector3d& shift) {
  const auto& in = s.intrinsics;
  const auto& d = s.depth_m[static_cast<std::size_t>(k)];
  int n = 0;
  for (const auto& p : pts) {
    const Eigen::Vector3d q = p + shift;
    if (q.z() <= 0.05) continue;
    const int u = static_cast<int>(std::lround(in.fx * q.x() / q.z() + in.cx));
    const int v = static_cast<int>(std::lround(in.fy * q.y() / q.z() + in.cy));
    if (u < 0 || v < 0 || u >= s.width() || v >= s.height()) continue;
    const float z = d[static_cast<std::size_t>(v) * s.width() + u];
    n += std::isfinite(z) && std::abs(z - q.z()) < 0.01;
  }
  return n;
}

// The island's displacement towards the camera along -x_A in frame k: the offset whose moved
// points land on the frame's depth most often (a hand on the handle hides some of it).
double follow(const DepthSequence& s, int k, const std::vector<Eigen::Vector3d>& pts,
              const Eigen::Vector3d& x_A) {
  constexpr double lo = -0.012, hi = 0.45, bin = 0.004;
  const int bins = static_cast<int>((hi - lo) / bin) + 1;
  std::vector<int> count(static_cast<std::size_t>(bins), 0);
  for (int b = 0; b < bins; ++b) {
    count[static_cast<std::size_t>(b)] = matches(s, k, pts, -x_A * (lo + b * bin));
  }
  int best = 0;
  for (int b = 1; b < bins; ++b) {
    if (count[static_cast<std::size_t>(b)] > count[static_cast<std::size_t>(best)]) best = b;
  }
  const int need = std::max(3, static_cast<int>(pts.size()) / 4);
  if (count[static_cast<std::size_t>(best)] < need) return std::nan("");
  // The hand on the handle and the arm reaching to it lie in front of it, at every depth up to
  // the camera, and fit the handle's points moved too far: the handle's offset is the farthest
  // from the camera (the smallest) that fits half as well as the best, or the local best just
  // beyond it.
  for (int b = 0; b < best; ++b) {
    if (count[static_cast<std::size_t>(b)] * 2 < count[static_cast<std::size_t>(best)]) continue;
    int top = b;
    for (int c = b + 1; c <= std::min(best, b + 2); ++c) {
      if (count[static_cast<std::size_t>(c)] > count[static_cast<std::size_t>(top)]) top = c;
    }
    best = top;
    break;
  }
  double sum = 0.0, weight = 0.0;
  for (int b = std::max(0, best - 1); b <= std::min(bins - 1, best + 1); ++b) {
    sum += (lo + b * bin) * count[static_cast<std::size_t>(b)];
    weight += count[static_cast<std::size_t>(b)];
  }
  // Behind the closed front is not a drawer's state (the points found something else there).
  const double state = sum / weight;
  return state < -0.006 ? std::nan("") : state;
}

using Point2 = Eigen::Vector2d;

double cross(const Point2& o, const Point2& a, const Point2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Convex hull (counter-clockwise, Andrew's monotone chain).
std::vector<Point2> hull(std::vector<Point2> p) {
  std::sort(p.begin(), p.end(), [](const Point2& a, const Point2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (p.size() < 3) return p;
  std::vector<Point2> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

// How far q lies outside the convex polygon h (pixels; negative inside: the distance to the
// nearest edge's line).
double outside_by(const std::vector<Point2>& h, const Point2& q) {
  if (h.size() < 3) return 1e9;
  double worst = -1e9;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const Point2& a = h[i];
    const Point2& b = h[(i + 1) % h.size()];
    const double len = (b - a).norm();
    if (len < 1e-9) continue;
    worst = std::max(worst, -cross(a, b, q) / len);
  }
  return worst;
}

bool inside(const std::vector<Point2>& h, const Point2& q) {
  if (h.size() < 3) return false;
  for (std::size_t i = 0; i < h.size(); ++i) {
    if (cross(h[i], h[(i + 1) % h.size()], q) < 0) return false;
  }
  return true;
}

// The grey of what has no depth (a dark front, not its handle or the arm), averaged over the
// given frames' colour images: NaN where no frame shows it. Pixels within 3 of one with depth
// more than 1 cm in front of the plane n.X = d (the front's outer face) are left out: the
// sensor drops the pixels along a depth edge, and their colour is the arm's or the handle's.
// Empty without colour.
std::vector<float> dark_grey(const DepthSequence& s, const std::vector<int>& frames,
                             const Eigen::Vector3d& n_face, double d_face) {
  if (!s.read_grey || frames.empty()) return {};
  const int w = s.width(), h = s.height();
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  constexpr int kMargin = 3;
  std::vector<float> sum(n, 0.0f), count(n, 0.0f);
  std::vector<int> near_row(n), line;
  const auto& in = s.intrinsics;
  const auto in_front = [&](float z, int u, int v) {
    if (!std::isfinite(z)) return false;
    const Eigen::Vector3d X((u - in.cx) / in.fx * z, (v - in.cy) / in.fy * z, z);
    return d_face - n_face.dot(X) > 0.01;
  };
  for (const int k : frames) {
    const std::vector<std::uint8_t> g = s.read_grey(k);
    if (g.size() != n) return {};
    const auto& d = s.depth_m[static_cast<std::size_t>(k)];
    // Pixels with depth within kMargin along the row, then within kMargin of those down the
    // column: a square window, by running counts.
    for (int v = 0; v < h; ++v) {
      line.assign(static_cast<std::size_t>(w) + 1, 0);
      for (int u = 0; u < w; ++u) {
        line[static_cast<std::size_t>(u) + 1] =
            line[static_cast<std::size_t>(u)] +
            (in_front(d[static_cast<std::size_t>(v) * w + u], u, v) ? 1 : 0);
      }
      for (int u = 0; u < w; ++u) {
        const int a = std::max(0, u - kMargin), b = std::min(w, u + kMargin + 1);
        near_row[static_cast<std::size_t>(v) * w + u] =
            line[static_cast<std::size_t>(b)] - line[static_cast<std::size_t>(a)];
      }
    }
    for (int u = 0; u < w; ++u) {
      line.assign(static_cast<std::size_t>(h) + 1, 0);
      for (int v = 0; v < h; ++v) {
        line[static_cast<std::size_t>(v) + 1] =
            line[static_cast<std::size_t>(v)] +
            (near_row[static_cast<std::size_t>(v) * w + u] > 0 ? 1 : 0);
      }
      for (int v = 0; v < h; ++v) {
        const int a = std::max(0, v - kMargin), b = std::min(h, v + kMargin + 1);
        if (line[static_cast<std::size_t>(b)] - line[static_cast<std::size_t>(a)] > 0) continue;
        const std::size_t i = static_cast<std::size_t>(v) * w + u;
        if (std::isfinite(d[i])) continue;
        sum[i] += g[i];
        count[i] += 1.0f;
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    sum[i] = count[i] > 0.0f ? sum[i] / count[i] : std::numeric_limits<float>::quiet_NaN();
  }
  return sum;
}

// A gap between two fronts side by side or stacked: a line on the front plane that is darker
// in the colour image than the front on both sides of it.
struct Seam {
  double at = 0.0;        // coordinate across the line
  double half_gap = 0.0;  // half the gap's width
  double contrast = 0.0;  // grey levels darker than the darker side
};

// Seams along `along` (lines at coordinate c of `across`, c in lo..hi) on the plane through
// `origin` spanned by the two unit axes, in `grey` (the dark front's grey, NaN where it is not
// seen). Each line is sampled about a pixel apart between line_lo and line_hi, where the line
// and the bands beside it are seen: the line's grey is the mean over a 3 mm band
// about it, each side's over a band 9-15 mm away. A seam is a local peak of the darkening (the
// darker side's grey less the line's) by at least 0.3 grey levels and a tenth of the front's
// grey, clear of the samples' noise, over at least half of the line.
std::vector<Seam> find_seams(const DepthSequence& s, const std::vector<float>& grey,
                             const Eigen::Vector3d& origin, const Eigen::Vector3d& along,
                             const Eigen::Vector3d& across, double line_lo, double line_hi,
                             double lo, double hi) {
  std::vector<Seam> out;
  if (grey.empty() || hi - lo < 0.01 || line_hi - line_lo < 0.05) return out;
  const auto& in = s.intrinsics;
  constexpr double kStep = 0.001;
  constexpr double kCentre[] = {-0.001, 0.0, 0.001};
  constexpr double kSide[] = {0.009, 0.011, 0.013, 0.015};
  const auto project = [&](const Eigen::Vector3d& X) {
    return Eigen::Vector2d(in.fx * X.x() / X.z() + in.cx, in.fy * X.y() / X.z() + in.cy);
  };
  // The mean grey of points X + across * offsets, false where one has depth or is outside.
  const auto band = [&](const Eigen::Vector3d& X, const auto& offsets, double& mean) {
    double sum = 0.0;
    for (const double off : offsets) {
      const Eigen::Vector3d Y = X + across * off;
      if (Y.z() < 0.05) return false;
      const Eigen::Vector2d q = project(Y);
      const long u = std::lround(q.x()), v = std::lround(q.y());
      if (u < 0 || v < 0 || u >= s.width() || v >= s.height()) return false;
      const std::size_t px = static_cast<std::size_t>(v) * static_cast<std::size_t>(s.width()) +
                             static_cast<std::size_t>(u);
      if (!std::isfinite(grey[px])) return false;
      sum += grey[px];
    }
    mean = sum / static_cast<double>(std::size(offsets));
    return true;
  };
  constexpr double kMinusSide[] = {-0.009, -0.011, -0.013, -0.015};
  std::vector<double> score, t_stat;
  std::vector<std::array<double, 3>> g;
  for (double c = lo; c <= hi + 1e-9; c += kStep) {
    const Eigen::Vector3d X0 = origin + along * line_lo + across * c;
    const Eigen::Vector3d X1 = origin + along * line_hi + across * c;
    if (X0.z() < 0.05 || X1.z() < 0.05) {
      score.push_back(0.0);
      t_stat.push_back(0.0);
      continue;
    }
    const int samples = std::clamp(static_cast<int>((project(X1) - project(X0)).norm()), 2, 4000);
    g.clear();
    for (int i = 0; i < samples; ++i) {
      const Eigen::Vector3d X = X0 + (X1 - X0) * (static_cast<double>(i) / (samples - 1));
      double m0 = 0.0, ma = 0.0, mb = 0.0;
      if (band(X, kCentre, m0) && band(X, kMinusSide, ma) && band(X, kSide, mb)) {
        g.push_back({m0, ma, mb});
      }
    }
    const int n = static_cast<int>(g.size());
    if (n < 30 || n * 2 < samples) {
      score.push_back(0.0);
      t_stat.push_back(0.0);
      continue;
    }
    double m0 = 0.0, ma = 0.0, mb = 0.0;
    for (const auto& v : g) m0 += v[0], ma += v[1], mb += v[2];
    m0 /= n, ma /= n, mb /= n;
    const int side = ma < mb ? 1 : 2;
    const double side_mean = std::min(ma, mb), dip = side_mean - m0;
    double var = 0.0;
    for (const auto& v : g) var += (v[side] - v[0] - dip) * (v[side] - v[0] - dip);
    var = std::max(1e-6, var / n);
    // A gradient across the front makes one side darker and the other lighter: no dip.
    const bool clear = dip >= 0.3 && dip >= 0.1 * side_mean;
    score.push_back(clear ? dip : 0.0);
    t_stat.push_back(dip / std::sqrt(var / n));
  }
  const int m = static_cast<int>(score.size());
  if (debug()) {
    int top = -1;
    for (int i = 0; i < m; ++i) {
      if (top < 0 || t_stat[static_cast<std::size_t>(i)] > t_stat[static_cast<std::size_t>(top)]) {
        top = i;
      }
    }
    if (top >= 0) {
      std::fprintf(stderr, "    seam search %.3f..%.3f: clearest at %.3f, %.2f grey, t %.1f\n", lo,
                   hi, lo + top * kStep, score[static_cast<std::size_t>(top)],
                   t_stat[static_cast<std::size_t>(top)]);
    }
  }
  const int nms = static_cast<int>(0.01 / kStep);
  const auto clear = [&](int i) {
    return score[static_cast<std::size_t>(i)] > 0.0 && t_stat[static_cast<std::size_t>(i)] >= 6.0;
  };
  for (int i = 0; i < m; ++i) {
    const double si = score[static_cast<std::size_t>(i)];
    if (!clear(i)) continue;
    bool peak = true;
    for (int j = std::max(0, i - nms); j <= std::min(m - 1, i + nms) && peak; ++j) {
      const double sj = score[static_cast<std::size_t>(j)];
      peak = j == i || !clear(j) || sj < si || (sj == si && j > i);
    }
    if (!peak) continue;
    // The gap's width: where the darkening stays above half its peak (the 3 mm band about the
    // line widens it by about that much).
    int a = i, b = i;
    while (a > 0 && score[static_cast<std::size_t>(a - 1)] > 0.5 * si) --a;
    while (b + 1 < m && score[static_cast<std::size_t>(b + 1)] > 0.5 * si) ++b;
    const double width = std::max(0.0, (b - a + 1) * kStep - 0.002);
    out.push_back({lo + i * kStep, std::min(0.004, 0.5 * width), si});
  }
  return out;
}

// Gaps between dark fronts that show the lit cabinet behind them: lines on the front plane
// whose pixels (in frame k) have depth behind the front's face (n_face.X > d_face + 3 mm) or
// are much brighter than the front (grey above `bright`), between bands 9-15 mm either side
// that are dark front (no depth, `grey` at most `dark`). The sensor drops many of a narrow
// gap's pixels and the colour shows most of them: either counts. A gap over at least 60 % of
// the samples whose sides are front, a local peak, is a seam.
std::vector<Seam> find_lit_gaps(const DepthSequence& s, int k, const std::vector<float>& grey,
                                const Eigen::Vector3d& n_face, double d_face, float dark,
                                float bright, const Eigen::Vector3d& origin,
                                const Eigen::Vector3d& along, const Eigen::Vector3d& across,
                                double line_lo, double line_hi, double lo, double hi) {
  std::vector<Seam> out;
  if (grey.empty() || hi - lo < 0.01 || line_hi - line_lo < 0.05) return out;
  // No front is larger (find_dark_front refuses such an outline): not worth the search.
  if (hi - lo > 2.5 || line_hi - line_lo > 2.5) return out;
  const auto& in = s.intrinsics;
  const auto& depth = s.depth_m[static_cast<std::size_t>(k)];
  constexpr double kStep = 0.001;
  constexpr double kCentre[] = {-0.002, -0.001, 0.0, 0.001, 0.002};
  constexpr double kSides[] = {-0.015, -0.012, -0.009, 0.009, 0.012, 0.015};
  // 1: front (no depth, dark), 2: gap (depth behind the face, or bright), 0: neither or
  // outside the image.
  const auto look = [&](const Eigen::Vector3d& X) {
    if (X.z() < 0.05) return 0;
    const long u = std::lround(in.fx * X.x() / X.z() + in.cx);
    const long v = std::lround(in.fy * X.y() / X.z() + in.cy);
    if (u < 0 || v < 0 || u >= s.width() || v >= s.height()) return 0;
    const std::size_t px = static_cast<std::size_t>(v) * static_cast<std::size_t>(s.width()) +
                           static_cast<std::size_t>(u);
    const float z = depth[px];
    if (std::isfinite(z)) {
      const Eigen::Vector3d P((u - in.cx) / in.fx * z, (v - in.cy) / in.fy * z, z);
      return n_face.dot(P) > d_face + 0.003 ? 2 : 0;
    }
    if (!std::isfinite(grey[px])) return 0;
    return grey[px] > bright ? 2 : grey[px] <= dark ? 1 : 0;
  };
  std::vector<double> score;
  for (double c = lo; c <= hi + 1e-9; c += kStep) {
    const Eigen::Vector3d X0 = origin + along * line_lo + across * c;
    const Eigen::Vector3d X1 = origin + along * line_hi + across * c;
    if (X0.z() < 0.05 || X1.z() < 0.05) {
      score.push_back(0.0);
      continue;
    }
    const Eigen::Vector2d q0(in.fx * X0.x() / X0.z(), in.fy * X0.y() / X0.z());
    const Eigen::Vector2d q1(in.fx * X1.x() / X1.z(), in.fy * X1.y() / X1.z());
    const int samples = std::clamp(static_cast<int>((q1 - q0).norm()), 2, 4000);
    int sided = 0, gap = 0;
    for (int i = 0; i < samples; ++i) {
      const Eigen::Vector3d X = X0 + (X1 - X0) * (static_cast<double>(i) / (samples - 1));
      bool sides = true;
      for (const double off : kSides) sides = sides && look(X + across * off) == 1;
      if (!sides) continue;
      ++sided;
      bool hit = false;
      for (const double off : kCentre) hit = hit || look(X + across * off) == 2;
      gap += hit;
    }
    score.push_back(sided >= 30 && sided * 2 >= samples
                        ? static_cast<double>(gap) / static_cast<double>(sided)
                        : 0.0);
  }
  const int m = static_cast<int>(score.size());
  if (debug() && m > 0) {
    const auto top = std::max_element(score.begin(), score.end());
    std::fprintf(stderr,
                 "    lit gap search %.3f..%.3f (dark %.0f, bright %.0f): best %.2f at %.3f\n", lo,
                 hi, dark, bright, *top, lo + static_cast<double>(top - score.begin()) * kStep);
  }
  const int nms = static_cast<int>(0.01 / kStep);
  for (int i = 0; i < m; ++i) {
    const double si = score[static_cast<std::size_t>(i)];
    if (si < 0.6) continue;
    bool peak = true;
    for (int j = std::max(0, i - nms); j <= std::min(m - 1, i + nms) && peak; ++j) {
      const double sj = score[static_cast<std::size_t>(j)];
      peak = j == i || sj < si || (sj == si && j > i);
    }
    if (!peak) continue;
    // The gap's width: where the share stays above half its peak (the 4 mm band about the
    // line widens it by about that much).
    int a = i, b = i;
    while (a > 0 && score[static_cast<std::size_t>(a - 1)] > 0.5 * si) --a;
    while (b + 1 < m && score[static_cast<std::size_t>(b + 1)] > 0.5 * si) ++b;
    const double width = std::max(0.0, (b - a + 1) * kStep - 0.004);
    out.push_back({lo + i * kStep, std::min(0.004, 0.5 * width), 100.0 * si});
  }
  return out;
}

}  // namespace

SilhouetteFit fit_dark_silhouette(const DepthSequence& s, int k, const Grid& g,
                                  const DarkFrontBox& box, double lo, double hi,
                                  const std::vector<float>* reference) {
  // At the right opening, nothing behind the front shows inside its silhouette, and nothing
  // dark shows outside the volume it swept from closed (where the scene had depth: with the
  // reference scene, where it had depth then; without it, between the volumes swept to this
  // opening and to the largest one tried).
  const auto& in = s.intrinsics;
  const Eigen::Vector3d back0 = box.centre0 + box.x_A * box.thickness;  // closed, on the face
  const double face_d = box.x_A.dot(back0);
  const auto project = [&](const Eigen::Vector3d& X) {
    return Point2(in.fx * X.x() / X.z() + in.cx, in.fy * X.y() / X.z() + in.cy);
  };
  const auto corners = [&](const Eigen::Vector3d& c, std::vector<Point2>& into) {
    for (double sy : {-0.5, 0.5}) {
      for (double sz : {-0.5, 0.5}) {
        into.push_back(project(c + box.y_A * (sy * box.width) + box.z_A * (sz * box.height)));
      }
    }
  };
  // Every corner the fit may use must lie in front of the camera (a camera almost touching the
  // front, or beside it, sees no silhouette to fit).
  for (const double off : {0.0, hi + box.thickness}) {
    for (double sy : {-0.5, 0.5}) {
      for (double sz : {-0.5, 0.5}) {
        const Eigen::Vector3d X =
            back0 - box.x_A * off + box.y_A * (sy * box.width) + box.z_A * (sz * box.height);
        if (X.z() < 0.05) return SilhouetteFit{};
      }
    }
  }
  // A pixel whose ray meets the cabinet's face beyond a side with a dark neighbour: dark there
  // may be the neighbour.
  const bool any_neighbour = std::find(box.dark_neighbours.begin(), box.dark_neighbours.end(),
                                       true) != box.dark_neighbours.end();
  const auto beside_dark = [&](int u, int v) {
    if (!any_neighbour) return false;
    const Eigen::Vector3d ray((u - in.cx) / in.fx, (v - in.cy) / in.fy, 1.0);
    const double nr = box.x_A.dot(ray);
    if (nr < 1e-3) return false;
    const Eigen::Vector3d q = ray * (face_d / nr) - back0;
    const double a = q.dot(box.y_A), b = q.dot(box.z_A);
    return (box.dark_neighbours[0] && a < -0.5 * box.width) ||
           (box.dark_neighbours[1] && a > 0.5 * box.width) ||
           (box.dark_neighbours[2] && b < -0.5 * box.height) ||
           (box.dark_neighbours[3] && b > 0.5 * box.height);
  };
  std::vector<Point2> widest;
  corners(back0, widest);
  corners(back0 - box.x_A * (hi + box.thickness), widest);
  const std::vector<Point2> W = hull(widest);
  const auto& depth = s.depth_m[static_cast<std::size_t>(k)];
  SilhouetteFit best;
  std::vector<std::pair<double, long>> tried;
  const int perimeter_cells = [&] {
    double len = 0.0;
    std::vector<Point2> f;
    corners(back0, f);
    const std::vector<Point2> F = hull(f);
    for (std::size_t i = 0; i < F.size(); ++i) len += (F[(i + 1) % F.size()] - F[i]).norm();
    return std::max(1, static_cast<int>(len / g.step));
  }();
  for (double cand = lo; cand <= hi + 1e-9; cand += 0.004) {
    std::vector<Point2> front, swept;
    corners(back0 - box.x_A * cand, front);
    corners(back0 - box.x_A * (cand + box.thickness), front);
    corners(back0, swept);
    corners(back0 - box.x_A * (cand + box.thickness), swept);
    const std::vector<Point2> F = hull(front), H = hull(swept);
    double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
    for (const auto& q : W) {
      u0 = std::min(u0, q.x());
      v0 = std::min(v0, q.y());
      u1 = std::max(u1, q.x());
      v1 = std::max(v1, q.y());
    }
    const int gu0 = std::max(0, static_cast<int>(u0) / g.step - 6);
    const int gv0 = std::max(0, static_cast<int>(v0) / g.step - 6);
    const int gu1 = std::min(g.cols - 1, static_cast<int>(u1) / g.step + 6);
    const int gv1 = std::min(g.rows - 1, static_cast<int>(v1) / g.step + 6);
    long err = 0;
    for (int gv = gv0; gv <= gv1; ++gv) {
      for (int gu = gu0; gu <= gu1; ++gu) {
        const int u = gu * g.step, v = gv * g.step;
        const Point2 q(u, v);
        const std::size_t px = static_cast<std::size_t>(v) * s.width() + u;
        const float z = depth[px];
        if (inside(F, q)) {
          if (std::isfinite(z)) {  // something behind the front where the front hides it
            const Eigen::Vector3d X((u - in.cx) / in.fx * z, (v - in.cy) / in.fy * z, z);
            err += face_d - box.x_A.dot(X) < cand + box.thickness - 0.02;
          }
        } else if (outside_by(H, q) > kEdgeDropoutPx && !std::isfinite(z) && !beside_dark(u, v)) {
          // Dark where the front cannot be.
          const bool had_depth = reference != nullptr ? std::isfinite((*reference)[px])
                                                      : outside_by(W, q) < -kEdgeDropoutPx;
          err += had_depth;
        }
      }
    }
    tried.emplace_back(cand, err);
    if (best.error_cells < 0 || err < best.error_cells) {
      best.error_cells = err;
      best.state = cand;
    }
  }
  best.perimeter_cells = perimeter_cells;
  {
    // The closed outline's edges, a cell apart, inside the image and without a dark neighbour.
    int clear = 0;
    for (int side = 0; side < 4; ++side) {
      if (box.dark_neighbours[static_cast<std::size_t>(side)]) continue;
      const bool along_z = side < 2;  // the -y and +y sides run along z_A
      const double sign = side % 2 == 0 ? -0.5 : 0.5;
      const Eigen::Vector3d mid =
          back0 + (along_z ? box.y_A * (sign * box.width) : box.z_A * (sign * box.height));
      const Eigen::Vector3d dir = along_z ? box.z_A : box.y_A;
      const double len = along_z ? box.height : box.width;
      const Point2 a = project(mid - dir * (0.5 * len)), b = project(mid + dir * (0.5 * len));
      const int n = std::max(1, static_cast<int>((b - a).norm() / g.step));
      for (int i = 0; i <= n; ++i) {
        const Point2 q = a + (b - a) * (static_cast<double>(i) / n);
        clear += q.x() >= 0 && q.y() >= 0 && q.x() < s.width() && q.y() < s.height();
      }
    }
    best.clear_perimeter_cells = clear;
  }
  // How well the fit is pinned down: the best misfit 2 cm or more away from it (a view that
  // shows none of the front's outline against the scene fits every opening equally well).
  best.runner_up_error_cells = -1;
  for (const auto& [cand, err] : tried) {
    if (std::abs(cand - best.state) < 0.02 - 1e-9) continue;
    if (best.runner_up_error_cells < 0 || err < best.runner_up_error_cells) {
      best.runner_up_error_cells = err;
    }
  }
  return best;
}

namespace {

Point2 project_point(const recording::CameraIntrinsics& in, const Eigen::Vector3d& X) {
  return Point2(in.fx * X.x() / X.z() + in.cx, in.fy * X.y() / X.z() + in.cy);
}

}  // namespace

DarkFrameCells dark_frame_cells(const DepthSequence& s, int k, const Grid& g,
                                const DarkFrontBox& box, const std::vector<float>* reference,
                                const std::vector<std::uint8_t>* grey, int grey_max) {
  const auto& in = s.intrinsics;
  DarkFrameCells out;
  out.step = 2 * g.step;
  out.cols = s.width() / out.step;
  out.rows = s.height() / out.step;
  const Eigen::Vector3d back0 = box.centre0 + box.x_A * box.thickness;  // closed, on the face
  const double face_d = box.x_A.dot(back0);
  std::vector<Point2> closed;
  for (const double off : {0.0, box.thickness}) {
    for (double sy : {-0.5, 0.5}) {
      for (double sz : {-0.5, 0.5}) {
        const Eigen::Vector3d X =
            box.centre0 + box.x_A * off + box.y_A * (sy * box.width) + box.z_A * (sz * box.height);
        if (X.z() < 0.05) return out;
        closed.push_back(project_point(in, X));
      }
    }
  }
  const std::vector<Point2> C0 = hull(closed);
  const bool any_neighbour = std::find(box.dark_neighbours.begin(), box.dark_neighbours.end(),
                                       true) != box.dark_neighbours.end();
  out.depth.assign(static_cast<std::size_t>(out.cols * out.rows), Eigen::Vector3d::Zero());
  out.has_depth.assign(static_cast<std::size_t>(out.cols * out.rows), 0);
  const auto& depth = s.depth_m[static_cast<std::size_t>(k)];
  for (int r = 0; r < out.rows; ++r) {
    for (int c = 0; c < out.cols; ++c) {
      const int u = c * out.step, v = r * out.step;
      const std::size_t px = static_cast<std::size_t>(v) * s.width() + u;
      const float z = depth[px];
      const Eigen::Vector3d ray((u - in.cx) / in.fx, (v - in.cy) / in.fy, 1.0);
      if (std::isfinite(z)) {
        out.depth[static_cast<std::size_t>(r * out.cols + c)] = ray * z;
        out.has_depth[static_cast<std::size_t>(r * out.cols + c)] = 1;
        continue;
      }
      // Without depth and bright in colour: not the dark front (the demonstrator's arm too
      // near the sensor).
      if (grey != nullptr && (*grey)[px] > grey_max) continue;
      // Beyond a side with a dark neighbour, dark may be the neighbour.
      const double nr = box.x_A.dot(ray);
      if (any_neighbour && nr > 1e-3) {
        const Eigen::Vector3d q = ray * (face_d / nr) - back0;
        const double a = q.dot(box.y_A), b = q.dot(box.z_A);
        if ((box.dark_neighbours[0] && a < -0.5 * box.width) ||
            (box.dark_neighbours[1] && a > 0.5 * box.width) ||
            (box.dark_neighbours[2] && b < -0.5 * box.height) ||
            (box.dark_neighbours[3] && b > 0.5 * box.height)) {
          continue;
        }
      }
      // Dark where the scene had depth, or where the closed front stood (the cabinet's face
      // shows there once the front moves away).
      const Point2 q(u, v);
      const bool had_depth = reference != nullptr && std::isfinite((*reference)[px]);
      if (had_depth || outside_by(C0, q) < -kEdgeDropoutPx) out.dark_wrong.push_back(q);
    }
  }
  out.valid = true;
  return out;
}

SilhouetteFit fit_dark_motion(const DepthSequence& s, const DarkFrameCells& cells,
                              const DarkFrontBox& box, const DarkMotion& motion, double lo,
                              double hi) {
  if (!cells.valid) return SilhouetteFit{};
  const auto& in = s.intrinsics;
  const auto pose = [&](double state) -> Eigen::Isometry3d {
    if (!motion.door) return Eigen::Isometry3d(Eigen::Translation3d(-box.x_A * state));
    return Eigen::Isometry3d(Eigen::Translation3d(motion.hinge_point) *
                             Eigen::AngleAxisd(state, motion.hinge_axis) *
                             Eigen::Translation3d(-motion.hinge_point));
  };
  // The front's eight corners at `state`; false where one lies behind the camera.
  const auto front = [&](double state, std::vector<Point2>& into) {
    const Eigen::Isometry3d T = pose(state);
    for (const double off : {0.0, box.thickness}) {
      for (double sy : {-0.5, 0.5}) {
        for (double sz : {-0.5, 0.5}) {
          const Eigen::Vector3d X = T * (box.centre0 + box.x_A * off + box.y_A * (sy * box.width) +
                                         box.z_A * (sz * box.height));
          if (X.z() < 0.05) return false;
          into.push_back(project_point(in, X));
        }
      }
    }
    return true;
  };
  const auto misfit = [&](double state) -> long {
    std::vector<Point2> corners;
    if (!front(state, corners)) return -1;
    const std::vector<Point2> F = hull(corners);
    // Where dark may be: the front, and for a drawer the box it pulled out (its sides).
    std::vector<Point2> H = F;
    if (!motion.door) {
      std::vector<Point2> swept = corners;
      front(0.0, swept);
      H = hull(swept);
    }
    const Eigen::Isometry3d T = pose(state);
    const Eigen::Vector3d n = T.linear() * box.x_A;
    const double d = n.dot(T * box.centre0);  // the moved outer face: n.X = d
    long err = 0;
    // Depth inside the silhouette not clearly in front of the front: the front returns none,
    // so it is what lies behind it (the cabinet's face just behind a closed front too).
    double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
    for (const auto& q : F) {
      u0 = std::min(u0, q.x()), v0 = std::min(v0, q.y());
      u1 = std::max(u1, q.x()), v1 = std::max(v1, q.y());
    }
    const int c0 = std::max(0, static_cast<int>(std::floor(u0 / cells.step)));
    const int r0 = std::max(0, static_cast<int>(std::floor(v0 / cells.step)));
    const int c1 = std::min(cells.cols - 1, static_cast<int>(std::ceil(u1 / cells.step)));
    const int r1 = std::min(cells.rows - 1, static_cast<int>(std::ceil(v1 / cells.step)));
    for (int r = r0; r <= r1; ++r) {
      for (int c = c0; c <= c1; ++c) {
        const std::size_t i = static_cast<std::size_t>(r * cells.cols + c);
        if (!cells.has_depth[i] || n.dot(cells.depth[i]) - d <= -0.01) continue;
        err += inside(F, Point2(c * cells.step, r * cells.step));
      }
    }
    for (const Point2& q : cells.dark_wrong) err += outside_by(H, q) > kEdgeDropoutPx;
    return err;
  };
  const double coarse_step = motion.door ? 0.09 : 0.02, fine_step = motion.door ? 0.015 : 0.004;
  SilhouetteFit best;
  std::vector<std::pair<double, long>> tried;
  double last = lo;
  for (double a = lo; a <= hi + 1e-9; a += coarse_step) {
    const long e = misfit(a);
    if (e < 0) break;  // the front would pass the camera: no further
    last = a;
    tried.emplace_back(a, e);
    if (best.error_cells < 0 || e < best.error_cells) best.error_cells = e, best.state = a;
  }
  if (best.error_cells < 0) return SilhouetteFit{};
  const double centre = best.state;
  const int fine = static_cast<int>(std::lround(0.5 * coarse_step / fine_step));
  for (int i = -fine; i <= fine; ++i) {
    const double a = centre + i * fine_step;
    if (a < lo - 1e-9 || a > last + 1e-9 || i == 0) continue;
    const long e = misfit(a);
    if (e < 0) continue;
    tried.emplace_back(a, e);
    if (e < best.error_cells) best.error_cells = e, best.state = a;
  }
  if (std::getenv("DRAWERBENCH_DEBUG_DOOR_FIT") != nullptr) {
    std::fprintf(stderr, "%s fit (%zu dark):", motion.door ? "door" : "drawer",
                 cells.dark_wrong.size());
    for (const auto& [a, e] : tried) std::fprintf(stderr, " %.2f:%ld", a, e);
    std::fprintf(stderr, "\n");
  }
  best.closed_error_cells = misfit(0.0);
  return best;
}

namespace {

// A handle's visible surface's centre, moved to where it is gripped (as find_handle does for lit
// fronts); nullopt where that lies outside the front (centre0, axes, width x height).
std::optional<Eigen::Vector3d> grip_point(const Island& handle, const Eigen::Vector3d& centre0,
                                          const Eigen::Vector3d& x_A, const Eigen::Vector3d& y_A,
                                          const Eigen::Vector3d& z_A, double width, double height) {
  std::vector<double> outs, ys, zs;
  for (const auto& p : handle.points) {
    outs.push_back(-(p - centre0).dot(x_A));
    ys.push_back((p - centre0).dot(y_A));
    zs.push_back((p - centre0).dot(z_A));
  }
  Eigen::Vector3d c = handle.centroid;
  const double along = -(c - centre0).dot(x_A);
  c += x_A * (along - detail::handle_grip_out(outs, ys, zs));
  const Eigen::Vector3d q = c - centre0;
  if (std::abs(q.dot(y_A)) < 0.5 * width && std::abs(q.dot(z_A)) < 0.5 * height) return c;
  return std::nullopt;
}

// The sides of a drawer's front (alo, ahi along y_A, blo, bhi along z_A, on the front's face)
// where the hole it shares with other fronts (whose handles lie inside it) holds no gap to show
// them: each side towards a neighbour's handle, somewhere between the two handles, where the
// front pulled out to its handle's state in the open frames explains them best (fit_dark_motion's
// misfit, summed). nullopt where the frames do not pin a side down (no opening seen against
// anything with depth).
struct MotionSplit {
  std::array<double, 4> side{};
  std::array<bool, 4> moved{};  // sides set between two handles
};

std::optional<MotionSplit> split_by_motion(const DepthSequence& s, const Grid& g,
                                           const std::vector<float>& reference, double front_d,
                                           double thickness, const Eigen::Vector3d& x_A,
                                           const Eigen::Vector3d& y_A, const Eigen::Vector3d& z_A,
                                           const std::vector<double>& states, const Island& handle,
                                           const std::vector<Island>& islands,
                                           const std::vector<std::size_t>& neighbours,
                                           const std::array<double, 4>& outline) {
  const int frames = static_cast<int>(states.size());
  const auto extent = [](const Island& isl, const Eigen::Vector3d& axis) {
    double lo = 1e9, hi = -1e9;
    for (const auto& p : isl.points) lo = std::min(lo, p.dot(axis)), hi = std::max(hi, p.dot(axis));
    return std::pair<double, double>(lo, hi);
  };
  // Each side's range: beyond the moving handle, short of the nearest neighbour's.
  struct Range {
    bool free = false;
    double lo = 0.0, hi = 0.0;
  };
  std::array<Range, 4> range;
  constexpr double kClear = 0.01;  // a front's edge clears its handle by at least this
  for (const std::size_t i : neighbours) {
    const Island& nb = islands[i];
    const Eigen::Vector3d d = nb.centroid - handle.centroid;
    const bool stacked = std::abs(d.dot(z_A)) >= std::abs(d.dot(y_A));
    const Eigen::Vector3d& axis = stacked ? z_A : y_A;
    const bool low = d.dot(axis) < 0.0;
    const auto side = static_cast<std::size_t>((stacked ? 2 : 0) + (low ? 0 : 1));
    const auto [h0, h1] = extent(handle, axis);
    const auto [n0, n1] = extent(nb, axis);
    Range& r = range[side];
    const double lo = low ? n1 + kClear : h1 + kClear, hi = low ? h0 - kClear : n0 - kClear;
    if (!r.free) {
      r = {true, lo, hi};
    } else {
      r.lo = std::max(r.lo, lo);  // the nearest neighbour bounds it
      r.hi = std::min(r.hi, hi);
    }
  }
  for (const Range& r : range) {
    if (r.free && r.hi - r.lo < 0.02) {  // handles too close to split
      if (debug()) std::fprintf(stderr, "  split: handles too close (%.3f..%.3f)\n", r.lo, r.hi);
      return std::nullopt;
    }
  }
  // The sides not split are the hole's: they must be a front's (a hole that runs on into a
  // background returning no depth either is wider than any front).
  constexpr double kMaxFront = 1.2;
  if ((!range[0].free && !range[1].free && outline[1] - outline[0] > kMaxFront) ||
      (!range[2].free && !range[3].free && outline[3] - outline[2] > kMaxFront)) {
    if (debug()) {
      std::fprintf(stderr, "  split: the hole runs on (%.3f x %.3f m)\n", outline[1] - outline[0],
                   outline[3] - outline[2]);
    }
    return std::nullopt;
  }
  // Up to five open frames (the handle at half its travel or more), spread over them.
  const double most = *std::max_element(states.begin(), states.end());
  std::vector<int> open;
  for (int k = 1; k < frames; ++k) {
    if (states[static_cast<std::size_t>(k)] >= 0.5 * most) open.push_back(k);
  }
  if (open.empty()) return std::nullopt;
  std::vector<int> use;
  const std::size_t n_use = std::min<std::size_t>(5, open.size());
  for (std::size_t i = 0; i < n_use; ++i) use.push_back(open[i * open.size() / n_use]);
  const auto misfit = [&](const std::array<double, 4>& sd) -> long {
    DarkFrontBox box;
    box.centre0 = y_A * (0.5 * (sd[0] + sd[1])) + z_A * (0.5 * (sd[2] + sd[3])) + x_A * front_d;
    box.x_A = x_A, box.y_A = y_A, box.z_A = z_A;
    box.width = sd[1] - sd[0], box.height = sd[3] - sd[2], box.thickness = thickness;
    long total = 0;
    for (const int k : use) {
      const double st = states[static_cast<std::size_t>(k)];
      const DarkFrameCells c = dark_frame_cells(s, k, g, box, &reference, nullptr, 255);
      const SilhouetteFit fit =
          fit_dark_motion(s, c, box, DarkMotion{}, std::max(0.0, st - 0.1), st + 0.03);
      if (fit.error_cells < 0) return -1;
      total += fit.error_cells;
    }
    return total;
  };
  MotionSplit out;
  out.side = outline;
  for (std::size_t sd = 0; sd < 4; ++sd) {
    if (!range[sd].free) continue;
    out.moved[sd] = true;
    out.side[sd] = 0.5 * (range[sd].lo + range[sd].hi);
  }
  // Each free side in turn, the others held; twice round. The misfit along the side last
  // scanned says how clearly it is pinned down.
  constexpr double kStep = 0.01;
  std::array<long, 4> best_err{-1, -1, -1, -1}, far_err{-1, -1, -1, -1};
  for (int round = 0; round < 2; ++round) {
    for (std::size_t sd = 0; sd < 4; ++sd) {
      if (!range[sd].free) continue;
      std::vector<std::pair<double, long>> tried;
      for (double at = range[sd].lo; at <= range[sd].hi + 1e-9; at += kStep) {
        std::array<double, 4> trial = out.side;
        trial[sd] = at;
        if (trial[1] - trial[0] < 0.05 || trial[3] - trial[2] < 0.05) continue;
        const long e = misfit(trial);
        if (e < 0) return std::nullopt;
        tried.emplace_back(at, e);
      }
      if (tried.empty()) return std::nullopt;
      const auto b = std::min_element(tried.begin(), tried.end(), [](const auto& x, const auto& y) {
        return x.second < y.second;
      });
      // At an end of its range, the fit wants the side past a handle: not a split it explains.
      if (b == tried.begin() || b + 1 == tried.end()) {
        if (debug()) {
          std::fprintf(stderr, "  split side %zu (%.3f..%.3f): best at an end, %.3f:", sd,
                       range[sd].lo, range[sd].hi, b->first);
          for (const auto& [at, e] : tried) std::fprintf(stderr, " %.2f:%ld", at, e);
          std::fprintf(stderr, "\n");
        }
        return std::nullopt;
      }
      out.side[sd] = b->first;
      best_err[sd] = b->second;
      far_err[sd] = -1;
      for (const auto& [at, e] : tried) {
        if (std::abs(at - b->first) < 0.03 - 1e-9) continue;
        if (far_err[sd] < 0 || e < far_err[sd]) far_err[sd] = e;
      }
      if (debug()) {
        std::fprintf(stderr, "  split side %zu (%.3f..%.3f): best %.3f (%ld), 3 cm off %ld:", sd,
                     range[sd].lo, range[sd].hi, b->first, b->second, far_err[sd]);
        for (const auto& [at, e] : tried) std::fprintf(stderr, " %.2f:%ld", at, e);
        std::fprintf(stderr, "\n");
      }
    }
  }
  if (debug()) {
    std::fprintf(stderr, "  split: sides %.3f %.3f %.3f %.3f\n", out.side[0], out.side[1],
                 out.side[2], out.side[3]);
  }
  for (std::size_t sd = 0; sd < 4; ++sd) {
    if (!range[sd].free) continue;
    // Pinned: 3 cm away the misfit is clearly worse.
    if (far_err[sd] >= 0 && far_err[sd] < best_err[sd] + 20) {
      return std::nullopt;
    }
  }
  return out;
}

// A dark door found by what its opening revealed. Where the closed front left a hole in the
// depth image, the cabinet's face (or what lies behind it) shows once the panel has turned away:
// that patch, in the frame where it is largest, spans the door's height (a vertical hinge) and
// runs in from its free edge. The hinge lies beyond its other end, where the panel turned about
// it (its silhouette fitted freely in the open frames) explains them best. It needs no handle:
// the door's may be under the demonstrator's hand, or lost as it swings.
struct RevealedDoor {
  std::array<double, 4> side{};  // alo, ahi (y_A), blo, bhi (z_A), on the front's face
  int hinge = 0;                 // 0: at alo, 1: at ahi
  std::vector<double> states;    // rad
  long misfit = 0, closed_misfit = 0;
  int revealed_cells = 0, frame = 0;
};

std::optional<RevealedDoor> find_revealed_door(const DepthSequence& s, const Grid& g,
                                               const std::vector<float>& reference,
                                               const std::vector<char>& outline, const Plane& P,
                                               double thickness, const Eigen::Vector3d& x_A,
                                               const Eigen::Vector3d& y_A,
                                               const Eigen::Vector3d& z_A) {
  const auto& in = s.intrinsics;
  const int frames = static_cast<int>(s.depth_m.size());
  const std::size_t cells = outline.size();
  const auto revealed_at = [&](std::size_t i, int k) -> std::optional<Eigen::Vector3d> {
    if (!outline[i]) return std::nullopt;
    const int u = static_cast<int>(i) % g.cols * g.step, v = static_cast<int>(i) / g.cols * g.step;
    const std::size_t px = static_cast<std::size_t>(v) * s.width() + u;
    if (std::isfinite(reference[px])) return std::nullopt;
    const float z = s.depth_m[static_cast<std::size_t>(k)][px];
    if (!std::isfinite(z)) return std::nullopt;
    const Eigen::Vector3d X((u - in.cx) / in.fx * z, (v - in.cy) / in.fy * z, z);
    if (P.distance(X) < -0.01) return std::nullopt;  // in front of the face: the arm
    return X;
  };
  constexpr int kMinRevealed = 300;  // grid cells
  // The outline's cells without depth in the reference: only they can be revealed.
  std::vector<std::size_t> hidden;
  for (std::size_t i = 0; i < cells; ++i) {
    if (!outline[i]) continue;
    const int u = static_cast<int>(i) % g.cols * g.step, v = static_cast<int>(i) / g.cols * g.step;
    if (!std::isfinite(reference[static_cast<std::size_t>(v) * s.width() + u])) hidden.push_back(i);
  }
  if (hidden.size() < static_cast<std::size_t>(kMinRevealed)) return std::nullopt;
  std::vector<int> count(static_cast<std::size_t>(frames), 0);
  int most = 1;
  for (int k = 1; k < frames; ++k) {
    for (const std::size_t i : hidden) count[static_cast<std::size_t>(k)] += !!revealed_at(i, k);
    if (count[static_cast<std::size_t>(k)] > count[static_cast<std::size_t>(most)]) most = k;
  }
  if (count[static_cast<std::size_t>(most)] < kMinRevealed) return std::nullopt;
  std::vector<char> mask(cells, 0);
  for (std::size_t i = 0; i < cells; ++i) mask[i] = !!revealed_at(i, most);
  auto parts = components(mask, g);
  const auto largest = std::max_element(
      parts.begin(), parts.end(), [](const auto& a, const auto& b) { return a.size() < b.size(); });
  if (largest == parts.end() || static_cast<int>(largest->size()) < kMinRevealed) {
    return std::nullopt;
  }
  std::vector<double> as, bs;
  for (const int c : *largest) {
    const Eigen::Vector3d X = *revealed_at(static_cast<std::size_t>(c), most);
    as.push_back(X.dot(y_A));
    bs.push_back(X.dot(z_A));
  }
  const auto [ra0, ra1] = side_extent(as, bs);
  const auto [rb0, rb1] = side_extent(bs, as);
  if (rb1 - rb0 < 0.05 || ra1 - ra0 < 0.02) return std::nullopt;
  // Up to three open frames (half the largest patch or more) for the search, spread over them.
  std::vector<int> open;
  for (int k = 1; k < frames; ++k) {
    if (count[static_cast<std::size_t>(k)] * 2 >= count[static_cast<std::size_t>(most)]) {
      open.push_back(k);
    }
  }
  std::vector<int> use;
  const std::size_t n_use = std::min<std::size_t>(3, open.size());
  for (std::size_t i = 0; i < n_use; ++i) use.push_back(open[i * open.size() / n_use]);
  struct Hypothesis {
    DarkFrontBox box;
    DarkMotion motion;
  };
  const auto hypothesis = [&](int hinge, double at) {
    Hypothesis h;
    const double lo = hinge == 0 ? at : ra0, hi = hinge == 0 ? ra1 : at;
    h.box.centre0 = y_A * (0.5 * (lo + hi)) + z_A * (0.5 * (rb0 + rb1)) + x_A * (P.d - thickness);
    h.box.x_A = x_A, h.box.y_A = y_A, h.box.z_A = z_A;
    h.box.width = hi - lo, h.box.height = rb1 - rb0, h.box.thickness = thickness;
    h.motion.door = true;
    h.motion.hinge_point = y_A * at + z_A * (0.5 * (rb0 + rb1)) + x_A * P.d;
    h.motion.hinge_axis = hinge == 0 ? z_A : Eigen::Vector3d(-z_A);
    return h;
  };
  constexpr double kMaxAngle = 1.75, kMaxWidth = 1.2;
  const auto misfit = [&](const Hypothesis& h, const std::vector<int>& ks, long* closed,
                          std::vector<double>* states) -> long {
    long total = 0;
    if (closed != nullptr) *closed = 0;
    for (const int k : ks) {
      const DarkFrameCells c = dark_frame_cells(s, k, g, h.box, &reference, nullptr, 255);
      const SilhouetteFit fit = fit_dark_motion(s, c, h.box, h.motion, 0.0, kMaxAngle);
      if (fit.error_cells < 0) return -1;
      total += fit.error_cells;
      if (closed != nullptr) *closed += fit.closed_error_cells;
      if (states != nullptr) (*states)[static_cast<std::size_t>(k)] = fit.state;
    }
    return total;
  };
  // Each side: the hinge from the patch's end out to a door kMaxWidth wide, 3 cm apart, then
  // to 1 cm about the best.
  struct Best {
    double at = 0.0;
    long err = -1, far = -1;
    bool at_end = false;
  };
  std::array<Best, 2> best;
  for (int hinge = 0; hinge < 2; ++hinge) {
    const double near = hinge == 0 ? ra0 : ra1, dir = hinge == 0 ? -1.0 : 1.0;
    const double reach = kMaxWidth - (ra1 - ra0);
    std::vector<std::pair<double, long>> tried;
    for (double off = 0.0; off <= reach + 1e-9; off += 0.03) {
      const long e = misfit(hypothesis(hinge, near + dir * off), use, nullptr, nullptr);
      if (e < 0) break;
      tried.emplace_back(off, e);
    }
    if (tried.empty()) continue;
    const auto coarse =
        std::min_element(tried.begin(), tried.end(),
                         [](const auto& x, const auto& y) { return x.second < y.second; });
    const double c_off = coarse->first;
    const bool last = coarse + 1 == tried.end() && tried.size() > 1;
    for (double off = c_off - 0.02; off <= c_off + 0.02 + 1e-9; off += 0.01) {
      if (off < -1e-9 || std::abs(off - c_off) < 1e-9) continue;
      const long e = misfit(hypothesis(hinge, near + dir * off), use, nullptr, nullptr);
      if (e >= 0) tried.emplace_back(off, e);
    }
    const auto b = std::min_element(tried.begin(), tried.end(), [](const auto& x, const auto& y) {
      return x.second < y.second;
    });
    Best& out = best[static_cast<std::size_t>(hinge)];
    out.at = near + dir * b->first;
    out.err = b->second;
    out.at_end = last;
    for (const auto& [off, e] : tried) {
      if (std::abs(off - b->first) < 0.03 - 1e-9) continue;
      if (out.far < 0 || e < out.far) out.far = e;
    }
    if (debug()) {
      std::fprintf(stderr, "  revealed door hinged %s: best %.3f (%ld), 3 cm off %ld:",
                   hinge == 0 ? "low" : "high", out.at, out.err, out.far);
      for (const auto& [off, e] : tried) std::fprintf(stderr, " %.2f:%ld", off, e);
      std::fprintf(stderr, "\n");
    }
  }
  if (debug()) {
    std::fprintf(stderr,
                 "  revealed: %d cells in frame %d (largest patch %zu), patch %.3f..%.3f x "
                 "%.3f..%.3f\n",
                 count[static_cast<std::size_t>(most)], most, largest->size(), ra0, ra1, rb0, rb1);
  }
  const int pick = best[1].err < 0 || (best[0].err >= 0 && best[0].err <= best[1].err) ? 0 : 1;
  const Best& b = best[static_cast<std::size_t>(pick)];
  const Best& other = best[static_cast<std::size_t>(1 - pick)];
  if (b.err < 0 || b.at_end) return std::nullopt;
  // Pinned down: 3 cm off the hinge fits clearly worse, and the other side's hinge too.
  if (b.far >= 0 && b.far < b.err + 20) return std::nullopt;
  if (other.err >= 0 && other.err < b.err + std::max<long>(20, b.err / 10)) return std::nullopt;
  RevealedDoor out;
  const Hypothesis h = hypothesis(pick, b.at);
  out.hinge = pick;
  out.side = pick == 0 ? std::array<double, 4>{b.at, ra1, rb0, rb1}
                       : std::array<double, 4>{ra0, b.at, rb0, rb1};
  out.states.assign(static_cast<std::size_t>(frames), 0.0);
  std::vector<int> all;
  for (int k = 1; k < frames; ++k) all.push_back(k);
  out.misfit = misfit(h, all, &out.closed_misfit, &out.states);
  if (debug()) {
    std::fprintf(stderr, "  revealed door: misfit %ld of the closed door's %ld in all frames\n",
                 out.misfit, out.closed_misfit);
  }
  if (out.misfit < 0 || out.misfit * 2 >= out.closed_misfit) return std::nullopt;
  out.revealed_cells = count[static_cast<std::size_t>(most)];
  out.frame = most;
  return out;
}

}  // namespace

DarkFront find_dark_front(const DepthSequence& s, const std::vector<float>& reference,
                          const Grid& g, const Eigen::Vector3d& up, const DetectorOptions& o,
                          std::mt19937& rng, const std::optional<Eigen::Vector3d>& lit_centre) {
  DarkFront out;
  const auto& in = s.intrinsics;
  const int frames = static_cast<int>(s.depth_m.size());
  const std::size_t cells = static_cast<std::size_t>(g.cols * g.rows);
  const auto pixel = [&](int cell) {
    return std::pair<int, int>((cell % g.cols) * g.step, (cell / g.cols) * g.step);
  };
  const auto ref_at = [&](int cell) -> std::optional<Eigen::Vector3d> {
    const auto [u, v] = pixel(cell);
    const float z = reference[static_cast<std::size_t>(v) * s.width() + u];
    if (!std::isfinite(z)) return std::nullopt;
    return Eigen::Vector3d((u - in.cx) / in.fx * z, (v - in.cy) / in.fy * z, z);
  };
  // A hole: no depth in at least half of the first fifth of the frames (the arm reaching in
  // gives some of the front's pixels depth in some frames, and it is not the front).
  const int first = std::max(2, frames / 5 + 1);
  std::vector<char> hole(cells, 0);
  for (std::size_t i = 0; i < cells; ++i) {
    const auto [u, v] = pixel(static_cast<int>(i));
    int missing = 0;
    for (int k = 0; k < first && k < frames; ++k) {
      missing += !std::isfinite(
          s.depth_m[static_cast<std::size_t>(k)][static_cast<std::size_t>(v) * s.width() + u]);
    }
    hole[i] = missing * 2 >= std::min(first, frames);
  }
  // A region and everything it encloses (not reachable from the image border around it).
  const auto fill = [&](const std::vector<char>& inside) {
    std::vector<char> reached(cells, 0);
    std::vector<int> stack;
    for (int gu = 0; gu < g.cols; ++gu) {
      for (int gv : {0, g.rows - 1}) stack.push_back(g.index(gu, gv));
    }
    for (int gv = 0; gv < g.rows; ++gv) {
      for (int gu : {0, g.cols - 1}) stack.push_back(g.index(gu, gv));
    }
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      if (inside[static_cast<std::size_t>(i)] || reached[static_cast<std::size_t>(i)]) continue;
      reached[static_cast<std::size_t>(i)] = 1;
      const int gu = i % g.cols, gv = i / g.cols;
      if (gu > 0) stack.push_back(i - 1);
      if (gu + 1 < g.cols) stack.push_back(i + 1);
      if (gv > 0) stack.push_back(i - g.cols);
      if (gv + 1 < g.rows) stack.push_back(i + g.cols);
    }
    std::vector<char> out_region(cells, 0);
    for (std::size_t i = 0; i < cells; ++i) out_region[i] = inside[i] || !reached[i];
    return out_region;
  };
  auto holes = components(hole, g);
  std::sort(holes.begin(), holes.end(),
            [](const auto& a, const auto& b) { return a.size() > b.size(); });
  const std::size_t min_hole = std::max<std::size_t>(150, cells / 400);
  // Why nothing was found: the reason from the region that got furthest.
  std::string why = "no dark region (a hole in the depth image) with a handle in it";
  int why_level = 0;
  const auto say = [&](int level, std::string text) {
    if (level < why_level) return;
    why_level = level;
    why = std::move(text);
  };
  for (std::size_t hi = 0; hi < holes.size() && hi < 4; ++hi) {
    const auto& hole_cells = holes[hi];
    if (hole_cells.size() < min_hole) break;
    // The outline: the hole and whatever it encloses (the handle).
    std::vector<char> in_hole(cells, 0);
    for (int c : hole_cells) in_hole[static_cast<std::size_t>(c)] = 1;
    std::vector<char> region = fill(in_hole), enclosed_valid(cells, 0);
    for (std::size_t i = 0; i < cells; ++i) {
      enclosed_valid[i] = region[i] && !in_hole[i] && !hole[i];
    }
    auto islands_cells = components(enclosed_valid, g);
    // The rim: valid cells within 4 cells outside the outline.
    std::vector<char> rim(cells, 0);
    for (int c : hole_cells) {
      const int gu = c % g.cols, gv = c / g.cols;
      for (int dv = -4; dv <= 4; ++dv) {
        for (int du = -4; du <= 4; ++du) {
          const int u2 = gu + du, v2 = gv + dv;
          if (u2 < 0 || v2 < 0 || u2 >= g.cols || v2 >= g.rows) continue;
          const int j = g.index(u2, v2);
          if (!region[static_cast<std::size_t>(j)]) rim[static_cast<std::size_t>(j)] = 1;
        }
      }
    }
    std::vector<Eigen::Vector3d> rim_pts;
    for (std::size_t i = 0; i < cells; ++i) {
      if (!rim[i]) continue;
      if (const auto p = ref_at(static_cast<int>(i))) rim_pts.push_back(*p);
    }
    if (rim_pts.size() < 30) {
      say(1, "a dark region without enough of the cabinet's face around it");
      continue;
    }
    // The cabinet's face: the largest plane of the rim that is not horizontal (seen from
    // below or above, the cabinet's underside or top is part of the rim too).
    std::optional<Plane> face;
    std::vector<Eigen::Vector3d> left = rim_pts;
    for (int attempt = 0; attempt < 3 && left.size() >= 30; ++attempt) {
      auto pl = ransac_plane(left, o.plane_inlier_m, 100, rng);
      if (!pl) break;
      if (std::abs(pl->n.dot(up)) < 0.7) {
        face = pl;
        break;
      }
      std::vector<Eigen::Vector3d> rest;
      for (const auto& p : left) {
        if (std::abs(pl->distance(p)) >= o.plane_inlier_m) rest.push_back(p);
      }
      left = std::move(rest);
    }
    if (!face) {
      say(1, "a dark region whose surroundings hold no upright face of a cabinet");
      continue;
    }
    Plane P = *face;
    if (P.n.z() < 0) P = {-P.n, -P.d};  // into the cabinet: away from the camera
    bool face_swapped = false;          // another plane of the rim chosen (below)
    const Plane first_face = P;
    // Behind a cabinet whose fronts are all dark, the rim is mostly the wall around it and the
    // cabinet's face only a few stiles: the largest plane is the wall, parallel to the face and
    // behind it, and the handles in the hole stand 20 cm or more out of it, too far for a
    // handle (seed 23, sample 192: "unknown"). The rim's vertical planes (through two
    // of its points and the up direction: a stile is too thin to pin a free plane's tilt) with a
    // tenth of its points (and a quarter all told, below) are weighed too: one that the hole's
    // enclosed patches stand 1-8 cm out of (handles) clearly more often than the first is the face.
    // A generator of its own keeps the shared one's draws as they were.
    {
      const auto rim_support = [&](const Plane& pl) {
        int n = 0;
        for (const auto& p : rim_pts) n += std::abs(pl.distance(p)) < o.plane_inlier_m;
        return n;
      };
      const auto handles_on = [&](const Plane& pl) {
        int n = 0;
        for (std::size_t i = 0; i < cells; ++i) {
          const auto p = enclosed_valid[i] ? ref_at(static_cast<int>(i)) : std::nullopt;
          if (!p) continue;
          const double out_by = -pl.distance(*p);
          n += out_by > 0.01 && out_by < 0.08;
        }
        return n;
      };
      std::mt19937 local(o.seed + static_cast<unsigned>(hi));
      std::vector<Eigen::Vector3d> rest;
      for (const auto& p : rim_pts) {
        if (std::abs(P.distance(p)) >= o.plane_inlier_m) rest.push_back(p);
      }
      const int first_handles = handles_on(P);
      int best_handles = first_handles;
      // Where the first plane makes the rim one face (three tenths of it), another plane only
      // chooses which face: a quarter of the rim will do (seed 17, sample 164: the face holds
      // 948 of 3171 points, the wall's patch more).
      const int first_rim = rim_support(P);
      const bool first_ok =
          first_rim >= 30 && first_rim * 10 >= static_cast<int>(rim_pts.size()) * 3;
      for (int attempt = 0; attempt < 4 && rest.size() >= 30; ++attempt) {
        std::uniform_int_distribution<std::size_t> pick(0, rest.size() - 1);
        std::optional<Plane> pl;
        std::size_t support = 0;
        for (int it = 0; it < 200; ++it) {
          const Eigen::Vector3d& p0 = rest[pick(local)];
          Eigen::Vector3d n = (rest[pick(local)] - p0).cross(up);
          if (n.norm() < 0.02) continue;  // 2 cm apart across the up direction at least
          n.normalize();
          const Plane c{n, n.dot(p0)};
          std::size_t on = 0;
          for (const auto& p : rest) on += std::abs(c.distance(p)) < o.plane_inlier_m;
          if (on > support) support = on, pl = c;
        }
        if (!pl) break;
        std::vector<Eigen::Vector3d> keep;
        for (const auto& p : rest) {
          if (std::abs(pl->distance(p)) >= o.plane_inlier_m) keep.push_back(p);
        }
        rest = std::move(keep);
        Plane c = *pl;
        {
          // Refitted freely to the rim's points on it, where that stays within 11 deg of
          // vertical (the up direction is the capture pose's, good to a degree or so).
          std::vector<Eigen::Vector3d> on;
          for (const auto& p : rim_pts) {
            if (std::abs(c.distance(p)) < o.plane_inlier_m) on.push_back(p);
          }
          const Plane f = fit_plane(on);
          if (std::abs(f.n.dot(up)) < 0.2) c = f;
        }
        if (c.n.z() < 0) c = {-c.n, -c.d};
        const int all = rim_support(c);
        if (support < std::max<std::size_t>(30, rim_pts.size() / 10) ||
            (first_ok ? all * 4 < static_cast<int>(rim_pts.size())
                      : all * 10 < static_cast<int>(rim_pts.size()) * 3)) {
          continue;
        }
        const int h = handles_on(c);
        if (debug()) {
          std::fprintf(stderr,
                       "  face candidate n %.3f %.3f %.3f d %.3f: %d rim points, %d cells 1-8 cm "
                       "out of it (the first plane: %d)\n",
                       c.n.x(), c.n.y(), c.n.z(), c.d, all, h, first_handles);
        }
        if (h > best_handles && h * 2 > first_handles * 3 + 10) {
          best_handles = h;
          P = c;
          face_swapped = true;
        }
      }
    }
    // A face chosen by the handles needs the hole to be a dark front's, dark in colour (half
    // the rim's grey or less in the first frame): the demonstrator's arm too near the sensor
    // leaves a hole as bright as its surroundings, and a lit drawer's handle beside it then
    // stands out of the face as a dark front's would (seed 23, sample 151: grey 163 against the
    // rim's 166; dark fronts' holes 2-20 against 22-126).
    if (face_swapped && s.read_grey) {
      const std::vector<std::uint8_t> g0 = s.read_grey(0);
      if (g0.size() == static_cast<std::size_t>(s.width()) * s.height()) {
        std::vector<double> hole_grey, rim_grey;
        for (const int c : hole_cells) {
          const auto [u, v] = pixel(c);
          const std::size_t px = static_cast<std::size_t>(v) * s.width() + u;
          if (!std::isfinite(s.depth_m.front()[px])) hole_grey.push_back(g0[px]);
        }
        for (std::size_t i = 0; i < cells; ++i) {
          if (!rim[i]) continue;
          const auto [u, v] = pixel(static_cast<int>(i));
          rim_grey.push_back(g0[static_cast<std::size_t>(v) * s.width() + u]);
        }
        if (!hole_grey.empty() && !rim_grey.empty() &&
            2.0 * percentile(hole_grey, 0.5) > percentile(rim_grey, 0.5)) {
          if (debug()) {
            std::fprintf(stderr,
                         "  the hole is not dark (grey %.0f, the rim's %.0f): first plane\n",
                         percentile(hole_grey, 0.5), percentile(rim_grey, 0.5));
          }
          P = first_face;
          face_swapped = false;
        }
      }
    }
    int rim_in = 0;
    for (const auto& p : rim_pts) rim_in += std::abs(P.distance(p)) < o.plane_inlier_m;
    if (rim_in < 30 || rim_in * 4 < static_cast<int>(rim_pts.size()) ||
        (!face_swapped && rim_in * 10 < static_cast<int>(rim_pts.size()) * 3)) {
      say(1, "a dark region whose surroundings are not one face of a cabinet");
      continue;
    }
    const Eigen::Vector3d x_A = P.n;
    if (debug()) {
      double mu = 0, mv = 0;
      for (int c : hole_cells) mu += (c % g.cols) * g.step, mv += (c / g.cols) * g.step;
      std::fprintf(stderr,
                   "dark region %zu (%zu cells about pixel %.0f %.0f): face n %.3f %.3f %.3f d "
                   "%.3f, %d of %zu rim points on it\n",
                   hi, hole_cells.size(), mu / hole_cells.size(), mv / hole_cells.size(), P.n.x(),
                   P.n.y(), P.n.z(), P.d, rim_in, rim_pts.size());
    }
    Eigen::Vector3d z = up - x_A * x_A.dot(up);
    if (z.norm() < 0.3) {
      say(1, "a dark region on a horizontal face (a lid or a shelf?): not a front");
      continue;
    }
    const Eigen::Vector3d z_A = z.normalized();
    const Eigen::Vector3d y_A = z_A.cross(x_A);
    // A handle next to the demonstrator's arm is no island of the hole where the arm runs on
    // out of the image: the region reaches the image border through it (seed 29, sample 79; the
    // arm over the closed front in the first frames). Cells that are the arm there (standing more
    // than 15 cm out of the face, or without depth in one of the first frames: the dark front
    // showed where the arm had been) bound the region too; patches they and the hole enclose,
    // touching the hole, are islands as well (their distance from the face decides below).
    {
      std::vector<char> bounds = in_hole;
      for (std::size_t i = 0; i < cells; ++i) {
        if (region[i]) continue;
        const auto p = ref_at(static_cast<int>(i));
        bool arm = p && -P.distance(*p) > 0.15;
        const auto [u, v] = pixel(static_cast<int>(i));
        for (int k = 0; k < first && k < frames && !arm && !hole[i]; ++k) {
          arm = !std::isfinite(
              s.depth_m[static_cast<std::size_t>(k)][static_cast<std::size_t>(v) * s.width() + u]);
        }
        bounds[i] = arm;
      }
      const std::vector<char> within = fill(bounds);
      std::vector<char> beside(cells, 0);
      for (std::size_t i = 0; i < cells; ++i) {
        beside[i] = within[i] && !region[i] && !bounds[i] && !hole[i];
      }
      for (auto& comp : components(beside, g)) {
        bool touches = false;
        for (const int c : comp) {
          const int gu = c % g.cols, gv = c / g.cols;
          for (const auto& [du, dv] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
            if (gu + du < 0 || gv + dv < 0 || gu + du >= g.cols || gv + dv >= g.rows) continue;
            touches = touches || in_hole[static_cast<std::size_t>(g.index(gu + du, gv + dv))];
          }
        }
        if (!touches) continue;
        if (debug()) std::fprintf(stderr, "  patch beside the arm: %zu cells\n", comp.size());
        islands_cells.push_back(std::move(comp));
      }
    }
    // Where no handle moved as a drawer's (none shows, none moved, or it swung away) or the
    // hole's outline cannot be the front's, a door may still have opened: what its turn
    // revealed of the cabinet's face bounds it.
    const std::vector<char> outline0 = region;
    const auto revealed_door = [&]() -> bool {
      const double t = o.dark_front_thickness_m;
      const auto rd = find_revealed_door(s, g, reference, outline0, P, t, x_A, y_A, z_A);
      if (!rd) return false;
      const auto& [alo, ahi, blo, bhi] = rd->side;
      const double width = ahi - alo, height = bhi - blo;
      if (width < 0.05 || height < 0.05 || width > 2.5 || height > 2.5) return false;
      out.looked = true;
      out.x_A = x_A, out.y_A = y_A, out.z_A = z_A;
      out.centre0 = y_A * (0.5 * (alo + ahi)) + z_A * (0.5 * (blo + bhi)) + x_A * (P.d - t);
      out.width_m = width, out.height_m = height;
      out.door = true;
      out.hinge_point = y_A * (rd->hinge == 0 ? alo : ahi) + z_A * (0.5 * (blo + bhi)) + x_A * P.d;
      out.hinge_axis = rd->hinge == 0 ? z_A : Eigen::Vector3d(-z_A);
      out.states = rd->states;
      out.travel_m = *std::max_element(out.states.begin(), out.states.end());
      out.door_note = "bounded by what its turn revealed of the cabinet's face (" +
                      std::to_string(rd->revealed_cells) + " cells in frame " +
                      std::to_string(rd->frame) + "); its silhouette turned about a hinge at the " +
                      std::string(rd->hinge == 0 ? "right" : "left") + " of it explains " +
                      std::to_string(rd->closed_misfit - rd->misfit) + " of " +
                      std::to_string(rd->closed_misfit) + " misfit cells";
      // The outline: the hole's cells whose rays meet the front's face inside the box.
      out.region.assign(cells, 0);
      for (std::size_t i = 0; i < cells; ++i) {
        if (!outline0[i]) continue;
        const auto [u, v] = pixel(static_cast<int>(i));
        const Eigen::Vector3d ray((u - in.cx) / in.fx, (v - in.cy) / in.fy, 1.0);
        const double nr = P.n.dot(ray);
        if (nr < 1e-3) continue;
        const Eigen::Vector3d X = ray * ((P.d - t) / nr);
        const double a = X.dot(y_A), b = X.dot(z_A);
        out.region[i] = a >= alo && a <= ahi && b >= blo && b <= bhi;
      }
      // The handle: the largest patch of the reference standing 1-12 cm out of the face in
      // front of the box (a handle at the front's edge touches the hole's rim, so it need not be
      // an island in the hole).
      std::vector<char> stands_out(cells, 0);
      for (std::size_t i = 0; i < cells; ++i) {
        const auto p = ref_at(static_cast<int>(i));
        if (!p) continue;
        // Still there in at least half of the first fifth of the frames (the reference keeps the
        // farthest depth of them: where the front returns none, the hand reaching in).
        const auto [u, v] = pixel(static_cast<int>(i));
        int still = 0;
        for (int k = 0; k < first && k < frames; ++k) {
          const float zk =
              s.depth_m[static_cast<std::size_t>(k)][static_cast<std::size_t>(v) * s.width() + u];
          still += std::isfinite(zk) && std::abs(zk - p->z()) < 0.01;
        }
        if (still * 2 < std::min(first, frames)) continue;
        const double out_by = -P.distance(*p), a = p->dot(y_A), b = p->dot(z_A);
        stands_out[i] = out_by > 0.01 && out_by < 0.12 && a > alo + 0.005 && a < ahi - 0.005 &&
                        b > blo + 0.005 && b < bhi - 0.005;
      }
      out.handle_C.reset();
      out.handle_cells = 0;
      for (const auto& ic : components(stands_out, g)) {
        if (ic.size() < 3 || static_cast<int>(ic.size()) <= out.handle_cells) continue;
        Island isl;
        for (const int c : ic) {
          isl.points.push_back(*ref_at(c));
          isl.centroid += isl.points.back();
        }
        isl.centroid /= static_cast<double>(isl.points.size());
        if (debug()) {
          const Eigen::Vector3d q = isl.centroid - out.centre0;
          int u0 = 1 << 20, u1 = -1, v0 = 1 << 20, v1 = -1;
          for (const int c : ic) {
            const auto [u, v] = pixel(c);
            u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
          }
          std::fprintf(stderr,
                       "  revealed door: %zu cells standing out, at %.3f %.3f %.3f, pixels %d..%d "
                       "x %d..%d\n",
                       ic.size(), q.dot(x_A), q.dot(y_A), q.dot(z_A), u0, u1, v0, v1);
        }
        if (const auto c = grip_point(isl, out.centre0, x_A, y_A, z_A, width, height)) {
          out.handle_C = c;
          out.handle_cells = static_cast<int>(ic.size());
        }
      }
      out.cut = out.hidden = false;
      out.seams = {};
      out.sides_from_motion = 0;
      out.revealed = true;
      out.found = true;
      if (debug()) {
        std::fprintf(stderr, "dark door from what it revealed: %.3f x %.3f m, hinge %s\n", width,
                     height, rd->hinge == 0 ? "low" : "high");
      }
      return true;
    };
    // A handle at the front's edge touches the hole's rim, so it is no island in the hole (seed
    // 17, sample 121: a dark door's handle at its free edge). Patches of the reference outside
    // the outline standing 1-15 cm out of the face, touching the hole, a handle's size and not
    // joined to anything standing farther out (the arm, the hand on the handle) are handles too.
    // Only where the hole is a dark front's, without depth in the first frame where it is in the
    // others, not the arm passing too near the sensor in the frames after it (seed 3,
    // sample 59: a lit drawer's handle beside the arm's hole).
    std::size_t missing0 = 0;
    for (const int c : hole_cells) {
      const auto [u, v] = pixel(c);
      missing0 += !std::isfinite(s.depth_m.front()[static_cast<std::size_t>(v) * s.width() + u]);
    }
    if (missing0 * 2 >= hole_cells.size()) {
      // The hole's extent on the face: a handle of the dark front lies within it; one of a lit
      // front beside the hole, touching it from outside, does not.
      double hole_a0 = 1e9, hole_a1 = -1e9, hole_b0 = 1e9, hole_b1 = -1e9;
      for (const int c : hole_cells) {
        const auto [u, v] = pixel(c);
        const Eigen::Vector3d ray((u - in.cx) / in.fx, (v - in.cy) / in.fy, 1.0);
        const double nr = P.n.dot(ray);
        if (nr < 1e-3) continue;
        const Eigen::Vector3d X = ray * (P.d / nr);
        hole_a0 = std::min(hole_a0, X.dot(y_A)), hole_a1 = std::max(hole_a1, X.dot(y_A));
        hole_b0 = std::min(hole_b0, X.dot(z_A)), hole_b1 = std::max(hole_b1, X.dot(z_A));
      }
      std::vector<char> slab(cells, 0), far_out(cells, 0);
      for (std::size_t i = 0; i < cells; ++i) {
        if (region[i]) continue;
        const auto p = ref_at(static_cast<int>(i));
        if (!p) continue;
        const double out_by = -P.distance(*p);
        slab[i] = out_by > 0.01 && out_by < 0.15;
        far_out[i] = out_by >= 0.15;
      }
      for (auto& comp : components(slab, g)) {
        if (comp.size() < 3) continue;
        bool touches = false, joined = false;
        std::vector<double> ys, zs;
        for (const int c : comp) {
          const int gu = c % g.cols, gv = c / g.cols;
          for (const auto& [du, dv] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
            if (gu + du < 0 || gv + dv < 0 || gu + du >= g.cols || gv + dv >= g.rows) continue;
            const auto j = static_cast<std::size_t>(g.index(gu + du, gv + dv));
            touches = touches || in_hole[j];
            joined = joined || far_out[j];
          }
          const Eigen::Vector3d p = *ref_at(c);
          ys.push_back(p.dot(y_A));
          zs.push_back(p.dot(z_A));
        }
        if (!touches || joined) continue;
        const double ext_y = percentile(ys, 0.98) - percentile(ys, 0.02);
        const double ext_z = percentile(zs, 0.98) - percentile(zs, 0.02);
        if (std::min(ext_y, ext_z) > 0.06 || std::max(ext_y, ext_z) > 0.4) continue;
        const double mid_a = percentile(ys, 0.5), mid_b = percentile(zs, 0.5);
        if (mid_a < hole_a0 || mid_a > hole_a1 || mid_b < hole_b0 || mid_b > hole_b1) continue;
        if (debug()) {
          std::fprintf(stderr, "  handle at the rim: %zu cells, %.3f x %.3f m\n", comp.size(),
                       ext_y, ext_z);
        }
        islands_cells.push_back(std::move(comp));
      }
    }
    // The handles: islands standing 1-15 cm out of the face.
    std::vector<Island> islands;
    for (auto& ic : islands_cells) {
      if (ic.size() < 3) continue;
      Island isl;
      std::vector<double> outs;
      for (int c : ic) {
        const auto p = ref_at(c);
        isl.points.push_back(*p);
        outs.push_back(-P.distance(*p));
        isl.centroid += *p;
      }
      isl.centroid /= static_cast<double>(isl.points.size());
      const double med = percentile(outs, 0.5);
      if (med < 0.01 || med > 0.15) continue;
      isl.cells = std::move(ic);
      islands.push_back(std::move(isl));
    }
    if (islands.empty()) {
      if (revealed_door()) return out;
      say(2, "a dark region with nothing standing out of it (no handle to follow)");
      continue;
    }
    out.looked = true;
    // Follow every island; the one that moved most is the handle of the part.
    for (Island& isl : islands) {
      isl.states.assign(static_cast<std::size_t>(frames), std::nan(""));
      for (int k = 0; k < frames; ++k) {
        isl.states[static_cast<std::size_t>(k)] = follow(s, k, isl.points, x_A);
      }
      double last = std::nan("");
      int last_k = -1;
      for (int k = 0; k < frames; ++k) {
        const double st = isl.states[static_cast<std::size_t>(k)];
        if (!std::isfinite(st)) continue;
        ++isl.found_frames;
        isl.travel = std::max(isl.travel, st);
        if (last_k >= 0) {
          const double dt = std::max(1e-3, s.timestamps_s[static_cast<std::size_t>(k)] -
                                               s.timestamps_s[static_cast<std::size_t>(last_k)]);
          isl.max_speed = std::max(isl.max_speed, std::abs(st - last) / dt);
        }
        last = st;
        last_k = k;
      }
      if (debug()) {
        std::fprintf(stderr,
                     "dark region %zu: island of %zu cells found in %d frames, travel %.3f"
                     " speed %.2f:",
                     hi, isl.cells.size(), isl.found_frames, isl.travel, isl.max_speed);
        for (double st : isl.states) std::fprintf(stderr, " %.3f", st);
        std::fprintf(stderr, "\n");
      }
    }
    // A handle the hand hid for most of the recording: found where it was closed in the first
    // frames, and out again in two frames running at one travel (the hand let go), every
    // step between the frames it was found in one a hand can make.
    const auto hidden_drawer_handle = [&](const Island& x) {
      if (x.found_frames * 2 >= frames || x.max_speed > kMaxDrawerSpeed) return false;
      if (frames < 3 || x.points.size() < 20) return false;
      for (int k = 0; k < 3; ++k) {
        const double st = x.states[static_cast<std::size_t>(k)];
        if (!std::isfinite(st) || std::abs(st) > 0.005) return false;
      }
      for (int k = 1; k < frames; ++k) {
        const double a = x.states[static_cast<std::size_t>(k - 1)];
        const double b = x.states[static_cast<std::size_t>(k)];
        if (std::isfinite(a) && std::isfinite(b) && a >= o.min_travel_m && std::abs(a - b) < 0.01) {
          return true;
        }
      }
      return false;
    };
    // Followed in most frames first (or hidden as above), then moving as a hand can move a part
    // (a speck that jumped onto the arm in a few frames travelled farther, but is no handle),
    // then by travel.
    std::size_t best = 0;
    const auto key = [&](const Island& x) {
      if (x.found_frames * 2 < frames && !hidden_drawer_handle(x)) {
        // Lost in most frames after it moved out as far as a part must, as a hand moves one:
        // a door's handle swinging sideways (followed only straight out), still a better
        // handle of the part than one that never moved (seed 17, sample 121).
        if (x.travel >= o.min_travel_m && x.max_speed <= kMaxDrawerSpeed) {
          return 0.5 * o.min_travel_m + x.found_frames * 1e-5;
        }
        return -1.0 + x.found_frames * 1e-3;
      }
      return x.max_speed > kMaxDrawerSpeed ? -0.5 + x.travel * 1e-3 : x.travel;
    };
    for (std::size_t i = 1; i < islands.size(); ++i) {
      if (key(islands[i]) > key(islands[best])) best = i;
    }
    // Islands that travelled as far (within 1 cm) moved with the same part: the handle and a
    // speck beside it (a few cells of its post, of the hand). The largest is the handle (seed 31,
    // sample 174: a 3-cell speck had travelled 4 mm farther than the 236-cell bar, and the grip
    // was 3 cm off).
    if (key(islands[best]) >= o.min_travel_m) {
      const double travelled = key(islands[best]);
      for (std::size_t i = 0; i < islands.size(); ++i) {
        if (key(islands[i]) >= o.min_travel_m && key(islands[i]) > travelled - 0.01 &&
            islands[i].cells.size() > islands[best].cells.size()) {
          best = i;
        }
      }
    }
    Island& handle = islands[best];
    // Why the handle's track is not a drawer's, where a door turning about a hinge may explain
    // it (the panel's silhouette decides below).
    std::string not_a_drawer;
    int not_a_drawer_level = 3;
    bool sideways_doubtful = false;  // a drawer's handle but for one frame, or a bar (below)
    if (handle.found_frames * 2 < frames && !hidden_drawer_handle(handle)) {
      not_a_drawer =
          "the handle in a dark region was lost in most frames: it moved, but not straight "
          "along the cabinet face's normal, and no door's silhouette explains it";
    } else if (handle.travel < o.min_travel_m) {
      if (revealed_door()) return out;
      say(3, "the handles in a dark region moved at most " + metres(handle.travel) +
                 " m along the cabinet face's normal: nothing opened there");
      continue;
    }
    if (not_a_drawer.empty() && handle.max_speed > kMaxDrawerSpeed) {
      if (revealed_door()) return out;
      say(3, "the handle in a dark region jumped " + metres(handle.max_speed) +
                 " m/s between frames: not a drawer being opened");
      continue;
    }
    // A drawer's handle moves straight along the normal; a door's swings sideways as well (and
    // for the first part of its arc mostly along the normal): where it is open, no sideways
    // shift may fit it clearly better.
    if (not_a_drawer.empty()) {
      int sideways = 0, open_frames = 0;
      for (int k = 0; k < frames; ++k) {
        const double st = handle.states[static_cast<std::size_t>(k)];
        if (!std::isfinite(st) || st < 0.5 * handle.travel) continue;
        ++open_frames;
        int straight = 0, best_side = 0;
        for (double ds = -0.03; ds <= 0.0801; ds += 0.01) {
          straight = std::max(straight, matches(s, k, handle.points, -x_A * (st + ds)));
        }
        for (const Eigen::Vector3d& dir : {y_A, z_A}) {
          for (double w = -0.12; w <= 0.1201; w += 0.01) {
            if (std::abs(w) < 0.015) continue;
            for (double ds = -0.03; ds <= 0.0801; ds += 0.01) {
              best_side =
                  std::max(best_side, matches(s, k, handle.points, -x_A * (st + ds) + dir * w));
            }
          }
        }
        sideways += best_side * 10 > straight * 20;
        if (debug()) {
          std::fprintf(stderr, "  frame %d state %.3f: straight %d, sideways %d of %zu\n", k, st,
                       straight, best_side, handle.points.size());
        }
      }
      // In a single frame of several the hand over the handle may fit a sideways shift better
      // (seed 17, sample 17: seen from below, the fingers hid all but 22 of the handle's 115
      // points in one frame): the drawer's silhouette is still weighed below, and taken where
      // it explains half of what the closed front does not.
      sideways_doubtful = sideways == 1 && open_frames >= 2;
      // A bar (4 cm long or more, three times as long as it is tall) shifted along its length
      // lands on itself: where the hand covers part of it in the open frames, a sideways shift
      // puts its points on the stretch left bare and fits better than the true one, straight
      // out (seed 13, sample 65: a drawer's bar, 53 of 57 points sideways against 25
      // straight). The silhouettes decide there too.
      if (sideways > 0 && open_frames >= 2) {
        std::vector<double> ys, zs;
        for (const auto& p : handle.points) ys.push_back(p.dot(y_A)), zs.push_back(p.dot(z_A));
        const double ey = percentile(ys, 0.98) - percentile(ys, 0.02);
        const double ez = percentile(zs, 0.98) - percentile(zs, 0.02);
        if (ey >= 0.04 && ey >= 3.0 * ez) sideways_doubtful = true;
      }
      if (sideways > 0) {
        not_a_drawer =
            "the handle in a dark region moved sideways as well as out of the cabinet's face, "
            "as about a hinge, but no door's silhouette explains it";
        not_a_drawer_level = 4;
      }
    }
    // States: the handle's displacement; frames where it was not found, between neighbours.
    std::vector<double> states = handle.states;
    for (int k = 0; k < frames; ++k) {
      if (std::isfinite(states[static_cast<std::size_t>(k)])) continue;
      int a = k - 1, b = k + 1;
      while (b < frames && !std::isfinite(states[static_cast<std::size_t>(b)])) ++b;
      const double sa = a >= 0 ? states[static_cast<std::size_t>(a)] : std::nan("");
      const double sb = b < frames ? states[static_cast<std::size_t>(b)] : std::nan("");
      for (int j = k; j < b; ++j) {
        double v = std::isfinite(sa) ? sa : sb;
        if (std::isfinite(sa) && std::isfinite(sb)) {
          v = sa + (sb - sa) * static_cast<double>(j - a) / static_cast<double>(b - a);
        }
        states[static_cast<std::size_t>(j)] = v;
      }
      k = b - 1;
    }
    const double s0 = states.front();
    for (double& st : states) st = std::max(0.0, st - s0);
    // The frames in which the handle is at its closed offset.
    std::vector<int> closed;
    for (int k = 0; k < frames; ++k) {
      const double st = handle.states[static_cast<std::size_t>(k)];
      if (std::isfinite(st) && std::abs(st - s0) < 0.003) closed.push_back(k);
    }
    // The closed front's outline again, from every frame in which it is closed: a pixel of the
    // front has no depth in at least one of them and, in the others, only something in front
    // of the face (the arm, a passing object), never the face itself or what lies behind it.
    {
      if (closed.size() >= 2) {
        std::vector<char> hole2(cells, 0);
        for (std::size_t i = 0; i < cells; ++i) {
          const auto [u, v] = pixel(static_cast<int>(i));
          bool missing = false, behind = false;
          for (int k : closed) {
            const Eigen::Vector3d X_px((u - in.cx) / in.fx, (v - in.cy) / in.fy, 1.0);
            const float zk =
                s.depth_m[static_cast<std::size_t>(k)][static_cast<std::size_t>(v) * s.width() + u];
            if (!std::isfinite(zk)) {
              missing = true;
            } else if (-P.distance(X_px * zk) < o.dark_front_thickness_m + 0.02) {
              behind = true;
              break;
            }
          }
          hole2[i] = missing && !behind;
        }
        std::size_t best_overlap = 0;
        std::vector<int> best_comp;
        auto parts = components(hole2, g);
        for (auto& comp : parts) {
          std::size_t overlap = 0;
          for (int c : comp) overlap += in_hole[static_cast<std::size_t>(c)];
          if (overlap > best_overlap) {
            best_overlap = overlap;
            best_comp = comp;
          }
        }
        // A gap between stacked fronts that shows the cabinet (depth behind the face) along
        // its length splits the hole into the fronts: the front is the part around the
        // moving handle (the most cells next to it), where that part is a front's size.
        {
          std::vector<int> part_of(cells, -1);
          for (std::size_t pi = 0; pi < parts.size(); ++pi) {
            for (int c : parts[pi]) part_of[static_cast<std::size_t>(c)] = static_cast<int>(pi);
          }
          std::vector<int> votes(parts.size(), 0);
          for (int c : handle.cells) {
            const int gu = c % g.cols, gv = c / g.cols;
            for (const auto& [du, dv] : {std::pair{-1, 0}, {1, 0}, {0, -1}, {0, 1}}) {
              if (gu + du < 0 || gv + dv < 0 || gu + du >= g.cols || gv + dv >= g.rows) continue;
              const int pi = part_of[static_cast<std::size_t>(g.index(gu + du, gv + dv))];
              if (pi >= 0) ++votes[static_cast<std::size_t>(pi)];
            }
          }
          const auto most = std::max_element(votes.begin(), votes.end());
          if (most != votes.end() && *most > 0) {
            const auto& around = parts[static_cast<std::size_t>(most - votes.begin())];
            std::size_t overlap = 0;
            for (int c : around) overlap += in_hole[static_cast<std::size_t>(c)];
            if (around != best_comp && overlap >= min_hole && overlap * 4 >= hole_cells.size()) {
              if (debug()) {
                std::fprintf(stderr, "  outline: the part around the handle (%zu of %zu cells)\n",
                             overlap, hole_cells.size());
              }
              best_comp = around;
              best_overlap = hole_cells.size();  // taken
            }
          }
        }
        if (best_overlap * 2 >= hole_cells.size()) {
          std::vector<char> in2(cells, 0);
          for (int c : best_comp) in2[static_cast<std::size_t>(c)] = 1;
          region = fill(in2);
        }
      }
    }
    // The outline on the cabinet's face and on the front's face.
    const double t = o.dark_front_thickness_m;
    // Where a cell's ray meets the plane `back` behind the front's face (0: the front's face,
    // t: the cabinet's face); nullopt for a ray along the planes.
    const auto on_plane = [&](std::size_t i, double back) -> std::optional<Eigen::Vector3d> {
      const auto [u, v] = pixel(static_cast<int>(i));
      const Eigen::Vector3d ray((u - in.cx) / in.fx, (v - in.cy) / in.fy, 1.0);
      const double nr = P.n.dot(ray);
      if (nr < 1e-3) return std::nullopt;
      return ray * ((P.d - t + back) / nr);
    };
    std::vector<double> a0, b0, a1, b1;
    for (std::size_t i = 0; i < cells; ++i) {
      if (!region[i]) continue;
      const auto X0 = on_plane(i, t), X1 = on_plane(i, 0.0);
      if (!X0 || !X1) continue;
      a0.push_back(X0->dot(y_A));
      b0.push_back(X0->dot(z_A));
      a1.push_back(X1->dot(y_A));
      b1.push_back(X1->dot(z_A));
    }
    const auto [alo0, ahi0] = side_extent(a0, b0);
    const auto [blo0, bhi0] = side_extent(b0, a0);
    const auto [alo1, ahi1] = side_extent(a1, b1);
    const auto [blo1, bhi1] = side_extent(b1, a1);
    double alo = std::max(alo0, alo1), ahi = std::min(ahi0, ahi1);
    double blo = std::max(blo0, blo1), bhi = std::min(bhi0, bhi1);
    // The outline cut to the sides (where a seam or a neighbour's handle set one).
    const auto cut_outline = [&] {
      for (std::size_t i = 0; i < cells; ++i) {
        if (!region[i]) continue;
        const auto X1 = on_plane(i, 0.0);
        if (!X1) continue;
        const double a = X1->dot(y_A), b = X1->dot(z_A);
        if (a < alo || a > ahi || b < blo || b > bhi) region[i] = 0;
      }
    };
    // Stacked or side-by-side dark fronts leave one hole: the gaps between them, dark lines in
    // the colour image, bound the front whose handle moved. A side on a seam is its edge, seen
    // (neither cut by the image nor hidden).
    bool seam_side[4] = {false, false, false, false};  // alo, ahi, blo, bhi
    std::vector<float> front_grey;                     // the dark front's grey in its closed frames
    // The median grey of the outline's cells that have one (30 or more), in a grey image.
    const auto median_grey = [&](const std::vector<float>& gr) -> std::optional<double> {
      if (gr.empty()) return std::nullopt;
      std::vector<double> gs;
      for (std::size_t i = 0; i < cells; ++i) {
        if (!region[i]) continue;
        const auto [u, v] = pixel(static_cast<int>(i));
        const float gv = gr[static_cast<std::size_t>(v) * s.width() + u];
        if (std::isfinite(gv)) gs.push_back(gv);
      }
      if (gs.size() < 30) return std::nullopt;
      return percentile(gs, 0.5);
    };
    {
      // Up to six frames in which the front is closed, spread over the recording.
      std::vector<int> use;
      for (std::size_t i = 0; i < std::min<std::size_t>(6, closed.size()); ++i) {
        use.push_back(closed[i * closed.size() / std::min<std::size_t>(6, closed.size())]);
      }
      const auto tg = std::chrono::steady_clock::now();
      front_grey = dark_grey(s, use, P.n, P.d - t);
      const std::vector<float>& grey = front_grey;
      if (debug()) {
        std::fprintf(stderr, "  grey of %zu closed frames: %.3f s\n", use.size(),
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - tg).count());
      }
      const Eigen::Vector3d origin = x_A * (P.d - t);
      const double hb = handle.centroid.dot(z_A), ha = handle.centroid.dot(y_A);
      // The front's own grey inside the hole, for gaps that show the lit cabinet.
      float dark_max = 0.0f, bright_min = 255.0f;
      if (const auto med = median_grey(grey)) {
        dark_max = static_cast<float>(2.0 * *med + 12.0);
        bright_min = static_cast<float>(4.0 * *med + 40.0);
      }
      int split = 0;
      // The seams across `across` (lines along `along`, sampled over line_lo..line_hi) between
      // low and high: the nearest on each side of the handle's coordinate h becomes that side.
      const auto bound = [&](const char* name, const Eigen::Vector3d& along,
                             const Eigen::Vector3d& across, double line_lo, double line_hi,
                             double h, double& low, double& high, bool& low_seam, bool& high_seam) {
        // A grey seam leaves at least 5 cm of a neighbour inside the outline (no front is
        // narrower; the shading within a few centimetres of a front's edge is no gap: seed 17,
        // sample 152); a lit gap, which shows the cabinet behind, may lie 3 cm from it.
        std::vector<Seam> seams =
            find_seams(s, grey, origin, along, across, line_lo, line_hi, low + 0.05, high - 0.05);
        if (!use.empty() && dark_max > 0.0f) {
          const std::vector<Seam> lit =
              find_lit_gaps(s, use.front(), grey, P.n, P.d - t, dark_max, bright_min, origin, along,
                            across, line_lo, line_hi, low + 0.03, high - 0.03);
          seams.insert(seams.end(), lit.begin(), lit.end());
        }
        for (const Seam& sm : seams) {
          if (debug()) {
            std::fprintf(stderr, "  %s seam at %.3f (handle %.3f): %.1f grey, gap %.1f mm\n", name,
                         sm.at, h, sm.contrast, 2000 * sm.half_gap);
          }
          if (sm.at < h - 0.015 && sm.at + sm.half_gap > low) {
            low = sm.at + sm.half_gap, low_seam = true, ++split;
          }
          if (sm.at > h + 0.015 && sm.at - sm.half_gap < high) {
            high = sm.at - sm.half_gap, high_seam = true, ++split;
          }
        }
      };
      bound("horizontal", y_A, z_A, alo + 0.02, ahi - 0.02, hb, blo, bhi, seam_side[2],
            seam_side[3]);
      bound("vertical", z_A, y_A, blo + 0.02, bhi - 0.02, ha, alo, ahi, seam_side[0], seam_side[1]);
      if (debug()) {
        std::fprintf(stderr, "  seams: %.3f s\n",
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - tg).count());
      }
      if (split > 0) cut_outline();  // the front's between its seams
    }
    // The handles of other fronts inside the outline: fronts whose gaps do not show.
    std::vector<std::size_t> inside_handles;
    for (std::size_t i = 0; i < islands.size(); ++i) {
      if (i == best || islands[i].found_frames * 2 < frames) continue;
      if ((islands[i].centroid - handle.centroid).norm() < 0.04) continue;  // the same handle
      const double a = islands[i].centroid.dot(y_A), b = islands[i].centroid.dot(z_A);
      if (a < alo || a > ahi || b < blo || b > bhi) continue;  // beyond a seam
      if (islands[i].travel < 0.01 && islands[i].cells.size() * 3 >= handle.cells.size()) {
        inside_handles.push_back(i);
      }
    }
    int neighbours = static_cast<int>(inside_handles.size()), motion_sides = 0;
    // A drawer's sides towards those handles from its own motion: where the silhouette of the
    // front pulled out to its handle's state explains the open frames best. A side too far out
    // puts the front over what the opening revealed (the carcass's rails, the scene behind it);
    // one too far in leaves the pulled-out front dark where the scene had depth.
    if (neighbours > 0 && not_a_drawer.empty()) {
      const auto split = split_by_motion(s, g, reference, P.d - t, t, x_A, y_A, z_A, states, handle,
                                         islands, inside_handles, {alo, ahi, blo, bhi});
      if (split) {
        alo = split->side[0], ahi = split->side[1], blo = split->side[2], bhi = split->side[3];
        for (int sd = 0; sd < 4; ++sd) {
          seam_side[sd] = seam_side[sd] || split->moved[static_cast<std::size_t>(sd)];
        }
        cut_outline();
        neighbours = 0;
        motion_sides = static_cast<int>(std::count(split->moved.begin(), split->moved.end(), true));
      }
    }
    if (neighbours > 0) {
      say(4, "a dark front (no depth) shares its dark region with the handles of " +
                 std::to_string(neighbours) +
                 " other front(s): its outline cannot be told from theirs; record where the gaps "
                 "between the fronts show, or light the fronts for the depth sensor");
      if (revealed_door()) return out;
      continue;
    }
    const double width = ahi - alo, height = bhi - blo;
    if (width < 0.05 || height < 0.05 || width > 2.5 || height > 2.5) {
      if (revealed_door()) return out;
      say(4, "a dark region of implausible size (" + metres(width) + " x " + metres(height) +
                 " m) for a front");
      continue;
    }
    // Each side: clear (the face or the scene behind it), cut by the image border, or hidden
    // behind something nearer the camera.
    int side_n[4] = {0, 0, 0, 0}, side_cut[4] = {0, 0, 0, 0}, side_hid[4] = {0, 0, 0, 0};
    for (std::size_t i = 0; i < cells; ++i) {
      if (!region[i]) continue;
      const int gu = static_cast<int>(i) % g.cols, gv = static_cast<int>(i) / g.cols;
      const int nb[4][2] = {{gu - 1, gv}, {gu + 1, gv}, {gu, gv - 1}, {gu, gv + 1}};
      int kind = -1;  // 0 clear, 1 cut, 2 hidden
      for (const auto& q : nb) {
        if (q[0] < 0 || q[1] < 0 || q[0] >= g.cols || q[1] >= g.rows) {
          kind = 1;
          break;
        }
        const int j = g.index(q[0], q[1]);
        if (region[static_cast<std::size_t>(j)]) continue;
        const auto p = ref_at(j);
        const int k2 = p && -P.distance(*p) > t + 0.03 ? 2 : 0;
        kind = std::max(kind, k2);
      }
      if (kind < 0) continue;
      const auto on_face = on_plane(i, t);
      if (!on_face) continue;
      const Eigen::Vector3d& X = *on_face;
      const double da[4] = {std::abs(X.dot(y_A) - alo), std::abs(X.dot(y_A) - ahi),
                            std::abs(X.dot(z_A) - blo), std::abs(X.dot(z_A) - bhi)};
      const int side = static_cast<int>(std::min_element(da, da + 4) - da);
      ++side_n[side];
      if (seam_side[side]) continue;
      side_cut[side] += kind == 1;
      side_hid[side] += kind == 2;
    }
    bool cut = false, hidden = false;
    if (debug()) {
      for (int sd = 0; sd < 4; ++sd) {
        std::fprintf(stderr, "  side %d: %d cells, %d cut, %d hidden\n", sd, side_n[sd],
                     side_cut[sd], side_hid[sd]);
      }
    }
    for (int sd = 0; sd < 4; ++sd) {
      cut = cut || side_cut[sd] * 10 > side_n[sd] || side_n[sd] == 0;
      hidden = hidden || side_hid[sd] * 10 > side_n[sd] * 3;
    }
    const double amid = 0.5 * (alo + ahi), bmid = 0.5 * (bhi + blo);
    out.x_A = x_A;
    out.y_A = y_A;
    out.z_A = z_A;
    out.centre0 = y_A * amid + z_A * bmid + x_A * (P.d - t);
    out.width_m = width;
    out.height_m = height;
    // Where the hand covers the handle, the handle's offset is the hand's, a little too far
    // out. The front's silhouette says where it is.
    DarkFrontBox box{out.centre0, x_A, y_A, z_A, width, height, t};
    for (int sd = 0; sd < 4; ++sd)
      box.dark_neighbours[static_cast<std::size_t>(sd)] = seam_side[sd];
    if (not_a_drawer.empty()) {
      for (int k = 1; k < frames; ++k) {
        const double st = states[static_cast<std::size_t>(k)];
        if (st < 0.01) continue;
        const SilhouetteFit fit =
            fit_dark_silhouette(s, k, g, box, std::max(0.0, st - 0.1), st + 0.03, &reference);
        if (debug()) {
          std::fprintf(stderr, "  silhouette frame %d: handle %.3f -> %.3f (%ld cells off)\n", k,
                       st, fit.state, fit.error_cells);
        }
        if (fit.error_cells >= 0) states[static_cast<std::size_t>(k)] = fit.state;
      }
    }
    // The lit path's front outside the outline wins over it anyway.
    bool weigh_door = true;
    if (lit_centre && lit_centre->z() > 0.05) {
      const int u =
          static_cast<int>(std::lround(in.fx * lit_centre->x() / lit_centre->z() + in.cx));
      const int v =
          static_cast<int>(std::lround(in.fy * lit_centre->y() / lit_centre->z() + in.cy));
      const int gu = u / g.step, gv = v / g.step;
      weigh_door = u >= 0 && v >= 0 && gu < g.cols && gv < g.rows &&
                   region[static_cast<std::size_t>(g.index(gu, gv))];
    }
    if (!weigh_door && !not_a_drawer.empty()) {
      if (revealed_door()) return out;
      say(not_a_drawer_level, not_a_drawer);
      continue;
    }
    // A door: the panel turned about a hinge at either side of the outline (on the cabinet's
    // face, at the panel's back), opening towards the camera. It is taken when one side's
    // silhouettes explain the recording clearly better than the other side's and than a
    // drawer's pulled out, each fitted freely in every frame.
    if (weigh_door) {
      struct Try {
        DarkMotion motion;
        double hi = 0.0;
        std::vector<double> states;
        long misfit = 0, closed_misfit = 0;
        int open = 0;
        bool ok = true;
      };
      std::array<Try, 3> tries;  // hinge at the low side, at the high side; a drawer
      for (int side = 0; side < 2; ++side) {
        Try& d = tries[static_cast<std::size_t>(side)];
        d.motion.door = true;
        d.motion.hinge_point = y_A * (side == 0 ? alo : ahi) + z_A * bmid + x_A * P.d;
        d.motion.hinge_axis = side == 0 ? z_A : Eigen::Vector3d(-z_A);
        d.hi = 1.75;
      }
      tries[2].hi = 0.45;
      // Without a drawer's track of the handle, the drawer is out already; with it, the drawer
      // is fitted about its handle's state (a front pulled out of the image explains anything).
      tries[2].ok = not_a_drawer.empty() || sideways_doubtful;
      for (Try& d : tries) d.states.assign(static_cast<std::size_t>(frames), 0.0);
      // The front's own grey: brighter cells without depth are something else (the arm).
      int grey_max = 255;
      if (const auto med = median_grey(front_grey)) {
        grey_max = std::max(30, static_cast<int>(2.0 * *med) + 12);
      }
      // The closed front's outline in the motion fit's cells (every second grid cell each way).
      double t_grey = 0.0;
      const auto t_fits = std::chrono::steady_clock::now();
      const long closed_cells = std::count(region.begin(), region.end(), static_cast<char>(1)) / 4;
      // First the drawer (when its handle's track says one) in every frame, the frames kept;
      // then the doors, unless the drawer explains half of what the closed front does not (a
      // door must explain twice what the drawer does to win).
      std::vector<DarkFrameCells> open_cells(static_cast<std::size_t>(frames));
      const auto fit_try = [&](Try& d, int k) {
        const bool drawer = !d.motion.door;
        const double st = states[static_cast<std::size_t>(k)];
        const SilhouetteFit fit =
            fit_dark_motion(s, open_cells[static_cast<std::size_t>(k)], box, d.motion,
                            drawer ? std::max(0.0, st - 0.1) : 0.0, drawer ? st + 0.03 : d.hi);
        if (fit.error_cells < 0) {
          d.ok = false;
          return;
        }
        d.states[static_cast<std::size_t>(k)] = fit.state;
        d.misfit += fit.error_cells;
        d.closed_misfit += fit.closed_error_cells;
        d.open += fit.state >= (d.motion.door ? 0.17 : 0.03);
      };
      long closed_frames_misfit = 0;
      for (int k = 1; k < frames; ++k) {
        // A frame the closed front explains (within a tenth of its outline's cells) is closed
        // for every hypothesis. The colour (to leave the arm out) only where it is not.
        DarkFrameCells frame_cells = dark_frame_cells(s, k, g, box, &reference, nullptr, 255);
        long closed_k = fit_dark_motion(s, frame_cells, box, tries[0].motion, 0.0, 0.0).error_cells;
        if (s.read_grey && !(closed_k >= 0 && closed_k * 10 <= closed_cells)) {
          const auto tk = std::chrono::steady_clock::now();
          const std::vector<std::uint8_t> grey_k = s.read_grey(k);
          t_grey += std::chrono::duration<double>(std::chrono::steady_clock::now() - tk).count();
          if (grey_k.size() == static_cast<std::size_t>(s.width()) * s.height()) {
            frame_cells = dark_frame_cells(s, k, g, box, &reference, &grey_k, grey_max);
            closed_k = fit_dark_motion(s, frame_cells, box, tries[0].motion, 0.0, 0.0).error_cells;
          }
        }
        if (closed_k >= 0 && closed_k * 10 <= closed_cells) {
          closed_frames_misfit += closed_k;
          continue;
        }
        open_cells[static_cast<std::size_t>(k)] = std::move(frame_cells);
        if (tries[2].ok) fit_try(tries[2], k);
      }
      const bool drawer_explains =
          tries[2].ok && (tries[2].closed_misfit - tries[2].misfit) * 2 >= tries[2].closed_misfit;
      bool drawer_by_silhouette = false;  // the handle's doubtful sideways fit overruled
      if (sideways_doubtful) {
        if (drawer_explains) {
          not_a_drawer.clear();
          drawer_by_silhouette = true;
        } else {
          tries[2].ok = false;
        }
      }
      for (int side = 0; side < 2; ++side) {
        Try& d = tries[static_cast<std::size_t>(side)];
        if (drawer_explains) {
          d.ok = false;
          continue;
        }
        for (int k = 1; k < frames && d.ok; ++k) {
          if (open_cells[static_cast<std::size_t>(k)].valid) fit_try(d, k);
        }
      }
      for (Try& d : tries) {
        if (d.ok) d.misfit += closed_frames_misfit, d.closed_misfit += closed_frames_misfit;
      }
      if (debug()) {
        std::fprintf(
            stderr, "  door or drawer: %.3f s (grey %.3f s)\n",
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t_fits).count(),
            t_grey);
        for (std::size_t i = 0; i < tries.size(); ++i) {
          std::fprintf(stderr, "  %s: ok %d, misfit %ld (closed %ld), %d open frames:",
                       i == 2 ? "drawer" : (i == 0 ? "door hinged low" : "door hinged high"),
                       tries[i].ok ? 1 : 0, tries[i].misfit, tries[i].closed_misfit, tries[i].open);
          for (double a : tries[i].states) std::fprintf(stderr, " %.2f", a);
          std::fprintf(stderr, "\n");
        }
      }
      const int pick = !tries[1].ok || (tries[0].ok && tries[0].misfit <= tries[1].misfit) ? 0 : 1;
      const Try& d = tries[static_cast<std::size_t>(pick)];
      const Try& other = tries[static_cast<std::size_t>(1 - pick)];
      const Try& drawer = tries[2];
      const bool door_wins = d.ok && d.open >= 2 && d.misfit * 2 < d.closed_misfit &&
                             (!other.ok || d.misfit * 3 < other.misfit * 2) &&
                             (!drawer.ok || (d.misfit * 3 < drawer.misfit * 2 &&
                                             d.closed_misfit - d.misfit >=
                                                 2 * (drawer.closed_misfit - drawer.misfit)));
      if (door_wins) {
        // An outline cut by the image border does not bound the door; what its turn revealed
        // of the cabinet's face does, where that finds it (seed 11, sample 93: the hole ran on
        // out of the image below the door, 60 cm for its 34).
        if (cut && revealed_door()) return out;
        out.door = true;
        out.hinge_point = d.motion.hinge_point;
        out.hinge_axis = d.motion.hinge_axis;
        states = d.states;
        out.door_note = "its silhouette turned about a hinge at the " +
                        std::string(pick == 0 ? "right" : "left") + " of its outline explains " +
                        std::to_string(d.closed_misfit - d.misfit) + " of " +
                        std::to_string(d.closed_misfit) + " misfit cells, a drawer's " +
                        std::to_string(drawer.closed_misfit - drawer.misfit);
      } else if (!not_a_drawer.empty()) {
        if (revealed_door()) return out;
        say(not_a_drawer_level, not_a_drawer);
        continue;
      } else if (drawer_by_silhouette) {
        states = drawer.states;
      }
    }
    out.states = states;
    out.handle_C = grip_point(handle, out.centre0, x_A, y_A, z_A, width, height);
    out.region = region;
    out.cut = cut;
    out.hidden = hidden;
    for (int sd = 0; sd < 4; ++sd) out.seams[static_cast<std::size_t>(sd)] = seam_side[sd];
    out.sides_from_motion = motion_sides;
    out.handle_cells = static_cast<int>(handle.cells.size());
    out.travel_m = out.door ? *std::max_element(states.begin(), states.end()) : handle.travel - s0;
    out.found = true;
    if (debug()) {
      std::fprintf(stderr,
                   "dark front: %.3f x %.3f m (face plane %.3f..%.3f / front plane %.3f..%.3f), "
                   "cut %d hidden %d, travel %.3f\n",
                   width, height, alo0, ahi0, alo1, ahi1, cut ? 1 : 0, hidden ? 1 : 0,
                   out.travel_m);
    }
    return out;
  }
  out.why = why;
  return out;
}

}  // namespace drawerbench::vision::detail
