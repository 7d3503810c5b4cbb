#pragma once
// Small text helpers for messages and reports.

#include <string>

namespace drawerbench {

// `value` in fixed-point notation with `decimals` digits after the point: fixed(0.0154, 3) is
// "0.015". Messages that name a measured value use it, so they read the same everywhere.
std::string fixed(double value, int decimals);

}  // namespace drawerbench
