#pragma once

#include <vector>

#include "core/camera_models.h"
#include "io/database.h"
#include "io/workspace.h"

namespace uwsfm {

// The survey's images as the database lists them. A database without images gets them from
// WS/images, with one camera: camera.yaml's, or without it `default_model` with the focal length
// guessed as 1.2 x the larger side of the first image (COLMAP's guess), with a warning.
// Returns whether it had to guess the camera through *guessed_camera.
std::vector<DatabaseImage> EnsureDatabaseImages(const Workspace& workspace, CameraModelId default_model,
                                                Database* database, bool* created = nullptr,
                                                bool* guessed_camera = nullptr);

}  // namespace uwsfm
