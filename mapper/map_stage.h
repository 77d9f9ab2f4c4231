#pragma once

#include <map>
#include <string>
#include <vector>

#include "io/workspace.h"
#include "mapper/hierarchical_mapper.h"
#include "mapper/incremental_mapper.h"

namespace uwsfm {

struct MapOptions {
  Workspace workspace;
  std::string mode = "hierarchical";  // or "incremental" (the paper's INC-NAV baseline)
  IncrementalMapperOptions incremental;  // also the engine of every cluster
  HierarchicalMapperOptions hierarchical;  // its `local` and `global_ba` are taken from `incremental`
  bool use_priors = true;  // false: ignore the navigation (a model up to a similarity)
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
MapSummary RunMap(const MapOptions& options);

}  // namespace uwsfm
