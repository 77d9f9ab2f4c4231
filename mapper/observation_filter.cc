#include "mapper/observation_filter.h"

#include <cmath>

#include "core/angles.h"
#include "geometry/triangulation.h"

namespace uwsfm {

std::size_t FilterObservations(double max_error_px, double min_angle_deg, const std::set<image_t>& images,
                               Reconstruction* reconstruction) {
  std::set<point3D_t> points;
  if (images.empty()) {
    for (const auto& [id, point] : reconstruction->Points3D()) points.insert(id);
  } else {
    for (const image_t image_id : images) {
      for (const Point2D& point2D : reconstruction->GetImage(image_id).points2D) {
        if (point2D.HasPoint3D()) points.insert(point2D.point3D_id);
      }
    }
  }
  const double min_angle = min_angle_deg * kDegToRad;
  std::size_t removed = 0;
  for (const point3D_t id : points) {
    if (!reconstruction->HasPoint3D(id)) continue;
    const Point3D point = reconstruction->GetPoint3D(id);
    for (const TrackElement& element : point.track) {
      const Image& image = reconstruction->GetImage(element.image_id);
      const auto pixel = reconstruction->GetCamera(image.camera_id).ImgFromPoint(image.cam_from_world * point.xyz);
      if (!pixel || (*pixel - image.points2D[element.point2D_idx].xy).norm() > max_error_px) {
        if (!reconstruction->HasPoint3D(id)) break;
        reconstruction->DeleteObservation(element.image_id, element.point2D_idx);
        ++removed;
      }
    }
    if (!reconstruction->HasPoint3D(id)) continue;
    std::vector<Eigen::Vector3d> centres;
    for (const TrackElement& element : reconstruction->GetPoint3D(id).track) {
      centres.push_back(reconstruction->GetImage(element.image_id).CentreInWorld());
    }
    if (MaxTriangulationAngle(centres, reconstruction->GetPoint3D(id).xyz) < min_angle) reconstruction->DeletePoint3D(id);
  }
  return removed;
}

}  // namespace uwsfm
