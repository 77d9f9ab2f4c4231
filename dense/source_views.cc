#include "dense/source_views.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/angles.h"

namespace uwsfm {

std::vector<SourceView> SelectSourceViews(const Reconstruction& model, image_t reference,
                                          const SourceViewOptions& options) {
  const Image& image = model.GetImage(reference);
  const Eigen::Vector3d centre = image.CentreInWorld();
  const double min_angle = options.min_triangulation_angle_deg * kDegToRad;
  const double full_angle = options.full_triangulation_angle_deg * kDegToRad;
  // Per candidate: its shared points (by index among the reference's) and their parallax weights.
  std::map<image_t, std::vector<std::pair<std::size_t, double>>> shared;
  std::size_t num_points = 0;
  for (const Point2D& point2D : image.points2D) {
    if (!point2D.HasPoint3D()) continue;
    const Point3D& point = model.GetPoint3D(point2D.point3D_id);
    const Eigen::Vector3d ray = (point.xyz - centre).normalized();
    for (const TrackElement& element : point.track) {
      if (element.image_id == reference || !model.GetImage(element.image_id).registered) continue;
      const Eigen::Vector3d other = (point.xyz - model.GetImage(element.image_id).CentreInWorld()).normalized();
      const double angle = std::acos(std::clamp(ray.dot(other), -1.0, 1.0));
      shared[element.image_id].emplace_back(
          num_points, std::clamp((angle - min_angle) / std::max(full_angle - min_angle, 1e-9), 0.0, 1.0));
    }
    ++num_points;
  }
  // Greedy by coverage: a point already seen by k chosen sources counts 1 / (1 + k) more, so
  // that the sources spread over the image instead of piling on one side of it.
  std::vector<int> chosen_seeing(num_points, 0);
  std::vector<SourceView> sources;
  std::map<image_t, std::vector<std::pair<std::size_t, double>>> candidates;
  for (auto& [image_id, points] : shared) {
    double score = 0;
    for (const auto& [index, weight] : points) score += weight;
    if (static_cast<int>(points.size()) >= options.min_shared_points && score > 0) candidates[image_id] = std::move(points);
  }
  while (static_cast<int>(sources.size()) < options.max_sources && !candidates.empty()) {
    auto best = candidates.end();
    double best_gain = -1;
    for (auto candidate = candidates.begin(); candidate != candidates.end(); ++candidate) {
      double gain = 0;
      for (const auto& [index, weight] : candidate->second) gain += weight / (1 + chosen_seeing[index]);
      if (gain > best_gain) best_gain = gain, best = candidate;  // ties: the lower id, met first
    }
    SourceView view;
    view.image_id = best->first;
    view.shared_points = static_cast<int>(best->second.size());
    for (const auto& [index, weight] : best->second) {
      view.score += weight;
      ++chosen_seeing[index];
    }
    sources.push_back(view);
    candidates.erase(best);
  }
  return sources;
}

}  // namespace uwsfm
