#pragma once

#include <cstdint>

#include <Eigen/Core>

namespace uwsfm {

// A perceptually ordered colour ramp (viridis, by 5 stops) for heights, errors and counts:
// t in [0, 1] (clamped) -> 8-bit RGB.
Eigen::Matrix<std::uint8_t, 3, 1> RampColor(double t);

}  // namespace uwsfm
