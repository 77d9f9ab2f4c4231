#include "distributed/mpi_map.h"

#include "core/logging.h"
#include "distributed/mpi_cluster_jobs.h"

namespace uwsfm {

std::optional<MapSummary> RunMapOnMpiRanks(const MapOptions& options) {
  MpiSession session(nullptr, nullptr);
  if (session.rank() > 0) {
    const ClusterJobContext context = PrepareClusterJobs(options);
    ServeClusterJobs(session, context.Inputs());
    return std::nullopt;
  }
  if (session.size() == 1) spdlog::warn("map --mpi on one rank: the cluster jobs run on its threads");
  MpiClusterJobRunner runner(session, {});
  // The workers wait for jobs until told to stop: told on every way out of the map.
  struct StopWorkers {
    MpiClusterJobRunner& runner;
    ~StopWorkers() { runner.StopWorkers(); }
  } stop{runner};
  return RunMap(options, session.size() > 1 ? &runner : nullptr);
}

}  // namespace uwsfm
