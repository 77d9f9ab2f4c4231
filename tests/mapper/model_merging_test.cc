#include "mapper/model_merging.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace uwsfm
