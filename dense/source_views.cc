#include "dense/source_views.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace uwsfm {

std::vector<SourceView> SelectSourceViews(const Reconstruction& model, image_t reference,
                                          const SourceViewOptions& options) {
  const Image& image = model.GetImage(reference);
  const Eigen::Vector3d centre = image.CentreInWorld();
  const double min_angle = options.min_triangulation_angle_deg * M_PI / 180.0;
  const double full_angle = options.full_triangulation_angle_deg * M_PI / 180.0;
  std::map<image_t, SourceView> views;
  for (const Point2D& point2D : image.points2D) {
    if (!point2D.HasPoint3D()) continue;
    const Point3D& point = model.GetPoint3D(point2D.point3D_id);
    const Eigen::Vector3d ray = (point.xyz - centre).normalized();
    for (const TrackElement& element : point.track) {
      if (element.image_id == reference || !model.GetImage(element.image_id).registered) continue;
      const Eigen::Vector3d other = (point.xyz - model.GetImage(element.image_id).CentreInWorld()).normalized();
      const double angle = std::acos(std::clamp(ray.dot(other), -1.0, 1.0));
      SourceView& view = views[element.image_id];
      view.image_id = element.image_id;
      ++view.shared_points;
      view.score += std::clamp((angle - min_angle) / std::max(full_angle - min_angle, 1e-9), 0.0, 1.0);
    }
  }
  std::vector<SourceView> sources;
  for (const auto& [image_id, view] : views) {
    if (view.shared_points >= options.min_shared_points && view.score > 0) sources.push_back(view);
  }
  std::stable_sort(sources.begin(), sources.end(), [](const SourceView& a, const SourceView& b) { return a.score > b.score; });
  if (static_cast<int>(sources.size()) > options.max_sources) sources.resize(options.max_sources);
  return sources;
}

}  // namespace uwsfm
