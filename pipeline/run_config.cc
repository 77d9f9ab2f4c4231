#include "pipeline/run_config.h"

#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/camera_models.h"
#include "core/error.h"

// Serializers for the value types the option structs hold.
namespace nlohmann {
template <>
struct adl_serializer<Eigen::Vector3d> {
  static void to_json(json& j, const Eigen::Vector3d& v) { j = {v.x(), v.y(), v.z()}; }
  static void from_json(const json& j, Eigen::Vector3d& v) {
    if (!j.is_array() || j.size() != 3) throw uwsfm::InputError("expected a list of 3 numbers");
    v = Eigen::Vector3d(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
  }
};
template <typename T>
struct adl_serializer<std::optional<T>> {
  static void to_json(json& j, const std::optional<T>& v) { j = v ? json(*v) : json(nullptr); }
  static void from_json(const json& j, std::optional<T>& v) {
    if (j.is_null()) v.reset();
    else v = j.get<T>();
  }
};
template <>
struct adl_serializer<std::filesystem::path> {
  static void to_json(json& j, const std::filesystem::path& v) { j = v.string(); }
  static void from_json(const json& j, std::filesystem::path& v) { v = j.get<std::string>(); }
};
}  // namespace nlohmann

namespace uwsfm {

// Enumerations by the names the command line uses.
void to_json(nlohmann::json& j, const CameraModelId& id) { j = std::string(CameraModelName(id)); }
void from_json(const nlohmann::json& j, CameraModelId& id) {
  const std::optional<CameraModelId> parsed = CameraModelIdFromName(j.get<std::string>());
  if (!parsed) throw InputError("unknown camera model '" + j.get<std::string>() + "' (" + SupportedCameraModelNames() + ")");
  id = *parsed;
}
void to_json(nlohmann::json& j, const PairingOptions::Mode& mode) {
  static const char* names[] = {"spatial", "sequential", "exhaustive", "file"};
  j = names[static_cast<int>(mode)];
}
void from_json(const nlohmann::json& j, PairingOptions::Mode& mode) { mode = PairingModeFromName(j.get<std::string>()); }
void to_json(nlohmann::json& j, const DescriptorMatchOptions::Method& method) {
  j = method == DescriptorMatchOptions::Method::kExact ? "exact" : "flann";
}
void from_json(const nlohmann::json& j, DescriptorMatchOptions::Method& method) {
  method = DescriptorMatchMethodFromName(j.get<std::string>());
}
void to_json(nlohmann::json& j, const LocalSolver& solver) { j = LocalSolverName(solver); }
void from_json(const nlohmann::json& j, LocalSolver& solver) { solver = ParseLocalSolver(j.get<std::string>()); }
void to_json(nlohmann::json& j, const BundleAdjustmentOptions::Loss& loss) {
  static const char* names[] = {"trivial", "huber", "cauchy"};
  j = names[static_cast<int>(loss)];
}
void from_json(const nlohmann::json& j, BundleAdjustmentOptions::Loss& loss) {
  const std::string name = j.get<std::string>();
  if (name == "trivial") loss = BundleAdjustmentOptions::Loss::kTrivial;
  else if (name == "huber") loss = BundleAdjustmentOptions::Loss::kHuber;
  else if (name == "cauchy") loss = BundleAdjustmentOptions::Loss::kCauchy;
  else throw InputError("unknown loss '" + name + "' (trivial, huber, cauchy)");
}
void to_json(nlohmann::json& j, const NavigationErrorModel::Kind& kind) {
  j = kind == NavigationErrorModel::Kind::kDrift ? "drift" : "independent";
}
void from_json(const nlohmann::json& j, NavigationErrorModel::Kind& kind) {
  const std::string name = j.get<std::string>();
  if (name == "drift") kind = NavigationErrorModel::Kind::kDrift;
  else if (name == "independent") kind = NavigationErrorModel::Kind::kIndependent;
  else throw InputError("unknown navigation error model '" + name + "' (drift, independent)");
}

// Every field but the workspace and the thread count, which come from the command line.
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(NavigationOptions, origin_lat_deg, origin_lon_deg)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(CameraPriorOptions, default_position_std_m, default_attitude_std_deg,
                                                altitude_std_fraction, min_altitude_std_m)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(PriorsOptions, navigation, camera_prior, image_times_path, from_exif,
                                                default_camera_model)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(NormalizeOptions, grid_cols, altitude_bins, target_mean, target_std,
                                                overwrite, skip_for_exif_gps)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SiftOptions, max_features, octave_layers, contrast_threshold,
                                                edge_threshold, sigma, upright, root_sift, domain_size_pooling,
                                                dsp_min_scale, dsp_max_scale, dsp_num_scales, grid_cols, grid_rows)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ExtractOptions, sift, use_normalized, mask_path, max_image_size,
                                                area_per_feature_px, max_chosen_size, overwrite)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(PairingOptions, mode, max_neighbours, radius_m, max_altitude_m, window,
                                                pairs_file)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(DescriptorMatchOptions, method, flann_trees, flann_checks, max_ratio,
                                                max_distance, cross_check)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TwoViewOptions, max_error_px, confidence, max_iterations, min_inliers,
                                                min_inlier_ratio, planar_inlier_ratio, min_parallax_deg)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(MatchOptions, pairing, descriptors, verification, cache_images,
                                                overwrite)
