#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/rigid3.h"
#include "sim/terrain.h"

namespace uwsfm {
class Database;
}

namespace uwsfm::sim {

// A survey without images: terrain points projected into every camera give keypoints, matches
// and verified two-view geometries, written straight into the database, so that the mapper can
// be tested and benchmarked on 10,000+ images in seconds.
struct GeometryOnlyOptions {
  double points_per_image = 800;    // seafloor point density, as points per image footprint
  double detection_rate = 0.8;      // a visible point is detected with this probability
  double pixel_noise = 0.5;         // keypoint noise std, px
  double outlier_fraction = 0.1;    // wrong matches added to each pair, relative to its true matches
  double weak_image_fraction = 0.02;  // images that see almost nothing (murky water, a bad frame)
  double weak_detection_rate = 0.03;
  int min_matches = 15;             // fewer verified matches: no pair
  // Each pair's two-view geometry is estimated from its own noisy keypoints and matches by the
  // verification `uwsfm match` runs (geometry/two_view.h, its defaults), so a mapper test sees
  // the relative poses a real survey gives it. true: the true relative pose and the matches
  // within max_epipolar_error_deg of its epipolar planes (a perfect RANSAC), for a test that
  // wants the truth explicitly.
  bool true_geometry = false;
  double max_epipolar_error_deg = 0.3;  // the true geometry's inlier threshold
};

struct GeometryOnlySummary {
  std::size_t num_points = 0, num_pairs = 0, num_weak_images = 0;
  double mean_keypoints = 0, mean_inliers = 0;
};

// Writes camera, images (named `names`), keypoints, matches and two-view geometries.
// Deterministic for a seed, whatever the thread count.
GeometryOnlySummary WriteGeometryOnlySurvey(const Terrain& terrain, const Camera& camera,
                                            const std::vector<std::string>& names,
                                            const std::vector<Rigid3d>& cams_from_world,
                                            const GeometryOnlyOptions& options, std::uint64_t seed, int threads,
                                            Database* database);

}  // namespace uwsfm::sim
