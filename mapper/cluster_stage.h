#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/types.h"
#include "io/workspace.h"
#include "mapper/clustering.h"

namespace uwsfm {

// A cluster job's input: WS/clusters/NNNN/images.txt, one image name a line (the output, the
// sub-model, goes to NNNN/sparse/ and NNNN/report.json).
void WriteClusterImageList(const std::filesystem::path& job, const std::vector<image_t>& images,
                           const std::map<image_t, std::string>& names);

struct ClusterStageOptions {
  Workspace workspace;
  ClusteringOptions clustering;
};

struct ClusterSummary {
  std::size_t images = 0, clustered = 0;  // clustered: in at least one cluster (an edge to another image)
  std::vector<std::size_t> sizes;         // of each job, NNNN in order
};

// `uwsfm cluster`: the normalized-cut clusters of the database's view graph as job folders
// WS/clusters/NNNN/images.txt (earlier jobs removed), and WS/reports/clusters.json; what `map`
// does first, for jobs run elsewhere.
ClusterSummary RunCluster(const ClusterStageOptions& options);

}  // namespace uwsfm
