#pragma once

#include <filesystem>

#include "core/camera.h"
#include "core/reconstruction.h"

namespace uwsfm {

// COLMAP's image_undistorter layout, which OpenMVS's InterfaceCOLMAP, COLMAP's
// patch_match_stereo and Meshroom import: `directory`/images/ (every registered image rendered
// through its PINHOLE camera, dense/undistortion.h's), sparse/ (the model with PINHOLE cameras
// and undistorted 2D points, text and binary), stereo/ (patch-match.cfg, fusion.cfg and the
// empty map folders). Images are read from `image_root` in parallel. A camera behind a port is not central: its views are
// rendered as a central camera's in water that sees what the port shows at the points' median
// distance (exact there, the refraction's depth dependence left about it). Returns the number
// of images written.
std::size_t ExportUndistortedWorkspace(const Reconstruction& model, const std::filesystem::path& image_root,
                                       double balance, const std::filesystem::path& directory, int threads);

}  // namespace uwsfm
