#include "sim/inwater_calibration.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <ceres/ceres.h>

namespace uwsfm::sim {
namespace {

constexpr int kColumns = 32, kRows = 24, kRanges = 6;

template <typename Model>
struct PixelOfPoint {
  Eigen::Vector3d point;
  Eigen::Vector2d pixel;
  template <typename T>
  bool operator()(const T* params, T* residuals) const {
    const T point_in_cam[3] = {T(point.x()), T(point.y()), T(point.z())};
    T projected[2];
    if (!ImgFromCam<Model>(params, point_in_cam, projected)) return false;
    residuals[0] = projected[0] - T(pixel.x());
    residuals[1] = projected[1] - T(pixel.y());
    return true;
  }
};

}  // namespace

CentralCalibration FitCentralCalibration(const Camera& refractive, double min_range_m, double max_range_m) {
  // The points: each pixel of a grid over the image, seen at evenly spread distances.
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector2d>> samples;
  for (int row = 0; row < kRows; ++row) {
    for (int column = 0; column < kColumns; ++column) {
      const Eigen::Vector2d pixel((column + 0.5) * refractive.width / kColumns, (row + 0.5) * refractive.height / kRows);
      const std::optional<Ray3d> ray = refractive.RayFromImg(pixel);
      if (!ray || !(ray->direction.z() > 0)) continue;
      for (int k = 0; k < kRanges; ++k) {
        const double range = min_range_m + (max_range_m - min_range_m) * k / (kRanges - 1);
        const double s = (range - ray->origin.z()) / ray->direction.z();
        if (s > 0) samples.emplace_back(ray->origin + s * ray->direction, pixel);
      }
    }
  }
  CentralCalibration fit;
  fit.camera = refractive;
  fit.camera.housing = PortHousing{};
  // Start from the camera in air with its focal length scaled as a flat port magnifies it.
  const double magnification = refractive.housing.type == PortType::kFlat
                                   ? refractive.housing.indices.water / refractive.housing.indices.air
                                   : 1.0;
  VisitCameraModel(fit.camera.model_id, [&](auto model) {
    using Model = decltype(model);
    fit.camera.params[Model::kFxIdx] *= magnification;
    if constexpr (Model::kFyIdx != Model::kFxIdx) fit.camera.params[Model::kFyIdx] *= magnification;
    ceres::Problem problem;
    for (const auto& [point, pixel] : samples) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PixelOfPoint<Model>, 2, Model::kNumParams>(
                                   new PixelOfPoint<Model>{point, pixel}),
                               nullptr, fit.camera.params.data());
    }
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_QR;
    options.max_num_iterations = 200;
    options.function_tolerance = 1e-12;
    options.parameter_tolerance = 1e-12;
    options.num_threads = 1;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
  });
  double squared = 0;
  for (const auto& [point, pixel] : samples) {
    const std::optional<Eigen::Vector2d> projected = fit.camera.ImgFromCam(point);
    const double error = projected ? (*projected - pixel).norm() : 1e9;
    squared += error * error;
    fit.max_px = std::max(fit.max_px, error);
  }
  fit.rms_px = samples.empty() ? 0 : std::sqrt(squared / samples.size());
  return fit;
}

}  // namespace uwsfm::sim
