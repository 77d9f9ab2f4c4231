#pragma once

#include <map>
#include <vector>

#include "core/pose_prior.h"
#include "core/reconstruction.h"
#include "mapper/incremental_mapper.h"

namespace uwsfm {

class Database;

struct IncrementalModelsReport {
  IncrementalMapperReport total;            // registered, points and unregistered of the result
  std::vector<std::size_t> model_images;    // registered images of each model, in the order built
};

// The incremental mapper run again on the images its models left (options.max_models,
// min_model_images), so that a survey that breaks into pieces no image pair joins strongly
// enough (a hover, a turn, murky water) gives a model of every piece, as COLMAP's mapper does.
// With priors every model is in the world frame at metric scale: they are joined into one and
// adjusted together. Without, each has a frame and scale of its own: the largest is returned
// and the others, largest first, go to `others`. `images` restricts it to a subset (a cluster
// job); empty: all.
Reconstruction RunIncrementalModels(const Database& database, const std::map<image_t, PosePrior>& priors,
                                    const std::vector<image_t>& images, const IncrementalMapperOptions& options,
                                    IncrementalModelsReport* report,
                                    std::vector<Reconstruction>* others, RigExtrinsic* rig = nullptr);

}  // namespace uwsfm
