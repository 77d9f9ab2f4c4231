#include "mapper/camera_calibration.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <ceres/ceres.h>
#include <opencv2/calib3d.hpp>

#include "geometry/absolute_pose.h"
#include "mapper/cost_functions.h"

namespace uwsfm {
namespace {

void CheckViews(const std::vector<Eigen::Vector3d>& board, const std::vector<BoardView>& views) {
  if (views.size() < 3) throw std::invalid_argument("calibration needs views of the board in 3 images at least");
  for (const BoardView& view : views) {
    if (view.corner_ids.size() != view.corners.size() || view.corners.size() < 6) {
      throw std::invalid_argument(view.name + ": " + std::to_string(view.corners.size()) + " corners (" +
                                  std::to_string(view.corner_ids.size()) + " ids); a view needs 6 at least");
    }
    for (const int id : view.corner_ids) {
      if (id < 0 || id >= static_cast<int>(board.size())) {
        throw std::invalid_argument(view.name + ": corner id " + std::to_string(id) + " is not on the board's " +
                                    std::to_string(board.size()));
      }
    }
  }
}

// Each view's and the overall RMS of the corners' reprojection errors (through the port, if any).
void MeasureErrors(const std::vector<Eigen::Vector3d>& board, const std::vector<BoardView>& views,
                   CameraCalibration* calibration) {
  double total = 0;
  std::size_t count = 0;
  calibration->rms_px.clear();
  calibration->used.resize(views.size(), true);
  for (std::size_t v = 0; v < views.size(); ++v) {
    double squared = 0;
    for (std::size_t k = 0; k < views[v].corners.size(); ++k) {
      const std::optional<Eigen::Vector2d> pixel =
          calibration->camera.ImgFromPoint(calibration->cam_from_board[v] * board[views[v].corner_ids[k]]);
      const double error = pixel ? (*pixel - views[v].corners[k]).squaredNorm() : 1e6;
      squared += error;
    }
    calibration->rms_px.push_back(std::sqrt(squared / views[v].corners.size()));
    if (!calibration->used[v]) continue;
    total += squared;
    count += views[v].corners.size();
  }
  calibration->total_rms_px = std::sqrt(total / count);
}

Rigid3d PoseFromRodrigues(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat rotation;
  cv::Rodrigues(rvec, rotation);
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r(i, j) = rotation.at<double>(i, j);
  }
  return Rigid3d(Eigen::Quaterniond(r), Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)));
}

