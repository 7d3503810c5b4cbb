#pragma once

// Kept to C++17 (see camera_source.hpp).

#include <cstddef>
#include <utility>
#include <vector>

namespace drawerbench::camera {

// Pairs two streams of timestamps (seconds; each sorted ascending) the way TUM's associate.py
// and ROS's approximate synchroniser do for recordings: every candidate pair closer than
// tolerance_s, closest first, each element used at most once; pairs that would cross an
// earlier pair (a later colour with an earlier depth) are dropped, so both streams play forward.
// Returns (index in a, index in b), ascending.
std::vector<std::pair<std::size_t, std::size_t>> associate_by_timestamp(
    const std::vector<double>& a, const std::vector<double>& b, double tolerance_s);

// The smallest |a[i] - b[j]| over all pairs (infinity when either is empty): what an error
// reports when nothing was associated.
double closest_gap_s(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace drawerbench::camera
