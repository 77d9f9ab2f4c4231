#pragma once

#include <filesystem>

#include "core/reconstruction.h"

namespace uwsfm {

// Colours every 3D point from the image of its first observation (the lowest image id: the
// same colour on every run), sampled at the observed pixel; images are read in parallel. A
// point whose image cannot be read keeps its colour. Returns the points coloured.
std::size_t ColorPointsFromImages(const std::filesystem::path& image_root, int threads, Reconstruction* model);
// Colours every 3D point by its height (RampColor, lowest to highest), where there are no images.
void ColorPointsByHeight(Reconstruction* model);

}  // namespace uwsfm
