// Presets modelled on the datasets of She et al. (JFR): clear and dense, mildly hazy, weakly
// textured under a strong light cone, turbid with murky patches, and a deep nodule field.

#include <map>

#include "core/error.h"
#include "sim/simulation.h"

namespace uwsfm::sim {
namespace {

struct Preset {
  std::string description;
  void (*apply)(SimulationOptions*);
};

const std::map<std::string, Preset>& Presets() {
  static const std::map<std::string, Preset> presets = {
      {"easy",
       {"clear water, rich texture, dense overlap (80% forward, 60% side), 4 lines of 30 m at 3 m altitude",
        [](SimulationOptions* o) {
          o->trajectory.side_overlap = 0.6;
          o->appearance.backscatter_per_m = 0.01;
        }}},
      {"medium",
       {"mild scatter, ripples and boulders, side overlap 40% with a weaker line, 5 lines of 35 m",
        [](SimulationOptions* o) {
          o->trajectory.tracks = 5;
          o->trajectory.track_length_m = 35;
          o->trajectory.side_overlap = 0.4;
          o->trajectory.weak_line = 3;  // lines 2 and 3 overlap by 15% only
          o->terrain.ripple_amplitude_m = 0.04;
          o->terrain.boulders_per_100m2 = 2.0;
          o->appearance.backscatter_per_m = 0.04;
          o->navigation.heading_bias_deg = 2.0;
        }}},
      {"featureless",
       {"clear water, weak texture with 40% nearly featureless mud, strong light-cone borders",
        [](SimulationOptions* o) {
          o->terrain.texture_contrast = 0.18;
          o->terrain.small_features_per_m2 = 3.0;
          o->terrain.featureless_fraction = 0.4;
          o->appearance.light_cone_half_angle_deg = 38;
          o->appearance.light_cone_softness_deg = 6;
          o->appearance.vignetting = 0.5;
        }}},
      {"turbid",
       {"strong scattering, murky patches where almost nothing matches, 4 lines of 30 m at 2.5 m altitude",
        [](SimulationOptions* o) {
          o->trajectory.altitude_m = 2.5;
          o->appearance.exposure_altitude_m = 2.5;
          o->appearance.attenuation_per_m = Eigen::Vector3d(0.55, 0.2, 0.22);
          o->appearance.backscatter_per_m = 0.12;
          o->appearance.murky_patches_per_1000m2 = 1.5;
          o->appearance.murky_patch_radius_m = 4.0;
          o->appearance.murky_backscatter_per_m = 0.5;
          o->appearance.noise_dn = 2.5;
        }}},
      {"nodules",
       {"4,100 m deep nodule field: strong scattering, uneven light, 8 long lines of 60 m, poor side overlap (25%)",
        [](SimulationOptions* o) {
          o->seafloor_depth_m = 4100;
          o->origin_lat_deg = -7.1;
          o->origin_lon_deg = -88.45;
          o->trajectory.tracks = 8;
          o->trajectory.track_length_m = 60;
          o->trajectory.side_overlap = 0.25;
          o->trajectory.altitude_m = 4.0;
          o->appearance.exposure_altitude_m = 4.0;
          o->terrain.nodules_per_m2 = 12;
          o->terrain.sediment_rgb = Eigen::Vector3d(0.52, 0.47, 0.36);
          o->terrain.relief_amplitude_m = 0.1;
          o->terrain.boulders_per_100m2 = 0.0;
          o->appearance.backscatter_per_m = 0.08;
          o->appearance.light_in_camera_m = Eigen::Vector3d(0.5, -0.9, 0.0);
          o->appearance.light_cone_half_angle_deg = 42;
          o->navigation.usbl_interval_s = 90;
          o->navigation.usbl_noise_m = 3.0;
          o->navigation.heading_bias_deg = 2.5;
        }}},
  };
  return presets;
}

}  // namespace

std::vector<std::string> PresetNames() {
  std::vector<std::string> names;
  for (const auto& [name, preset] : Presets()) names.push_back(name);
  return names;
}

std::string DescribePreset(const std::string& name) { return Presets().at(name).description; }

SimulationOptions PresetOptions(const std::string& name) {
  const auto it = Presets().find(name);
  if (it == Presets().end()) {
    std::string known;
    for (const std::string& preset : PresetNames()) known += (known.empty() ? "" : ", ") + preset;
    throw InputError("unknown preset '" + name + "' (known: " + known + ")");
  }
  SimulationOptions options;
  options.preset = name;
  it->second.apply(&options);
  return options;
}

}  // namespace uwsfm::sim
