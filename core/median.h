#pragma once

#include <vector>

namespace uwsfm {

// The median of `values` (not empty; of an even count, the upper of the middle two), found in
// linear time on the copy taken.
double Median(std::vector<double> values);

// The value at `fraction` (0..1) of the sorted values: the element at index fraction x count
// (the last for 1); 0 for none. Percentile(values, 0.5) is the median.
double Percentile(std::vector<double> values, double fraction);

}  // namespace uwsfm
