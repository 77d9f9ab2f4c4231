#pragma once

#include <map>
#include <optional>

#include "core/pose_prior.h"
#include "core/reconstruction.h"
#include "core/sim3.h"

namespace uwsfm {

// Priors without attitude (EXIF GPS of a phone, a drone or a surface vehicle) hold a model's
// position and scale but cannot start it: the first camera has no orientation to be put at. The
// incremental mapper builds such a model up to a similarity and moves it into the world frame
// once its images' prior centres span enough ground for their noise.
struct PriorAlignmentOptions {
  int min_images = 3;
  // The prior centres' extent along their main axis (from their spread less the fixes' noise)
  // must be at least this many times the median prior position std: GPS of 5-10 m aligns a
  // model once its images span some 30 m.
  double min_extent_stds = 3.0;
  // Centres whose spread across their main axis (less the noise) is below this fraction of the
  // spread along it lie on a line (a street, one survey line): the rotation about the line is then the one
  // that turns the cameras' mean image "down" (+y) closest to the world's down, as people and
  // vehicles hold cameras upright.
  double max_line_ratio = 0.2;
};

// The similarity world_from_model that moves the registered images' centres onto their prior
// centres (Umeyama, the rotation about a line by the cameras' image down), or nullopt where too
// few images have a prior or they span too little.
std::optional<Sim3d> WorldFromModelByPriorCentres(const Reconstruction& model, const std::map<image_t, PosePrior>& priors,
                                                  const PriorAlignmentOptions& options);

// Moves every registered image's pose and every point by world_from_model.
void TransformReconstruction(const Sim3d& world_from_model, Reconstruction* model);

}  // namespace uwsfm
