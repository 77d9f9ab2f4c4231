#include "io/colmap_model_checks.h"

#include <algorithm>

#include "core/error.h"

namespace uwsfm {

CameraModelId RequireCameraModel(const std::string& name, const std::string& where) {
  const std::optional<CameraModelId> id = CameraModelIdFromName(name);
  if (!id) {
    throw InputError(where + ": unknown camera model '" + name + "' (known: " + SupportedCameraModelNames() + ")");
  }
  return *id;
}

CameraModelId RequireCameraModel(int model_id, const std::string& where) {
  const std::optional<CameraModelId> id = CameraModelIdFromInt(model_id);
  if (!id) {
    throw InputError(where + ": unknown camera model id " + std::to_string(model_id) + " (known: " +
                     SupportedCameraModelNames() + ")");
  }
  return *id;
}

void AddCheckedCamera(Camera camera, const std::string& where, Reconstruction* reconstruction) {
  if (const std::string error = camera.ParamsError(); !error.empty()) {
    throw InputError(where + ": camera " + std::to_string(camera.camera_id) + ": " + error);
  }
  if (reconstruction->HasCamera(camera.camera_id)) {
    throw InputError(where + ": camera " + std::to_string(camera.camera_id) + " appears twice");
  }
  reconstruction->AddCamera(std::move(camera));
}

void AddCheckedImage(Image image, const std::string& where, Reconstruction* reconstruction) {
  if (!reconstruction->HasCamera(image.camera_id)) {
    throw InputError(where + ": image " + std::to_string(image.image_id) + " refers to missing camera " +
                     std::to_string(image.camera_id));
  }
  if (reconstruction->HasImage(image.image_id)) {
    throw InputError(where + ": image " + std::to_string(image.image_id) + " appears twice");
  }
  reconstruction->AddImage(std::move(image));
}

void AddCheckedPoint3D(point3D_t point3D_id, Point3D point, const std::string& where,
                       Reconstruction* reconstruction) {
  const std::string what = where + ": point " + std::to_string(point3D_id);
  if (point3D_id == kInvalidPoint3DId || reconstruction->HasPoint3D(point3D_id)) {
    throw InputError(what + ": id invalid or used twice");
  }
  if (!point.xyz.allFinite()) throw InputError(what + ": position is not finite");
  if (point.track.empty()) throw InputError(what + ": empty track");
  for (const TrackElement& element : point.track) {
    if (!reconstruction->HasImage(element.image_id)) {
      throw InputError(what + ": track references missing image " + std::to_string(element.image_id));
    }
    const Image& image = reconstruction->GetImage(element.image_id);
    if (element.point2D_idx >= image.points2D.size()) {
      throw InputError(what + ": track references 2D point " + std::to_string(element.point2D_idx) +
                       " of image " + std::to_string(element.image_id) + ", which has " +
                       std::to_string(image.points2D.size()));
    }
    if (image.points2D[element.point2D_idx].HasPoint3D()) {
      throw InputError(what + ": 2D point " + std::to_string(element.point2D_idx) + " of image " +
                       std::to_string(element.image_id) + " is already in another track");
    }
  }
  reconstruction->AddPoint3DWithId(point3D_id, std::move(point));
}

void CheckPointRefs(const std::vector<ImagePointRefs>& refs, const Reconstruction& reconstruction) {
  for (const ImagePointRefs& image_refs : refs) {
    const Image& image = reconstruction.GetImage(image_refs.image_id);
    for (std::size_t idx = 0; idx < image_refs.point3D_ids.size(); ++idx) {
      const point3D_t declared = image_refs.point3D_ids[idx];
      if (declared != image.points2D[idx].point3D_id) {
        throw InputError(image_refs.where + ": image " + std::to_string(image.image_id) + " 2D point " +
                         std::to_string(idx) + " names 3D point " +
                         (declared == kInvalidPoint3DId ? std::string("-1") : std::to_string(declared)) +
                         ", which the points file does not pair with it");
      }
    }
  }
}

std::vector<point3D_t> SortedPoint3DIds(const Reconstruction& reconstruction) {
  std::vector<point3D_t> ids;
  ids.reserve(reconstruction.Points3D().size());
  for (const auto& [id, point] : reconstruction.Points3D()) ids.push_back(id);
  std::sort(ids.begin(), ids.end());
  return ids;
}

}  // namespace uwsfm
