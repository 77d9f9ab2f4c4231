#pragma once

#include <filesystem>

#include "core/camera.h"
#include "core/reconstruction.h"

namespace uwsfm {

// The pinhole camera an undistorted view of `camera` is rendered with: same image size, the
// field of view from the largest rectangle of valid pixels (balance 0) to the whole image's
// bounding box (balance 1), capped at 70 degrees off the axis for fisheyes.
Camera UndistortedCamera(const Camera& camera, double balance);

// COLMAP's image_undistorter layout, which OpenMVS's InterfaceCOLMAP, COLMAP's
// patch_match_stereo and Meshroom import: `directory`/images/ (every registered image rendered
// through its PINHOLE camera), sparse/ (the model with PINHOLE cameras and undistorted 2D points,
// text and binary), stereo/ (patch-match.cfg, fusion.cfg and the empty map folders). Images
// are read from `image_root` in parallel. A camera behind a port is not central: its views are
// rendered as a central camera's in water that sees what the port shows at the points' median
// distance (exact there, the refraction's depth dependence left about it). Returns the number
// of images written.
std::size_t ExportUndistortedWorkspace(const Reconstruction& model, const std::filesystem::path& image_root,
                                       double balance, const std::filesystem::path& directory, int threads);

}  // namespace uwsfm