// OpenCV's calibration on every view given.
CameraCalibration FitInAir(CameraModelId model, int width, int height, const std::vector<Eigen::Vector3d>& board,
                           const std::vector<BoardView>& views) {
  // OpenCV takes single-precision points, and puts pixel centres at integers (COLMAP at +0.5).
  std::vector<std::vector<cv::Point3f>> object_points(views.size());
  std::vector<std::vector<cv::Point2f>> image_points(views.size());
  for (std::size_t v = 0; v < views.size(); ++v) {
    for (std::size_t k = 0; k < views[v].corners.size(); ++k) {
      const Eigen::Vector3d& corner = board[views[v].corner_ids[k]];
      object_points[v].emplace_back(corner.x(), corner.y(), corner.z());
      image_points[v].emplace_back(views[v].corners[k].x() - 0.5, views[v].corners[k].y() - 0.5);
    }
  }
  const cv::Size size(width, height);
  cv::Mat K, distortion;
  std::vector<cv::Mat> rvecs, tvecs;
  CameraCalibration calibration;
  calibration.camera.camera_id = 1;
  calibration.camera.model_id = model;
  calibration.camera.width = width;
  calibration.camera.height = height;
  if (model == CameraModelId::kOpenCVFisheye) {
    cv::fisheye::calibrate(object_points, image_points, size, K, distortion, rvecs, tvecs,
                           cv::fisheye::CALIB_RECOMPUTE_EXTRINSIC | cv::fisheye::CALIB_FIX_SKEW,
                           cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-12));
    calibration.camera.params = {K.at<double>(0, 0),       K.at<double>(1, 1),       K.at<double>(0, 2) + 0.5,
                                 K.at<double>(1, 2) + 0.5, distortion.at<double>(0), distortion.at<double>(1),
                                 distortion.at<double>(2), distortion.at<double>(3)};
  } else {
    // Each model's parameters free, the rest of OpenCV's held at zero.
    int flags = cv::CALIB_FIX_K3;
    switch (model) {
      case CameraModelId::kSimplePinhole: flags |= cv::CALIB_FIX_ASPECT_RATIO | cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_FIX_K1 | cv::CALIB_FIX_K2; break;
      case CameraModelId::kPinhole: flags |= cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_FIX_K1 | cv::CALIB_FIX_K2; break;
      case CameraModelId::kSimpleRadial: flags |= cv::CALIB_FIX_ASPECT_RATIO | cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_FIX_K2; break;
      case CameraModelId::kRadial: flags |= cv::CALIB_FIX_ASPECT_RATIO | cv::CALIB_ZERO_TANGENT_DIST; break;
      default: break;  // OPENCV: k1, k2, p1, p2
    }
    K = cv::Mat::eye(3, 3, CV_64F);  // aspect ratio 1 where it is held
    cv::calibrateCamera(object_points, image_points, size, K, distortion, rvecs, tvecs, flags,
                        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-12));
    const double fx = K.at<double>(0, 0), fy = K.at<double>(1, 1);
    const double cx = K.at<double>(0, 2) + 0.5, cy = K.at<double>(1, 2) + 0.5;
    const double k1 = distortion.at<double>(0), k2 = distortion.at<double>(1);
    const double p1 = distortion.at<double>(2), p2 = distortion.at<double>(3);
    switch (model) {
      case CameraModelId::kSimplePinhole: calibration.camera.params = {fx, cx, cy}; break;
      case CameraModelId::kPinhole: calibration.camera.params = {fx, fy, cx, cy}; break;
      case CameraModelId::kSimpleRadial: calibration.camera.params = {fx, cx, cy, k1}; break;
      case CameraModelId::kRadial: calibration.camera.params = {fx, cx, cy, k1, k2}; break;
      default: calibration.camera.params = {fx, fy, cx, cy, k1, k2, p1, p2}; break;
    }
  }
  for (std::size_t v = 0; v < views.size(); ++v) calibration.cam_from_board.push_back(PoseFromRodrigues(rvecs[v], tvecs[v]));
  MeasureErrors(board, views, &calibration);
  return calibration;
}

}  // namespace

CameraCalibration CalibrateInAir(CameraModelId model, int width, int height, const std::vector<Eigen::Vector3d>& board,
                                 const std::vector<BoardView>& views) {
  CheckViews(board, views);
  CameraCalibration first = FitInAir(model, width, height, board, views);
  std::vector<double> sorted = first.rms_px;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double limit = kViewRejectionRatio * sorted[sorted.size() / 2];
  std::vector<BoardView> kept;
  std::vector<std::size_t> kept_index;
  for (std::size_t v = 0; v < views.size(); ++v) {
    if (first.rms_px[v] > limit) continue;
    kept.push_back(views[v]);
    kept_index.push_back(v);
  }
  if (kept.size() == views.size() || kept.size() < 3) return first;
  const CameraCalibration refit = FitInAir(model, width, height, board, kept);
  CameraCalibration calibration = first;  // the poses of the views left out
  calibration.camera = refit.camera;
  calibration.used.assign(views.size(), false);
  for (std::size_t k = 0; k < kept.size(); ++k) {
    calibration.cam_from_board[kept_index[k]] = refit.cam_from_board[k];
    calibration.used[kept_index[k]] = true;
  }
  MeasureErrors(board, views, &calibration);
  for (std::size_t v = 0; v < views.size(); ++v) {
    if (!calibration.used[v]) calibration.rms_px[v] = first.rms_px[v];  // why it was left out
  }
  return calibration;
}

