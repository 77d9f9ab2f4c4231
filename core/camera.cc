#include "core/camera.h"

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>
#include <Eigen/LU>

namespace uwsfm {
namespace {

constexpr int kMaxUndistortionIterations = 100;
constexpr double kUndistortionTolerance = 1e-12;

template <typename Model>
void DistortNormalized(const double* extra, const Eigen::Vector2d& uv, Eigen::Vector2d* distorted) {
  double du, dv;
  Model::Distortion(extra, uv.x(), uv.y(), &du, &dv);
  *distorted = uv + Eigen::Vector2d(du, dv);
}

template <typename Model>
Eigen::Matrix2d DistortionJacobian(const double* extra, const Eigen::Vector2d& uv) {
  // Central differences: the distortion is a low-order polynomial, so this is accurate to
  // round-off and needs no derivative code per model.
  Eigen::Matrix2d jacobian;
  for (int k = 0; k < 2; ++k) {
    const double step = 1e-7 * std::max(1.0, std::abs(uv[k]));
    Eigen::Vector2d plus = uv, minus = uv, distorted_plus, distorted_minus;
    plus[k] += step;
    minus[k] -= step;
    DistortNormalized<Model>(extra, plus, &distorted_plus);
    DistortNormalized<Model>(extra, minus, &distorted_minus);
    jacobian.col(k) = (distorted_plus - distorted_minus) / (2 * step);
  }
  return jacobian;
}

// Where the distortion maps one to one: the Jacobian keeps orientation (det > 0) and does not
// mirror both axes (trace > 0), which a radial polynomial does for points it folds back from the
// opposite side of the axis.
bool IsOneToOne(const Eigen::Matrix2d& jacobian) { return jacobian.determinant() > 0 && jacobian.trace() > 0; }

// Newton iteration for u with u + distortion(u) = target, started at the target.
template <typename Model>
std::optional<Eigen::Vector2d> UndistortNormalized(const double* extra,
                                                   const Eigen::Vector2d& target) {
  Eigen::Vector2d uv = target;
  for (int iteration = 0; iteration < kMaxUndistortionIterations; ++iteration) {
    Eigen::Vector2d distorted;
    DistortNormalized<Model>(extra, uv, &distorted);
    const Eigen::Vector2d residual = distorted - target;
    if (residual.norm() < kUndistortionTolerance * std::max(1.0, target.norm())) {
      // Converged: accept only where the mapping is locally one to one.
      if (!IsOneToOne(DistortionJacobian<Model>(extra, uv))) return std::nullopt;
      return uv;
    }
    const Eigen::Matrix2d jacobian = DistortionJacobian<Model>(extra, uv);
    if (!(std::abs(jacobian.determinant()) > 1e-12)) return std::nullopt;
    uv -= jacobian.inverse() * residual;
    if (!uv.allFinite()) return std::nullopt;
  }
  return std::nullopt;
}

double FisheyeAngleDerivative(const double* extra, double theta) {
  const double t2 = theta * theta;
  return 1 + t2 * (3 * extra[0] + t2 * (5 * extra[1] + t2 * (7 * extra[2] + t2 * 9 * extra[3])));
}

// Newton iteration for theta with DistortedAngle(theta) = theta_distorted, on the increasing
// branch of the polynomial and within [0, pi].
std::optional<double> UndistortFisheyeAngle(const double* extra, double theta_distorted) {
  double theta = theta_distorted;
  for (int iteration = 0; iteration < kMaxUndistortionIterations; ++iteration) {
    const double value = OpenCVFisheyeModel::DistortedAngle(extra, theta) - theta_distorted;
    const double derivative = FisheyeAngleDerivative(extra, theta);
    if (std::abs(value) < kUndistortionTolerance * std::max(1.0, theta_distorted)) {
      if (derivative <= 0 || theta < 0 || theta > std::numbers::pi) return std::nullopt;
      return theta;
    }
    if (!(derivative > 1e-12)) return std::nullopt;
    theta -= value / derivative;
    if (!std::isfinite(theta)) return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace

double Camera::MeanFocalLength() const {
  return VisitCameraModel(model_id, [&](auto model) {
    using Model = decltype(model);
    return 0.5 * (params[Model::kFxIdx] + params[Model::kFyIdx]);
  });
}

double Camera::AngleOfPixels(double pixels) const {
  const double in_air = std::atan(pixels / MeanFocalLength());
  if (!housing.IsRefractive()) return in_air;
  // In water, where the errors are measured: a flat port narrows every angle by about n_water.
  const Eigen::Vector2d centre = PrincipalPoint();
  const std::optional<Ray3d> a = RayFromImg(centre), b = RayFromImg(centre + Eigen::Vector2d(pixels, 0));
  if (!a || !b) return in_air;
  return std::atan2(a->direction.cross(b->direction).norm(), a->direction.dot(b->direction));
}

Eigen::Vector2d Camera::PrincipalPoint() const {
  return VisitCameraModel(model_id, [&](auto model) {
    using Model = decltype(model);
    return Eigen::Vector2d(params[Model::kCxIdx], params[Model::kCyIdx]);
  });
}

std::string Camera::ParamsError() const {
  const int expected = CameraModelNumParams(model_id);
  if (static_cast<int>(params.size()) != expected) {
    return std::string(ModelName()) + " takes " + std::to_string(expected) + " parameters (" +
           std::string(CameraModelParamsInfo(model_id)) + "), got " +
           std::to_string(params.size());
  }
  if (width <= 0 || height <= 0) return "image size must be positive";
  for (const double value : params) {
    if (!std::isfinite(value)) return "parameters must be finite";
  }
  const std::string error = VisitCameraModel(model_id, [&](auto model) -> std::string {
    using Model = decltype(model);
    if (!(params[Model::kFxIdx] > 0 && params[Model::kFyIdx] > 0)) {
      return "focal length must be positive";
    }
    return "";
  });
  if (!error.empty()) return error;
  if (std::string housing_error = housing.ParamsError(); !housing_error.empty()) return "housing: " + housing_error;
  return "";
}

std::optional<Eigen::Vector2d> Camera::ImgFromCam(const Eigen::Vector3d& point_in_cam) const {
  return VisitCameraModel(model_id, [&](auto model) -> std::optional<Eigen::Vector2d> {
    using Model = decltype(model);
    Eigen::Vector2d pixel;
    if (!uwsfm::ImgFromCam<Model>(params.data(), point_in_cam.data(), pixel.data())) {
      return std::nullopt;
    }
    if constexpr (Model::kFisheye) {
      const double theta = std::atan2(point_in_cam.head<2>().norm(), point_in_cam.z());
      if (FisheyeAngleDerivative(params.data() + 4, theta) <= 0) return std::nullopt;
    } else {
      const Eigen::Vector2d uv = point_in_cam.head<2>() / point_in_cam.z();
      if (!IsOneToOne(DistortionJacobian<Model>(params.data() + Model::kCyIdx + 1, uv))) return std::nullopt;
    }
    return pixel;
  });
}

std::optional<Eigen::Vector3d> Camera::CamFromImg(const Eigen::Vector2d& pixel) const {
  return VisitCameraModel(model_id, [&](auto model) -> std::optional<Eigen::Vector3d> {
    using Model = decltype(model);
    const Eigen::Vector2d distorted((pixel.x() - params[Model::kCxIdx]) / params[Model::kFxIdx],
                                    (pixel.y() - params[Model::kCyIdx]) / params[Model::kFyIdx]);
    if constexpr (Model::kFisheye) {
      const double theta_distorted = distorted.norm();
      if (theta_distorted < 1e-15) return Eigen::Vector3d::UnitZ();
      const std::optional<double> theta = UndistortFisheyeAngle(params.data() + 4, theta_distorted);
      if (!theta) return std::nullopt;
      const Eigen::Vector2d direction = distorted / theta_distorted;
      return Eigen::Vector3d(std::sin(*theta) * direction.x(), std::sin(*theta) * direction.y(),
                             std::cos(*theta));
    } else {
      const std::optional<Eigen::Vector2d> uv =
          UndistortNormalized<Model>(params.data() + Model::kCyIdx + 1, distorted);
      if (!uv) return std::nullopt;
      return Eigen::Vector3d(uv->x(), uv->y(), 1.0).normalized();
    }
  });
}

std::optional<Eigen::Vector2d> Camera::ImgFromPoint(const Eigen::Vector3d& point_in_cam) const {
  if (!housing.IsRefractive()) return ImgFromCam(point_in_cam);
  const std::optional<Eigen::Vector3d> air_direction = AirDirectionToPoint(housing, point_in_cam);
  if (!air_direction) return std::nullopt;
  return ImgFromCam(*air_direction);
}

std::optional<Ray3d> Camera::RayFromImg(const Eigen::Vector2d& pixel) const {
  const std::optional<Eigen::Vector3d> air_direction = CamFromImg(pixel);
  if (!air_direction) return std::nullopt;
  if (!housing.IsRefractive()) return Ray3d{Eigen::Vector3d::Zero(), *air_direction};
  return WaterRayOfAirDirection(housing, *air_direction);
}

bool Camera::IsInImage(const Eigen::Vector2d& pixel) const {
  return pixel.x() >= 0 && pixel.x() <= width && pixel.y() >= 0 && pixel.y() <= height;
}

bool Camera::IsValidPixel(const Eigen::Vector2d& pixel) const {
  return IsInImage(pixel) && CamFromImg(pixel).has_value();
}

Camera MakeDefaultCamera(CameraModelId model_id, int width, int height, double focal_length_px) {
  Camera camera;
  camera.model_id = model_id;
  camera.width = width;
  camera.height = height;
  camera.params.assign(CameraModelNumParams(model_id), 0.0);
  VisitCameraModel(model_id, [&](auto model) {
    using Model = decltype(model);
    camera.params[Model::kFxIdx] = focal_length_px;
    camera.params[Model::kFyIdx] = focal_length_px;
    camera.params[Model::kCxIdx] = 0.5 * width;
    camera.params[Model::kCyIdx] = 0.5 * height;
  });
  return camera;
}

}  // namespace uwsfm
