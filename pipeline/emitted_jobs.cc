#include "pipeline/emitted_jobs.h"

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/database.h"
#include "pipeline/run_config.h"

namespace uwsfm {
namespace {

std::filesystem::path JobConfigPath(const Workspace& workspace) { return workspace.Clusters() / "config.json"; }

}  // namespace

ClusterSummary EmitClusterJobs(const MapOptions& options) {
  const ClusterSummary summary = RunCluster({options.workspace, options.hierarchical.clustering});
  RunConfig config;
  config.map = options;
  WriteFileAtomically(JobConfigPath(options.workspace), RunConfigToJson(config).dump(2) + "\n");
  // The jobs open the database read-only, on hosts that share its disk: no WAL there.
  Database(options.workspace.Database().string()).LeaveWalMode();
  return summary;
}

MapOptions ReadEmittedJobOptions(const Workspace& workspace, int threads) {
  const std::filesystem::path path = JobConfigPath(workspace);
  if (!std::filesystem::exists(path)) throw InputError(path.string() + ": missing (run `uwsfm map --emit-jobs` first)");
  MapOptions options = ReadRunConfig(path).map;
  options.workspace = workspace;
  options.threads = threads;
  return options;
}

}  // namespace uwsfm
