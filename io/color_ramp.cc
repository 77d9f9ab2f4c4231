#include "io/color_ramp.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace uwsfm {

Eigen::Matrix<std::uint8_t, 3, 1> RampColor(double t) {
  static constexpr std::array<std::array<double, 3>, 5> kStops{
      {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}}};
  const double x = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * (kStops.size() - 1);
  const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(x), kStops.size() - 2);
  const double f = x - i;
  Eigen::Matrix<std::uint8_t, 3, 1> color;
  for (int c = 0; c < 3; ++c) {
    color[c] = static_cast<std::uint8_t>(std::lround(kStops[i][c] + f * (kStops[i + 1][c] - kStops[i][c])));
  }
  return color;
}

}  // namespace uwsfm
