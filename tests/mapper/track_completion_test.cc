#include "mapper/track_completion.h"

#include <gtest/gtest.h>

namespace uwsfm {
namespace {

// Five downward cameras 3 m above a flat floor, 0.4 m apart along x, over the point `kPoint`.
// Each image has keypoint 0 at the point's exact projection and keypoint 1 ten pixels off it.
const Eigen::Vector3d kPoint(0.8, 0.1, 0.0);

Reconstruction Cameras(int count = 5) {
  Reconstruction model;
  Camera camera = MakeDefaultCamera(CameraModelId::kPinhole, 640, 480, 400);
  camera.camera_id = 1;
  model.AddCamera(camera);
  const Eigen::Quaterniond world_from_cam(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));  // looking down
  for (image_t id = 1; id <= static_cast<image_t>(count); ++id) {
    const Eigen::Vector3d centre(0.4 * (id - 1), 0, 3);
    Image image;
    image.image_id = id;
    image.name = "img" + std::to_string(id);
    image.camera_id = 1;
    image.cam_from_world = Rigid3d(world_from_cam.inverse(), -(world_from_cam.inverse() * centre));
    const Eigen::Vector2d pixel = *camera.ImgFromCam(image.cam_from_world * kPoint);
    image.points2D = {Point2D{pixel}, Point2D{pixel + Eigen::Vector2d(10, 0)}};
    model.AddImage(image);
    model.RegisterImage(id);
  }
  return model;
}

CorrespondenceGraph Graph(const std::vector<std::pair<TrackElement, TrackElement>>& matches) {
  CorrespondenceGraph graph;
  for (const auto& [a, b] : matches) graph.AddPair(a.image_id, b.image_id, {{a.point2D_idx, b.point2D_idx}});
  graph.Finalize();
  return graph;
}

TEST(CorrespondenceGraph, HoldsEveryMatchBothWaysAndKnowsTwoViewFeatures) {
  const CorrespondenceGraph graph = Graph({{{1, 0}, {2, 0}}, {{2, 0}, {3, 0}}, {{1, 1}, {4, 1}}});
  EXPECT_EQ(graph.NumMatches(), 3u);
  const auto of_2 = graph.Matches(2, 0);
  ASSERT_EQ(of_2.size(), 2u);
  EXPECT_EQ(of_2[0], (TrackElement{1, 0}));  // by image
  EXPECT_EQ(of_2[1], (TrackElement{3, 0}));
  ASSERT_EQ(graph.Matches(4, 1).size(), 1u);
  EXPECT_EQ(graph.Matches(4, 1)[0], (TrackElement{1, 1}));
  EXPECT_TRUE(graph.Matches(4, 0).empty());
  EXPECT_TRUE(graph.Matches(9, 0).empty());
  EXPECT_TRUE(graph.IsTwoViewObservation(1, 1));   // 1:1 <-> 4:1 and nothing else
  EXPECT_FALSE(graph.IsTwoViewObservation(1, 0));  // 1:0's match 2:0 has a second match
  EXPECT_FALSE(graph.IsTwoViewObservation(2, 0));
}

// The point is triangulated from images 1 and 2; image 3's keypoint 0 is matched to image 2's,
// and image 5's is matched to image 3's only through image 4's keypoint 1, which is 10 px off.
// An observation added brings its own matches within reach.
TEST(CompleteTracks, AddsMatchedObservationsThatFitAlongChainsOfMatches) {
  const auto graph = Graph({{{1, 0}, {2, 0}}, {{2, 0}, {3, 0}}, {{3, 0}, {4, 1}}, {{4, 1}, {5, 0}}});
  for (const auto& [transitivity, expected] : std::vector<std::pair<int, std::size_t>>{{0, 2}, {1, 3}, {2, 4}}) {
    Reconstruction model = Cameras();
    const point3D_t id = model.AddPoint3D(kPoint, {{1, 0}, {2, 0}});
    TrackCompletionOptions options;
    options.max_transitivity = transitivity;
    EXPECT_EQ(CompleteTracks(graph, options, {id}, &model), expected - 2) << "transitivity " << transitivity;
    EXPECT_EQ(model.GetPoint3D(id).track.size(), expected) << "transitivity " << transitivity;
  }
}

TEST(CompleteTracks, LeavesOutWhatDoesNotFitWhatHasAPointAndUnregisteredImages) {
  // 3:1 is 10 px off the point; 4:0 belongs to another point; image 5 is not registered.
  const auto graph = Graph({{{1, 0}, {3, 1}}, {{1, 0}, {4, 0}}, {{2, 0}, {5, 0}}});
  Reconstruction model = Cameras();
  model.DeregisterImage(5);
  const point3D_t id = model.AddPoint3D(kPoint, {{1, 0}, {2, 0}});
  const point3D_t other = model.AddPoint3D(kPoint, {{4, 0}, {3, 0}});
  EXPECT_EQ(CompleteTracks(graph, TrackCompletionOptions{}, {id}, &model), 0u);
  EXPECT_EQ(model.GetPoint3D(id).track.size(), 2u);
  EXPECT_EQ(model.GetPoint3D(other).track.size(), 2u);
  TrackCompletionOptions wide;
  wide.max_reprojection_error_px = 12;  // now 3:1 fits, but image 3 is in `other`'s track, not this one's
  EXPECT_EQ(CompleteTracks(graph, wide, {id}, &model), 1u);
  EXPECT_EQ(model.GetPoint3D(id).track.back(), (TrackElement{3, 1}));
}

TEST(MergeTracks, JoinsPointsLinkedByAMatchThatFitOneAnother) {
  // Points (1, 2) and (3, 4) of one feature, 2 mm apart, and a match 2:0 <-> 3:0 between them.
  const auto graph = Graph({{{2, 0}, {3, 0}}});
  Reconstruction model = Cameras();
  const point3D_t a = model.AddPoint3D(kPoint + Eigen::Vector3d(0.001, 0, 0), {{1, 0}, {2, 0}});
  const point3D_t b = model.AddPoint3D(kPoint - Eigen::Vector3d(0.001, 0, 0), {{3, 0}, {4, 0}});
  EXPECT_EQ(MergeTracks(graph, TrackCompletionOptions{}, {a, b}, &model), 1u);
  ASSERT_EQ(model.Points3D().size(), 1u);
  const Point3D& merged = model.Points3D().begin()->second;
  EXPECT_EQ(merged.track.size(), 4u);
  EXPECT_LT((merged.xyz - kPoint).norm(), 1e-9);
}

TEST(MergeTracks, KeepsApartPointsThatDoNotFitOrShareAnImage) {
  {
    // 0.1 m apart on the floor: about 13 px in every image.
    const auto graph = Graph({{{2, 0}, {3, 0}}});
    Reconstruction model = Cameras();
    const point3D_t a = model.AddPoint3D(kPoint, {{1, 0}, {2, 0}});
    const point3D_t b = model.AddPoint3D(kPoint + Eigen::Vector3d(0.1, 0, 0), {{3, 0}, {4, 0}});
    EXPECT_EQ(MergeTracks(graph, TrackCompletionOptions{}, {a, b}, &model), 0u);
    EXPECT_EQ(model.Points3D().size(), 2u);
  }
  {
    // Both tracks see image 2 (at keypoints 0 and 1): one image cannot see one point twice.
    const auto graph = Graph({{{1, 0}, {3, 0}}});
    Reconstruction model = Cameras();
    const point3D_t a = model.AddPoint3D(kPoint, {{1, 0}, {2, 0}});
    const point3D_t b = model.AddPoint3D(kPoint, {{3, 0}, {2, 1}});
    EXPECT_FALSE(TryMergePoints(a, b, 100.0, &model));
    EXPECT_EQ(MergeTracks(graph, TrackCompletionOptions{}, {a, b}, &model), 0u);
  }
}

}  // namespace
}  // namespace uwsfm