CameraCalibration CalibrateHousing(const CameraCalibration& air, const std::vector<BoardView>& air_views,
                                   const PortHousing& nominal, const std::vector<Eigen::Vector3d>& board,
                                   const std::vector<BoardView>& views) {
  CheckViews(board, views);
  CheckViews(board, air_views);
  const Camera& in_air = air.camera;
  if (!nominal.IsRefractive()) throw std::invalid_argument("a housing fit needs a FLAT_PORT or DOME_PORT to start from");
  CameraCalibration calibration;
  calibration.camera = in_air;
  calibration.camera.housing = nominal;
  // The board poses from the nominal port's rays (generalized P3P, every corner an inlier to 4 px).
  AbsolutePoseOptions pose_options;
  pose_options.max_error_rad = calibration.camera.AngleOfPixels(4.0);
  for (const BoardView& view : views) {
    std::vector<Ray3d> rays;
    std::vector<Eigen::Vector3d> points;
    for (std::size_t k = 0; k < view.corners.size(); ++k) {
      const std::optional<Ray3d> ray = calibration.camera.RayFromImg(view.corners[k]);
      if (!ray) continue;
      rays.push_back(*ray);
      points.push_back(board[view.corner_ids[k]]);
    }
    pose_options.min_inliers = std::max(4, static_cast<int>(view.corners.size() / 2));
    const std::optional<AbsolutePose> pose = EstimateNonCentralAbsolutePose(rays, points, pose_options);
    if (!pose) throw std::invalid_argument(view.name + ": the board's pose is not found through the nominal port");
    calibration.cam_from_board.push_back(pose->cam_from_world);
  }
  // Poses, port and intrinsics together, the board held.
  std::array<double, kPortNumParams> port = nominal.Params();
  if (nominal.type == PortType::kFlat) Eigen::Map<Eigen::Vector3d>(port.data()).normalize();
  std::vector<double> params = in_air.params;
  std::vector<Eigen::Vector3d> corners = board;
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;  // one loss for every corner
  ceres::Problem problem(problem_options);
  ceres::HuberLoss loss(2.0);
  for (std::size_t v = 0; v < views.size(); ++v) {
    Rigid3d& pose = calibration.cam_from_board[v];
    for (std::size_t k = 0; k < views[v].corners.size(); ++k) {
      ceres::CostFunction* cost = VisitCameraModel(in_air.model_id, [&](auto model) -> ceres::CostFunction* {
        return PortReprojectionCost<decltype(model)>::Create(views[v].corners[k], calibration.camera.housing);
      });
      problem.AddResidualBlock(cost, &loss, pose.rotation.coeffs().data(), pose.translation.data(),
                               corners[views[v].corner_ids[k]].data(), params.data(), port.data());
    }
    problem.SetManifold(pose.rotation.coeffs().data(), new ceres::EigenQuaternionManifold);
  }
  // The air views, through no port, tie the intrinsics to what the camera alone does.
  std::vector<Rigid3d> air_poses = air.cam_from_board;
  for (std::size_t v = 0; v < air_views.size(); ++v) {
    if (v < air.used.size() && !air.used[v]) continue;
    Rigid3d& pose = air_poses[v];
    for (std::size_t k = 0; k < air_views[v].corners.size(); ++k) {
      ceres::CostFunction* cost = VisitCameraModel(in_air.model_id, [&](auto model) -> ceres::CostFunction* {
        return ReprojectionCost<decltype(model)>::Create(air_views[v].corners[k]);
      });
      problem.AddResidualBlock(cost, &loss, pose.rotation.coeffs().data(), pose.translation.data(),
                               corners[air_views[v].corner_ids[k]].data(), params.data());
    }
    problem.SetManifold(pose.rotation.coeffs().data(), new ceres::EigenQuaternionManifold);
  }
  for (Eigen::Vector3d& corner : corners) problem.SetParameterBlockConstant(corner.data());
  problem.SetManifold(port.data(), PortManifold(nominal.type));
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;  // a few dozen views and one camera: small
  options.max_num_iterations = 200;
  options.function_tolerance = 1e-12;
  options.gradient_tolerance = 1e-14;
  options.parameter_tolerance = 1e-12;
  options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  calibration.camera.params = params;
  calibration.camera.housing.SetParams(port.data());
  MeasureErrors(board, views, &calibration);
  return calibration;
}

}  // namespace uwsfm
