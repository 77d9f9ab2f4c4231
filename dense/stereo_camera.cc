#include "dense/stereo_camera.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "core/thread_pool.h"

namespace uwsfm {
namespace {

// The tables' nodes span the image and a quarter of it beyond each side (points projected just
// outside, a window's corner), this many nodes along the longer side; and this many ranges.
constexpr double kMarginFraction = 0.25;
constexpr int kNodesAlongLongerSide = 96;
constexpr int kRangeSamples = 8;

// The ray in water that passes through a point of the camera frame.
std::optional<Ray3d> WaterRayThrough(const PortHousing& housing, const Eigen::Vector3d& point) {
  const std::optional<Eigen::Vector3d> air = AirDirectionToPoint(housing, point);
  return air ? WaterRayOfAirDirection(housing, *air) : std::nullopt;
}

// The point at `range` from the camera centre on a ray that starts inside that sphere.
Eigen::Vector3d AtRange(const Ray3d& ray, double range) {
  const double along = ray.origin.dot(ray.direction);
  const double s = -along + std::sqrt(std::max(0.0, along * along - ray.origin.squaredNorm() + range * range));
  return ray.origin + s * ray.direction;
}

}  // namespace

struct StereoCamera::Refraction {
  Eigen::Matrix3d K;                    // of the image the tables are in
  double left = 0, top = 0, step = 1;  // node (i, j) is at pixel (left + i step, top + j step)
  int cols = 0, rows = 0;
  double first_inverse_range = 0, inverse_range_step = 1;  // of the offsets' samples, 1/m
  std::vector<PixelRay> rays;              // per node: the true ray of its pixel
  std::vector<Eigen::Vector2d> offsets;    // per node and range sample: true pixel - pinhole's
  std::vector<std::uint8_t> valid;         // per node: both traced

  // The cell of pixel (u, v) and the weights in it; false outside the nodes or by an invalid one.
  bool Cell(double u, double v, std::size_t* corner, double* a, double* b) const {
    const double gx = (u - left) / step, gy = (v - top) / step;
    if (!(gx >= 0 && gy >= 0 && gx <= cols - 1 && gy <= rows - 1)) return false;
    const int i = std::min(static_cast<int>(gx), cols - 2), j = std::min(static_cast<int>(gy), rows - 2);
    *a = gx - i, *b = gy - j;
    *corner = static_cast<std::size_t>(j) * cols + i;
    return valid[*corner] && valid[*corner + 1] && valid[*corner + cols] && valid[*corner + cols + 1];
  }

