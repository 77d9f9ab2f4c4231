#include "io/workspace_images.h"

#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/logging.h"
#include "io/calibration.h"
#include "io/image_list.h"
#include "io/image_reader.h"

namespace uwsfm {

std::vector<DatabaseImage> EnsureDatabaseImages(const Workspace& workspace, CameraModelId default_model,
                                                Database* database, bool* created, bool* guessed_camera) {
  if (created) *created = false;
  if (guessed_camera) *guessed_camera = false;
  std::vector<DatabaseImage> images = database->ReadAllImages();
  if (!images.empty()) return images;
  const std::vector<std::string> names = ListImages(workspace.Images());
  if (names.empty()) throw InputError(workspace.Images().string() + ": no images found");
  Camera camera;
  if (std::filesystem::exists(workspace.CameraYaml())) {
    camera = ReadCameraYaml(workspace.CameraYaml().string());
  } else {
    const std::filesystem::path first = workspace.Images() / names.front();
    std::string error;
    const cv::Mat image = ReadImage(first, cv::IMREAD_UNCHANGED, &error);
    if (image.empty()) throw InputError(first.string() + ": " + error + " (needed to size the default camera)");
    camera = MakeDefaultCamera(default_model, image.cols, image.rows, 1.2 * std::max(image.cols, image.rows));
    camera.has_prior_focal_length = false;
    if (guessed_camera) *guessed_camera = true;
    spdlog::warn("{}: not found; using {} {}x{} with focal length {:.1f} px (1.2 x the larger side), to be "
                 "refined by bundle adjustment",
                 workspace.CameraYaml().string(), camera.ModelName(), camera.width, camera.height, camera.params[0]);
  }
  const camera_t camera_id = database->WriteCamera(camera);
  for (const std::string& name : names) database->WriteImage({0, name, camera_id});
  if (created) *created = true;
  return database->ReadAllImages();
}

}  // namespace uwsfm
