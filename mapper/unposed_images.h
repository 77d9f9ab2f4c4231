#pragma once

#include <vector>

#include "core/reconstruction.h"

namespace uwsfm {

class Database;

// A model of the database's cameras and of its images in `subset` (every image where empty)
// with their keypoints as 2D points: nothing registered, no points. What a mapper starts from.
Reconstruction UnposedImages(const Database& database, const std::vector<image_t>& subset);

}  // namespace uwsfm
