#pragma once

#include <cstdint>
#include <string>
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
  double random_walk_m_per_sqrt_m = 0.0;  // horizontal random walk per axis, std per sqrt(metre) travelled
  double usbl_interval_s = 40.0;       // a fix every this many seconds; <= 0: only the launch fix
  double usbl_noise_m = 1.0;           // horizontal std of a fix
  double usbl_gain = 0.6;              // how far a fix pulls the estimate towards itself; 1: a reset,
                                       // and the record is marked as a fix (nav.csv's `fix` column)
  double depth_noise_m = 0.02;
  double attitude_noise_deg = 0.2;     // per image
  double roll_pitch_bias_deg = 0.3;
  double altitude_noise_m = 0.05;
};

// Named navigation error models (`uwsfm simulate --navigation NAME`) applied over `options`:
// `fused` (the defaults above: DVL dead reckoning pulled back by USBL), `random-walk` (a pure
// random walk of 0.02 m per sqrt(m) from a launch at a surveyed position (5 cm), no biases, no
// fixes), `dvl-scale`
// (dead reckoning with a 2% velocity scale error and a 0.5 degree heading bias, no fixes),
// `usbl-fixes` (a random walk of 0.05 m per sqrt(m) reset by USBL fixes of 0.1 m every 60 s,
// marked in nav.csv).
// Throws InputError for an unknown name.
void ApplyNavigationPreset(const std::string& name, NavigationErrorOptions* options);
std::vector<std::string> NavigationPresetNames();

// Navigation records (ENU position, attitude, altitude, time, std) for the true trajectory. The
// std columns state the error scale: the fix noise combined with the drift accumulated since
// the last fix. Image names are filled in by the caller.
std::vector<NavRecord> SimulateNavigation(const std::vector<TrajectoryPoint>& truth,
                                          const NavigationErrorOptions& options, std::uint64_t seed);

}  // namespace uwsfm::sim
