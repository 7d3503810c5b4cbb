#include "core/camera/association.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <tuple>

namespace drawerbench::camera {

std::vector<std::pair<std::size_t, std::size_t>> associate_by_timestamp(
    const std::vector<double>& a, const std::vector<double>& b, double tolerance_s) {
  if (!(tolerance_s >= 0.0) || !std::isfinite(tolerance_s)) {
    throw std::invalid_argument("associate_by_timestamp: tolerance must be finite and >= 0");
  }
  // Candidates from a sliding window over b: both are sorted, so each a[i] only looks at the b
  // within the tolerance (a handful), not at all of b.
  std::vector<std::tuple<double, std::size_t, std::size_t>> candidates;
  std::size_t first = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    while (first < b.size() && b[first] < a[i] - tolerance_s) ++first;
    for (std::size_t j = first; j < b.size() && b[j] <= a[i] + tolerance_s; ++j) {
      candidates.emplace_back(std::abs(a[i] - b[j]), i, j);
    }
  }
  // Closest first; ties by index so the result never depends on the sort's stability.
  std::sort(candidates.begin(), candidates.end());
  std::vector<bool> used_a(a.size(), false), used_b(b.size(), false);
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (const auto& [gap, i, j] : candidates) {
    (void)gap;
    if (used_a[i] || used_b[j]) continue;
    used_a[i] = used_b[j] = true;
    pairs.emplace_back(i, j);
  }
  std::sort(pairs.begin(), pairs.end());
  // Greedy matching can cross (a1 < a2 paired with b1 > b2) when streams jitter by about the
  // tolerance; playback reads both streams forward, so keep the pairs whose b increases.
  std::vector<std::pair<std::size_t, std::size_t>> forward;
  for (const auto& p : pairs) {
    if (forward.empty() || p.second > forward.back().second) forward.push_back(p);
  }
  return forward;
}

double closest_gap_s(const std::vector<double>& a, const std::vector<double>& b) {
  double best = std::numeric_limits<double>::infinity();
  if (b.empty()) return best;
  for (double t : a) {
    const auto it = std::lower_bound(b.begin(), b.end(), t);
    if (it != b.end()) best = std::min(best, std::abs(*it - t));
    if (it != b.begin()) best = std::min(best, std::abs(*std::prev(it) - t));
  }
  return best;
}

}  // namespace drawerbench::camera
