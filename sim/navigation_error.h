#pragma once

#include <cstdint>
#include <vector>

#include "io/navigation.h"
#include "sim/trajectory.h"

namespace uwsfm::sim {

// What an AUV's navigation filter outputs: DVL dead reckoning (heading bias, velocity scale
// error, velocity noise) whose drift grows with distance, pulled back by sparse USBL fixes with
// metre-level noise; an accurate pressure depth; attitude with noise and a small bias.
// Globally reasonable, locally wrong.
struct NavigationErrorOptions {
  double heading_bias_deg = 1.5;       // DVL/compass misalignment
  double velocity_scale_error = 0.01;  // relative
  double velocity_noise_mps = 0.005;   // per trigger interval
  double usbl_interval_s = 40.0;       // a fix every this many seconds
  double usbl_noise_m = 1.0;           // horizontal std of a fix
  double usbl_gain = 0.6;              // how far a fix pulls the estimate towards itself
  double depth_noise_m = 0.02;
  double attitude_noise_deg = 0.2;     // per image
  double roll_pitch_bias_deg = 0.3;
  double altitude_noise_m = 0.05;
};

// Navigation records (ENU position, attitude, altitude, time, std) for the true trajectory. The
// std columns state the error scale: the fix noise combined with the drift accumulated since
// the last fix. Image names are filled in by the caller.
std::vector<NavRecord> SimulateNavigation(const std::vector<TrajectoryPoint>& truth,
                                          const NavigationErrorOptions& options, std::uint64_t seed);

}  // namespace uwsfm::sim