// Not max_error_rad: the mapper sets it from map.incremental.registration_max_error_px.
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(AbsolutePoseOptions, confidence, max_iterations, min_inliers,
                                                min_inlier_ratio)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(NavigationErrorModel, kind, knot_spacing_m, dvl_scale_std,
                                                dvl_heading_std_deg, white_std_m,
                                                random_walk_m_per_sqrt_m, correlation_length_m, min_images)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(BundleAdjustmentOptions, loss, loss_scale_px, use_pose_priors,
                                                navigation_error,
                                                use_altitude_priors, altitude_cone_deg, max_altitude_deviation,
                                                refine_focal_length, refine_principal_point, refine_extra_params,
                                                exif_focal_length_std, guessed_focal_length_std,
                                                refine_body_from_camera, rig_rotation_std_deg, rig_translation_std_m, refine_housing,
                                                reprojection_std_px,
                                                max_iterations, function_tolerance, initial_trust_region_radius,
                                                dense_below_images, iterative_from_images)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(PriorAlignmentOptions, min_images, min_extent_stds, max_line_ratio)
// Not max_error_rad: the mapper sets it from map.incremental.registration_max_error_px.
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(PlanePoseOptions, plane_max_distance_ratio, min_plane_inlier_ratio,
                                                min_matches, max_normal_angle_deg)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TrackCompletionOptions, max_reprojection_error_px, max_transitivity)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(IncrementalMapperOptions, min_initial_inliers, min_initial_angle_deg,
                                                initial_relaxations, absolute_pose, registration_max_error_px,
                                                min_inliers_with_prior, prior_agreement_stds,
                                                max_registration_trials, plane_bridge_min_inliers, plane_bridge,
                                                min_triangulation_angle_deg, create_max_angle_error_deg,
                                                max_reprojection_error_px, retriangulation_min_ratio,
                                                max_retriangulation_trials, two_view_tracks_below_shared,
                                                track_completion, local_ba_images, local_ba_max_iterations,
                                                local_ba_function_tolerance, global_ba_growth, bundle_adjustment,
                                                prior_alignment, max_models, min_model_images)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ClusteringOptions, max_cluster_images, overlap, min_edge_inliers,
                                                min_side_fraction)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(WeakAreaOptions, min_shared_fraction, min_matches,
                                                revisit_cluster_images, rounds, neighbourhood_growth,
                                                min_registered_fraction)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(PoseGraphOptions, rho_rel, rho_abs, rho_sm, loss_scale, outlier_threshold,
                                                max_iterations, function_tolerance,
                                                drift_estimate_function_tolerance)
// Not threads: the mapper's.
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(MergeOptions, max_reprojection_error_px, min_triangulation_angle_deg)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TrackSelectionOptions, above_observations, grid_cells,
                                                observations_per_cell, long_track)
// Not threads: the stage's.
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(RotationAveragingOptions, relative_rotation_std_deg, loss_scale_deg,
                                                outlier_threshold_deg, prior_disagreement_stds,
                                                min_prior_disagreement_deg, use_priors, max_iterations)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(GlobalPositioningOptions, bearing_std, loss_scale, max_iterations,
                                                function_tolerance, dense_below_cameras)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(GlobalResultCheck, min_registered_fraction,
                                                max_mean_reprojection_error_px, max_median_prior_offset_stds)
// Not max_error_rad: from max_error_px.
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(LateRegistrationOptions, below_observations, absolute_pose, max_error_px,
                                                min_inliers_with_prior, prior_agreement_stds)
// Not bundle_adjustment: the incremental mapper's (MapOptions).
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(GlobalMapperOptions, min_pair_inliers, rotation_averaging, positioning,
                                                positioning_tracks_per_image, initial_max_error_px, triangulation,
                                                two_view_tracks_below_shared,
                                                track_completion, ba_tracks, first_ba_on_selected_tracks, final_ba,
                                                final_ba_function_tolerance, late_registration,
                                                min_image_observations,
                                                check)
