#include "mapper/map_stage.h"

#include <fstream>
#include <sstream>

#include <cblas.h>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/logging.h"
#include "core/thread_pool.h"
#include "io/atomic_file.h"
#include "io/calibration.h"
#include "io/colmap_model.h"
#include "io/database.h"
#include "mapper/incremental_models.h"

namespace uwsfm {
namespace {

nlohmann::json RigJson(const RigExtrinsic& rig) {
  const Eigen::Quaterniond& q = rig.refined.rotation;
  const Eigen::Vector3d& t = rig.refined.translation;
  return {{"rotation", {q.w(), q.x(), q.y(), q.z()}}, {"translation", {t.x(), t.y(), t.z()}}};
}

// sparse/interpolated.csv: images without a pose from vision, never part of the COLMAP model.
std::string InterpolatedCsv(const std::vector<InterpolatedPose>& poses) {
  std::ostringstream csv;
  csv.precision(17);
  csv << "image,qw,qx,qy,qz,tx,ty,tz,reason\n";
  for (const InterpolatedPose& pose : poses) {
    const Eigen::Quaterniond& q = pose.cam_from_world.rotation;
    const Eigen::Vector3d& t = pose.cam_from_world.translation;
    csv << pose.name << "," << q.w() << "," << q.x() << "," << q.y() << "," << q.z() << "," << t.x() << "," << t.y()
        << "," << t.z() << ",\"" << pose.reason << "\"\n";
  }
  return csv.str();
}

// The drift model the global BA took the priors under (null: independent priors).
nlohmann::json DriftJson(const HierarchicalMapperReport& report) {
  if (!report.global_ba_drift) return nullptr;
  const DriftParameters& drift = *report.global_ba_drift;
  const auto finite = [](double value) { return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json("infinite"); };
  return {{"white_std_m", drift.white_std_m},
          {"random_walk_m_per_sqrt_m", drift.random_walk_m_per_sqrt_m},
          {"correlation_length_m", finite(drift.correlation_length_m)},
          {"estimated", drift.estimated},
          {"images", drift.images},
          {"jumps", report.navigation_jumps},
          {"dvl_scale_error", report.dvl_scale_error},
          {"dvl_heading_bias_deg", report.dvl_heading_bias_deg},
          {"altimeter_std_m", report.global_ba_altimeter_std_m ? nlohmann::json(*report.global_ba_altimeter_std_m) : nullptr}};
}

nlohmann::json HierarchicalJson(const HierarchicalMapperReport& report, const std::map<image_t, std::string>& names) {
  const auto named = [&](const std::vector<image_t>& image_ids) {
    nlohmann::json list = nlohmann::json::array();
    for (const image_t image_id : image_ids) list.push_back(names.at(image_id));
    return list;
  };
  nlohmann::json rounds = nlohmann::json::array();
  for (const RevisitRound& round : report.rounds) {
    nlohmann::json areas = nlohmann::json::array();
    for (const std::vector<image_t>& area : round.weak_areas) areas.push_back(named(area));
    nlohmann::json histogram = nlohmann::json::object();
    for (const auto& [edges, images] : round.constraints_histogram) histogram[std::to_string(edges)] = images;
    rounds.push_back({{"clusters", round.clusters},
                      {"weak_pairs", round.weak_pairs},
                      {"unregistered", round.unregistered},
                      {"few_constraints", round.few_constraints},
                      {"constraints_histogram", histogram},
                      {"weak_areas", areas},
                      {"unregistered_images", named(round.unregistered_images)}});
  }
  nlohmann::json clusters = nlohmann::json::array();
  for (std::size_t i = 0; i < report.clusters.size(); ++i) {
    nlohmann::json cluster = {{"round", report.cluster_rounds[i]}, {"solver", report.cluster_solvers[i]}};
    if (!report.cluster_fallbacks[i].empty()) cluster["fallback"] = report.cluster_fallbacks[i];
    cluster["images"] = named(report.clusters[i]);
    clusters.push_back(std::move(cluster));
  }
  // How many sub-models each solver made, and how many global results fell back.
  nlohmann::json solvers = nlohmann::json::object();
  std::size_t fallbacks = 0;
  for (std::size_t i = 0; i < report.clusters.size(); ++i) {
    if (!report.cluster_solvers[i].empty()) solvers[report.cluster_solvers[i]] = solvers.value(report.cluster_solvers[i], 0) + 1;
    fallbacks += !report.cluster_fallbacks[i].empty();
  }
  // The pose graph's: the last assessment's edges are its relative edges.
  const nlohmann::json constraints = rounds.empty() ? nlohmann::json::object() : rounds.back()["constraints_histogram"];
  nlohmann::json ablation = nlohmann::json::array();
  for (const AblationRow& row : report.ablation) {
    ablation.push_back({{"method", row.method},
                        {"registered", row.registered},
                        {"points", row.points},
                        {"mean_track_length", row.mean_track_length},
                        {"mean_reprojection_error_px", row.mean_reprojection_error_px},
                        {"mean_reprojection_error_all_px", row.mean_reprojection_error_all_px},
                        {"dropped_fraction", row.dropped_fraction}});
  }
  return {{"clusters", report.clusters.size()},
          {"local_solvers", solvers},
          {"global_fallbacks", fallbacks},
          {"cluster_images", clusters},
          {"ablation", ablation},
          {"failed_clusters", report.failed_clusters},
          {"retried_jobs", report.retried_jobs},
          {"rounds", rounds},
          {"pose_graph",
           {{"vertices", report.pose_graph.vertices},
            {"relative_edges", report.pose_graph.relative_edges},
            {"rejected_edges", report.pose_graph.rejected_edges},
            {"smooth_motion_terms", report.pose_graph.smooth_motion_terms},
            {"isolated", report.pose_graph.isolated.size()},
            {"iterations", report.pose_graph.iterations},
            {"seconds", report.pose_graph.seconds}}},
          {"track_completion",
           {{"completed_observations", report.track_completion.completed},
            {"merged_points", report.track_completion.merged}}},
          {"registered_again", report.registered_again},
          {"navigation_drift", DriftJson(report)},
          {"constraints_histogram", constraints},
          {"interpolated", report.interpolated.size()}};
}

nlohmann::json GlobalJson(const GlobalMapperReport& report) {
  return {{"passed", report.passed},
          {"failure", report.failure},
          {"connected", report.connected},
          {"pairs", report.pairs},
          {"tracks", report.tracks},
          {"positioning_tracks", report.positioning_tracks},
          {"completed_observations", report.completed_observations},
          {"registered_again", report.registered_again},
          {"median_prior_offset_stds", report.median_prior_offset_stds},
          {"rotation_averaging",
           {{"vertices", report.rotations.vertices},
            {"edges", report.rotations.edges},
            {"rejected_by_priors", report.rotations.rejected_by_priors.size()},
            {"outliers", report.rotations.outliers.size()},
            {"unreached", report.rotations.unreached}}},
          {"global_positioning",
           {{"cameras", report.positioning.cameras},
            {"points", report.positioning.points},
            {"observations", report.positioning.observations}}}};
}

// The first round's jobs, as `uwsfm cluster` (or map --emit-jobs) listed them in clusters.json:
// later folders are revisit jobs of an earlier --collect.
std::size_t EmittedJobs(const Workspace& workspace) {
  const std::filesystem::path path = workspace.Reports() / "clusters.json";
  std::ifstream file(path);
  const nlohmann::json json = nlohmann::json::parse(file, nullptr, false);
  if (!file || json.is_discarded() || !json.contains("jobs") || json["jobs"].empty()) {
    throw InputError(path.string() + ": no cluster jobs to collect (run `uwsfm map --emit-jobs` first)");
  }
  return json["jobs"].size();
}

}  // namespace

ClusterJobContext PrepareClusterJobs(const MapOptions& options, Database::Access access) {
  const Workspace& workspace = options.workspace;
  if (options.mode != "hierarchical" && options.mode != "incremental" && options.mode != "global") {
    throw InputError("map --mode " + options.mode + ": unknown (hierarchical, incremental or global)");
  }
  if (!std::filesystem::exists(workspace.Database())) {
    throw InputError(workspace.Database().string() + ": no database (run extract and match first)");
  }
  // The sparse Cholesky factorizations of the adjustments and the pose graph run on BLAS, on
  // one thread: the stage's threads are Ceres' and the cluster pool's, and BLAS threads beside
  // them spin for work (sched_yield) on the cores those need. On 2 cores, one BLAS thread made
  // a 988-image map 10% faster, its global BA included (benchmarks/RESULTS.md). Set here so that
  // the result does not depend on what ran before in the process.
  openblas_set_num_threads(1);
  ClusterJobContext context;
  context.database = std::make_unique<Database>(workspace.Database().string(), access);
  const Database& database = *context.database;
  if (options.use_priors) context.priors = database.ReadAllPosePriors();
  for (const DatabaseImage& image : database.ReadAllImages()) context.names[image.image_id] = image.name;

  // Cameras without a calibration (no camera.yaml: the focal length from EXIF or guessed) have
  // their focal length and distortion refined, in every bundle adjustment.
  context.incremental = options.incremental;
  for (const Camera& camera : database.ReadAllCameras()) {
    if (!std::filesystem::exists(workspace.CameraYaml()) || !camera.has_prior_focal_length) {
      context.uncalibrated.push_back(camera.camera_id);
      context.incremental.bundle_adjustment.focal_length_priors[camera.camera_id] = {camera.MeanFocalLength(),
                                                                                    camera.has_prior_focal_length};
    }
  }
  if (!context.uncalibrated.empty()) {
    context.incremental.bundle_adjustment.refine_focal_length = true;
    context.incremental.bundle_adjustment.refine_extra_params = true;
  }
  // A port is refined in the final adjustments only (the global BA, the global solve), where the
  // whole survey's spread of distances constrains it.
  const bool refine_housing = context.incremental.bundle_adjustment.refine_housing;
  context.incremental.bundle_adjustment.refine_housing = false;
  context.hierarchical = options.hierarchical;
  context.hierarchical.local = context.incremental;
  context.hierarchical.global_ba = context.incremental.bundle_adjustment;
  context.hierarchical.global_ba.refine_housing = refine_housing;
  context.hierarchical.global.bundle_adjustment = context.incremental.bundle_adjustment;
  if (context.hierarchical.local_solver == LocalSolver::kGlobal && PositionFixesOnly(context.priors)) {
    // The global solver's rotations are anchored by the attitude priors (RunGlobalMapper).
    spdlog::info("map: position fixes without attitude (EXIF GPS): the clusters by the incremental solver");
    context.hierarchical.local_solver = LocalSolver::kIncremental;
  }
  context.hierarchical.threads = options.threads;
  context.global = options.global;
  context.global.bundle_adjustment = context.incremental.bundle_adjustment;
  context.global.bundle_adjustment.refine_housing = refine_housing;
  context.global.threads = options.threads;
  return context;
}

LocalSfmSummary RunLocalSfm(const MapOptions& options, const std::filesystem::path& job) {
  // A batch job, maybe on another host than the database's disk: read-only, no WAL.
  const ClusterJobContext context = PrepareClusterJobs(options, Database::Access::kReadOnly);
  const std::vector<image_t> images = ReadClusterJobImages(job, context.names);
  const std::unique_ptr<Reconstruction> model = RunClusterJob(context.Inputs(), ClusterJobKind::kCluster, images, job);
  return {images.size(), model->NumRegisteredImages(), model->Points3D().size()};
}

MapSummary RunMap(const MapOptions& options, ClusterJobRunner* runner) {
  const Workspace& workspace = options.workspace;
  const ClusterJobContext context = PrepareClusterJobs(options);
  const Database& database = *context.database;
  const std::map<image_t, PosePrior>& priors = context.priors;
  std::optional<RigExtrinsic> rig;
  if (options.incremental.bundle_adjustment.refine_body_from_camera && !priors.empty()) {
    if (!std::filesystem::exists(workspace.RigYaml())) {
      throw InputError(workspace.RigYaml().string() + ": needed to refine body_from_camera, but missing");
    }
    const Rigid3d nominal = ReadRigYaml(workspace.RigYaml().string());
    rig = RigExtrinsic{nominal, nominal};
  }
  const IncrementalMapperOptions& incremental = context.incremental;
  const std::vector<camera_t>& uncalibrated = context.uncalibrated;
  if (!uncalibrated.empty()) {
    spdlog::warn("map: {} camera(s) without calibration: focal length and distortion refined by bundle adjustment, "
                 "the result written to {}", uncalibrated.size(), workspace.root.string() + "/camera.refined.yaml");
  }

  MapSummary summary;
  summary.mode = options.mode;
  if (summary.mode != "incremental" && priors.empty()) {
    // Sub-models without navigation each have a frame and scale of their own, which the pose
    // graph cannot join, and the global solver takes its frame and scale from the priors; the
    // incremental mapper builds one model up to a similarity.
    spdlog::warn("map: no navigation priors{}: the {} mapper needs them, running the incremental one",
                 options.use_priors ? " in the database" : " (--no-priors)", summary.mode);
    summary.mode = "incremental";
  }
  nlohmann::json json;
  Reconstruction reconstruction;
  std::vector<InterpolatedPose> interpolated;
  std::vector<Reconstruction> other_models;  // without priors: the pieces beside the largest
  std::map<std::string, double> seconds;
  if (summary.mode == "global") {
    GlobalMapperReport report;
    reconstruction = RunGlobalMapper(database, priors, {}, context.global, &report, rig ? &*rig : nullptr);
    seconds = report.seconds;
    json["global"] = GlobalJson(report);
    if (report.passed) {
      summary.unregistered = report.unregistered;
    } else {
      spdlog::warn("map: the global solve failed its check ({}): the hierarchical mapper instead", report.failure);
      summary.mode = "hierarchical";
    }
  }
  if (summary.mode == "incremental") {
    IncrementalMapperOptions mapper = incremental;
    mapper.threads = options.threads;
    IncrementalModelsReport report;
    reconstruction = RunIncrementalModels(database, priors, {}, mapper, &report, &other_models, rig ? &*rig : nullptr);
    summary.unregistered = report.total.unregistered;
    seconds = report.total.seconds;
    json["merged_tracks"] = report.total.merged_tracks;
    json["completed_observations"] = report.total.completed_observations;
    json["models"] = report.model_images;
  } else if (summary.mode == "hierarchical") {
    HierarchicalMapperReport report;
    std::size_t collect_jobs = 0;
    if (options.collect) {
      collect_jobs = EmittedJobs(workspace);
    } else {
      std::filesystem::remove_all(workspace.Clusters());  // the jobs of this run only
    }
    reconstruction = RunHierarchicalMapper(database, priors, context.hierarchical, workspace.Clusters(), &report,
                                           rig ? &*rig : nullptr, {runner, collect_jobs});
    for (const InterpolatedPose& pose : report.interpolated) summary.unregistered.push_back(pose.name);
    for (const auto& [phase, value] : report.seconds) seconds[phase] += value;
    json["hierarchical"] = HierarchicalJson(report, context.names);
    interpolated = report.interpolated;
  }
  WriteModelText(workspace.Sparse(), reconstruction);
  WriteModelBinary(workspace.Sparse(), reconstruction);
  // The other pieces of a survey without navigation, each in a frame of its own.
  std::filesystem::remove_all(workspace.Sparse() / "models");
  for (std::size_t k = 0; k < other_models.size(); ++k) {
    const std::filesystem::path folder = workspace.Sparse() / "models" / fmt::format("{:02d}", k + 1);
    std::filesystem::create_directories(folder);
    WriteModelText(folder, other_models[k]);
    WriteModelBinary(folder, other_models[k]);
    json["other_models"].push_back({{"folder", std::filesystem::relative(folder, workspace.root).string()},
                                    {"registered", other_models[k].NumRegisteredImages()}});
  }
  if (summary.mode == "hierarchical") {
    WriteFileAtomically(workspace.Sparse() / "interpolated.csv", InterpolatedCsv(interpolated));
  }
  summary.num_images = database.NumImages();
  summary.registered = reconstruction.NumRegisteredImages();
  summary.points = reconstruction.Points3D().size();
  summary.mean_track_length = reconstruction.MeanTrackLength();
  summary.mean_reprojection_error_px = reconstruction.MeanReprojectionError();
  for (const auto& [phase, value] : seconds) summary.seconds += value;

  std::filesystem::create_directories(workspace.Reports());
  json["mode"] = summary.mode;
  json["images"] = summary.num_images;
  json["registered"] = summary.registered;
  json["points"] = summary.points;
  json["mean_track_length"] = summary.mean_track_length;
  json["mean_reprojection_error_px"] = summary.mean_reprojection_error_px;
  json["metric"] = !priors.empty();
  json["unregistered"] = summary.unregistered;
  json["seconds"] = seconds;
  if (rig) json["body_from_camera"] = RigJson(*rig);
  // The refined calibration of cameras that had none: camera.refined.yaml (the first), else
  // camera_<id>.refined.yaml.
  for (const camera_t camera_id : uncalibrated) {
    if (!reconstruction.HasCamera(camera_id)) continue;
    const std::string name = camera_id == uncalibrated.front() ? "camera.refined.yaml"
                                                                : fmt::format("camera_{}.refined.yaml", camera_id);
    WriteCameraYaml((workspace.root / name).string(), reconstruction.GetCamera(camera_id));
    json["refined_cameras"].push_back(name);
  }
  // A refined port: camera.refined.yaml too (the housing beside the calibration).
  if (options.incremental.bundle_adjustment.refine_housing) {
    for (const auto& [camera_id, camera] : reconstruction.Cameras()) {
      if (!camera.housing.IsRefractive() || std::count(uncalibrated.begin(), uncalibrated.end(), camera_id)) continue;
      const std::string name = camera_id == reconstruction.Cameras().begin()->first
                                   ? "camera.refined.yaml"
                                   : fmt::format("camera_{}.refined.yaml", camera_id);
      WriteCameraYaml((workspace.root / name).string(), camera);
      json["refined_cameras"].push_back(name);
      const std::array<double, kPortNumParams> params = camera.housing.Params();
      json["refined_housings"][std::to_string(camera_id)] = {{"type", std::string(PortTypeName(camera.housing.type))},
                                                             {"params", params}};
    }
  }
  WriteFileAtomically(workspace.Reports() / "map.json", json.dump(2) + "\n");
  return summary;
}

}  // namespace uwsfm
