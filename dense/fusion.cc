#include "dense/fusion.h"

#include <cmath>
#include <optional>

#include "core/angles.h"
#include "core/thread_pool.h"

namespace uwsfm {
namespace {

// The world point and normal of pixel (x, y) of a view (pixel centres at +0.5).
struct Surfel {
  Eigen::Vector3d xyz;
  Eigen::Vector3d normal;
};

std::optional<Surfel> SurfelOf(const DepthView& view, const Rigid3d& world_from_cam, int x, int y) {
  const std::size_t index = static_cast<std::size_t>(y) * view.depth.width + x;
  const std::optional<PixelRay> ray = view.camera.RayAt(x + 0.5, y + 0.5);
  if (!ray) return std::nullopt;
  return Surfel{world_from_cam * ray->PointAtDepth(view.depth.depth[index]),
                world_from_cam.rotation * view.depth.normal[index].cast<double>()};
}

}  // namespace

std::vector<FusedPoint> FuseView(const DepthView& view, std::size_t index,
                                 const std::vector<std::pair<std::size_t, const DepthView*>>& neighbours,
                                 const FusionOptions& options) {
  const Rigid3d world_from_cam = view.cam_from_world.Inverse();
  std::vector<Rigid3d> neighbour_world_from_cam;
  for (const auto& [j, other] : neighbours) neighbour_world_from_cam.push_back(other->cam_from_world.Inverse());
  const double cos_normal = std::cos(options.max_normal_angle_deg * kDegToRad);
  const DepthMap& map = view.depth;
  const bool coloured = view.colour.type() == CV_8UC3 && view.colour.cols == map.width && view.colour.rows == map.height;
  std::vector<FusedPoint> points;
  for (int y = 0; y < map.height; ++y) {
    for (int x = 0; x < map.width; ++x) {
      if (!(map.DepthAt(x, y) > 0)) continue;
      const std::optional<Surfel> own = SurfelOf(view, world_from_cam, x, y);
      if (!own) continue;
      const Surfel& surfel = *own;
      Eigen::Vector3d sum_xyz = surfel.xyz, sum_normal = surfel.normal;
      int agreeing = 1;
      bool owned = true;  // no lower-numbered view agrees
      for (std::size_t k = 0; k < neighbours.size(); ++k) {
        const DepthView& other = *neighbours[k].second;
        const Eigen::Vector3d in_other = other.cam_from_world * surfel.xyz;
        const std::optional<Eigen::Vector2d> pixel = other.camera.Project(in_other);
        if (!pixel) continue;
        const int u = static_cast<int>(std::floor(pixel->x())), v = static_cast<int>(std::floor(pixel->y()));
        if (u < 0 || v < 0 || u >= other.depth.width || v >= other.depth.height) continue;
        const float depth = other.depth.DepthAt(u, v);
        if (!(depth > 0) || std::abs(depth - in_other.z()) > options.max_depth_difference * in_other.z()) continue;
        const std::optional<Surfel> seen = SurfelOf(other, neighbour_world_from_cam[k], u, v);
        if (!seen || seen->normal.dot(surfel.normal) < cos_normal) continue;
        sum_xyz += seen->xyz;
        sum_normal += seen->normal;
        ++agreeing;
        if (neighbours[k].first < index) owned = false;
      }
      if (agreeing < options.min_consistent_views || !owned) continue;
      FusedPoint point;
      point.xyz = (sum_xyz / agreeing).cast<float>();
      point.normal = sum_normal.normalized().cast<float>();
      point.views = agreeing;
      if (coloured) {
        const cv::Vec3b bgr = view.colour.at<cv::Vec3b>(y, x);
        point.colour = {bgr[2], bgr[1], bgr[0]};
      }
      points.push_back(point);
    }
  }
  return points;
}

std::vector<FusedPoint> FuseDepthMaps(const std::vector<DepthView>& views, const FusionOptions& options) {
  std::vector<std::vector<FusedPoint>> by_view(views.size());
  ParallelFor(views.size(), options.threads, [&](std::size_t i) {
    std::vector<std::pair<std::size_t, const DepthView*>> neighbours;
    for (const int j : views[i].neighbours) neighbours.emplace_back(static_cast<std::size_t>(j), &views[j]);
    by_view[i] = FuseView(views[i], i, neighbours, options);
  });
  std::vector<FusedPoint> points;
  for (auto& view_points : by_view) points.insert(points.end(), view_points.begin(), view_points.end());
  return points;
}

}  // namespace uwsfm
