#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "mapper/cluster_jobs.h"
#include "mapper/clustering.h"
#include "mapper/incremental_mapper.h"
#include "mapper/late_registration.h"
#include "mapper/local_solver.h"
#include "mapper/model_merging.h"
#include "mapper/track_completion.h"
#include "mapper/track_selection.h"
#include "mapper/weak_areas.h"
#include "pgo/pose_graph.h"

namespace uwsfm {

struct HierarchicalMapperOptions {
  ClusteringOptions clustering;
  // The solver of every cluster and revisit job (its threads: 1 per job): the global one, with
  // the incremental one where its result fails its check (see README and RESULTS.md for why).
  LocalSolver local_solver = LocalSolver::kGlobal;
  IncrementalMapperOptions local;   // the incremental solver's options
  GlobalMapperOptions global;       // the global solver's (its bundle adjustment: `local`'s)
  WeakAreaOptions weak_areas;
  PoseGraphOptions pose_graph;
  int min_shared_points = 15;       // a pair sharing this many points in a sub-model is a pose-graph edge
  // An image in no such pair keeps those sharing this many: its pose follows its neighbours'.
  int min_shared_points_alone = 6;
  // Images with fewer relative edges are counted as weakly constrained: inside a lawnmower
  // survey an image shares points with 20 to 30 of its 30 spatial neighbours; at a cluster's cut
  // with fewer (the revisit's work), and with none where it is registered nowhere.
  int few_constraints = 20;
  // A sub-model's last bundle adjustment stops at this relative cost change (the incremental
  // mapper's own final one goes to 1e-6): the global BA refines every pose and point again.
  double cluster_function_tolerance = 1e-4;
  // A cluster's global adjustments along the way, each time it grew by this fraction (the
  // incremental mapper's own is 0.1): a cluster is small and held by its priors, so it drifts
  // little between them, and the global BA adjusts it again.
  double cluster_global_ba_growth = 0.3;
  // Whether the global local solver ends a sub-model with a bundle adjustment of all its points
  // (GlobalMapperOptions::final_ba); without, its poses are those of its first adjustment (on
  // selected tracks), which the pose graph and the merged model's global BA take on. Off: on
  // 36-988 images the same model (ATE to 0.5%), the clusters and the revisit twice as fast.
  bool cluster_final_ba = false;
  MergeOptions merge;
  TrackCompletionOptions track_completion;  // of the merged model, before the global BA
  LateRegistrationOptions late_registration;  // of its images left with too few observations
  BundleAdjustmentOptions global_ba;
  // The global BA stops where an iteration lowers its cost by less than this fraction (a bundle
  // adjustment's default is 1e-6). Under the Cauchy loss it converges linearly from about there
  // (outliers' weights settle slowly): on the five 290-image presets 1e-5 took 12-21 iterations
  // where 1e-6 took 16-36, for the same N_c, shape, rotations and scale to the digits eval
  // prints, and maps 9-35% faster (RESULTS.md, 2026-12-24, fourth session).
  double global_ba_function_tolerance = 1e-5;
  // Its first trust region (a bundle adjustment's default is 1e4). It starts at the pose graph's
  // poses, near its optimum, where the default's damping crawls along the drift's soft
  // directions: at 7,961 images 27 iterations, where 1e6 takes 18 to a lower cost, the same
  // model to eval's digits (1e8: 11 iterations, the shape 0.4% coarser there and the presets'
  // adjustments 5-25% slower; RESULTS.md, 2026-12-25, tenth session).
  double global_ba_initial_trust_region_radius = 1e6;
  TrackSelectionOptions global_ba_tracks;  // a large survey's global BA on a subset of its tracks
  // The paper's ablation before the global BA: direct triangulation of all verified matches at
  // the prior poses (DT), at the pose-graph poses (PGO), and of the sub-models' inlier tracks
  // at the pose-graph poses (PGO-inlier); observations beyond ablation_max_error_px dropped.
  bool ablation = false;
  double ablation_max_error_px = 20.0;
  int threads = 0;                  // clusters in parallel; the global steps use them all
};

struct AblationRow {
  std::string method;  // DT, PGO, PGO-inlier
  std::size_t registered = 0, points = 0;
  double mean_track_length = 0, mean_reprojection_error_px = 0;  // of the points kept
  // Over every observation of the tracks, at their triangulation from all of them (what the
  // threshold cut is not hidden), and the share of observations the threshold dropped.
  double mean_reprojection_error_all_px = 0, dropped_fraction = 0;
};

// What the survey looked like after each pass of local SfM (0: the clusters, then each revisit).
struct RevisitRound {
  std::size_t clusters = 0, weak_pairs = 0, unregistered = 0, few_constraints = 0;
  std::vector<std::vector<image_t>> weak_areas;  // as found after this pass (WeakAreas::areas)
  std::vector<image_t> unregistered_images;
  std::map<int, std::size_t> constraints_histogram;  // relative pose-graph edges of an image -> images
};

// An image without a pose from vision: its pose-graph estimate (smooth motion and prior).
struct InterpolatedPose {
  std::string name;
  Rigid3d cam_from_world;
  std::string reason;
};

// Where the cluster jobs run (ClusterJobRunner), and whether the first round already ran
// elsewhere (`uwsfm map --emit-jobs`, then `uwsfm local-sfm --job` on each): then its clusters
// are the first `collect_jobs` job folders' images.txt, its sub-models what they left, and a job
// that left none runs here. Revisit rounds always go through the runner.
struct ClusterJobSource {
  ClusterJobRunner* runner = nullptr;  // null: the threads of this process
  std::size_t collect_jobs = 0;        // 0: cluster here
};

// The options of every cluster job: the local solver on one thread, with the cluster's
// tolerance (and the incremental one's global-adjustment growth).
LocalSolverOptions ClusterJobOptions(const HierarchicalMapperOptions& options);

struct HierarchicalMapperReport {
  std::size_t num_images = 0, registered = 0, points = 0;
  double mean_track_length = 0, mean_reprojection_error_px = 0;
  std::vector<std::vector<image_t>> clusters;  // every cluster job, revisits included
  std::vector<int> cluster_rounds;             // of each: 0 the normalized cut, then each revisit
  std::vector<std::string> cluster_solvers;    // of each: the solver that made its sub-model ("" failed)
  std::vector<std::string> cluster_fallbacks;  // of each: why its global result was not taken
  std::vector<std::size_t> failed_clusters;
  std::size_t retried_jobs = 0;  // runs of a job beyond its first (a worker died or the job failed)
  std::vector<RevisitRound> rounds;
  PoseGraphReport pose_graph;
  // The navigation's drift as the merged model's global BA took it (estimated from the model,
  // or as given; navigation_drift.h), the jumps it found, dead reckoning's scale error and
  // heading bias, and the altimeter's std.
  std::optional<DriftParameters> global_ba_drift;
  std::size_t navigation_jumps = 0;
  double dvl_scale_error = 0, dvl_heading_bias_deg = 0;
  std::optional<double> global_ba_altimeter_std_m;
  TrackCompletionReport track_completion;  // of the merged model
  std::size_t registered_again = 0;         // its images posed again (RegisterImagesAgain)
  std::map<image_t, int> constraints;  // relative pose-graph edges per image
  std::vector<InterpolatedPose> interpolated;
  std::vector<AblationRow> ablation;  // with options.ablation
  std::map<std::string, double> seconds;
};

// The paper's navigation-aided hierarchical SfM: normalized-cut clusters of the view graph,
// the incremental mapper on each (concurrently, each sub-model in the world frame through its
// priors), weak-area revisits, a global pose graph over every image, the sub-models' tracks
// merged and re-triangulated with its poses, and a global bundle adjustment with the priors.
// Where `jobs` is given, each cluster is written there as a job folder (NNNN/images.txt in,
// NNNN/sparse/ and NNNN/report.json out).
Reconstruction RunHierarchicalMapper(const Database& database, const std::map<image_t, PosePrior>& priors,
                                     const HierarchicalMapperOptions& options, const std::filesystem::path& jobs,
                                     HierarchicalMapperReport* report, RigExtrinsic* rig = nullptr,
                                     const ClusterJobSource& source = {});

}  // namespace uwsfm
