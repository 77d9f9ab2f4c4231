#include <cstdio>
#include <memory>

#include "features/color_normalization.h"
#include "tools/commands.h"

namespace uwsfm::tools {

CommandRunner AddNormalizeCommand(CLI::App& app, const GlobalOptions& global) {
  auto options = std::make_shared<NormalizeOptions>();
  auto workspace = std::make_shared<std::string>();
  app.add_option("--workspace", *workspace, "survey workspace; writes WS/normalized/")->required();
  app.add_option("--altitude-bins", options->altitude_bins, "lighting statistics per altitude bin (nav.csv altitude)")
      ->capture_default_str();
  app.add_option("--grid", options->grid_cols, "statistics cells across the frame")->capture_default_str();
  app.add_option("--target-mean", options->target_mean, "grey level of the dominant seafloor colour")->capture_default_str();
  app.add_option("--target-std", options->target_std, "grey levels per spread of the seafloor")->capture_default_str();
  app.add_flag("--overwrite", options->overwrite, "rewrite images normalized before");
  return [options, workspace, &global] {
    options->workspace.root = *workspace;
    options->threads = global.threads;
    const NormalizeSummary summary = RunNormalize(*options);
    std::printf("normalize: %zu images, %zu written, %zu kept from an earlier run, %zu skipped, %d altitude bin(s), in %.1f s\n",
                summary.num_images, summary.written, summary.already_done, summary.failed.size(),
                summary.altitude_bins, summary.seconds);
    std::printf("illumination non-uniformity (CV of 8x6 block means): %.3f before, %.3f after\n",
                summary.uniformity_before, summary.uniformity_after);
    for (const std::string& failure : summary.failed) std::printf("  skipped %s\n", failure.c_str());
    return 0;
  };
}

}  // namespace uwsfm::tools
