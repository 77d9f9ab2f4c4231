#pragma once

#include <cstddef>
#include <map>
#include <string>

#include "core/pose_prior.h"
#include "core/reconstruction.h"
#include "mapper/bundle_adjustment.h"
#include "mapper/track_selection.h"

namespace uwsfm {

struct GlobalAdjustmentReport {
  BundleAdjustmentReport poses;     // the adjustment of every pose, on the selected tracks if any
  std::size_t selected_points = 0;  // 0: every point was in it
  std::size_t selected_observations = 0;
  std::size_t refined_points = 0;   // the others, refined alone at the adjusted poses
  std::size_t unrefined_points = 0;  // of the others, where a camera that sees them cannot project them: left
  std::string message;
};

// The global bundle adjustment of a whole model. A model of up to selection.above_observations
// observations is adjusted whole; a larger one on its selected tracks (SelectTracks), with every
// pose, prior and altimeter term, and then every other point alone at the adjusted poses (with
// the intrinsics as adjusted, RefinePointsAlone), so that the memory follows the images.
GlobalAdjustmentReport AdjustGlobally(const BundleAdjustmentOptions& options, const TrackSelectionOptions& selection,
                                      const std::map<image_t, PosePrior>& priors, Reconstruction* model,
                                      RigExtrinsic* rig = nullptr);

}  // namespace uwsfm
