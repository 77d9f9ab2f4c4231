#include "sim/geometry_only.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "core/angles.h"
#include "core/progress.h"
#include "core/thread_pool.h"
#include "geometry/triangulation.h"
#include "geometry/two_view.h"
#include "io/database.h"
#include "sim/noise.h"

namespace uwsfm::sim {
namespace {

// Points binned in square cells of the horizontal plane, for footprint queries.
class PointGrid {
 public:
  PointGrid(const std::vector<Eigen::Vector3d>& points, double cell) : points_(points), cell_(cell) {
    for (std::size_t i = 0; i < points.size(); ++i) cells_[Key(points[i].x(), points[i].y())].push_back(i);
  }
  template <typename F>
  void ForEachNear(const Eigen::Vector2d& centre, double radius, F&& visit) const {
    const std::int64_t x0 = Index(centre.x() - radius), x1 = Index(centre.x() + radius);
    const std::int64_t y0 = Index(centre.y() - radius), y1 = Index(centre.y() + radius);
    for (std::int64_t y = y0; y <= y1; ++y) {
      for (std::int64_t x = x0; x <= x1; ++x) {
        const auto it = cells_.find(Pack(x, y));
        if (it == cells_.end()) continue;
        for (const std::size_t i : it->second) visit(i);
      }
    }
  }

