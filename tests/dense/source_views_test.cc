// Source views for a depth map, chosen from the sparse model by shared points and parallax.

#include "dense/source_views.h"

#include <gtest/gtest.h>

#include "tests/geometry/looking_down.h"

namespace uwsfm {
namespace {

// Cameras 3 m above 200 points on the floor, at x = `positions` (m); image i sees the points
// with index in [from_i, to_i).
Reconstruction LineOfViews(const std::vector<double>& positions, const std::vector<std::pair<int, int>>& seen) {
  Reconstruction model;
  Camera camera = MakeDefaultCamera(CameraModelId::kPinhole, 640, 480, 500);
  camera.camera_id = 1;
  model.AddCamera(camera);
  for (std::size_t i = 0; i < positions.size(); ++i) {
    Image image;
    image.image_id = static_cast<image_t>(i + 1);
    image.name = "img" + std::to_string(i + 1);
    image.camera_id = 1;
    image.cam_from_world = testing::LookingDownFrom(Eigen::Vector3d(positions[i], 0, 3), 0.0);
    image.points2D.resize(200);
    model.AddImage(image);
    model.RegisterImage(image.image_id);
  }
  for (int p = 0; p < 200; ++p) {
    std::vector<TrackElement> track;
    for (std::size_t i = 0; i < positions.size(); ++i) {
      if (p >= seen[i].first && p < seen[i].second) track.push_back({static_cast<image_t>(i + 1), static_cast<point2D_t>(p)});
    }
    if (track.size() >= 2) model.AddPoint3D(Eigen::Vector3d(-1 + 0.01 * p, 0.3 * std::sin(p), 0), track);
  }
  return model;
}

// Image 2 was taken 1 cm from image 1 and shares all 200 of its points; image 3, 0.5 m along
// the line (10 degrees of parallax), shares 120; image 4 shares 10.
TEST(SourceViews, ANeighbourWithParallaxComesBeforeANearDuplicate) {
  const Reconstruction model = LineOfViews({0.0, 0.01, 0.5, 1.5}, {{0, 200}, {0, 200}, {80, 200}, {190, 200}});
  const std::vector<SourceView> sources = SelectSourceViews(model, 1);
  ASSERT_EQ(sources.size(), 1u);  // the duplicate has no parallax to count, image 4 too few points
  EXPECT_EQ(sources[0].image_id, 3u);
  EXPECT_EQ(sources[0].shared_points, 120);

  SourceViewOptions options;
  options.min_triangulation_angle_deg = 0;  // parallax no longer required: the duplicate counts
  options.full_triangulation_angle_deg = 0;
  const std::vector<SourceView> any = SelectSourceViews(model, 1, options);
  ASSERT_EQ(any.size(), 2u);
  EXPECT_EQ(any[0].image_id, 2u);
  EXPECT_EQ(any[1].image_id, 3u);
}

}  // namespace
}  // namespace uwsfm
