#include <cstdio>
#include <memory>

#include "features/extract_stage.h"
#include "tools/commands.h"

namespace uwsfm::tools {

CommandRunner AddExtractCommand(CLI::App& app, const GlobalOptions& global) {
  auto options = std::make_shared<ExtractOptions>();
  auto workspace = std::make_shared<std::string>();
  SiftOptions& sift = options->sift;
  app.add_option("--workspace", *workspace, "survey workspace")->required();
  app.add_flag("--use-normalized", options->use_normalized, "read WS/normalized/ (from `uwsfm normalize`)");
  app.add_option("--mask", options->mask_path, "8-bit image: features only where non-zero (e.g. inside the light cone)");
  app.add_option("--max-features", sift.max_features, "strongest kept, spread over the image")->capture_default_str();
  app.add_option("--max-image-size", options->max_image_size, "larger images are scaled down to this side for detection (0: chosen from the image and --max-features; -1: never)")
      ->capture_default_str();
  app.add_option("--contrast-threshold", sift.contrast_threshold, "SIFT contrast threshold (OpenCV units)")
      ->capture_default_str();
  app.add_option("--edge-threshold", sift.edge_threshold, "SIFT edge threshold")->capture_default_str();
  app.add_flag("--upright", sift.upright, "no orientation (a level downward camera)");
  app.add_flag("--dsp", sift.domain_size_pooling, "DSP-SIFT: descriptors pooled over domain sizes (1/6..3, 10 scales)");
  app.add_flag("!--no-root-sift", sift.root_sift, "plain L2-normalized SIFT instead of RootSIFT");
  app.add_flag("--overwrite", options->overwrite, "re-extract images that already have features");
  return [options, workspace, &global] {
    options->workspace.root = *workspace;
    options->threads = global.threads;
    const ExtractSummary summary = RunExtract(*options);
    std::printf("extract: %zu images, %zu extracted (%.0f features each), %zu kept from an earlier run, %zu skipped, in %.1f s\n",
                summary.num_images, summary.extracted, summary.mean_features, summary.already_done,
                summary.failed.size(), summary.seconds);
    for (const std::string& failure : summary.failed) std::printf("  skipped %s\n", failure.c_str());
    return 0;
  };
}

}  // namespace uwsfm::tools
