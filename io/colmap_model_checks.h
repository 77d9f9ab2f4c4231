#pragma once

// Validation shared by the text and binary COLMAP model readers. `where` names the file and
// line or record ("images.txt:12", "points3D.bin: point 40") that a message points to.

#include <string>
#include <vector>

#include "core/reconstruction.h"

namespace uwsfm {

CameraModelId RequireCameraModel(const std::string& name, const std::string& where);
CameraModelId RequireCameraModel(int model_id, const std::string& where);
void AddCheckedCamera(Camera camera, const std::string& where, Reconstruction* reconstruction);
void AddCheckedImage(Image image, const std::string& where, Reconstruction* reconstruction);
void AddCheckedPoint3D(point3D_t point3D_id, Point3D point, const std::string& where,
                       Reconstruction* reconstruction);

// The 3D point ids an image file declares for each 2D point; checked against the tracks of
// points3D once both are read.
struct ImagePointRefs {
  image_t image_id = 0;
  std::string where;
  std::vector<point3D_t> point3D_ids;
};
void CheckPointRefs(const std::vector<ImagePointRefs>& refs, const Reconstruction& reconstruction);

std::vector<point3D_t> SortedPoint3DIds(const Reconstruction& reconstruction);

}  // namespace uwsfm
