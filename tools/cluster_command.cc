#include <cstdio>
#include <memory>

#include "mapper/cluster_stage.h"
#include "tools/commands.h"

namespace uwsfm::tools {

CommandRunner AddClusterCommand(CLI::App& app, const GlobalOptions&) {
  auto options = std::make_shared<ClusterStageOptions>();
  auto workspace = std::make_shared<std::string>();
  app.add_option("--workspace", *workspace, "survey workspace with a matched database")->required();
  app.add_option("--cluster-size", options->clustering.max_cluster_images, "most images in a cluster")
      ->capture_default_str();
  app.add_option("--overlap", options->clustering.overlap, "growth of each cluster across its cuts (fraction)")
      ->capture_default_str();
  app.add_option("--min-edge-inliers", options->clustering.min_edge_inliers, "weaker view-graph edges are left out of the graph")
      ->capture_default_str();
  return [=] {
    options->workspace.root = *workspace;
    const ClusterSummary summary = RunCluster(*options);
    std::printf("cluster: %zu jobs in %s (%zu of %zu images in at least one):", summary.sizes.size(),
                options->workspace.Clusters().c_str(), summary.clustered, summary.images);
    for (const std::size_t size : summary.sizes) std::printf(" %zu", size);
    std::printf("\n");
    return 0;
  };
}

}  // namespace uwsfm::tools
