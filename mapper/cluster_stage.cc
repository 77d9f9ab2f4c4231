#include "mapper/cluster_stage.h"

#include <set>

#include <nlohmann/json.hpp>
#include <spdlog/fmt/fmt.h>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/database.h"

namespace uwsfm {

void WriteClusterImageList(const std::filesystem::path& job, const std::vector<image_t>& images,
                           const std::map<image_t, std::string>& names) {
  std::filesystem::create_directories(job);
  std::string list;
  for (const image_t image_id : images) list += names.at(image_id) + "\n";
  WriteFileAtomically(job / "images.txt", list);
}

ClusterSummary RunCluster(const ClusterStageOptions& options) {
  const Workspace& workspace = options.workspace;
  if (!std::filesystem::exists(workspace.Database())) {
    throw InputError(workspace.Database().string() + ": no database (run extract and match first)");
  }
  const Database database(workspace.Database().string());
  std::map<image_t, std::string> names;
  for (const DatabaseImage& image : database.ReadAllImages()) names[image.image_id] = image.name;
  const std::vector<std::vector<image_t>> clusters = ClusterViewGraph(database.ReadViewGraph(), {}, options.clustering);

  ClusterSummary summary;
  summary.images = names.size();
  std::set<image_t> clustered;
  std::filesystem::remove_all(workspace.Clusters());
  nlohmann::json jobs = nlohmann::json::array();
  for (std::size_t index = 0; index < clusters.size(); ++index) {
    const std::string job = fmt::format("{:04d}", index);
    WriteClusterImageList(workspace.Clusters() / job, clusters[index], names);
    clustered.insert(clusters[index].begin(), clusters[index].end());
    summary.sizes.push_back(clusters[index].size());
    jobs.push_back({{"job", job}, {"images", clusters[index].size()}});
  }
  summary.clustered = clustered.size();
  std::filesystem::create_directories(workspace.Reports());
  const nlohmann::json json = {{"images", summary.images},
                               {"clustered", summary.clustered},
                               {"max_cluster_images", options.clustering.max_cluster_images},
                               {"overlap", options.clustering.overlap},
                               {"jobs", jobs}};
  WriteFileAtomically(workspace.Reports() / "clusters.json", json.dump(2) + "\n");
  return summary;
}

}  // namespace uwsfm
