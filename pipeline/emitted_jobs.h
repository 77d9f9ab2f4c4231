#pragma once

// A hierarchical map split for a batch scheduler: `uwsfm map --emit-jobs` writes the first
// round's job folders and the options every job shares (WS/clusters/config.json, in the run
// config's layout); `uwsfm local-sfm --job` and `uwsfm map --collect` read them back.

#include "mapper/cluster_stage.h"
#include "mapper/map_stage.h"

namespace uwsfm {

ClusterSummary EmitClusterJobs(const MapOptions& options);

// The options EmitClusterJobs left, with the given workspace and thread count.
MapOptions ReadEmittedJobOptions(const Workspace& workspace, int threads);

}  // namespace uwsfm
