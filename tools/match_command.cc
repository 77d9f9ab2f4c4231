#include <cstdio>
#include <memory>

#include "features/match_stage.h"
#include "tools/commands.h"

namespace uwsfm::tools {

CommandRunner AddMatchCommand(CLI::App& app, const GlobalOptions& global) {
  auto options = std::make_shared<MatchOptions>();
  auto workspace = std::make_shared<std::string>();
  auto mode = std::make_shared<std::string>("spatial");
  auto matcher = std::make_shared<std::string>("exact");
  PairingOptions& pairing = options->pairing;
  app.add_option("--workspace", *workspace, "survey workspace")->required();
  app.add_option("--pairs", *mode, "spatial (by prior position), sequential, exhaustive or file")->capture_default_str();
  app.add_option("--pairs-file", pairing.pairs_file, "with --pairs file: one pair a line, 'name1 name2'");
  app.add_option("--max-neighbours", pairing.max_neighbours, "spatial: neighbours per image")->capture_default_str();
  app.add_option("--radius", pairing.radius_m, "spatial: max distance of prior centres, m (0: from altitude and field of view)")
      ->capture_default_str();
  app.add_option("--window", pairing.window, "sequential: images ahead to match")->capture_default_str();
  app.add_option("--matcher", *matcher, "exact (deterministic) or flann (approximate k-d trees, for many features)")
      ->capture_default_str();
  app.add_option("--max-ratio", options->descriptors.max_ratio, "Lowe's ratio test")->capture_default_str();
  app.add_flag("!--no-cross-check", options->descriptors.cross_check, "keep matches that are not mutual");
  app.add_option("--max-error", options->verification.max_error_px, "verification threshold: each observation's distance from its triangulated point, px")->capture_default_str();
  app.add_option("--min-inliers", options->verification.min_inliers, "fewer: pair not verified")->capture_default_str();
  app.add_option("--cache-images", options->cache_images, "images whose descriptors stay in memory")->capture_default_str();
  app.add_flag("--overwrite", options->overwrite, "redo pairs verified by an earlier run");
  return [options, workspace, mode, matcher, &global] {
    options->descriptors.method = DescriptorMatchMethodFromName(*matcher);
    options->workspace.root = *workspace;
    options->threads = global.threads;
    options->pairing.mode = PairingModeFromName(*mode);
    const MatchSummary summary = RunMatch(*options);
    std::printf("match: %zu pairs selected, %zu matched now (%zu kept from an earlier run), %zu verified "
                "(%.0f inliers each), in %.1f s\n",
                summary.pairs, summary.matched, summary.already_done, summary.verified, summary.mean_inliers,
                summary.seconds);
    if (!summary.images_without_verified_pair.empty()) {
      std::printf("%zu images have no verified pair:", summary.images_without_verified_pair.size());
      for (const std::string& name : summary.images_without_verified_pair) std::printf(" %s", name.c_str());
      std::printf("\n");
    }
    return 0;
  };
}

}  // namespace uwsfm::tools
