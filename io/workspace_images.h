#pragma once

#include <vector>

#include "core/camera_models.h"
#include "io/database.h"
#include "io/workspace.h"

namespace uwsfm {

// The survey's images as the database lists them. A database without images gets them from
// WS/images, with camera.yaml's camera; without it, with one `default_model` camera per folder
// of images, sized by the folder's first image, its focal length from that image's EXIF where
// it has one, else guessed as 1.2 x the larger side (COLMAP's guess), with a warning.
// Returns whether it had to guess the camera through *guessed_camera.
std::vector<DatabaseImage> EnsureDatabaseImages(const Workspace& workspace, CameraModelId default_model,
                                                Database* database, bool* created = nullptr,
                                                bool* guessed_camera = nullptr);

}  // namespace uwsfm
