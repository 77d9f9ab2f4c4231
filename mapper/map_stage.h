#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "io/database.h"
#include "io/workspace.h"
#include "mapper/hierarchical_mapper.h"
#include "mapper/incremental_mapper.h"

namespace uwsfm {

struct MapOptions {
  Workspace workspace;
  // "hierarchical" (clusters, revisit, pose graph, merge, global BA), "incremental" (the
  // paper's INC-NAV baseline: one incremental solve) or "global" (one global solve of the
  // whole survey, the hierarchical mapper where its result fails its check).
  std::string mode = "hierarchical";
  IncrementalMapperOptions incremental;  // also the incremental solver of every cluster
  // Its `local`, `global_ba` and the global solver's bundle adjustment are `incremental`'s.
  HierarchicalMapperOptions hierarchical;
  GlobalMapperOptions global;  // mode "global" (its bundle adjustment: `incremental`'s)
  bool use_priors = true;  // false: ignore the navigation (a model up to a similarity)
  // The hierarchical mapper's first round of cluster jobs ran elsewhere (`uwsfm cluster` or
  // `map --emit-jobs`, then `uwsfm local-sfm --job` on each): take their sub-models from
  // WS/clusters/ and run here the jobs that left none.
  bool collect = false;
  int threads = 0;
};

struct MapSummary {
  std::string mode;
  std::size_t num_images = 0, registered = 0, points = 0;
  double mean_track_length = 0, mean_reprojection_error_px = 0, seconds = 0;
  std::vector<std::string> unregistered;  // named; posed by the pose graph where hierarchical
};

// `uwsfm map`: the chosen mapper on the whole workspace; writes WS/sparse/ (cameras, images,
// points3D as .txt and .bin), WS/sparse/interpolated.csv (hierarchical: the images posed only by
// the pose graph) and WS/reports/map.json; the hierarchical mapper's cluster jobs go to
// WS/clusters/.
// With `runner`, the cluster jobs run there (the ranks of an MPI run) instead of on this
// process's threads.
MapSummary RunMap(const MapOptions& options, ClusterJobRunner* runner = nullptr);

// The database, priors and cluster-job options of a run, prepared as RunMap prepares them, for
// the jobs run elsewhere (`uwsfm local-sfm`, the worker ranks of an MPI run).
struct ClusterJobContext {
  std::unique_ptr<Database> database;
  std::map<image_t, PosePrior> priors;
  std::map<image_t, std::string> names;
  IncrementalMapperOptions incremental;      // options.incremental, with uncalibrated cameras refined
  std::vector<camera_t> uncalibrated;
  HierarchicalMapperOptions hierarchical;   // its local and global_ba from `incremental`
  GlobalMapperOptions global;               // its bundle adjustment from `incremental`
  ClusterJobInputs Inputs() const {
    return {*database, priors, names, ClusterJobOptions(hierarchical), hierarchical.weak_areas.min_registered_fraction};
  }
};
ClusterJobContext PrepareClusterJobs(const MapOptions& options,
                                     Database::Access access = Database::Access::kReadWrite);

struct LocalSfmSummary {
  std::size_t images = 0, registered = 0, points = 0;
};

// `uwsfm local-sfm --job WS/clusters/NNNN`: one cluster job (its images.txt in; sparse/ and
// report.json out), with the options the whole run uses.
LocalSfmSummary RunLocalSfm(const MapOptions& options, const std::filesystem::path& job);

}  // namespace uwsfm
