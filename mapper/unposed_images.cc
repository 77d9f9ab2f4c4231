#include "mapper/unposed_images.h"

#include <set>

#include "io/database.h"

namespace uwsfm {

Reconstruction UnposedImages(const Database& database, const std::vector<image_t>& subset) {
  Reconstruction model;
  const std::set<image_t> wanted(subset.begin(), subset.end());
  for (const Camera& camera : database.ReadAllCameras()) model.AddCamera(camera);
  for (const DatabaseImage& stored : database.ReadAllImages()) {
    if (!wanted.empty() && !wanted.count(stored.image_id)) continue;
    Image image;
    image.image_id = stored.image_id;
    image.name = stored.name;
    image.camera_id = stored.camera_id;
    for (const FeatureKeypoint& keypoint : database.ReadKeypoints(stored.image_id)) {
      Point2D point;
      point.xy = Eigen::Vector2d(keypoint.x, keypoint.y);
      image.points2D.push_back(point);
    }
    model.AddImage(std::move(image));
  }
  return model;
}

}  // namespace uwsfm
