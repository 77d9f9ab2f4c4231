#pragma once

#include <vector>

namespace uwsfm {

// The median of `values` (not empty; of an even count, the upper of the middle two), found in
// linear time on the copy taken.
double Median(std::vector<double> values);

}  // namespace uwsfm
