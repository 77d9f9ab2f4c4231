#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/camera_models.h"
#include "io/camera_prior.h"
#include "io/navigation.h"
#include "io/workspace.h"

namespace uwsfm {

struct PriorsOptions {
  Workspace workspace;
  NavigationOptions navigation;  // world origin (default: the first record's lat/lon)
  CameraPriorOptions camera_prior;
  // The `image,time` list used where nav.csv has no image column (navigation logged at its own
  // rate). Default (empty): WS/image_times.csv.
  std::string image_times_path;
  // The navigation from the images' EXIF GPS instead of nav.csv (ReadExifNavigation).
  bool from_exif = false;
  // Camera model for a workspace without camera.yaml: the focal length is guessed as 1.2 x the
  // larger image side, as COLMAP does, and left for bundle adjustment to refine.
  CameraModelId default_camera_model = CameraModelId::kSimpleRadial;
};

struct PriorsSummary {
  std::size_t num_images = 0;
  std::size_t with_prior = 0;
  std::size_t with_attitude = 0;
  std::vector<std::string> images_without_prior;  // named, for the warning
  std::size_t navigation_without_image = 0;       // records naming no image of the workspace
  Eigen::Vector3d extent_min = Eigen::Vector3d::Zero(), extent_max = Eigen::Vector3d::Zero();  // ENU, m
  std::optional<double> origin_lat_deg, origin_lon_deg;
  bool created_images = false;  // the database had no images: the stage added them
  bool guessed_camera = false;  // no camera.yaml: a default camera was made
  bool default_rig = false;     // no rig.yaml: camera frame = vehicle frame
};

// `uwsfm priors`: reads WS/nav.csv (and the image_times list where needed), WS/rig.yaml and
// the image list (from the database where it has images, else WS/images with camera.yaml),
// writes each image's prior into WS/database.db and WS/priors.csv (DESIGN.md conventions).
// Throws InputError for bad input; the database is changed in one transaction, priors.csv
// atomically, so a failure leaves both as they were.
PriorsSummary RunPriors(const PriorsOptions& options);

}  // namespace uwsfm
