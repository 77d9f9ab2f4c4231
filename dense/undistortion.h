#pragma once

#include <optional>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/reconstruction.h"

namespace uwsfm {

// The direction a pixel sees along in the camera frame: its bearing, or behind a port its ray's
// in water (the central camera the undistorted views are of). nullopt where it sees nothing.
std::optional<Eigen::Vector3d> ViewDirection(const Camera& camera, const Eigen::Vector2d& pixel);

// The pinhole camera an undistorted view of `camera` is rendered with: same image size, the
// field of view from the largest rectangle of valid pixels (balance 0) to the whole image's
// bounding box (balance 1), capped at 70 degrees off the axis for fisheyes.
Camera UndistortedCamera(const Camera& camera, double balance);

// The intrinsic matrix of a PINHOLE camera (fx, fy, cx, cy).
Eigen::Matrix3d PinholeIntrinsics(const Camera& pinhole);

// The same pinhole camera with its longer side at most `max_side` pixels (0 or larger: itself).
Camera ScaledPinhole(const Camera& pinhole, int max_side);

// The distances from `camera_id`'s registered images to the points they see: the median (where a
// port's refraction is undistorted exactly) and the 1st and 99th percentiles; 3, 1.5 and 6 m
// where there are none.
struct PointRanges {
  double median = 3.0, low = 1.5, high = 6.0;
};
PointRanges MeasurePointRanges(const Reconstruction& model, camera_t camera_id);

// Renders the images of `camera` as `pinhole` (UndistortedCamera, possibly scaled) sees them.
// Behind a port the camera is not central: each pinhole pixel shows what the port shows along
// its ray at `range_m` (exact there, the refraction's depth dependence left about it).
class Undistorter {
 public:
  Undistorter(const Camera& camera, const Camera& pinhole, double range_m = 0);
  // Any OpenCV image of the camera's size (grey or colour); a reduced view is smoothed first
  // against aliasing. Pixels that see nothing of the image are 0.
  cv::Mat Apply(const cv::Mat& image) const;

 private:
  cv::Mat map_x_, map_y_;
  double reduction_ = 1;  // source pixels per pinhole pixel
};

}  // namespace uwsfm
