#include "io/workspace_images.h"

#include <map>

#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/logging.h"
#include "io/calibration.h"
#include "io/exif.h"
#include "io/image_list.h"
#include "io/image_reader.h"

namespace uwsfm {
namespace {

Camera GuessCamera(const std::filesystem::path& first_image, CameraModelId model) {
  std::string error;
  const cv::Mat image = ReadImage(first_image, cv::IMREAD_UNCHANGED, &error);
  if (image.empty()) throw InputError(first_image.string() + ": " + error + " (needed to size the default camera)");
  const std::optional<double> exif_focal = ReadImageExif(first_image).FocalLengthPx(image.cols, image.rows);
  Camera camera = MakeDefaultCamera(model, image.cols, image.rows, exif_focal.value_or(1.2 * std::max(image.cols, image.rows)));
  camera.has_prior_focal_length = exif_focal.has_value();  // COLMAP's flag: from EXIF, not a guess
  spdlog::warn("no camera.yaml: images of {}/ get {} {}x{} with focal length {:.1f} px ({}), refined by bundle "
               "adjustment into camera.refined.yaml",
               first_image.parent_path().string(), camera.ModelName(), camera.width, camera.height, camera.params[0],
               exif_focal ? "from EXIF" : "1.2 x the larger side");
  return camera;
}

}  // namespace

std::vector<DatabaseImage> EnsureDatabaseImages(const Workspace& workspace, CameraModelId default_model,
                                                Database* database, bool* created, bool* guessed_camera) {
  if (created) *created = false;
  if (guessed_camera) *guessed_camera = false;
  std::vector<DatabaseImage> images = database->ReadAllImages();
  if (!images.empty()) return images;
  const std::vector<std::string> names = ListImages(workspace.Images());
  if (names.empty()) throw InputError(workspace.Images().string() + ": no images found");
  if (std::filesystem::exists(workspace.CameraYaml())) {
    const Camera camera = ReadCameraYaml(workspace.CameraYaml().string());
    if (camera.housing.IsRefractive()) {
      spdlog::info("{}: a {} camera behind a {}: its rays are refracted through the port", workspace.CameraYaml().string(),
                   camera.ModelName(), PortTypeName(camera.housing.type));
    }
    const camera_t camera_id = database->WriteCamera(camera);
    for (const std::string& name : names) database->WriteImage({0, name, camera_id});
  } else {
    // No calibration: one camera per folder of images, sized by its first image, its focal
    // length from that image's EXIF where it has one, else guessed; all refined by the mapper.
    if (guessed_camera) *guessed_camera = true;
    std::map<std::filesystem::path, camera_t> camera_of_folder;
    for (const std::string& name : names) {
      const std::filesystem::path folder = std::filesystem::path(name).parent_path();
      auto camera = camera_of_folder.find(folder);
      if (camera == camera_of_folder.end()) {
        camera = camera_of_folder.emplace(folder, database->WriteCamera(GuessCamera(workspace.Images() / name, default_model))).first;
      }
      database->WriteImage({0, name, camera->second});
    }
  }
  if (created) *created = true;
  return database->ReadAllImages();
}

}  // namespace uwsfm
