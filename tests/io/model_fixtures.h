#pragma once

#include <random>

#include "core/reconstruction.h"

namespace uwsfm::testing {

// A small but complete model: two cameras, `num_images` images over a random 3D scene (one of
// them left unregistered), each 3D point observed in three or more images, with noise.
inline Reconstruction RandomReconstruction(int num_images = 5, int num_points = 40, unsigned seed = 1) {
  std::mt19937 random(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(-1, 1);
  Reconstruction reconstruction;
  Camera pinhole = MakeDefaultCamera(CameraModelId::kPinhole, 640, 480, 500.123456789);
  pinhole.camera_id = 1;
  Camera fisheye = MakeDefaultCamera(CameraModelId::kOpenCVFisheye, 1024, 768, 400.5);
  fisheye.camera_id = 2;
  fisheye.params[4] = 0.0123456789;
  reconstruction.AddCamera(pinhole);
  reconstruction.AddCamera(fisheye);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < num_points; ++i) points.emplace_back(uniform(random) * 2, uniform(random) * 2, 6 + uniform(random));
  for (int j = 0; j < num_images; ++j) {
    Image image;
    image.image_id = static_cast<image_t>(10 + j);
    image.name = "dive_1/img_" + std::to_string(j) + ".png";  // in a folder, as images are named
    image.camera_id = j % 2 ? 2 : 1;
    image.cam_from_world =
        Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.05 * normal(random), Eigen::Vector3d(normal(random), normal(random), normal(random)).normalized())),
                Eigen::Vector3d(0.3 * j - 0.6, 0.1 * normal(random), 0.1 * normal(random)));
    const Camera& camera = reconstruction.GetCamera(image.camera_id);
    for (const Eigen::Vector3d& point : points) {
      Point2D point2D;
      point2D.xy = *camera.ImgFromCam(image.cam_from_world * point) + 0.3 * Eigen::Vector2d(normal(random), normal(random));
      image.points2D.push_back(point2D);
    }
    Point2D unmatched;
    unmatched.xy = Eigen::Vector2d(1.25, 2.5);
    image.points2D.push_back(unmatched);
    reconstruction.AddImage(image);
    if (j + 1 < num_images) reconstruction.RegisterImage(image.image_id);
  }
  for (int i = 0; i < num_points; ++i) {
    std::vector<TrackElement> track;
    for (int j = 0; j + 1 < num_images; ++j) {
      if ((i + j) % 5 != 0) track.push_back({static_cast<image_t>(10 + j), static_cast<point2D_t>(i)});
    }
    reconstruction.AddPoint3D(points[i], track,
                              {static_cast<std::uint8_t>(i * 6), static_cast<std::uint8_t>(255 - i), 7});
  }
  reconstruction.UpdatePointErrors();
  return reconstruction;
}

}  // namespace uwsfm::testing
