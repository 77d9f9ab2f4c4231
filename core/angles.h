#pragma once

#include <numbers>

namespace uwsfm {

// Degrees are what users write (navigation, options, reports); radians are what the maths takes.
inline constexpr double kDegToRad = std::numbers::pi / 180.0;
inline constexpr double kRadToDeg = 180.0 / std::numbers::pi;

}  // namespace uwsfm
