#pragma once

#include <map>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "core/camera.h"
#include "core/rigid3.h"
#include "core/types.h"

namespace uwsfm {

struct Point2D {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  // px
  point3D_t point3D_id = kInvalidPoint3DId;
  bool HasPoint3D() const { return point3D_id != kInvalidPoint3DId; }
};

struct Image {
  image_t image_id = 0;
  std::string name;  // path relative to the images folder
  camera_t camera_id = 0;
  Rigid3d cam_from_world;
  bool registered = false;
  std::vector<Point2D> points2D;

  std::size_t NumPoints3D() const;
  Eigen::Vector3d CentreInWorld() const { return cam_from_world.InverseTranslation(); }
};

struct TrackElement {
  image_t image_id = 0;
  point2D_t point2D_idx = 0;
  bool operator==(const TrackElement&) const = default;
};

struct Point3D {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();  // world frame, m
  Eigen::Matrix<std::uint8_t, 3, 1> color = Eigen::Matrix<std::uint8_t, 3, 1>::Zero();
  double error = -1.0;  // mean reprojection error, px; negative while unknown
  std::vector<TrackElement> track;
};

// A sparse model: cameras, images (registered or not) with their 2D points, and 3D points whose
// tracks link back to those 2D points. Every mutation keeps both directions consistent.
class Reconstruction {
 public:
  const std::map<camera_t, Camera>& Cameras() const { return cameras_; }
  const std::map<image_t, Image>& Images() const { return images_; }
  const std::unordered_map<point3D_t, Point3D>& Points3D() const { return points3D_; }

  const Camera& GetCamera(camera_t camera_id) const;
  Camera& GetCamera(camera_t camera_id);
  const Image& GetImage(image_t image_id) const;
  Image& GetImage(image_t image_id);
  const Point3D& GetPoint3D(point3D_t point3D_id) const;
  Point3D& GetPoint3D(point3D_t point3D_id);
  bool HasCamera(camera_t camera_id) const { return cameras_.count(camera_id) > 0; }
  bool HasImage(image_t image_id) const { return images_.count(image_id) > 0; }
  bool HasPoint3D(point3D_t point3D_id) const { return points3D_.count(point3D_id) > 0; }

  void AddCamera(Camera camera);
  // The image's 2D points must not reference 3D points yet; its camera must exist.
  void AddImage(Image image);
  void RegisterImage(image_t image_id);
  // Removes the image's observations from their tracks (and points left with fewer than two).
  void DeregisterImage(image_t image_id);

  // Adds a point observed by the given 2D points, which must exist and be unassigned.
  point3D_t AddPoint3D(const Eigen::Vector3d& xyz, std::vector<TrackElement> track,
                       const Eigen::Matrix<std::uint8_t, 3, 1>& color = {0, 0, 0});
  // Keeps the id a model file gave the point (readers only); fails if it is taken.
  void AddPoint3DWithId(point3D_t point3D_id, Point3D point);
  void AddObservation(point3D_t point3D_id, const TrackElement& element);
  // Removes one observation; a point left with fewer than two observations is deleted.
  void DeleteObservation(image_t image_id, point2D_t point2D_idx);
  void DeletePoint3D(point3D_t point3D_id);
  // Joins two points observed by disjoint sets of 2D points into one, at the mean of their
  // positions weighted by track length; returns the new point's id.
  point3D_t MergePoints3D(point3D_t point3D_id1, point3D_t point3D_id2);

  std::size_t NumRegisteredImages() const;
  std::vector<image_t> RegisteredImageIds() const;
  std::size_t NumObservations() const;
  double MeanTrackLength() const;
  double MeanObservationsPerRegisteredImage() const;
  // Mean of the points' stored errors (px); call UpdatePointErrors first for current ones.
  double MeanReprojectionError() const;
  // Recomputes every point's mean reprojection error from the current poses and cameras.
  void UpdatePointErrors();

 private:
  std::map<camera_t, Camera> cameras_;
  std::map<image_t, Image> images_;
  std::unordered_map<point3D_t, Point3D> points3D_;
  point3D_t next_point3D_id_ = 1;
};

}  // namespace uwsfm