// The hierarchical mapper's local and global BA options are the incremental mapper's (MapOptions).
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(HierarchicalMapperOptions, clustering, local_solver, global, weak_areas,
                                                pose_graph, min_shared_points, min_shared_points_alone,
                                                few_constraints, cluster_function_tolerance, cluster_global_ba_growth,
                                                cluster_final_ba, merge, track_completion, late_registration,
                                                global_ba_function_tolerance, global_ba_initial_trust_region_radius,
                                                global_ba_tracks,
                                                ablation, ablation_max_error_px)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(MapOptions, mode, incremental, hierarchical, global, use_priors)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SourceViewOptions, max_sources, min_shared_points,
                                                min_triangulation_angle_deg, full_triangulation_angle_deg)
// Not threads: the stage's.
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(PatchMatchOptions, window_radius, window_step, iterations,
                                                coarsest_side, fine_iterations, min_propagated_gain, best_sources,
                                                max_cost, min_patch_std, seed)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(FusionOptions, min_consistent_views, max_depth_difference,
                                                max_normal_angle_deg)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(OrthomosaicOptions, cell_m, max_raster_side, blend_views, blend_band,
                                                feather_px, max_incidence_deg, band_cells)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(DenseOptions, max_image_size, fisheye_balance, sources, patch_match,
                                                fusion, depth_margin, min_plane_inliers, min_sparse_points, dem_cell_m,
                                                dem_min_points, orthomosaic, orthomosaic_options, run_max_images,
                                                overwrite)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(EvalOptions, models, ground_truth)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ReportOptions, png_width)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ExportOptions, formats, colmap_binary, fisheye_balance, dem_cell_m,
                                                orthomosaic_cell_m, max_raster_side)

namespace {

// Every key of `given` must exist in `reference` (the defaults) with a value of the same kind,
// so that a typo in a config file is an error, not a silently ignored option.
void CheckAgainstDefaults(const nlohmann::json& given, const nlohmann::json& reference, const std::string& source,
                          const std::string& key_path) {
  const auto fail = [&](const std::string& what) { throw InputError(source + ": " + key_path + ": " + what); };
  if (reference.is_null()) return;  // an optional value: checked by its parser
  if (reference.is_object()) {
    if (!given.is_object()) fail("expected an object of options");
    for (const auto& [key, value] : given.items()) {
      if (!reference.contains(key)) fail("unknown option '" + key + "'");
      CheckAgainstDefaults(value, reference[key], source, key_path.empty() ? key : key_path + "." + key);
    }
    return;
  }
  if (reference.is_number() && !given.is_number()) fail("expected a number");
  if (reference.is_number_integer() && given.is_number_float() &&
      given.get<double>() != std::floor(given.get<double>())) {
    fail("expected a whole number");
  }
  if (reference.is_boolean() && !given.is_boolean()) fail("expected true or false");
  if (reference.is_string() && !given.is_string()) fail("expected a string");
  if (reference.is_array() && !given.is_array()) fail("expected a list");
}

}  // namespace

RunConfig::RunConfig() { extract.use_normalized = true; }

const nlohmann::json& StageConfig(const nlohmann::json& config, std::string_view stage) {
  if (stage == "cluster") return config.at("map").at("hierarchical").at("clustering");
  return config.at(std::string(stage));
}

nlohmann::json RunConfigToJson(const RunConfig& config) {
  return {{"priors", config.priors}, {"normalize", config.normalize}, {"extract", config.extract},
          {"match", config.match},   {"map", config.map},             {"dense", config.dense}, {"eval", config.eval},
          {"report", config.report}, {"export", config.exports}};
}

RunConfig RunConfigFromJson(const nlohmann::json& json, const std::string& source) {
  RunConfig config;
  const nlohmann::json defaults = RunConfigToJson(config);
  CheckAgainstDefaults(json, defaults, source, "");
  try {
    nlohmann::json merged = defaults;
    merged.merge_patch(json);
    merged.at("priors").get_to(config.priors);
    merged.at("normalize").get_to(config.normalize);
    merged.at("extract").get_to(config.extract);
    merged.at("match").get_to(config.match);
    merged.at("map").get_to(config.map);
    merged.at("dense").get_to(config.dense);
    merged.at("eval").get_to(config.eval);
    merged.at("report").get_to(config.report);
    merged.at("export").get_to(config.exports);
  } catch (const InputError& error) {
    throw InputError(source + ": " + error.what());
  } catch (const nlohmann::json::exception& error) {
    throw InputError(source + ": " + error.what());
  }
  if (config.map.mode != "hierarchical" && config.map.mode != "incremental" && config.map.mode != "global") {
    throw InputError(source + ": map.mode: unknown mode '" + config.map.mode + "' (hierarchical, incremental, global)");
  }
  return config;
}

RunConfig ReadRunConfig(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot read the config file");
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& error) {
    throw InputError(path.string() + ": not valid JSON (" + error.what() + ")");
  }
  return RunConfigFromJson(json, path.string());
}

}  // namespace uwsfm
