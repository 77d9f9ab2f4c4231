#include <cstdio>
#include <memory>

#include "dense/dense_stage.h"
#include "tools/commands.h"

namespace uwsfm::tools {

CommandRunner AddDenseCommand(CLI::App& app, const GlobalOptions& global) {
  auto options = std::make_shared<DenseOptions>();
  auto workspace = std::make_shared<std::string>();
  app.add_option("--workspace", *workspace, "survey workspace with a model in WS/sparse/; writes WS/dense/")->required();
  app.add_option("--max-image-size", options->max_image_size,
                 "longer side of the depth maps, px (0: the images' own size)")->capture_default_str();
  app.add_option("--fisheye-balance", options->fisheye_balance,
                 "field of view kept by the undistorted views (0: the largest rectangle of valid pixels, 1: all)")
      ->capture_default_str();
  app.add_option("--sources", options->sources.max_sources, "source views per depth map")->capture_default_str();
  app.add_option("--iterations", options->patch_match.iterations, "PatchMatch sweeps at the coarsest level")
      ->capture_default_str();
  app.add_option("--coarsest-side", options->patch_match.coarsest_side,
                 "PatchMatch coarse to fine: views halved until their longer side is at most this, px (0: full size only)")
      ->capture_default_str();
  app.add_option("--fine-iterations", options->patch_match.fine_iterations,
                 "PatchMatch sweeps at each finer level")->capture_default_str();
  app.add_option("--min-propagated-gain", options->patch_match.min_propagated_gain,
                 "PatchMatch: a pixel's new plane is tried by its neighbours again only where it lowered its cost "
                 "(1 - NCC) by more than this (0: every change)")
      ->capture_default_str();
  app.add_option("--window-radius", options->patch_match.window_radius,
                 "PatchMatch window's half side, px (sampled every second pixel)")->capture_default_str();
  app.add_option("--max-cost", options->patch_match.max_cost,
                 "1 - NCC above which a pixel keeps no depth (higher keeps weaker texture; fusion checks it)")
      ->capture_default_str();
  app.add_option("--min-views", options->fusion.min_consistent_views,
                 "depth maps that must agree on a fused point")->capture_default_str();
  app.add_option("--max-normal-angle", options->fusion.max_normal_angle_deg,
                 "angle between two maps' normals beyond which they do not agree, deg")->capture_default_str();
  app.add_option("--dem-cell", options->dem_cell_m, "DEM cell, m (0: 4x the depth maps' ground sampling distance)")
      ->capture_default_str();
  app.add_option("--ortho-cell", options->orthomosaic_options.cell_m,
                 "orthomosaic cell, m (0: the images' ground sampling distance)")->capture_default_str();
  app.add_flag("!--no-orthomosaic", options->orthomosaic, "the cloud and the DEM only");
  app.add_flag("--overwrite", options->overwrite, "recompute the depth maps an earlier run kept");
  return [options, workspace, &global] {
    options->workspace.root = *workspace;
    options->threads = global.threads;
    const DenseSummary summary = RunDense(*options);
    std::printf("dense: %zu images, %zu depth maps computed (%.1f s each), %zu kept from an earlier run, %zu without; "
                "%.0f%% of their pixels with a depth, GSD %.4f m\n",
                summary.images, summary.computed, summary.seconds_per_image, summary.already_done,
                summary.failed.size(), 100 * summary.valid_fraction, summary.gsd_m);
    std::printf("dense: %zu fused points in %s/dense/points.ply\n", summary.points, workspace->c_str());
    if (summary.dem_cells > 0) {
      std::printf("dense: DEM %dx%d cells of %.3f (%zu with a height; %s)\n", summary.dem.cols, summary.dem.rows,
                  summary.dem.cell, summary.dem_cells,
                  summary.dem.epsg > 0 ? ("m, EPSG:" + std::to_string(summary.dem.epsg)).c_str()
                                       : "the seafloor's own frame, model units");
    }
    if (summary.orthomosaic_cells > 0) {
      std::printf("dense: orthomosaic %dx%d cells of %.4f m\n", summary.orthomosaic.cols, summary.orthomosaic.rows,
                  summary.orthomosaic.cell);
    }
    for (const std::string& failure : summary.failed) std::printf("  no depth map: %s\n", failure.c_str());
    return 0;
  };
}

}  // namespace uwsfm::tools
