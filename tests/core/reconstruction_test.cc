#include "core/reconstruction.h"

#include <gtest/gtest.h>

namespace uwsfm {
namespace {

// Two cameras 1 m apart looking along +z at points 5 m away, each image with 4 2D points.
Reconstruction TwoViewScene() {
  Reconstruction reconstruction;
  reconstruction.AddCamera(MakeDefaultCamera(CameraModelId::kPinhole, 640, 480, 500));
  for (image_t id : {1u, 2u}) {
    Image image;
    image.image_id = id;
    image.name = "img" + std::to_string(id) + ".png";
    image.camera_id = 0;
    image.cam_from_world = Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(id == 1 ? 0.0 : -1.0, 0, 0));
    image.points2D.resize(4);
    reconstruction.AddImage(image);
    reconstruction.RegisterImage(id);
  }
  return reconstruction;
}

TEST(Reconstruction, PointsAndObservationsStayConsistent) {
  Reconstruction reconstruction = TwoViewScene();
  const point3D_t id = reconstruction.AddPoint3D(Eigen::Vector3d(0, 0, 5), {{1, 0}, {2, 0}});
  EXPECT_EQ(reconstruction.GetImage(1).points2D[0].point3D_id, id);
  EXPECT_EQ(reconstruction.GetImage(2).NumPoints3D(), 1u);
  EXPECT_THROW(reconstruction.AddPoint3D(Eigen::Vector3d(1, 0, 5), {{1, 0}, {2, 1}}), std::invalid_argument);
  EXPECT_THROW(reconstruction.AddPoint3D(Eigen::Vector3d(1, 0, 5), {{1, 9}}), std::out_of_range);
  EXPECT_THROW(reconstruction.AddPoint3D(Eigen::Vector3d(1, 0, 5), {{7, 0}}), std::out_of_range);
  EXPECT_EQ(reconstruction.NumObservations(), 2u);
  EXPECT_DOUBLE_EQ(reconstruction.MeanTrackLength(), 2.0);
  EXPECT_DOUBLE_EQ(reconstruction.MeanObservationsPerRegisteredImage(), 1.0);

  // A point left with one observation is no point.
  reconstruction.DeleteObservation(1, 0);
  EXPECT_FALSE(reconstruction.HasPoint3D(id));
  EXPECT_FALSE(reconstruction.GetImage(2).points2D[0].HasPoint3D());
}

TEST(Reconstruction, DeregisterRemovesObservations) {
  Reconstruction reconstruction = TwoViewScene();
  const point3D_t id = reconstruction.AddPoint3D(Eigen::Vector3d(0, 0, 5), {{1, 0}, {2, 0}});
  reconstruction.DeregisterImage(2);
  EXPECT_FALSE(reconstruction.HasPoint3D(id));
  EXPECT_EQ(reconstruction.NumRegisteredImages(), 1u);
  EXPECT_EQ(reconstruction.RegisteredImageIds(), std::vector<image_t>{1});
}

TEST(Reconstruction, MergeJoinsTracksAtTheWeightedMean) {
  Reconstruction reconstruction = TwoViewScene();
  Image third = reconstruction.GetImage(1);
  third.image_id = 3;
  third.name = "img3.png";
  for (Point2D& point : third.points2D) point.point3D_id = kInvalidPoint3DId;
  reconstruction.AddImage(third);
  reconstruction.RegisterImage(3);
  const point3D_t a = reconstruction.AddPoint3D(Eigen::Vector3d(0, 0, 5), {{1, 1}, {2, 1}});
  const point3D_t b = reconstruction.AddPoint3D(Eigen::Vector3d(0, 0, 8), {{3, 1}, {1, 2}, {2, 2}, {3, 2}});
  const point3D_t merged = reconstruction.MergePoints3D(a, b);
  EXPECT_FALSE(reconstruction.HasPoint3D(a));
  EXPECT_FALSE(reconstruction.HasPoint3D(b));
  EXPECT_EQ(reconstruction.GetPoint3D(merged).track.size(), 6u);
  EXPECT_NEAR(reconstruction.GetPoint3D(merged).xyz.z(), (2 * 5.0 + 4 * 8.0) / 6, 1e-12);
  EXPECT_EQ(reconstruction.GetImage(3).points2D[2].point3D_id, merged);
}

TEST(Reconstruction, ReprojectionErrorFromPosesAndCamera) {
  Reconstruction reconstruction = TwoViewScene();
  const Eigen::Vector3d xyz(0.5, 0.2, 5);
  for (image_t id : {1u, 2u}) {
    const Image& image = reconstruction.GetImage(id);
    reconstruction.GetImage(id).points2D[3].xy =
        *reconstruction.GetCamera(0).ImgFromCam(image.cam_from_world * xyz) + Eigen::Vector2d(3, 4);
  }
  reconstruction.AddPoint3D(xyz, {{1, 3}, {2, 3}});
  reconstruction.UpdatePointErrors();
  EXPECT_NEAR(reconstruction.MeanReprojectionError(), 5.0, 1e-9);
}

TEST(Reconstruction, RejectsImagesOfMissingCamerasAndDuplicates) {
  Reconstruction reconstruction = TwoViewScene();
  Image image;
  image.image_id = 9;
  image.camera_id = 4;
  EXPECT_THROW(reconstruction.AddImage(image), std::invalid_argument);
  image.camera_id = 0;
  image.image_id = 1;
  EXPECT_THROW(reconstruction.AddImage(image), std::invalid_argument);
}

}  // namespace
}  // namespace uwsfm
