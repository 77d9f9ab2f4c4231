#pragma once

#include <memory>
#include <optional>

#include <Eigen/Core>

#include "core/port_housing.h"

namespace uwsfm {

// A pixel's ray in a view's camera frame: the point at depth z (along the optical axis) is
// origin + (z - origin.z) direction. direction.z is 1.
struct PixelRay {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();

  Eigen::Vector3d PointAtDepth(double depth) const { return origin + (depth - origin.z()) * direction; }
};

// The camera of a dense view: the pinhole K of its undistorted image (pixel centres at +0.5)
// and, behind a port, the refraction the pinhole leaves out. A refractive camera's image is
// undistorted to the pinhole that is exact at one range from the camera centre (Undistorter);
// nearer or farther, a pixel sees along its own ray in water, which starts on the port and
// misses the pinhole's centre: at 3 m behind a flat port that is a few tenths of a pixel per
// metre of range (tests). Lookup tables over the image, built once per camera by tracing
// through the port, give every pixel's ray and every point's pixel to about 1e-3 px, at a
// small fraction of a trace's cost, so that PatchMatch can afford them for every window it
// scores and fusion for every pixel.
class StereoCamera {
 public:
  StereoCamera() = default;
  // A central pinhole (any camera without a port, once undistorted).
  StereoCamera(const Eigen::Matrix3d& K);  // NOLINT: a pinhole is a StereoCamera

  // The undistorted image of a camera behind `housing` (width x height pixels, pinhole K exact
  // at `range_m`), its tables sampled for points `min_range_m` to `max_range_m` from the
  // camera (extrapolated beyond). Throws std::invalid_argument for a housing without
  // refraction, ranges out of order, or a housing no pixel's ray gets through.
  static StereoCamera Refractive(const Eigen::Matrix3d& K, int width, int height, const PortHousing& housing,
                                 double range_m, double min_range_m, double max_range_m, int threads = 0);

  const Eigen::Matrix3d& K() const { return K_; }
  bool IsCentral() const { return refraction_ == nullptr; }

  // The camera of the image resized by (sx, sy): pixel coordinates u' = sx u, v' = sy v (as
  // OpenCV's area resize maps pixel centres at +0.5). The tables are shared.
  StereoCamera Scaled(double sx, double sy) const;

  // The ray pixel (u, v) sees along; nullopt where no ray leaves the port there.
  std::optional<PixelRay> RayAt(double u, double v) const;

  // The pixel (u, v) at which a point of the camera frame appears; nullopt behind the camera or
  // where no ray through the port reaches it.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& point) const;

 private:
  struct Refraction;

  Eigen::Matrix3d K_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d K_inv_ = Eigen::Matrix3d::Identity();
  Eigen::Vector2d scale_ = Eigen::Vector2d::Ones();  // of this image against the tables'
  std::shared_ptr<const Refraction> refraction_;
};

}  // namespace uwsfm