 private:
  std::int64_t Index(double v) const { return static_cast<std::int64_t>(std::floor(v / cell_)); }
  static std::int64_t Pack(std::int64_t x, std::int64_t y) { return (x << 32) ^ (y & 0xffffffff); }
  std::int64_t Key(double x, double y) const { return Pack(Index(x), Index(y)); }
  const std::vector<Eigen::Vector3d>& points_;
  double cell_;
  std::unordered_map<std::int64_t, std::vector<std::size_t>> cells_;
};

struct ImageObservations {
  FeatureKeypoints keypoints;
  std::vector<std::pair<std::size_t, point2D_t>> point_to_keypoint;  // sorted by point
};

// The true relative pose, and the matches within max_error_deg of its epipolar planes: what a
// perfect RANSAC would return.
TwoViewGeometry TrueTwoViewGeometry(const Camera& camera, const FeatureKeypoints& keypoints1,
                                    const FeatureKeypoints& keypoints2, const FeatureMatches& matches,
                                    const Rigid3d& cam2_from_cam1, double max_error_deg) {
  TwoViewGeometry geometry;
  geometry.config = TwoViewGeometry::kCalibrated;
  geometry.cam2_from_cam1 = Rigid3d(cam2_from_cam1.rotation, cam2_from_cam1.translation.normalized());
  geometry.E = EssentialMatrix(cam2_from_cam1);
  const double max_error = std::sin(max_error_deg * kDegToRad);
  for (const FeatureMatch& match : matches) {
    const FeatureKeypoint& k1 = keypoints1[match.point2D_idx1];
    const FeatureKeypoint& k2 = keypoints2[match.point2D_idx2];
    const auto ray1 = camera.RayFromImg(Eigen::Vector2d(k1.x, k1.y));
    const auto ray2 = camera.RayFromImg(Eigen::Vector2d(k2.x, k2.y));
    if (!ray1 || !ray2) continue;
    if (camera.housing.IsRefractive()) {
      // Rays with origins meet in no epipolar plane: both within the bound of where they meet.
      const std::vector<BearingObservation> rays{{Rigid3d(), ray1->direction, ray1->origin},
                                                 {cam2_from_cam1, ray2->direction, ray2->origin}};
      const std::optional<Eigen::Vector3d> point = TriangulatePoint(rays);
      if (point && IsInFront(rays[0], *point) && IsInFront(rays[1], *point) &&
          std::max(AngularError(rays[0], *point), AngularError(rays[1], *point)) <= max_error_deg * kDegToRad) {
        geometry.inlier_matches.push_back(match);
      }
      continue;
    }
    // Angle between f2 and the epipolar plane of f1.
    const Eigen::Vector3d normal = geometry.E * ray1->direction;
    if (std::abs(ray2->direction.dot(normal)) <= max_error * normal.norm()) geometry.inlier_matches.push_back(match);
  }
  return geometry;
}

}  // namespace

GeometryOnlySummary WriteGeometryOnlySurvey(const Terrain& terrain, const Camera& camera,
                                            const std::vector<std::string>& names,
                                            const std::vector<Rigid3d>& cams_from_world,
                                            const GeometryOnlyOptions& options, std::uint64_t seed, int threads,
                                            Database* database) {
  GeometryOnlySummary summary;
  TwoViewOptions verification;
  verification.min_inliers = options.min_matches;
  const std::size_t num_images = names.size();
  // The farthest any image sees on the floor: bearings at the image corners, over the highest camera.
  double max_tan = 0, max_height = 0;
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(0, 0), Eigen::Vector2d(camera.width, camera.height),
                                       Eigen::Vector2d(0, camera.height), Eigen::Vector2d(camera.width, 0)}) {
    const Eigen::Vector3d bearing = camera.RayFromImg(corner).value_or(Ray3d{{}, Eigen::Vector3d::UnitZ()}).direction;
    max_tan = std::max(max_tan, bearing.head<2>().norm() / std::max(bearing.z(), 0.2));
  }
  for (const Rigid3d& cam_from_world : cams_from_world) {
    const Eigen::Vector3d centre = cam_from_world.InverseTranslation();
    max_height = std::max(max_height, centre.z() - terrain.Height(centre.x(), centre.y()));
  }
  const double reach = 1.3 * max_height * max_tan + 0.5;

  // Seafloor points at the density that gives each footprint about points_per_image.
  const Eigen::Vector2d extent = terrain.MaxXY() - terrain.MinXY();
  const double footprint_area = std::pow(max_height * max_tan * std::sqrt(2.0), 2) * 0.5;
  const std::size_t num_points = static_cast<std::size_t>(options.points_per_image / footprint_area * extent.prod());
  std::vector<Eigen::Vector3d> points(num_points);
  ParallelFor(num_points, threads, [&](std::size_t i) {
    const double x = terrain.MinXY().x() + extent.x() * HashToUnit(Hash(seed, static_cast<std::int64_t>(i), 0));
    const double y = terrain.MinXY().y() + extent.y() * HashToUnit(Hash(seed, static_cast<std::int64_t>(i), 1));
    points[i] = Eigen::Vector3d(x, y, terrain.Height(x, y));
  });
  summary.num_points = num_points;
  const PointGrid grid(points, 1.0);

  std::vector<ImageObservations> observations(num_images);
  std::vector<char> weak(num_images);
  ParallelFor(num_images, threads, [&](std::size_t j) {
    weak[j] = HashToUnit(Hash(seed + 1, static_cast<std::int64_t>(j), 0)) < options.weak_image_fraction;
    const double detection_rate = weak[j] ? options.weak_detection_rate : options.detection_rate;
    const Rigid3d& cam_from_world = cams_from_world[j];
    std::vector<std::size_t> candidates;
    grid.ForEachNear(cam_from_world.InverseTranslation().head<2>(), reach, [&](std::size_t i) { candidates.push_back(i); });
    std::sort(candidates.begin(), candidates.end());
    ImageObservations& image = observations[j];
    for (const std::size_t i : candidates) {
      const std::uint64_t h = Hash(seed + 2, static_cast<std::int64_t>(i), static_cast<std::int64_t>(j));
      if (HashToUnit(h) >= detection_rate) continue;
      const auto pixel = camera.ImgFromPoint(cam_from_world * points[i]);
      if (!pixel || !camera.IsInImage(*pixel)) continue;
      const Eigen::Vector2d noisy = *pixel + options.pixel_noise * Eigen::Vector2d(HashToNormal(h + 1), HashToNormal(h + 2));
      if (!camera.IsInImage(noisy)) continue;
      image.point_to_keypoint.emplace_back(i, static_cast<point2D_t>(image.keypoints.size()));
      const float scale = static_cast<float>(1.5 + 4.0 * HashToUnit(h + 3));
      image.keypoints.push_back({static_cast<float>(noisy.x()), static_cast<float>(noisy.y()), scale, 0, 0, scale});
    }
  });

  // Candidate pairs: images whose footprints can overlap.
  std::vector<Eigen::Vector3d> centres(num_images);
  for (std::size_t j = 0; j < num_images; ++j) centres[j] = cams_from_world[j].InverseTranslation();
  const PointGrid centre_grid(centres, reach);
  std::vector<std::vector<std::pair<image_t, TwoViewGeometry>>> pair_geometries(num_images);
  std::vector<std::vector<FeatureMatches>> pair_matches(num_images);
  Progress progress("simulate", num_images, "images");
  ParallelFor(num_images, threads, [&](std::size_t j1) {
    std::vector<std::size_t> others;
    centre_grid.ForEachNear(centres[j1].head<2>(), 2 * reach, [&](std::size_t j2) {
      if (j2 > j1 && (centres[j2] - centres[j1]).head<2>().norm() < 2 * reach) others.push_back(j2);
    });
    std::sort(others.begin(), others.end());
    const ImageObservations& a = observations[j1];
    for (const std::size_t j2 : others) {
      const ImageObservations& b = observations[j2];
      FeatureMatches matches;
      std::size_t ia = 0, ib = 0;
      while (ia < a.point_to_keypoint.size() && ib < b.point_to_keypoint.size()) {
        if (a.point_to_keypoint[ia].first < b.point_to_keypoint[ib].first) {
          ++ia;
        } else if (a.point_to_keypoint[ia].first > b.point_to_keypoint[ib].first) {
          ++ib;
        } else {
          matches.push_back({a.point_to_keypoint[ia++].second, b.point_to_keypoint[ib++].second});
        }
      }
      if (static_cast<int>(matches.size()) < options.min_matches) continue;
      const std::size_t true_matches = matches.size();
      const std::size_t num_outliers = static_cast<std::size_t>(options.outlier_fraction * true_matches);
      for (std::size_t k = 0; k < num_outliers; ++k) {
        const std::uint64_t h = Hash(seed + 3, static_cast<std::int64_t>(j1 * num_images + j2), static_cast<std::int64_t>(k));
        matches.push_back({static_cast<point2D_t>(Hash(h) % a.keypoints.size()),
                           static_cast<point2D_t>(Hash(h + 1) % b.keypoints.size())});
      }
      TwoViewGeometry geometry = options.true_geometry
                                     ? TrueTwoViewGeometry(camera, a.keypoints, b.keypoints, matches,
                                                           cams_from_world[j2] * cams_from_world[j1].Inverse(),
                                                           options.max_epipolar_error_deg)
                                     : EstimateTwoViewGeometry(camera, a.keypoints, camera, b.keypoints, matches, verification);
      if (geometry.config == TwoViewGeometry::kDegenerate) continue;
      if (static_cast<int>(geometry.inlier_matches.size()) < options.min_matches) continue;
      pair_geometries[j1].emplace_back(static_cast<image_t>(j2), std::move(geometry));
      pair_matches[j1].push_back(std::move(matches));
    }
    progress.Advance();
  });
  progress.Finish();

  // One transaction, written in image order: the same database whatever the thread count.
  Database::Transaction transaction(database);
  Camera stored = camera;
  const camera_t camera_id = database->WriteCamera(stored);
  std::vector<image_t> ids(num_images);
  double keypoint_sum = 0, inlier_sum = 0;
  for (std::size_t j = 0; j < num_images; ++j) {
    ids[j] = database->WriteImage({0, names[j], camera_id});
    database->WriteKeypoints(ids[j], observations[j].keypoints);
    keypoint_sum += observations[j].keypoints.size();
    summary.num_weak_images += weak[j];
  }
  for (std::size_t j1 = 0; j1 < num_images; ++j1) {
    for (std::size_t k = 0; k < pair_geometries[j1].size(); ++k) {
      const auto& [j2, geometry] = pair_geometries[j1][k];
      database->WriteMatches(ids[j1], ids[j2], pair_matches[j1][k]);
      database->WriteTwoViewGeometry(ids[j1], ids[j2], geometry);
      inlier_sum += geometry.inlier_matches.size();
      ++summary.num_pairs;
    }
  }
  transaction.Commit();
  summary.mean_keypoints = num_images ? keypoint_sum / num_images : 0;
  summary.mean_inliers = summary.num_pairs ? inlier_sum / summary.num_pairs : 0;
  return summary;
}

}  // namespace uwsfm::sim
