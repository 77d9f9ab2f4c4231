#pragma once

#include <cstddef>
#include <vector>

#include "core/reconstruction.h"

namespace uwsfm {

// A subset of the tracks that holds every pose (as TheiaSfM selects tracks for its bundle
// adjustment): in each cell of a grid over each image, a few observations of its longest and
// best-fitting tracks. A global bundle adjustment on the subset needs memory in proportion to
// the images, not to the points (Ceres' problem and solver take about 0.8 KB an observation);
// the other points are then refined alone at the adjusted poses.
struct TrackSelectionOptions {
  // Select only in a model of more observations than this (0: always); a smaller one is
  // adjusted whole. Four million (about 5,000 images of 800 observations) take about 5 GB in
  // a whole adjustment; the subset's poses are less precise (on 500 images, 30% of the
  // observations: rotation error 0.065 degrees against 0.038), so it is for what does not fit.
  std::size_t above_observations = 4'000'000;
  int grid_cells = 8;              // per side of the image
  int observations_per_cell = 2;   // selected observations an image keeps in each cell it has points in
  int long_track = 10;             // tracks this long rank as equally long; then the lower error first
};

// The selected points' ids, sorted. Ranks by the points' stored errors (UpdatePointErrors).
// Images are visited in id order, and a track chosen for one image counts in the cells of every
// image that sees it, so the subset stays small where images overlap.
std::vector<point3D_t> SelectTracks(const Reconstruction& model, const TrackSelectionOptions& options);

// The model's points other than `selected` (sorted ids, as SelectTracks gives them), sorted.
std::vector<point3D_t> UnselectedPoints(const Reconstruction& model, const std::vector<point3D_t>& selected);

}  // namespace uwsfm
