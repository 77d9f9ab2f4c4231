#include <cstdio>
#include <memory>

#include "mapper/map_stage.h"
#include "tools/commands.h"

namespace uwsfm::tools {

CommandRunner AddMapCommand(CLI::App& app, const GlobalOptions& global) {
  auto options = std::make_shared<MapOptions>();
  auto workspace = std::make_shared<std::string>();
  IncrementalMapperOptions& mapper = options->incremental;
  HierarchicalMapperOptions& hierarchical = options->hierarchical;
  app.add_option("--workspace", *workspace, "survey workspace")->required();
  app.add_option("--mode", options->mode,
                 "hierarchical (clusters, weak-area revisit, pose graph, merge) or incremental (INC-NAV)")
      ->check(CLI::IsMember({"hierarchical", "incremental"}))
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
  return [options, workspace, &global] {
    options->workspace.root = *workspace;
    options->threads = global.threads;
    const MapSummary summary = RunMap(*options);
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

}  // namespace uwsfm::tools
