#pragma once

#include <vector>

namespace drawerbench {

// The p-quantile (p in 0..1) with linear interpolation between the two nearest ranks (p = 0.5:
// the median, the mean of the middle two for an even count); 0 for no values.
double percentile(std::vector<double> values, double p);

}  // namespace drawerbench
