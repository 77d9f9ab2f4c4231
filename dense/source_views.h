#pragma once

#include <vector>

#include "core/reconstruction.h"
#include "core/types.h"

namespace uwsfm {

struct SourceViewOptions {
  int max_sources = 5;  // the views a depth map is matched against
  int min_shared_points = 20;
  // A shared point counts by its parallax between the two cameras: nothing below the first
  // angle (a near-duplicate view fixes no depth), fully from the second.
  double min_triangulation_angle_deg = 1.0;
  double full_triangulation_angle_deg = 5.0;
};

struct SourceView {
  image_t image_id = 0;
  int shared_points = 0;
  double score = 0;  // the shared points, each weighted by its parallax
};

// The images a reference image's depth map is matched against, from the sparse model as COLMAP
// and OpenMVS choose them: by the points they share with it, each weighted by its triangulation
// angle between the two cameras (a neighbour along the line with parallax wins over a view from
// nearly the same place), chosen greedily so that each next one adds most where the chosen ones
// see least: sources on every side of the image, so that all of it gets a depth. In the order
// chosen (ties by id); only views with at least `min_shared_points`.
std::vector<SourceView> SelectSourceViews(const Reconstruction& model, image_t reference,
                                          const SourceViewOptions& options = {});

}  // namespace uwsfm
