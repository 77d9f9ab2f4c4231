#include "sim/options_json.h"

#include <algorithm>

#include "core/error.h"

namespace nlohmann {

template <>
struct adl_serializer<Eigen::Vector3d> {
  static void to_json(json& j, const Eigen::Vector3d& v) { j = json::array({v.x(), v.y(), v.z()}); }
  static void from_json(const json& j, Eigen::Vector3d& v) {
    if (!j.is_array() || j.size() != 3) throw std::invalid_argument("expected a list of 3 numbers");
    v = Eigen::Vector3d(j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>());
  }
};

template <>
struct adl_serializer<uwsfm::Rigid3d> {
  static void to_json(json& j, const uwsfm::Rigid3d& t) {
    const Eigen::Quaterniond& q = t.rotation;
    j = json{{"rotation_wxyz", {q.w(), q.x(), q.y(), q.z()}}, {"translation_m", t.translation}};
  }
  static void from_json(const json& j, uwsfm::Rigid3d& t) {
    const auto q = j.at("rotation_wxyz").get<std::vector<double>>();
    if (q.size() != 4) throw std::invalid_argument("rotation_wxyz needs 4 numbers");
    t = uwsfm::Rigid3d(Eigen::Quaterniond(q[0], q[1], q[2], q[3]), j.at("translation_m").get<Eigen::Vector3d>());
  }
};

// Every key written; a key left out keeps the housing's default (a sim.json of an older version
// has no housing: NONE).
template <>
struct adl_serializer<uwsfm::PortHousing> {
  static void to_json(json& j, const uwsfm::PortHousing& h) {
    j = json{{"type", std::string(uwsfm::PortTypeName(h.type))},
             {"interface_normal", h.interface_normal},
             {"interface_distance", h.interface_distance},
             {"dome_centre", h.dome_centre},
             {"dome_radius", h.dome_radius},
             {"glass_thickness", h.glass_thickness},
             {"n_air", h.indices.air},
             {"n_glass", h.indices.glass},
             {"n_water", h.indices.water}};
  }
  static void from_json(const json& j, uwsfm::PortHousing& h) {
    const std::string type = j.value("type", std::string(uwsfm::PortTypeName(h.type)));
    const std::optional<uwsfm::PortType> parsed = uwsfm::PortTypeFromName(type);
    if (!parsed) throw std::invalid_argument("housing.type '" + type + "' is not NONE, FLAT_PORT or DOME_PORT");
    h.type = *parsed;
    if (j.contains("interface_normal")) h.interface_normal = j.at("interface_normal").get<Eigen::Vector3d>();
    if (j.contains("dome_centre")) h.dome_centre = j.at("dome_centre").get<Eigen::Vector3d>();
    h.interface_distance = j.value("interface_distance", h.interface_distance);
    h.dome_radius = j.value("dome_radius", h.dome_radius);
    h.glass_thickness = j.value("glass_thickness", h.glass_thickness);
    h.indices.air = j.value("n_air", h.indices.air);
    h.indices.glass = j.value("n_glass", h.indices.glass);
    h.indices.water = j.value("n_water", h.indices.water);
  }
};

template <>
struct adl_serializer<uwsfm::CalibrationBoard> {
  static void to_json(json& j, const uwsfm::CalibrationBoard& b) {
    j = json{{"type", std::string(uwsfm::BoardTypeName(b.type))},
             {"inner_columns", b.inner_columns},
             {"inner_rows", b.inner_rows},
             {"square_m", b.square_m},
             {"marker_m", b.marker_m},
             {"dictionary", b.dictionary}};
  }
  static void from_json(const json& j, uwsfm::CalibrationBoard& b) {
    const std::string type = j.value("type", std::string(uwsfm::BoardTypeName(b.type)));
    const std::optional<uwsfm::BoardType> parsed = uwsfm::BoardTypeFromName(type);
    if (!parsed) throw std::invalid_argument("calibration_board.type '" + type + "' is not chessboard or charuco");
    b.type = *parsed;
    b.inner_columns = j.value("inner_columns", b.inner_columns);
    b.inner_rows = j.value("inner_rows", b.inner_rows);
    b.square_m = j.value("square_m", b.square_m);
    b.marker_m = j.value("marker_m", b.marker_m);
    b.dictionary = j.value("dictionary", b.dictionary);
  }
};

}  // namespace nlohmann

