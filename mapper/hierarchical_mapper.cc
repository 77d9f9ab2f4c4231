#include "mapper/hierarchical_mapper.h"

#include <algorithm>
#include <memory>
#include <set>

#include <fmt/format.h>

#include "core/error.h"
#include "core/logging.h"
#include "core/phase_timer.h"
#include "core/natural_order.h"
#include "io/database.h"
#include "mapper/cluster_jobs.h"
#include "mapper/global_adjustment.h"
#include "mapper/late_registration.h"
#include "mapper/observation_filter.h"
#include "mapper/track_completion.h"

namespace uwsfm {
namespace {

struct SubModel {
  std::vector<image_t> images;
  std::unique_ptr<Reconstruction> model;  // null: the cluster failed
  std::string solver, fallback;           // ClusterJobOutcome's
  SharedPoints shared;                    // the model's, counted once for every assessment
};

std::vector<const Reconstruction*> Models(const std::vector<SubModel>& sub_models) {
  std::vector<const Reconstruction*> models;
  for (const SubModel& sub_model : sub_models) {
    if (sub_model.model) models.push_back(sub_model.model.get());
  }
  return models;
}

// Each of Models(sub_models)' shared points.
std::vector<const SharedPoints*> SharedPerModel(const std::vector<SubModel>& sub_models) {
  std::vector<const SharedPoints*> shared;
  for (const SubModel& sub_model : sub_models) {
    if (sub_model.model) shared.push_back(&sub_model.shared);
  }
  return shared;
}

// A job's model (and its solver, and the shared points every assessment reads) into its sub-model.
void TakeOutcome(ClusterJobOutcome&& outcome, SubModel* sub_model) {
  sub_model->shared = SharedPointsPerPair(*outcome.model);
  sub_model->model = std::move(outcome.model);
  sub_model->solver = std::move(outcome.solver);
  sub_model->fallback = std::move(outcome.fallback);
}

// The local SfM of every sub-model without a model yet (from `first` on) through the runner; a
// failed cluster is logged and left empty, its images for the weak-area step.
void RunClusterJobs(const ClusterJobInputs& inputs, ClusterJobKind kind, ClusterJobRunner& runner,
                    const std::filesystem::path& jobs, std::size_t first, std::vector<SubModel>* sub_models,
                    HierarchicalMapperReport* report) {
  std::vector<std::size_t> indices;
  std::vector<std::vector<image_t>> images;
  std::vector<std::filesystem::path> folders;
  for (std::size_t index = first; index < sub_models->size(); ++index) {
    if ((*sub_models)[index].model) continue;
    indices.push_back(index);
    images.push_back((*sub_models)[index].images);
    folders.push_back(jobs.empty() ? jobs : jobs / fmt::format("{:04d}", index));
  }
  std::vector<ClusterJobOutcome> outcomes = runner.Run(inputs, kind, images, folders);
  for (std::size_t k = 0; k < outcomes.size(); ++k) {
    const std::size_t index = indices[k];
    report->retried_jobs += std::max(0, outcomes[k].attempts - 1);
    if (outcomes[k].model) {
      TakeOutcome(std::move(outcomes[k]), &(*sub_models)[index]);
      continue;
    }
    spdlog::warn("map: cluster {:04d} ({} images) failed{}: {}; its images go to the weak-area step", index,
                 (*sub_models)[index].images.size(),
                 outcomes[k].attempts > 1 ? fmt::format(" {} times", outcomes[k].attempts) : "", outcomes[k].error);
    report->failed_clusters.push_back(index);
  }
}

std::set<image_t> RegisteredAnywhere(const std::vector<SubModel>& sub_models) {
  std::set<image_t> registered;
  for (const Reconstruction* model : Models(sub_models)) {
    for (const image_t image_id : model->RegisteredImageIds()) registered.insert(image_id);
  }
  return registered;
}

std::map<image_t, int> ConstraintsPerImage(const std::vector<RelativePoseEdge>& edges) {
  std::map<image_t, std::set<image_t>> neighbours;
  for (const RelativePoseEdge& edge : edges) {
    neighbours[edge.image_id1].insert(edge.image_id2);
    neighbours[edge.image_id2].insert(edge.image_id1);
  }
  std::map<image_t, int> counts;
  for (const auto& [image_id, others] : neighbours) counts[image_id] = static_cast<int>(others.size());
  return counts;
}

AblationRow Triangulated(const std::string& method, const std::vector<std::vector<TrackElement>>& tracks,
                         const MergeOptions& options, Reconstruction* model) {
  TriangulationStats stats;
  TriangulateTracks(tracks, options, model, &stats);
  model->UpdatePointErrors();
  return {method,
          model->NumRegisteredImages(),
          model->Points3D().size(),
          model->MeanTrackLength(),
          model->MeanReprojectionError(),
          stats.MeanErrorAllPx(),
          stats.DroppedFraction()};
}

// DT, PGO and PGO-inlier (HierarchicalMapperOptions::ablation).
std::vector<AblationRow> Ablation(const Database& database, const ViewGraph& graph,
                                  const std::vector<const Reconstruction*>& models,
                                  const std::map<image_t, PosePrior>& priors,
                                  const std::map<image_t, Rigid3d>& pose_graph_poses, const MergeOptions& options) {
  std::map<image_t, Rigid3d> prior_poses;
  for (const auto& [image_id, pose] : pose_graph_poses) {
    if (const auto prior = priors.find(image_id); prior != priors.end()) prior_poses[image_id] = prior->second.cam_from_world;
  }
  Reconstruction posed = PosedImages(models, pose_graph_poses);
  TrackBuilder matches;
  for (const auto& [pair_id, pair] : graph.Pairs()) {
    if (!posed.HasImage(pair.image_id1) || !posed.HasImage(pair.image_id2)) continue;
    const auto geometry = database.ReadTwoViewGeometry(pair.image_id1, pair.image_id2);
    if (!geometry) continue;
    for (const FeatureMatch& match : geometry->inlier_matches) {
      matches.Link({pair.image_id1, match.point2D_idx1}, {pair.image_id2, match.point2D_idx2});
    }
  }
  const std::vector<std::vector<TrackElement>> all_tracks = matches.Tracks();
  std::vector<AblationRow> rows;
  Reconstruction direct = PosedImages(models, prior_poses);
  rows.push_back(Triangulated("DT", all_tracks, options, &direct));
  rows.push_back(Triangulated("PGO", all_tracks, options, &posed));
  Reconstruction inlier = PosedImages(models, pose_graph_poses);
  rows.push_back(Triangulated("PGO-inlier", SubModelTracks(models), options, &inlier));
  return rows;
}

// The survey as every phase sees it: images in capture order, their names, the view graph.
struct Survey {
  std::vector<image_t> capture_order;
  std::map<image_t, std::string> names;
  ViewGraph graph;
};

Survey ReadSurvey(const Database& database) {
  std::vector<DatabaseImage> images = database.ReadAllImages();
  std::sort(images.begin(), images.end(), [](const DatabaseImage& a, const DatabaseImage& b) {
    return NaturalLess(a.name, b.name);
  });
  Survey survey;
  for (const DatabaseImage& image : images) {
    survey.capture_order.push_back(image.image_id);
    survey.names[image.image_id] = image.name;
  }
  survey.graph = database.ReadViewGraph();
  return survey;
}

// Phase 1: normalized-cut clusters of the view graph and local SfM on each (or, collecting, the
// jobs run elsewhere: what they left, and here what they did not finish).
std::vector<SubModel> SolveClusters(const Survey& survey, const HierarchicalMapperOptions& options,
                                    const ClusterJobInputs& inputs, ClusterJobRunner& runner,
                                    const std::filesystem::path& jobs, std::size_t collect_jobs,
                                    HierarchicalMapperReport* report) {
  const auto timed = [&](const char* phase, auto&& f) { return Timed(report->seconds, phase, f); };
  std::vector<SubModel> sub_models;
  if (collect_jobs > 0) {
    std::size_t collected = 0;
    for (std::size_t index = 0; index < collect_jobs; ++index) {
      const std::filesystem::path folder = jobs / fmt::format("{:04d}", index);
      ClusterJobOutcome left = ReadClusterJobResult(folder);
      collected += left.model != nullptr;
      sub_models.push_back({ReadClusterJobImages(folder, survey.names), nullptr, "", "", {}});
      if (left.model) TakeOutcome(std::move(left), &sub_models.back());
    }
    spdlog::info("map: collected {} of {} cluster jobs from {}; running the other {} here", collected,
                 sub_models.size(), jobs.string(), sub_models.size() - collected);
  } else {
    timed("cluster", [&] {
      for (std::vector<image_t>& cluster : ClusterViewGraph(survey.graph, {}, options.clustering)) {
        sub_models.push_back({std::move(cluster), nullptr, "", "", {}});
      }
    });
    spdlog::info("map: {} clusters of at most {} images (+{:.0f}% overlap), {} solver", sub_models.size(),
                 options.clustering.max_cluster_images, 100 * options.clustering.overlap,
                 LocalSolverName(options.local_solver));
  }
  timed("local_sfm", [&] { RunClusterJobs(inputs, ClusterJobKind::kCluster, runner, jobs, 0, &sub_models, report); });
  return sub_models;
}

// Phase 2: weak areas found and revisited, each round in a larger neighbourhood. Returns the
// pose graph's relative edges of the sub-models in the end.
std::vector<RelativePoseEdge> RevisitWeakAreas(const Survey& survey, const HierarchicalMapperOptions& options,
                                               const ClusterJobInputs& inputs, ClusterJobRunner& runner,
                                               const std::filesystem::path& jobs, std::vector<SubModel>* sub_models,
                                               HierarchicalMapperReport* report) {
  std::vector<RelativePoseEdge> edges;
  // Each assessment also finds the relative edges of the sub-models so far.
  const auto assess = [&](std::size_t clusters) {
    const std::set<image_t> registered = RegisteredAnywhere(*sub_models);
    const WeakAreas areas = FindWeakAreas(survey.graph, SharedPointCounts(SharedPerModel(*sub_models)), registered,
                                          survey.capture_order, options.weak_areas);
    edges = RelativeEdges(Models(*sub_models), SharedPerModel(*sub_models), options.min_shared_points,
                          options.min_shared_points_alone);
    report->constraints = ConstraintsPerImage(edges);
    RevisitRound round{clusters, areas.weak_pairs.size(), areas.unregistered.size(), 0, areas.areas, areas.unregistered, {}};
    for (const image_t image_id : survey.capture_order) {
      const auto count = report->constraints.find(image_id);
      const int edges = count == report->constraints.end() ? 0 : count->second;
      if (edges < options.few_constraints) ++round.few_constraints;
      ++round.constraints_histogram[edges];
    }
    report->rounds.push_back(round);
    spdlog::info("map: after {} clusters: {} weak pairs, {} images registered nowhere, {} with fewer than {} "
                 "pose-graph constraints",
                 clusters, round.weak_pairs, round.unregistered, round.few_constraints, options.few_constraints);
    return areas;
  };
  WeakAreas areas = assess(sub_models->size());
  for (int round = 0; round < options.weak_areas.rounds; ++round) {
    const std::size_t first = sub_models->size();
    for (std::vector<image_t>& cluster : RevisitClusters(survey.graph, areas, options.weak_areas, round)) {
      sub_models->push_back({std::move(cluster), nullptr, "", "", {}});
    }
    if (sub_models->size() == first) break;
    Timed(report->seconds, "revisit",
          [&] { RunClusterJobs(inputs, ClusterJobKind::kRevisit, runner, jobs, first, sub_models, report); });
    areas = assess(sub_models->size() - first);
  }
  for (const SubModel& sub_model : *sub_models) {
    report->clusters.push_back(sub_model.images);
    report->cluster_solvers.push_back(sub_model.model ? sub_model.solver : "");
    report->cluster_fallbacks.push_back(sub_model.fallback);
  }
  report->cluster_rounds.assign(report->clusters.size(), 0);
  for (std::size_t round = 1, first = report->rounds[0].clusters; round < report->rounds.size(); ++round) {
    for (std::size_t i = first; i < first + report->rounds[round].clusters; ++i) report->cluster_rounds[i] = round;
    first += report->rounds[round].clusters;
  }
  return edges;
}

// Phase 3: the global pose graph over every image, each vertex started at its pose in the
// sub-model where it has the most observations (`best_observations`: that count per image).
PoseGraph OptimizeSurveyPoseGraph(const Survey& survey, const std::map<image_t, PosePrior>& priors,
                                  std::vector<RelativePoseEdge> edges, const std::vector<SubModel>& sub_models,
                                  const HierarchicalMapperOptions& options, std::map<image_t, std::size_t>* best_observations,
                                  HierarchicalMapperReport* report) {
  PoseGraph pose_graph;
  pose_graph.capture_order = survey.capture_order;
  pose_graph.priors = priors;
  pose_graph.edges = std::move(edges);
  for (const Reconstruction* model : Models(sub_models)) {
    for (const image_t image_id : model->RegisteredImageIds()) {
      const std::size_t observations = model->GetImage(image_id).NumPoints3D();
      if (observations > (*best_observations)[image_id]) {
        (*best_observations)[image_id] = observations;
        pose_graph.cams_from_world[image_id] = model->GetImage(image_id).cam_from_world;
      }
    }
  }
  PoseGraphOptions pose_graph_options = options.pose_graph;
  pose_graph_options.threads = options.threads;
  pose_graph_options.navigation_error = options.global_ba.navigation_error;
  report->pose_graph = Timed(report->seconds, "pose_graph", [&] { return OptimizePoseGraph(pose_graph_options, &pose_graph); });
  spdlog::info("map: pose graph of {} vertices, {} relative edges ({} rejected as wrong), {} smooth-motion terms: {}",
               report->pose_graph.vertices, report->pose_graph.relative_edges, report->pose_graph.rejected_edges,
               report->pose_graph.smooth_motion_terms, report->pose_graph.message);
  return pose_graph;
}

// Phase 4: the sub-models' tracks merged and re-triangulated at the pose graph's poses, then
// the tracks cut at the clusters' borders (and observations a cluster never saw) joined through
// the verified matches, and images left with too few observations posed again on them. The
// sub-models are released: their memory is the global adjustment's.
Reconstruction MergeSubModelTracks(const Database& database, const std::map<image_t, PosePrior>& priors,
                                   const HierarchicalMapperOptions& options,
                                   const std::map<image_t, Rigid3d>& poses, std::vector<SubModel>* sub_models,
                                   HierarchicalMapperReport* report) {
  const auto timed = [&](const char* phase, auto&& f) { return Timed(report->seconds, phase, f); };
  MergeOptions merge = options.merge;
  merge.threads = options.threads;
  Reconstruction merged = timed("merge", [&] { return MergeSubModels(Models(*sub_models), poses, merge); });
  for (SubModel& sub_model : *sub_models) {
    sub_model.model.reset();
    sub_model.shared = {};
  }
  timed("complete_tracks", [&] {
    const std::vector<image_t> registered = merged.RegisteredImageIds();
    const CorrespondenceGraph correspondences =
        ReadCorrespondenceGraph(database, {registered.begin(), registered.end()}, kMinTrackPairInliers);
    report->track_completion =
        CompleteAndMergeTracks(correspondences, options.track_completion, PointsSeenBy(merged, {}), &merged);
    report->registered_again = RegisterImagesAgain(correspondences, priors, options.late_registration, &merged).size();
    spdlog::info("map: merged model: {} observations joined tracks, {} points merged, {} images posed again",
                 report->track_completion.completed, report->track_completion.merged, report->registered_again);
  });
  return merged;
}

// Phase 5: the one global bundle adjustment with the priors (again after filtering where that
// changed the problem noticeably); images left without observations are deregistered.
void AdjustMergedModel(const std::map<image_t, PosePrior>& priors, const HierarchicalMapperOptions& options,
                       Reconstruction* merged, RigExtrinsic* rig, HierarchicalMapperReport* report) {
  BundleAdjustmentOptions ba = options.global_ba;
  ba.threads = options.threads;
  ba.function_tolerance = options.global_ba_function_tolerance;
  ba.initial_trust_region_radius = options.global_ba_initial_trust_region_radius;
  Timed(report->seconds, "global_ba", [&] {
    const GlobalAdjustmentReport adjusted = AdjustGlobally(ba, options.global_ba_tracks, priors, merged, rig);
    spdlog::info("map: global bundle adjustment: {}", adjusted.message);
    report->global_ba_drift = adjusted.poses.drift;
    report->navigation_jumps = adjusted.poses.navigation_jumps;
    report->dvl_scale_error = adjusted.poses.dvl_scale_error;
    report->dvl_heading_bias_deg = adjusted.poses.dvl_heading_bias_deg;
    report->global_ba_altimeter_std_m = adjusted.poses.altimeter_std_m;
    const std::size_t observations = merged->NumObservations();
    const std::size_t removed = FilterObservations(options.merge.max_reprojection_error_px,
                                                   options.merge.min_triangulation_angle_deg, {}, merged);
    if (removed > 0.01 * observations) {
      spdlog::info("map: global bundle adjustment after filtering: {}",
                   AdjustGlobally(ba, options.global_ba_tracks, priors, merged, rig).message);
    }
  });
  for (const image_t image_id : merged->RegisteredImageIds()) {
    if (merged->GetImage(image_id).NumPoints3D() == 0) merged->DeregisterImage(image_id);
  }
}

// Every image without a pose from vision keeps its pose-graph estimate, flagged.
std::vector<InterpolatedPose> InterpolatedPoses(const Survey& survey, const Reconstruction& merged,
                                                const PoseGraph& pose_graph,
                                                const std::map<image_t, std::size_t>& best_observations) {
  std::vector<InterpolatedPose> interpolated;
  for (const image_t image_id : survey.capture_order) {
    if (merged.HasImage(image_id) && merged.GetImage(image_id).registered) continue;
    const auto pose = pose_graph.cams_from_world.find(image_id);
    if (pose == pose_graph.cams_from_world.end()) continue;
    const bool in_sub_model = best_observations.count(image_id) > 0;
    interpolated.push_back({survey.names.at(image_id), pose->second,
                            in_sub_model ? "registered in a sub-model; no observation survived the merge"
                                         : "registered in no sub-model: smooth motion and prior"});
  }
  return interpolated;
}

}  // namespace

LocalSolverOptions ClusterJobOptions(const HierarchicalMapperOptions& options) {
  LocalSolverOptions job{options.local_solver, options.local, options.global};
  job.incremental.threads = 1;
  job.incremental.bundle_adjustment.function_tolerance = options.cluster_function_tolerance;
  job.incremental.global_ba_growth = options.cluster_global_ba_growth;
  job.global.threads = 1;
  job.global.bundle_adjustment = job.incremental.bundle_adjustment;
  job.global.final_ba = options.cluster_final_ba;
  return job;
}

Reconstruction RunHierarchicalMapper(const Database& database, const std::map<image_t, PosePrior>& priors,
                                     const HierarchicalMapperOptions& options, const std::filesystem::path& jobs,
                                     HierarchicalMapperReport* report, RigExtrinsic* rig, const ClusterJobSource& source) {
  const Survey survey = ReadSurvey(database);
  report->num_images = survey.capture_order.size();
  const ClusterJobInputs inputs{database, priors, survey.names, ClusterJobOptions(options),
                                options.weak_areas.min_registered_fraction};
  ThreadedClusterJobRunner threads(options.threads);
  ClusterJobRunner& runner = source.runner ? *source.runner : threads;

  std::vector<SubModel> sub_models =
      SolveClusters(survey, options, inputs, runner, jobs, source.collect_jobs, report);
  std::vector<RelativePoseEdge> edges = RevisitWeakAreas(survey, options, inputs, runner, jobs, &sub_models, report);
  std::map<image_t, std::size_t> best_observations;
  const PoseGraph pose_graph =
      OptimizeSurveyPoseGraph(survey, priors, std::move(edges), sub_models, options, &best_observations, report);
  if (options.ablation) {
    MergeOptions loose = options.merge;
    loose.threads = options.threads;
    loose.max_reprojection_error_px = options.ablation_max_error_px;
    report->ablation = Timed(report->seconds, "ablation", [&] {
      return Ablation(database, survey.graph, Models(sub_models), priors, pose_graph.cams_from_world, loose);
    });
  }
  Reconstruction merged = MergeSubModelTracks(database, priors, options, pose_graph.cams_from_world, &sub_models, report);
  AdjustMergedModel(priors, options, &merged, rig, report);
  report->interpolated = InterpolatedPoses(survey, merged, pose_graph, best_observations);

  merged.UpdatePointErrors();
  report->registered = merged.NumRegisteredImages();
  report->points = merged.Points3D().size();
  report->mean_track_length = merged.MeanTrackLength();
  report->mean_reprojection_error_px = merged.MeanReprojectionError();
  return merged;
}

}  // namespace uwsfm
