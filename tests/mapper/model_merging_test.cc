#include "mapper/model_merging.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

namespace uwsfm {
namespace {

TEST(TrackBuilder, JoinsLinkedObservationsAndDropsContradictions) {
  TrackBuilder builder;
  builder.Link({1, 0}, {2, 0});
  builder.Link({3, 5}, {2, 0});
  builder.Link({4, 1}, {5, 1});
  builder.Link({4, 2}, {5, 1});  // image 4 at two keypoints of one track: it cannot be both
  const auto tracks = builder.Tracks();
  ASSERT_EQ(tracks.size(), 1u);
  EXPECT_EQ(tracks[0], (std::vector<TrackElement>{{1, 0}, {2, 0}, {3, 5}}));
}

TEST(MergeSubModels, OnePointFromTwoSubModelsSharingAnImage) {
  // Three downward cameras over one point; sub-model A sees it from images 1, 2, B from 2, 3.
  Camera camera = MakeDefaultCamera(CameraModelId::kPinhole, 640, 480, 400);
  camera.camera_id = 1;
  const Eigen::Vector3d point(0.2, -0.1, -50);
  std::map<image_t, Rigid3d> poses;
  Reconstruction a, b;
  a.AddCamera(camera);
  b.AddCamera(camera);
  for (image_t id = 1; id <= 3; ++id) {
    const Eigen::Quaterniond world_from_cam(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
    const Eigen::Vector3d centre(0.5 * id - 1.0, 0, -47);
    poses[id] = Rigid3d(world_from_cam.inverse(), -(world_from_cam.inverse() * centre));
    Image image;
    image.image_id = id;
    image.name = "img" + std::to_string(id);
    image.camera_id = 1;
    image.cam_from_world = poses[id];
    image.points2D.push_back(Point2D{*camera.ImgFromCam(poses[id] * point)});
    if (id <= 2) a.AddImage(image), a.RegisterImage(id);
    if (id >= 2) b.AddImage(image), b.RegisterImage(id);
  }
  a.AddPoint3D(point + Eigen::Vector3d(0.01, 0, 0), {{1, 0}, {2, 0}});
  b.AddPoint3D(point - Eigen::Vector3d(0.01, 0, 0), {{2, 0}, {3, 0}});
  const Reconstruction merged = MergeSubModels({&a, &b}, poses, MergeOptions{});
  EXPECT_EQ(merged.NumRegisteredImages(), 3u);
  ASSERT_EQ(merged.Points3D().size(), 1u);
  const Point3D& merged_point = merged.Points3D().begin()->second;
  EXPECT_EQ(merged_point.track.size(), 3u);
  EXPECT_LT((merged_point.xyz - point).norm(), 1e-6);  // re-triangulated at the given poses
}

// A track seen by four images, one of whose keypoints its lens model cannot invert (beyond the
// largest radius a barrel-distorted SIMPLE_RADIAL reaches): that observation is left out, the
// point is kept from the other three.
TEST(TriangulateTracks, AnObservationWithoutABearingIsDroppedNotTheTrack) {
  Camera pinhole = MakeDefaultCamera(CameraModelId::kPinhole, 640, 480, 400);
  pinhole.camera_id = 1;
  Camera barrel = MakeDefaultCamera(CameraModelId::kSimpleRadial, 640, 480, 400);
  barrel.camera_id = 2;
  barrel.params[3] = -0.5;  // distorted radius at most 0.54 (218 px from the centre)
  Reconstruction model;
  model.AddCamera(pinhole);
  model.AddCamera(barrel);
  const Eigen::Vector3d point(0.2, -0.1, -50);
  for (image_t id = 1; id <= 4; ++id) {
    const Eigen::Quaterniond world_from_cam(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
    const Eigen::Vector3d centre(0.5 * id - 1.0, 0, -47);
    Image image;
    image.image_id = id;
    image.name = "img" + std::to_string(id);
    image.camera_id = id == 4 ? 2 : 1;
    image.cam_from_world = Rigid3d(world_from_cam.inverse(), -(world_from_cam.inverse() * centre));
    const Eigen::Vector2d pixel = id == 4 ? Eigen::Vector2d(635, 475) : *pinhole.ImgFromCam(image.cam_from_world * point);
    image.points2D.push_back(Point2D{pixel});
    model.AddImage(image);
    model.RegisterImage(id);
  }
  ASSERT_FALSE(barrel.CamFromImg(Eigen::Vector2d(635, 475)).has_value());
  TriangulateTracks({{{1, 0}, {2, 0}, {3, 0}, {4, 0}}}, MergeOptions{}, &model);
  ASSERT_EQ(model.Points3D().size(), 1u);
  const Point3D& triangulated = model.Points3D().begin()->second;
  EXPECT_EQ(triangulated.track, (std::vector<TrackElement>{{1, 0}, {2, 0}, {3, 0}}));
  EXPECT_LT((triangulated.xyz - point).norm(), 1e-6);
}

// Images 1-3 share many points; image 4 shares 8 with image 3 and 4 with image 2. Image 4
// keeps its edge to image 3 (else its pose would stay the sub-model's while the others move);
// a weak pair of two joined images adds nothing.
TEST(RelativeEdges, AnImageNoStrongPairJoinsKeepsItsWeakerPairs) {
  Reconstruction model;
  Camera camera = MakeDefaultCamera(CameraModelId::kPinhole, 640, 480, 400);
  camera.camera_id = 1;
  model.AddCamera(camera);
  for (image_t id = 1; id <= 4; ++id) {
    Image image;
    image.image_id = id;
    image.name = "img" + std::to_string(id);
    image.camera_id = 1;
    image.cam_from_world = Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * id, Eigen::Vector3d::UnitZ())),
                                   Eigen::Vector3d(0.5 * id, 0, 0));
    model.AddImage(image);
    model.RegisterImage(id);
  }
  const SharedPoints shared{{{1, 2}, 20}, {{1, 3}, 20}, {{2, 3}, 20}, {{3, 4}, 8}, {{2, 4}, 4}};
  const SharedPoints weak_again{{{1, 2}, 8}};
  const std::vector<RelativePoseEdge> edges = RelativeEdges({&model, &model}, {&shared, &weak_again}, 15, 6);
  std::set<std::pair<image_t, image_t>> pairs;
  for (const RelativePoseEdge& edge : edges) pairs.insert({edge.image_id1, edge.image_id2});
  EXPECT_EQ(pairs, (std::set<std::pair<image_t, image_t>>{{1, 2}, {1, 3}, {2, 3}, {3, 4}}));
  EXPECT_EQ(edges.size(), 4u);
  const auto alone = std::find_if(edges.begin(), edges.end(), [](const RelativePoseEdge& e) { return e.image_id2 == 4; });
  ASSERT_NE(alone, edges.end());
  const Rigid3d expected = model.GetImage(4).cam_from_world * model.GetImage(3).cam_from_world.Inverse();
  EXPECT_LT((alone->cam2_from_cam1.translation - expected.translation).norm(), 1e-12);
  EXPECT_LT(alone->cam2_from_cam1.rotation.angularDistance(expected.rotation), 1e-12);
}

}  // namespace
}  // namespace uwsfm
