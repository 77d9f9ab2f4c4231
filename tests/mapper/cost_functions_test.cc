#include "mapper/cost_functions.h"

#include <algorithm>
#include <array>
#include <random>

#include <gtest/gtest.h>

#include "core/camera.h"

namespace uwsfm {
namespace {

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct Evaluation {
  bool ok = false;
  Eigen::Vector2d residuals;
  std::vector<RowMajor> jacobians;
};

Evaluation Evaluate(const ceres::CostFunction& cost, const std::vector<double*>& blocks) {
  Evaluation evaluation;
  const std::vector<int32_t>& sizes = cost.parameter_block_sizes();
  std::vector<double*> jacobians;
  for (const int32_t size : sizes) evaluation.jacobians.emplace_back(RowMajor::Zero(2, size));
  for (RowMajor& jacobian : evaluation.jacobians) jacobians.push_back(jacobian.data());
  evaluation.ok = cost.Evaluate(blocks.data(), evaluation.residuals.data(), jacobians.data());
  // The residuals alone (no Jacobians asked), as Ceres evaluates a step, are the same.
  Eigen::Vector2d residuals_only;
  const bool ok = cost.Evaluate(blocks.data(), residuals_only.data(), nullptr);
  EXPECT_EQ(ok, evaluation.ok);
  if (ok) {
    EXPECT_LT((residuals_only - evaluation.residuals).norm(), 1e-12);
  }
  return evaluation;
}

// Every camera model with some distortion, posed at random over points in front of it (and,
// slightly off the unit sphere, as a quaternion is between two steps of the manifold).
class AnalyticReprojection : public ::testing::TestWithParam<CameraModelId> {};

TEST_P(AnalyticReprojection, MatchesAutodiffOfTheWholeExpression) {
  Camera camera = MakeDefaultCamera(GetParam(), 640, 480, 420);
  for (std::size_t i = 0; i < camera.params.size(); ++i) {
    if (i > static_cast<std::size_t>(VisitCameraModel(camera.model_id, [](auto m) { return decltype(m)::kCyIdx; }))) {
      camera.params[i] = 0.02 / static_cast<double>(i);
    }
  }
  std::mt19937 random(7);
  std::uniform_real_distribution<double> uniform(-1, 1);
  const Eigen::Vector2d observed(300.5, 250.25);
  // Central, then behind a flat port and a decentred dome: the analytic chain through the port.
  PortHousing flat, dome;
  flat.type = PortType::kFlat;
  flat.interface_normal = Eigen::Vector3d(0.02, -0.01, 1).normalized();
  flat.interface_distance = 0.02;
  flat.glass_thickness = 0.01;
  dome.type = PortType::kDome;
  dome.dome_centre = Eigen::Vector3d(0.002, 0.001, 0.004);
  dome.dome_radius = 0.05;
  dome.glass_thickness = 0.008;
  for (int trial = 0; trial < 150; ++trial) {
    const PortHousing* housing = trial < 50 ? nullptr : trial < 100 ? &flat : &dome;
    Eigen::Quaterniond rotation = Eigen::Quaterniond::UnitRandom();
    rotation.coeffs() *= 1 + 1e-3 * uniform(random);
    const Eigen::Vector3d direction(0.6 * uniform(random), 0.6 * uniform(random), 1);
    const Eigen::Vector3d point_in_cam = (2 + uniform(random)) * direction;
    Eigen::Vector3d translation(uniform(random), uniform(random), uniform(random));
    Eigen::Vector3d point = rotation.normalized().inverse() * (point_in_cam - translation);
    // The unnormalized quaternion's own rotation: put the point where it projects in the image.
    translation = point_in_cam - RotatePoint(rotation.coeffs().data(), point);

    std::vector<double> params = camera.params;
    // One pose block, as the bundle adjustment adds them: the rotation, then the translation.
    std::array<double, 7> pose;
    std::copy_n(rotation.coeffs().data(), 4, pose.begin());
    std::copy_n(translation.data(), 3, pose.begin() + 4);
    const Evaluation autodiff = VisitCameraModel(camera.model_id, [&](auto model) {
      std::unique_ptr<ceres::CostFunction> cost(ReprojectionCost<decltype(model)>::CreateOnPose(observed, housing));
      return Evaluate(*cost, {pose.data(), point.data(), params.data()});
    });
    ASSERT_TRUE(autodiff.ok);
    const Evaluation fixed_camera = VisitCameraModel(camera.model_id, [&](auto model) {
      FixedCameraReprojectionCost<decltype(model)> cost(observed, params.data(), housing);
      return Evaluate(cost, {pose.data(), point.data()});
    });
    ASSERT_TRUE(fixed_camera.ok);
    const double scale = autodiff.jacobians[1].norm();
    EXPECT_LT((fixed_camera.residuals - autodiff.residuals).norm(), 1e-9);
    for (int block = 0; block < 2; ++block) {
      EXPECT_LT((fixed_camera.jacobians[block] - autodiff.jacobians[block]).norm(), 1e-9 * scale)
          << "block " << block << "\n" << fixed_camera.jacobians[block] << "\nautodiff\n" << autodiff.jacobians[block];
    }

    rotation.normalize();
    const Rigid3d cam_from_world(rotation, point_in_cam - rotation * point);
    const Evaluation fixed_pose = VisitCameraModel(camera.model_id, [&](auto model) {
      FixedPoseReprojectionCost<decltype(model)> cost(observed, cam_from_world, params.data(), housing);
      return Evaluate(cost, {point.data()});
    });
    std::array<double, 7> unit_pose;
    std::copy_n(rotation.coeffs().data(), 4, unit_pose.begin());
    std::copy_n(cam_from_world.translation.data(), 3, unit_pose.begin() + 4);
    const Evaluation reference = VisitCameraModel(camera.model_id, [&](auto model) {
      std::unique_ptr<ceres::CostFunction> cost(ReprojectionCost<decltype(model)>::CreateOnPose(observed, housing));
      return Evaluate(*cost, {unit_pose.data(), point.data(), params.data()});
    });
    ASSERT_TRUE(fixed_pose.ok);
    EXPECT_LT((fixed_pose.residuals - reference.residuals).norm(), 1e-9);
    EXPECT_LT((fixed_pose.jacobians[0] - reference.jacobians[1]).norm(), 1e-9 * scale);
  }
}

TEST_P(AnalyticReprojection, APointBehindAPerspectiveCameraFails) {
  const Camera camera = MakeDefaultCamera(GetParam(), 640, 480, 420);
  if (VisitCameraModel(camera.model_id, [](auto model) { return decltype(model)::kFisheye; })) {
    GTEST_SKIP() << "a fisheye model sees behind its axis";
  }
  const std::array<double, 7> pose{0, 0, 0, 1, 0, 0, 0};  // identity rotation, zero translation
  Eigen::Vector3d point(0.1, 0.2, -3);
  double residuals[2];
  const double* blocks[] = {pose.data(), point.data()};
  VisitCameraModel(camera.model_id, [&](auto model) {
    const FixedCameraReprojectionCost<decltype(model)> cost(Eigen::Vector2d(320, 240), camera.params.data());
    EXPECT_FALSE(cost.Evaluate(blocks, residuals, nullptr));
    const FixedPoseReprojectionCost<decltype(model)> held(Eigen::Vector2d(320, 240), Rigid3d(), camera.params.data());
    const double* point_block[] = {point.data()};
    EXPECT_FALSE(held.Evaluate(point_block, residuals, nullptr));
  });
}

INSTANTIATE_TEST_SUITE_P(EveryCameraModel, AnalyticReprojection,
                         ::testing::Values(CameraModelId::kSimplePinhole, CameraModelId::kPinhole,
                                         CameraModelId::kSimpleRadial, CameraModelId::kRadial, CameraModelId::kOpenCV,
                                         CameraModelId::kOpenCVFisheye));

}  // namespace
}  // namespace uwsfm
