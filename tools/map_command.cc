#include <cstdio>
#include <memory>

#include "core/error.h"
#include "mapper/map_stage.h"
#include "tools/commands.h"

namespace uwsfm::tools {

CommandRunner AddMapCommand(CLI::App& app, const GlobalOptions& global) {
  auto options = std::make_shared<MapOptions>();
  auto workspace = std::make_shared<std::string>();
  auto mode = std::make_shared<std::string>("incremental");
  IncrementalMapperOptions& mapper = options->incremental;
  app.add_option("--workspace", *workspace, "survey workspace")->required();
  app.add_option("--mode", *mode, "incremental (the navigation-aided incremental mapper, INC-NAV)")->capture_default_str();
  app.add_option("--min-inliers", mapper.absolute_pose.min_inliers, "2D-3D inliers to register an image (6: COLMAP-PRO)")
      ->capture_default_str();
  app.add_option("--max-error", mapper.max_reprojection_error_px, "reprojection error to keep an observation, px")
      ->capture_default_str();
  app.add_flag("!--no-priors", options->use_priors, "ignore the navigation: a model up to a similarity");
  app.add_flag("--refine-rig", mapper.bundle_adjustment.refine_body_from_camera,
               "refine the camera's mounting (rig.yaml) in global bundle adjustment; written to map.json");
  return [options, workspace, mode, &global] {
    if (*mode != "incremental") throw InputError("--mode " + *mode + ": only 'incremental' is available");
    options->workspace.root = *workspace;
    options->threads = global.threads;
    const IncrementalMapperReport report = RunMap(*options);
    std::printf("map: %zu of %zu images registered, %zu points, track length %.2f, reprojection error %.3f px, in %.1f s\n",
                report.registered, report.num_images, report.points, report.mean_track_length,
                report.mean_reprojection_error_px, TotalSeconds(report));
    if (!report.unregistered.empty()) {
      std::printf("%zu images not registered:", report.unregistered.size());
      for (const std::string& name : report.unregistered) std::printf(" %s", name.c_str());
      std::printf("\n");
    }
    std::printf("wrote %s and %s\n", options->workspace.Sparse().c_str(), (options->workspace.Reports() / "map.json").c_str());
    return 0;
  };
}

}  // namespace uwsfm::tools
