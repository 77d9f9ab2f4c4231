#include "core/median.h"

#include <algorithm>

namespace uwsfm {

double Median(std::vector<double> values) {
  const auto middle = values.begin() + values.size() / 2;
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

}  // namespace uwsfm
