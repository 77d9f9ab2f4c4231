#include "sim/navigation_error.h"

#include <cmath>

#include "core/angles.h"
#include "core/error.h"
#include "sim/noise.h"

namespace uwsfm::sim {

std::vector<std::string> NavigationPresetNames() { return {"fused", "random-walk", "dvl-scale", "usbl-fixes"}; }

void ApplyNavigationPreset(const std::string& name, NavigationErrorOptions* options) {
  const auto pure_random_walk = [&] {
    options->heading_bias_deg = 0;
    options->velocity_scale_error = 0;
    options->velocity_noise_mps = 0;
    options->random_walk_m_per_sqrt_m = 0.02;
    options->usbl_interval_s = 0;
    options->usbl_noise_m = 0.05;  // launched from a surveyed position
  };
  if (name == "fused") return;
  if (name == "random-walk") {
    pure_random_walk();
  } else if (name == "dvl-scale") {
    options->heading_bias_deg = 0.5;
    options->velocity_scale_error = 0.02;
    options->usbl_interval_s = 0;
  } else if (name == "usbl-fixes") {
    pure_random_walk();
    options->random_walk_m_per_sqrt_m = 0.05;
    options->usbl_interval_s = 60;
    options->usbl_noise_m = 0.1;
    options->usbl_gain = 1.0;
  } else {
    std::string known;
    for (const std::string& preset : NavigationPresetNames()) known += (known.empty() ? "" : ", ") + preset;
    throw InputError("unknown navigation preset '" + name + "' (known: " + known + ")");
  }
}

std::vector<NavRecord> SimulateNavigation(const std::vector<TrajectoryPoint>& truth,
                                          const NavigationErrorOptions& options, std::uint64_t seed) {
  std::vector<NavRecord> records;
  records.reserve(truth.size());
  const auto normal = [&](std::int64_t index, std::int64_t channel) {
    return HashToNormal(Hash(seed, index, channel));
  };
  const double heading_bias = options.heading_bias_deg * kDegToRad;
  const Eigen::Rotation2Dd bias_rotation(-heading_bias);  // clockwise heading bias turns ENU vectors the other way
  const double roll_bias = options.roll_pitch_bias_deg * normal(-1, 0);
  const double pitch_bias = options.roll_pitch_bias_deg * normal(-1, 1);
  const double drift_per_m = std::hypot(heading_bias, options.velocity_scale_error);

  Eigen::Vector2d estimate = truth.empty() ? Eigen::Vector2d::Zero() : Eigen::Vector2d(truth[0].world_from_body.translation.head<2>());
  double last_fix_time = -1e300;
  double distance_since_fix = 0;
  double fix_std = options.usbl_noise_m;  // the filter's uncertainty after a fix
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const TrajectoryPoint& point = truth[i];
    const Eigen::Vector3d true_position = point.world_from_body.translation;
    if (i > 0) {
      // Dead reckoning of the true displacement through the biased, scaled DVL.
      const Eigen::Vector2d step = true_position.head<2>() - truth[i - 1].world_from_body.translation.head<2>();
      estimate += (1.0 + options.velocity_scale_error) * (bias_rotation * step) +
                  options.velocity_noise_mps * Eigen::Vector2d(normal(i, 0), normal(i, 1)) +
                  options.random_walk_m_per_sqrt_m * std::sqrt(step.norm()) * Eigen::Vector2d(normal(i, 9), normal(i, 10));
      distance_since_fix += step.norm();
    }
    const bool fix_now = i == 0 || (options.usbl_interval_s > 0 && point.time_s - last_fix_time >= options.usbl_interval_s);
    NavRecord record;
    if (fix_now) {
      const Eigen::Vector2d fix = true_position.head<2>() + options.usbl_noise_m * Eigen::Vector2d(normal(i, 2), normal(i, 3));
      estimate += options.usbl_gain * (fix - estimate);
      last_fix_time = point.time_s;
      distance_since_fix = 0;
      fix_std = options.usbl_noise_m * std::sqrt(options.usbl_gain);
      record.fix = options.usbl_gain >= 1.0;
    }
    record.time_s = point.time_s;
    record.position_world = Eigen::Vector3d(estimate.x(), estimate.y(), true_position.z() + options.depth_noise_m * normal(i, 4));
    const Eigen::Vector3d ypr = YawPitchRollFromWorldFromBody(point.world_from_body.rotation.toRotationMatrix());
    record.yaw_pitch_roll_deg = Eigen::Vector3d(
        ypr[0] + options.heading_bias_deg + options.attitude_noise_deg * normal(i, 5),
        ypr[1] + pitch_bias + options.attitude_noise_deg * normal(i, 6),
        ypr[2] + roll_bias + options.attitude_noise_deg * normal(i, 7));
    record.altitude_m = point.altitude_m + options.altitude_noise_m * normal(i, 8);
    const double walk = options.random_walk_m_per_sqrt_m;
    const double horizontal_std = std::sqrt(fix_std * fix_std + std::pow(drift_per_m * distance_since_fix, 2) +
                                            walk * walk * distance_since_fix);
    record.position_std_m = Eigen::Vector3d(horizontal_std, horizontal_std, std::max(options.depth_noise_m, 0.01));
    const double attitude_std = std::hypot(options.attitude_noise_deg, options.roll_pitch_bias_deg);
    record.attitude_std_deg = Eigen::Vector3d(std::hypot(options.attitude_noise_deg, options.heading_bias_deg),
                                              attitude_std, attitude_std);
    records.push_back(record);
  }
  return records;
}

}  // namespace uwsfm::sim
