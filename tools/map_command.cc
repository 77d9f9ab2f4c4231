#include <cstdio>
#include <memory>

#include "core/error.h"
#include "mapper/map_stage.h"
#include "pipeline/emitted_jobs.h"
#include "tools/commands.h"
#ifdef UWSFM_HAVE_MPI
#include "distributed/mpi_map.h"
#endif

namespace uwsfm::tools {

CommandRunner AddMapCommand(CLI::App& app, const GlobalOptions& global) {
  auto options = std::make_shared<MapOptions>();
  auto workspace = std::make_shared<std::string>();
  IncrementalMapperOptions& mapper = options->incremental;
  HierarchicalMapperOptions& hierarchical = options->hierarchical;
  app.add_option("--workspace", *workspace, "survey workspace")->required();
  app.add_option("--mode", options->mode,
                 "hierarchical (clusters, weak-area revisit, pose graph, merge), incremental (INC-NAV) or global (one "
                 "global solve of the whole survey)")
      ->check(CLI::IsMember({"hierarchical", "incremental", "global"}))
      ->capture_default_str();
  auto local_solver = std::make_shared<std::string>(LocalSolverName(hierarchical.local_solver));
  app.add_option("--local-solver", *local_solver,
                 "the solver of the clusters and the revisit: global (rotation averaging and positioning from the "
                 "navigation, one BA) or incremental (the paper's local SfM)")
      ->check(CLI::IsMember({"global", "incremental"}))
      ->capture_default_str();
  app.add_option("--min-inliers", mapper.absolute_pose.min_inliers, "2D-3D inliers to register an image (6: COLMAP-PRO)")
      ->capture_default_str();
  app.add_option("--max-error", mapper.max_reprojection_error_px, "reprojection error to keep an observation, px")
      ->capture_default_str();
  app.add_option("--cluster-size", hierarchical.clustering.max_cluster_images, "most images in a cluster")
      ->capture_default_str();
  app.add_option("--overlap", hierarchical.clustering.overlap, "growth of each cluster across its cuts (fraction)")
      ->capture_default_str();
  app.add_option("--revisit-rounds", hierarchical.weak_areas.rounds, "weak-area revisit rounds")->capture_default_str();
  app.add_option("--weak-min-matches", hierarchical.weak_areas.min_matches,
                 "verified matches above which a pair sharing few 3D points is weak (mu)")
      ->capture_default_str();
  app.add_flag("--ablation", hierarchical.ablation,
               "also triangulate DT, PGO and PGO-inlier before the global BA (the paper's ablation, in map.json and eval)");
  app.add_flag("!--no-priors", options->use_priors, "ignore the navigation: a model up to a similarity");
  app.add_flag("--refine-rig", mapper.bundle_adjustment.refine_body_from_camera,
               "refine the camera's mounting (rig.yaml) in global bundle adjustment; written to map.json");
  app.add_flag("--refine-housing", mapper.bundle_adjustment.refine_housing,
               "refine a port's interface distance and normal (flat) or decentring (dome) in global bundle "
               "adjustment; written to camera.refined.yaml and map.json");
  auto mpi = std::make_shared<bool>(false), emit_jobs = std::make_shared<bool>(false);
  app.add_flag("--mpi", *mpi, "under mpirun: rank 0 maps, the other ranks run the cluster jobs");
  CLI::Option* emit = app.add_flag("--emit-jobs", *emit_jobs,
                                   "write the cluster jobs and their options to WS/clusters/ and stop (for a batch "
                                   "scheduler: `uwsfm local-sfm --job` each, then --collect)");
  app.add_flag("--collect", options->collect,
               "the sub-models of the jobs --emit-jobs wrote (with their options), then the rest of the map")
      ->excludes(emit);
  return [options, workspace, mpi, emit_jobs, local_solver, &global] {
    options->workspace.root = *workspace;
    options->hierarchical.local_solver = ParseLocalSolver(*local_solver);
    options->threads = global.threads;
    if (*emit_jobs) {
      const ClusterSummary jobs = EmitClusterJobs(*options);
      const std::string clusters = options->workspace.Clusters().string();
      std::printf("map: %zu cluster jobs in %s; run `uwsfm local-sfm --job %s/NNNN` for NNNN = 0000 to %04zu (a job "
                  "array: scripts/slurm_local_sfm.sh), then `uwsfm map --workspace %s --collect`\n",
                  jobs.sizes.size(), clusters.c_str(), clusters.c_str(), jobs.sizes.empty() ? 0 : jobs.sizes.size() - 1,
                  options->workspace.root.c_str());
      return 0;
    }
    if (options->collect) {
      *options = ReadEmittedJobOptions(options->workspace, global.threads);
      options->collect = true;
    }
    MapSummary summary;
    if (*mpi) {
#ifdef UWSFM_HAVE_MPI
      const std::optional<MapSummary> ranked = RunMapOnMpiRanks(*options);
      if (!ranked) return 0;  // a worker rank: rank 0 reports
      summary = *ranked;
#else
      throw InputError("map --mpi: this uwsfm was built without MPI (install libopenmpi-dev and openmpi-bin, rebuild)");
#endif
    } else {
      summary = RunMap(*options);
    }
    std::printf("map (%s): %zu of %zu images registered, %zu points, track length %.2f, reprojection error %.3f px, "
                "in %.1f s\n",
                summary.mode.c_str(), summary.registered, summary.num_images, summary.points,
                summary.mean_track_length, summary.mean_reprojection_error_px, summary.seconds);
    if (!summary.unregistered.empty()) {
      std::printf("%zu images not registered%s:", summary.unregistered.size(),
                  summary.mode == "hierarchical" ? " (posed by the pose graph in sparse/interpolated.csv)" : "");
      for (const std::string& name : summary.unregistered) std::printf(" %s", name.c_str());
      std::printf("\n");
    }
    std::printf("wrote %s and %s\n", options->workspace.Sparse().c_str(), (options->workspace.Reports() / "map.json").c_str());
    return 0;
  };
}

CommandRunner AddLocalSfmCommand(CLI::App& app, const GlobalOptions& global) {
  auto job = std::make_shared<std::string>();
  app.add_option("--job", *job, "a job folder WS/clusters/NNNN that `uwsfm map --emit-jobs` wrote")->required();
  return [job, &global] {
    const std::filesystem::path folder = std::filesystem::absolute(*job).lexically_normal();
    Workspace workspace;
    workspace.root = folder.parent_path().parent_path();
    const LocalSfmSummary summary = RunLocalSfm(ReadEmittedJobOptions(workspace, global.threads), folder);
    std::printf("local-sfm: %zu of %zu images registered, %zu points, in %s\n", summary.registered, summary.images,
                summary.points, (folder / "sparse").c_str());
    return 0;
  };
}

}  // namespace uwsfm::tools
