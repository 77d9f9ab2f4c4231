#include "core/reconstruction.h"

#include <algorithm>
#include <stdexcept>

namespace uwsfm {
namespace {

template <typename Map>
auto& FindOrThrow(Map& map, const typename Map::key_type& key, const char* what) {
  const auto it = map.find(key);
  if (it == map.end()) {
    throw std::out_of_range(std::string("no ") + what + " with id " + std::to_string(key));
  }
  return it->second;
}

}  // namespace

std::size_t Image::NumPoints3D() const {
  return std::count_if(points2D.begin(), points2D.end(),
                       [](const Point2D& point) { return point.HasPoint3D(); });
}

const Camera& Reconstruction::GetCamera(camera_t id) const { return FindOrThrow(cameras_, id, "camera"); }
Camera& Reconstruction::GetCamera(camera_t id) { return FindOrThrow(cameras_, id, "camera"); }
const Image& Reconstruction::GetImage(image_t id) const { return FindOrThrow(images_, id, "image"); }
Image& Reconstruction::GetImage(image_t id) { return FindOrThrow(images_, id, "image"); }
const Point3D& Reconstruction::GetPoint3D(point3D_t id) const {
  return FindOrThrow(points3D_, id, "3D point");
}
Point3D& Reconstruction::GetPoint3D(point3D_t id) { return FindOrThrow(points3D_, id, "3D point"); }

void Reconstruction::AddCamera(Camera camera) {
  const camera_t id = camera.camera_id;
  if (!cameras_.emplace(id, std::move(camera)).second) {
    throw std::invalid_argument("camera " + std::to_string(id) + " already exists");
  }
}

void Reconstruction::AddImage(Image image) {
  if (!HasCamera(image.camera_id)) {
    throw std::invalid_argument("image " + image.name + " refers to missing camera " +
                                std::to_string(image.camera_id));
  }
  for (const Point2D& point : image.points2D) {
    if (point.HasPoint3D()) {
      throw std::invalid_argument("image " + image.name + " is added with 3D points assigned");
    }
  }
  const image_t id = image.image_id;
  if (!images_.emplace(id, std::move(image)).second) {
    throw std::invalid_argument("image " + std::to_string(id) + " already exists");
  }
}

void Reconstruction::RegisterImage(image_t image_id) { GetImage(image_id).registered = true; }

void Reconstruction::DeregisterImage(image_t image_id) {
  Image& image = GetImage(image_id);
  for (point2D_t idx = 0; idx < image.points2D.size(); ++idx) {
    if (image.points2D[idx].HasPoint3D()) DeleteObservation(image_id, idx);
  }
  image.registered = false;
}

point3D_t Reconstruction::AddPoint3D(const Eigen::Vector3d& xyz, std::vector<TrackElement> track,
                                     const Eigen::Matrix<std::uint8_t, 3, 1>& color) {
  Point3D point;
  point.xyz = xyz;
  point.color = color;
  point.track = std::move(track);
  const point3D_t id = next_point3D_id_;
  AddPoint3DWithId(id, std::move(point));
  return id;
}

void Reconstruction::AddPoint3DWithId(point3D_t point3D_id, Point3D point) {
  if (point3D_id == kInvalidPoint3DId || HasPoint3D(point3D_id)) {
    throw std::invalid_argument("3D point id " + std::to_string(point3D_id) + " is taken");
  }
  for (const TrackElement& element : point.track) {
    Image& image = GetImage(element.image_id);
    if (element.point2D_idx >= image.points2D.size()) {
      throw std::out_of_range("image " + image.name + " has no 2D point " +
                              std::to_string(element.point2D_idx));
    }
    if (image.points2D[element.point2D_idx].HasPoint3D()) {
      throw std::invalid_argument("2D point " + std::to_string(element.point2D_idx) +
                                  " of image " + image.name + " already observes a 3D point");
    }
  }
  for (const TrackElement& element : point.track) {
    GetImage(element.image_id).points2D[element.point2D_idx].point3D_id = point3D_id;
  }
  points3D_.emplace(point3D_id, std::move(point));
  next_point3D_id_ = std::max(next_point3D_id_, point3D_id + 1);
}

void Reconstruction::AddObservation(point3D_t point3D_id, const TrackElement& element) {
  Point3D& point = GetPoint3D(point3D_id);
  Point2D& point2D = GetImage(element.image_id).points2D.at(element.point2D_idx);
  if (point2D.HasPoint3D()) {
    throw std::invalid_argument("2D point already observes a 3D point");
  }
  point2D.point3D_id = point3D_id;
  point.track.push_back(element);
}

void Reconstruction::DeleteObservation(image_t image_id, point2D_t point2D_idx) {
  Point2D& point2D = GetImage(image_id).points2D.at(point2D_idx);
  const point3D_t point3D_id = point2D.point3D_id;
  Point3D& point = GetPoint3D(point3D_id);
  if (point.track.size() <= 2) {
    DeletePoint3D(point3D_id);
    return;
  }
  std::erase(point.track, TrackElement{image_id, point2D_idx});
  point2D.point3D_id = kInvalidPoint3DId;
}

void Reconstruction::DeletePoint3D(point3D_t point3D_id) {
  const Point3D& point = GetPoint3D(point3D_id);
  for (const TrackElement& element : point.track) {
    GetImage(element.image_id).points2D.at(element.point2D_idx).point3D_id = kInvalidPoint3DId;
  }
  points3D_.erase(point3D_id);
}

point3D_t Reconstruction::MergePoints3D(point3D_t point3D_id1, point3D_t point3D_id2) {
  const Point3D point1 = GetPoint3D(point3D_id1);
  const Point3D point2 = GetPoint3D(point3D_id2);
  const double weight1 = static_cast<double>(point1.track.size());
  const double weight2 = static_cast<double>(point2.track.size());
  const Eigen::Vector3d xyz = (weight1 * point1.xyz + weight2 * point2.xyz) / (weight1 + weight2);
  const Eigen::Vector3d color =
      (weight1 * point1.color.cast<double>() + weight2 * point2.color.cast<double>()) /
      (weight1 + weight2);
  std::vector<TrackElement> track = point1.track;
  track.insert(track.end(), point2.track.begin(), point2.track.end());
  DeletePoint3D(point3D_id1);
  DeletePoint3D(point3D_id2);
  return AddPoint3D(xyz, std::move(track), color.array().round().cast<std::uint8_t>());
}

std::size_t Reconstruction::NumRegisteredImages() const {
  return std::count_if(images_.begin(), images_.end(),
                       [](const auto& entry) { return entry.second.registered; });
}

std::vector<image_t> Reconstruction::RegisteredImageIds() const {
  std::vector<image_t> ids;
  for (const auto& [id, image] : images_) {
    if (image.registered) ids.push_back(id);
  }
  return ids;
}

std::size_t Reconstruction::NumObservations() const {
  std::size_t count = 0;
  for (const auto& [id, point] : points3D_) count += point.track.size();
  return count;
}

double Reconstruction::MeanTrackLength() const {
  return points3D_.empty() ? 0.0 : static_cast<double>(NumObservations()) / points3D_.size();
}

double Reconstruction::MeanObservationsPerRegisteredImage() const {
  const std::size_t registered = NumRegisteredImages();
  return registered == 0 ? 0.0 : static_cast<double>(NumObservations()) / registered;
}

double Reconstruction::MeanReprojectionError() const {
  double sum = 0.0;
  std::size_t count = 0;
  for (const auto& [id, point] : points3D_) {
    if (point.error >= 0) {
      sum += point.error;
      ++count;
    }
  }
  return count == 0 ? 0.0 : sum / count;
}

void Reconstruction::UpdatePointErrors() {
  for (auto& [id, point] : points3D_) {
    double sum = 0.0;
    std::size_t count = 0;
    for (const TrackElement& element : point.track) {
      const Image& image = GetImage(element.image_id);
      const auto pixel = GetCamera(image.camera_id).ImgFromPoint(image.cam_from_world * point.xyz);
      if (!pixel) continue;
      sum += (*pixel - image.points2D[element.point2D_idx].xy).norm();
      ++count;
    }
    point.error = count == 0 ? -1.0 : sum / count;
  }
}

}  // namespace uwsfm