  template <typename Value>
  static Value Bilinear(const Value& v00, const Value& v10, const Value& v01, const Value& v11, double a, double b) {
    return (1 - b) * ((1 - a) * v00 + a * v10) + b * ((1 - a) * v01 + a * v11);
  }
};

StereoCamera::StereoCamera(const Eigen::Matrix3d& K) : K_(K), K_inv_(K.inverse()) {}

StereoCamera StereoCamera::Refractive(const Eigen::Matrix3d& K, int width, int height, const PortHousing& housing,
                                      double range_m, double min_range_m, double max_range_m, int threads) {
  if (!housing.IsRefractive()) throw std::invalid_argument("stereo camera: the housing has no port");
  if (!(min_range_m > 0 && min_range_m < max_range_m && width > 0 && height > 0)) {
    throw std::invalid_argument("stereo camera: the ranges must be 0 < min < max and the image not empty");
  }
  auto refraction = std::make_shared<Refraction>();
  Refraction& r = *refraction;
  r.K = K;
  r.step = (1 + 2 * kMarginFraction) * std::max(width, height) / (kNodesAlongLongerSide - 1);
  r.left = -kMarginFraction * width;
  r.top = -kMarginFraction * height;
  r.cols = static_cast<int>(std::ceil((1 + 2 * kMarginFraction) * width / r.step)) + 1;
  r.rows = static_cast<int>(std::ceil((1 + 2 * kMarginFraction) * height / r.step)) + 1;
  // The offset is close to linear in the inverse range (a ray's miss of the centre, seen from
  // farther away): sampled evenly in it.
  r.first_inverse_range = 1.0 / max_range_m;
  r.inverse_range_step = (1.0 / min_range_m - 1.0 / max_range_m) / (kRangeSamples - 1);
  const std::size_t nodes = static_cast<std::size_t>(r.cols) * r.rows;
  r.rays.resize(nodes);
  r.offsets.resize(nodes * kRangeSamples);
  r.valid.assign(nodes, 0);
  const Eigen::Matrix3d K_inv = K.inverse();
  // The pixel of the undistorted image that shows a point: the water ray through it, at range_m
  // (where the pinhole is exact), seen by the pinhole.
  const auto exact_pixel = [&](const Eigen::Vector3d& point) -> std::optional<Eigen::Vector2d> {
    const std::optional<Ray3d> water = WaterRayThrough(housing, point);
    if (!water) return std::nullopt;
    const Eigen::Vector3d seen = AtRange(*water, range_m);
    if (!(seen.z() > 0)) return std::nullopt;
    return (K * seen).hnormalized();
  };
  ParallelFor(static_cast<std::size_t>(r.rows), threads, [&](std::size_t j) {
    for (int i = 0; i < r.cols; ++i) {
      const std::size_t node = j * r.cols + i;
      const Eigen::Vector2d pixel(r.left + i * r.step, r.top + static_cast<double>(j) * r.step);
      const Eigen::Vector3d pinhole_direction = (K_inv * pixel.homogeneous()).normalized();
      const std::optional<Ray3d> water = WaterRayThrough(housing, range_m * pinhole_direction);
      if (!water || !(water->direction.z() > 1e-3)) continue;
      r.rays[node] = {water->origin, water->direction / water->direction.z()};
      bool traced = true;
      for (int k = 0; k < kRangeSamples && traced; ++k) {
        const double range = 1.0 / (r.first_inverse_range + k * r.inverse_range_step);
        const std::optional<Eigen::Vector2d> seen = exact_pixel(range * pinhole_direction);
        traced = seen.has_value();
        if (traced) r.offsets[node * kRangeSamples + k] = *seen - pixel;
      }
      r.valid[node] = traced;
    }
  });
  if (std::none_of(r.valid.begin(), r.valid.end(), [](std::uint8_t v) { return v != 0; })) {
    throw std::invalid_argument("stereo camera: no ray of the image gets through the port");
  }
  StereoCamera camera(K);
  camera.refraction_ = std::move(refraction);
  return camera;
}

StereoCamera StereoCamera::Scaled(double sx, double sy) const {
  StereoCamera scaled(Eigen::DiagonalMatrix<double, 3>(sx, sy, 1.0) * K_);
  scaled.scale_ = scale_.cwiseProduct(Eigen::Vector2d(sx, sy));
  scaled.refraction_ = refraction_;
  return scaled;
}

std::optional<PixelRay> StereoCamera::RayAt(double u, double v) const {
  if (!refraction_) return PixelRay{Eigen::Vector3d::Zero(), K_inv_ * Eigen::Vector3d(u, v, 1.0)};
  const Refraction& r = *refraction_;
  std::size_t corner;
  double a, b;
  if (!r.Cell(u / scale_.x(), v / scale_.y(), &corner, &a, &b)) return std::nullopt;
  const std::size_t cols = static_cast<std::size_t>(r.cols);
  const auto at = [&](std::size_t node) { return r.rays[node]; };
  PixelRay ray;
  ray.origin = Refraction::Bilinear(at(corner).origin, at(corner + 1).origin, at(corner + cols).origin,
                                    at(corner + cols + 1).origin, a, b);
  ray.direction = Refraction::Bilinear(at(corner).direction, at(corner + 1).direction, at(corner + cols).direction,
                                       at(corner + cols + 1).direction, a, b);  // z stays 1
  return ray;
}

std::optional<Eigen::Vector2d> StereoCamera::Project(const Eigen::Vector3d& point) const {
  if (!(point.z() > 0)) return std::nullopt;
  const Eigen::Vector2d pinhole = (K_ * point).hnormalized();
  if (!refraction_) return pinhole;
  const Refraction& r = *refraction_;
  std::size_t corner;
  double a, b;
  if (!r.Cell(pinhole.x() / scale_.x(), pinhole.y() / scale_.y(), &corner, &a, &b)) return std::nullopt;
  // Linear in the inverse range between its two samples (beyond the ends, the end segment's).
  const double t = (1.0 / point.norm() - r.first_inverse_range) / r.inverse_range_step;
  const int k = std::clamp(static_cast<int>(std::floor(t)), 0, kRangeSamples - 2);
  const double c = t - k;
  const std::size_t cols = static_cast<std::size_t>(r.cols);
  const auto at = [&](std::size_t node) {
    const Eigen::Vector2d& near_sample = r.offsets[node * kRangeSamples + k];
    return Eigen::Vector2d(near_sample + c * (r.offsets[node * kRangeSamples + k + 1] - near_sample));
  };
  const Eigen::Vector2d offset = Refraction::Bilinear(at(corner), at(corner + 1), at(corner + cols), at(corner + cols + 1), a, b);
  return pinhole + offset.cwiseProduct(scale_);
}

}  // namespace uwsfm
