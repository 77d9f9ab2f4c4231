#pragma once

#include "io/workspace.h"
#include "mapper/incremental_mapper.h"

namespace uwsfm {

struct MapOptions {
  Workspace workspace;
  IncrementalMapperOptions incremental;
  bool use_priors = true;  // false: ignore the navigation (a model up to a similarity)
  int threads = 0;
};

// `uwsfm map --mode incremental`: the incremental mapper on the whole workspace; writes
// WS/sparse/ (cameras, images, points3D as .txt and .bin) and WS/reports/map.json.
IncrementalMapperReport RunMap(const MapOptions& options);

}  // namespace uwsfm
