#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/camera_models.h"
#include "core/port_housing.h"
#include "core/types.h"

namespace uwsfm {

// An intrinsic calibration: a COLMAP camera model with its parameters in COLMAP's order.
struct Camera {
  camera_t camera_id = 0;
  CameraModelId model_id = CameraModelId::kPinhole;
  int width = 0;   // px
  int height = 0;  // px
  std::vector<double> params;
  // True where the focal length came from a calibration or EXIF, not a guess (COLMAP's
  // prior_focal_length).
  bool has_prior_focal_length = true;
  // The port the camera looks through (none: a central camera in air, or one calibrated in
  // water). The model and params above are the camera inside the housing.
  PortHousing housing;

  std::string_view ModelName() const { return CameraModelName(model_id); }
  double MeanFocalLength() const;
  // The angle a distance of `pixels` subtends at the principal point: a pixel threshold for
  // the solvers that measure errors between bearings (absolute pose, planes).
  double AngleOfPixels(double pixels) const;
  Eigen::Vector2d PrincipalPoint() const;

  // Empty when the parameters fit the model, the size is positive and the housing is
  // physically meaningful, else what is wrong.
  std::string ParamsError() const;

  // Pixel of a point in camera coordinates; nullopt behind the camera or where the
  // distortion polynomial no longer maps one to one (it would fold points back into view).
  std::optional<Eigen::Vector2d> ImgFromCam(const Eigen::Vector3d& point_in_cam) const;

  // Unit bearing vector of a pixel, by iterative undistortion (Newton); nullopt where the
  // iteration does not converge or the pixel lies beyond the model's one-to-one range.
  // Fisheye bearings cover the whole field of view, beyond 90 degrees from the axis too.
  std::optional<Eigen::Vector3d> CamFromImg(const Eigen::Vector2d& pixel) const;

  // Through the housing: the pixel of a point in camera coordinates, and the ray in water a pixel
  // sees (from the camera centre without a housing). As ImgFromCam and CamFromImg where the
  // camera has none.
  std::optional<Eigen::Vector2d> ImgFromPoint(const Eigen::Vector3d& point_in_cam) const;
  std::optional<Ray3d> RayFromImg(const Eigen::Vector2d& pixel) const;

  // Inside the image rectangle [0, width] x [0, height].
  bool IsInImage(const Eigen::Vector2d& pixel) const;
  // Inside the image and where the model can be inverted: a pixel that sees the scene.
  bool IsValidPixel(const Eigen::Vector2d& pixel) const;
};

// A camera of the given model with focal length f and the principal point at the image centre,
// distortion zero: the usual starting point without calibration.
Camera MakeDefaultCamera(CameraModelId model_id, int width, int height, double focal_length_px);

}  // namespace uwsfm
