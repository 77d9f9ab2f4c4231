#include "dense/undistortion.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

#include "core/median.h"

namespace uwsfm {
namespace {

constexpr double kMaxFisheyeTangent = 2.75;  // tan(70 deg)

// Normalized image-plane coordinates (x/z, y/z) of a pixel; nullopt where it sees nothing in front.
std::optional<Eigen::Vector2d> ImagePlane(const Camera& camera, const Eigen::Vector2d& pixel) {
  const std::optional<Eigen::Vector3d> ray = ViewDirection(camera, pixel);
  if (!ray || ray->z() <= 1e-6) return std::nullopt;
  Eigen::Vector2d plane = ray->head<2>() / ray->z();
  if (plane.cwiseAbs().maxCoeff() > kMaxFisheyeTangent) plane *= kMaxFisheyeTangent / plane.cwiseAbs().maxCoeff();
  return plane;
}

}  // namespace

std::optional<Eigen::Vector3d> ViewDirection(const Camera& camera, const Eigen::Vector2d& pixel) {
  const std::optional<Ray3d> ray = camera.RayFromImg(pixel);
  return ray ? std::optional<Eigen::Vector3d>(ray->direction) : std::nullopt;
}

Camera UndistortedCamera(const Camera& camera, double balance) {
  // The image border, seen on the image plane: the inner rectangle lies inside it everywhere,
  // the outer one holds all of it.
  double inner_left = -1e9, inner_right = 1e9, inner_top = -1e9, inner_bottom = 1e9;
  double outer_left = 1e9, outer_right = -1e9, outer_top = 1e9, outer_bottom = -1e9;
  const int steps = 64;
  for (int i = 0; i <= steps; ++i) {
    const double u = camera.width * i / double(steps), v = camera.height * i / double(steps);
    const auto left = ImagePlane(camera, {0.0, v}), right = ImagePlane(camera, {double(camera.width), v});
    const auto top = ImagePlane(camera, {u, 0.0}), bottom = ImagePlane(camera, {u, double(camera.height)});
    if (left) inner_left = std::max(inner_left, left->x()), outer_left = std::min(outer_left, left->x());
    if (right) inner_right = std::min(inner_right, right->x()), outer_right = std::max(outer_right, right->x());
    if (top) inner_top = std::max(inner_top, top->y()), outer_top = std::min(outer_top, top->y());
    if (bottom) inner_bottom = std::min(inner_bottom, bottom->y()), outer_bottom = std::max(outer_bottom, bottom->y());
    for (const auto& point : {left, right, top, bottom}) {
      if (!point) continue;
      outer_left = std::min(outer_left, point->x()), outer_right = std::max(outer_right, point->x());
      outer_top = std::min(outer_top, point->y()), outer_bottom = std::max(outer_bottom, point->y());
    }
  }
  if (!(inner_left < inner_right && inner_top < inner_bottom)) {
    throw std::runtime_error("camera " + std::to_string(camera.camera_id) + ": its border cannot be undistorted");
  }
  const double b = std::clamp(balance, 0.0, 1.0);
  const double left = inner_left + b * (outer_left - inner_left), right = inner_right + b * (outer_right - inner_right);
  const double top = inner_top + b * (outer_top - inner_top), bottom = inner_bottom + b * (outer_bottom - inner_bottom);
  Camera pinhole;
  pinhole.camera_id = camera.camera_id;
  pinhole.model_id = CameraModelId::kPinhole;
  pinhole.width = camera.width;
  pinhole.height = camera.height;
  const double fx = camera.width / (right - left), fy = camera.height / (bottom - top);
  pinhole.params = {fx, fy, -left * fx, -top * fy};
  pinhole.has_prior_focal_length = true;
  return pinhole;
}

Eigen::Matrix3d PinholeIntrinsics(const Camera& pinhole) {
  Eigen::Matrix3d K;
  K << pinhole.params[0], 0, pinhole.params[2], 0, pinhole.params[1], pinhole.params[3], 0, 0, 1;
  return K;
}

Camera ScaledPinhole(const Camera& pinhole, int max_side) {
  const int side = std::max(pinhole.width, pinhole.height);
  if (max_side <= 0 || side <= max_side) return pinhole;
  const double scale = static_cast<double>(max_side) / side;
  Camera scaled = pinhole;
  scaled.width = std::max(1, static_cast<int>(std::lround(pinhole.width * scale)));
  scaled.height = std::max(1, static_cast<int>(std::lround(pinhole.height * scale)));
  // Each axis by its own rounded ratio, so that the image's border stays where it was.
  const double sx = static_cast<double>(scaled.width) / pinhole.width, sy = static_cast<double>(scaled.height) / pinhole.height;
  scaled.params = {pinhole.params[0] * sx, pinhole.params[1] * sy, pinhole.params[2] * sx, pinhole.params[3] * sy};
  return scaled;
}

PointRanges MeasurePointRanges(const Reconstruction& model, camera_t camera_id) {
  std::vector<double> ranges;
  for (const image_t image_id : model.RegisteredImageIds()) {
    const Image& image = model.GetImage(image_id);
    if (image.camera_id != camera_id) continue;
    for (const Point2D& point : image.points2D) {
      if (point.HasPoint3D()) ranges.push_back((image.cam_from_world * model.GetPoint3D(point.point3D_id).xyz).norm());
    }
  }
  if (ranges.empty()) return {};
  std::sort(ranges.begin(), ranges.end());
  return {Median(ranges), ranges[ranges.size() / 100], ranges[ranges.size() - 1 - ranges.size() / 100]};
}

Undistorter::Undistorter(const Camera& camera, const Camera& pinhole, double range_m) {
  map_x_.create(pinhole.height, pinhole.width, CV_32F);
  map_y_.create(pinhole.height, pinhole.width, CV_32F);
  const double fx = pinhole.params[0], fy = pinhole.params[1], cx = pinhole.params[2], cy = pinhole.params[3];
  for (int row = 0; row < pinhole.height; ++row) {
    for (int col = 0; col < pinhole.width; ++col) {
      const Eigen::Vector3d ray((col + 0.5 - cx) / fx, (row + 0.5 - cy) / fy, 1.0);
      const std::optional<Eigen::Vector2d> pixel =
          camera.housing.IsRefractive() ? camera.ImgFromPoint(range_m * ray.normalized()) : camera.ImgFromCam(ray);
      map_x_.at<float>(row, col) = pixel ? static_cast<float>(pixel->x() - 0.5) : -1.f;
      map_y_.at<float>(row, col) = pixel ? static_cast<float>(pixel->y() - 0.5) : -1.f;
    }
  }
  reduction_ = std::max(static_cast<double>(camera.width) / pinhole.width, static_cast<double>(camera.height) / pinhole.height);
}

cv::Mat Undistorter::Apply(const cv::Mat& image) const {
  cv::Mat source = image;
  if (reduction_ > 1.25) {
    // A Gaussian that leaves the reduced image's own resolution (sigma 0.5 px there) and takes
    // out what it cannot hold.
    const double sigma = 0.5 * std::sqrt(reduction_ * reduction_ - 1.0);
    cv::GaussianBlur(image, source, cv::Size(), sigma, sigma, cv::BORDER_REFLECT);
  }
  cv::Mat result;
  cv::remap(source, result, map_x_, map_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  return result;
}

}  // namespace uwsfm
