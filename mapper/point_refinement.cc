#include "mapper/point_refinement.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <unordered_map>

#include <ceres/ceres.h>

#include "core/camera_models.h"
#include "core/progress.h"
#include "core/thread_pool.h"
#include "mapper/cost_functions.h"

namespace uwsfm {
namespace {

// An observation of the point: its image's held pose and camera, and the keypoint.
struct HeldView {
  const Eigen::Matrix3d* rotation;
  const Eigen::Vector3d* translation;
  const Camera* camera;
  Eigen::Vector2d observed_px;
};

// The robust cost 1/2 sum rho(|r|^2) at a point, and where asked the Gauss-Newton system of the
// reweighted residuals (sum rho' J^T J, sum rho' J^T r): Ceres' corrector for a loss whose
// second derivative is not positive (Cauchy, Huber, none), so the steps are the adjustment's.
// False where the point is behind a camera.
bool Evaluate(const std::vector<HeldView>& views, const ceres::LossFunction* loss, const Eigen::Vector3d& point,
              double* cost, Eigen::Matrix3d* hessian, Eigen::Vector3d* gradient) {
  *cost = 0;
  if (hessian) {
    hessian->setZero();
    gradient->setZero();
  }
  for (const HeldView& view : views) {
    const Eigen::Vector3d point_in_cam = *view.rotation * point + *view.translation;
    Eigen::Vector2d pixel;
    Eigen::Matrix<double, 2, 3, Eigen::RowMajor> by_point_in_cam;
    const bool projected = VisitCameraModel(view.camera->model_id, [&](auto model) {
      return ImgFromCamWithJacobian<decltype(model)>(view.camera->params.data(), &view.camera->housing, point_in_cam,
                                                     &pixel, hessian ? &by_point_in_cam : nullptr);
    });
    if (!projected) return false;
    const Eigen::Vector2d residual = pixel - view.observed_px;
    double rho[3] = {residual.squaredNorm(), 1, 0};
    if (loss) loss->Evaluate(residual.squaredNorm(), rho);
    *cost += 0.5 * rho[0];
    if (hessian) {
      const Eigen::Matrix<double, 2, 3> jacobian = by_point_in_cam * *view.rotation;
      *hessian += rho[1] * jacobian.transpose() * jacobian;
      *gradient += rho[1] * jacobian.transpose() * residual;
    }
  }
  return true;
}

// Levenberg-Marquardt on one point, Ceres' way: the step scaled by the Hessian's diagonal, its
// trust region grown on a good step and shrunk by 2, 4, 8... on rejected ones in a row. Returns
// the iterations taken, or -1 where the start cannot be evaluated.
int RefinePoint(const std::vector<HeldView>& views, const ceres::LossFunction* loss, const BundleAdjustmentOptions& options,
                Eigen::Vector3d* point) {
  double cost;
  Eigen::Matrix3d hessian;
  Eigen::Vector3d gradient;
  if (!Evaluate(views, loss, *point, &cost, &hessian, &gradient)) return -1;
  double radius = 1e4, decrease = 2;
  int iteration = 0;
  while (iteration < options.max_iterations) {
    ++iteration;
    const Eigen::Vector3d scaling = hessian.diagonal().cwiseMax(1e-6);  // Ceres' min_lm_diagonal
    Eigen::Matrix3d damped = hessian;
    damped.diagonal() += scaling / radius;
    const Eigen::Vector3d step = damped.ldlt().solve(-gradient);
    if (!step.allFinite()) break;
    // The model's decrease: -(g' s + s' H s / 2).
    const double predicted = -(gradient.dot(step) + 0.5 * step.dot(hessian * step));
    const Eigen::Vector3d candidate = *point + step;
    // The candidate's derivatives with its cost, in one pass over the views: most steps are
    // taken, and the next iteration needs them.
    double new_cost;
    Eigen::Matrix3d new_hessian;
    Eigen::Vector3d new_gradient;
    if (predicted > 0 && Evaluate(views, loss, candidate, &new_cost, &new_hessian, &new_gradient) && new_cost < cost &&
        (cost - new_cost) / predicted > 1e-3) {
      const double ratio = (cost - new_cost) / predicted;
      radius /= std::max(1.0 / 3.0, 1.0 - std::pow(2 * ratio - 1, 3));
      decrease = 2;
      const bool converged = cost - new_cost <= options.function_tolerance * cost ||
                             step.norm() <= 1e-2 * options.function_tolerance * (point->norm() + 1e-2 * options.function_tolerance);
      *point = candidate;
      cost = new_cost;
      hessian = new_hessian;
      gradient = new_gradient;
      if (converged) break;
    } else {
      radius /= decrease;
      decrease *= 2;
      if (radius < 1e-32) break;
    }
  }
  return iteration;
}

}  // namespace

PointRefinementReport RefinePointsAlone(const BundleAdjustmentOptions& options, const std::vector<point3D_t>& points,
                                        Reconstruction* model) {
  // Every registered image's pose as a matrix, once.
  std::unordered_map<image_t, std::pair<Eigen::Matrix3d, Eigen::Vector3d>> poses;
  for (const image_t image_id : model->RegisteredImageIds()) {
    const Rigid3d& pose = model->GetImage(image_id).cam_from_world;
    poses.emplace(image_id, std::pair{pose.rotation.toRotationMatrix(), pose.translation});
  }
  const std::unique_ptr<ceres::LossFunction> loss(NewReprojectionLoss(options));
  std::atomic<std::size_t> refined{0}, failed{0}, iterations{0};
  Progress progress("global_ba", points.size(), "points refined");
  ParallelFor(points.size(), EffectiveNumThreads(options.threads), [&](std::size_t k) {
    Point3D& point = model->GetPoint3D(points[k]);
    std::vector<HeldView> views;
    views.reserve(point.track.size());
    for (const TrackElement& element : point.track) {
      const Image& image = model->GetImage(element.image_id);
      const auto& [rotation, translation] = poses.at(element.image_id);
      views.push_back({&rotation, &translation, &model->GetCamera(image.camera_id),
                       image.points2D[element.point2D_idx].xy});
    }
    const int taken = RefinePoint(views, loss.get(), options, &point.xyz);
    if (taken < 0) {
      ++failed;
    } else {
      ++refined;
      iterations += taken;
    }
    progress.Advance();
  });
  progress.Finish();
  return {refined.load(), failed.load(), iterations.load()};
}

}  // namespace uwsfm