namespace uwsfm::sim {

NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TerrainOptions, relief_amplitude_m, relief_wavelength_m, slope_deg,
                                                slope_azimuth_deg, ripple_amplitude_m, ripple_wavelength_m,
                                                ripple_azimuth_deg, boulders_per_100m2, nodules_per_m2,
                                                texture_contrast, small_features_per_m2, featureless_fraction,
                                                sediment_rgb, grid_resolution_m)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TrajectoryOptions, tracks, track_length_m, altitude_m, speed_mps,
                                                forward_overlap, side_overlap, weak_line, weak_line_side_overlap, heading_deg, turns, cross_track,
                                                attitude_oscillation_deg, yaw_oscillation_deg)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(AppearanceOptions, attenuation_per_m, backscatter_per_m,
                                                backscatter_rgb, light_in_camera_m, light_cone_half_angle_deg,
                                                light_cone_softness_deg, vignetting, noise_dn, exposure_altitude_m,
                                                murky_patches_per_1000m2, murky_patch_radius_m,
                                                murky_backscatter_per_m)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(NavigationErrorOptions, heading_bias_deg, velocity_scale_error,
                                                velocity_noise_mps, random_walk_m_per_sqrt_m, usbl_interval_s, usbl_noise_m, usbl_gain,
                                                depth_noise_m, attitude_noise_deg, roll_pitch_bias_deg,
                                                altitude_noise_m)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(GeometryOnlyOptions, points_per_image, detection_rate, pixel_noise,
                                                outlier_fraction, weak_image_fraction, weak_detection_rate,
                                                min_matches, true_geometry, max_epipolar_error_deg)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SimulationOptions, preset, seed, width, height, horizontal_fov_deg,
                                                approximate_images, square_area, geometry_only, jpeg, jpeg_quality,
                                                seafloor_depth_m, origin_lat_deg, origin_lon_deg, body_from_camera,
                                                housing, calibration_boards, calibration_board, terrain, trajectory, appearance,
                                                navigation, geometry)

nlohmann::json ToJson(const SimulationOptions& options) {
  // The thread count is left out on purpose: results do not depend on it.
  return options;
}

SimulationOptions FromJson(const nlohmann::json& json) { return json.get<SimulationOptions>(); }

std::vector<std::string> PresetParameters(const std::string& preset) {
  SimulationOptions defaults;
  defaults.preset = preset;
  const nlohmann::json base = ToJson(defaults), chosen = ToJson(PresetOptions(preset));
  const nlohmann::json flat_base = base.flatten(), flat_chosen = chosen.flatten();
  std::vector<std::string> parameters;
  for (const auto& [path, value] : flat_chosen.items()) {
    if (flat_base.contains(path) && flat_base.at(path) == value) continue;
    // An array flattens to one entry per element: report the whole array, once.
    nlohmann::json::json_pointer pointer(path);
    if (!chosen.at(pointer.parent_pointer()).is_object()) pointer = pointer.parent_pointer();
    std::string key = pointer.to_string().substr(1);
    std::replace(key.begin(), key.end(), '/', '.');
    const std::string entry = key + "=" + chosen.at(pointer).dump();
    if (parameters.empty() || parameters.back() != entry) parameters.push_back(entry);
  }
  return parameters;
}

void ApplyOverride(const std::string& assignment, SimulationOptions* options) {
  const std::size_t equals = assignment.find('=');
  if (equals == std::string::npos) throw InputError("--set " + assignment + ": expected section.key=value");
  const std::string key = assignment.substr(0, equals), text = assignment.substr(equals + 1);
  std::string path = "/" + key;
  std::replace(path.begin(), path.end(), '.', '/');
  nlohmann::json json = ToJson(*options);
  const nlohmann::json::json_pointer pointer(path);
  if (!json.contains(pointer) || json.at(pointer).is_object()) {
    throw InputError("--set " + key + ": unknown parameter (sim.json lists them all)");
  }
  nlohmann::json value = nlohmann::json::parse(text, nullptr, false);
  if (value.is_discarded()) value = text;  // a bare word: a string
  const nlohmann::json& old = json.at(pointer);
  if (old.type() != value.type() && !(old.is_number() && value.is_number())) {
    throw InputError("--set " + key + ": expected a value like " + old.dump() + ", got " + text);
  }
  json[pointer] = value;
  try {
    *options = FromJson(json);
  } catch (const std::exception& error) {
    throw InputError("--set " + key + ": " + error.what());
  }
}

}  // namespace uwsfm::sim
