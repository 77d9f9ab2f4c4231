#include "mapper/pose_block_cost.h"

#include <random>

#include <gtest/gtest.h>

#include "core/camera.h"
#include "mapper/cost_functions.h"

namespace uwsfm {
namespace {

using TermJacobian = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct TermValues {
  Eigen::VectorXd residuals;
  std::vector<TermJacobian> jacobians;
};

// Evaluates `cost`, the Jacobians of the blocks `wanted` marks only (Ceres asks none of a held block).
TermValues EvaluateTerm(const ceres::CostFunction& cost, const std::vector<double*>& blocks, const std::vector<bool>& wanted) {
  TermValues evaluation;
  evaluation.residuals.resize(cost.num_residuals());
  std::vector<double*> jacobians;
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    evaluation.jacobians.emplace_back(TermJacobian::Constant(cost.num_residuals(), cost.parameter_block_sizes()[k], 7.0));
    jacobians.push_back(wanted[k] ? evaluation.jacobians.back().data() : nullptr);
  }
  EXPECT_TRUE(cost.Evaluate(blocks.data(), evaluation.residuals.data(), jacobians.data()));
  return evaluation;
}

// The pose block's Jacobian is the rotation's columns, then the translation's, of the same
// term on separate blocks; the other blocks' are the term's own.
TEST(PoseBlockCost, JoinsTheRotationAndTranslationColumnsOfEachPose) {
  std::mt19937 random(3);
  std::normal_distribution<double> noise(0, 0.05);
  // Two poses (an image's and the rig's), each a quaternion then a translation, and three knots.
  std::vector<double> image_pose{0.1, -0.2, 0.05, 0.97, 1.0, -2.0, 3.0};
  std::vector<double> rig_pose{0.01, 0.02, -0.01, 1.0, 0.1, 0.0, -0.05};
  std::vector<double> knot_a{0.3, -0.1}, knot_b{0.2, 0.1}, dead_reckoning{0.01, 0.002};
  Matrix6d covariance = Matrix6d::Identity() * 0.01;
  DriftKnots::Place place;
  place.knot = 0;
  place.weight = 0.4;
  const Rigid3d body_from_world(Eigen::Quaterniond(0.98, 0.1, -0.1, 0.05).normalized(), Eigen::Vector3d(1.1, -1.9, 2.8));
  const auto separate = [&] {
    return std::unique_ptr<ceres::CostFunction>(RigPosePriorDriftCost::Create(body_from_world, covariance, place));
  };
  const PoseBlockCost joined(separate(), 0b101);  // blocks 0-1 and 2-3 of the seven
  ASSERT_EQ(joined.parameter_block_sizes(), (std::vector<int32_t>{7, 7, 2, 2, 2}));

  for (const std::vector<bool>& wanted : {std::vector<bool>{true, true, true, true, true},
                                          std::vector<bool>{false, true, true, false, true}}) {
    for (double& value : image_pose) value += noise(random);
    const TermValues by_pose = EvaluateTerm(joined, {image_pose.data(), rig_pose.data(), knot_a.data(), knot_b.data(),
                                                 dead_reckoning.data()}, wanted);
    const TermValues by_half = EvaluateTerm(*separate(),
                                        {image_pose.data(), image_pose.data() + 4, rig_pose.data(), rig_pose.data() + 4,
                                         knot_a.data(), knot_b.data(), dead_reckoning.data()},
                                        {wanted[0], wanted[0], wanted[1], wanted[1], wanted[2], wanted[3], wanted[4]});
    EXPECT_EQ(by_pose.residuals, by_half.residuals);
    for (int pose = 0; pose < 2; ++pose) {
      if (!wanted[pose]) continue;
      EXPECT_EQ(by_pose.jacobians[pose].leftCols(4), by_half.jacobians[2 * pose]) << "pose " << pose;
      EXPECT_EQ(by_pose.jacobians[pose].rightCols(3), by_half.jacobians[2 * pose + 1]) << "pose " << pose;
    }
    for (int knot = 0; knot < 3; ++knot) {
      if (wanted[2 + knot]) {
        EXPECT_EQ(by_pose.jacobians[2 + knot], by_half.jacobians[4 + knot]) << "knot " << knot;
      }
    }
    // A block whose Jacobian was not asked for is left as it was.
    for (std::size_t k = 0; k < wanted.size(); ++k) {
      if (!wanted[k]) {
        EXPECT_TRUE((by_pose.jacobians[k].array() == 7.0).all()) << "block " << k;
      }
    }
  }
}

TEST(PoseBlockCost, AReprojectionTermOnAPoseBlockAdjustsAsOnItsHalves) {
  const Camera camera = MakeDefaultCamera(CameraModelId::kOpenCV, 640, 480, 420);
  std::vector<double> pose{0.02, -0.01, 0.03, 1.0, 0.1, -0.2, 0.3};
  std::vector<double> point{0.3, -0.2, 4.0};
  std::vector<double> params = camera.params;
  const auto separate = [&] {
    return VisitCameraModel(camera.model_id, [&](auto model) {
      return std::unique_ptr<ceres::CostFunction>(ReprojectionCost<decltype(model)>::Create({300.5, 250.25}));
    });
  };
  const PoseBlockCost joined(separate(), 0b1);
  const TermValues by_pose = EvaluateTerm(joined, {pose.data(), point.data(), params.data()}, {true, true, false});
  const TermValues by_half =
      EvaluateTerm(*separate(), {pose.data(), pose.data() + 4, point.data(), params.data()}, {true, true, true, false});
  EXPECT_EQ(by_pose.residuals, by_half.residuals);
  EXPECT_EQ(by_pose.jacobians[0].leftCols(4), by_half.jacobians[0]);
  EXPECT_EQ(by_pose.jacobians[0].rightCols(3), by_half.jacobians[1]);
  EXPECT_EQ(by_pose.jacobians[1], by_half.jacobians[2]);

  // The bundle adjustment's own forms on a pose block: the same values and derivatives.
  const std::unique_ptr<ceres::CostFunction> on_pose = VisitCameraModel(camera.model_id, [&](auto model) {
    return std::unique_ptr<ceres::CostFunction>(ReprojectionCost<decltype(model)>::CreateOnPose({300.5, 250.25}));
  });
  const TermValues native = EvaluateTerm(*on_pose, {pose.data(), point.data(), params.data()}, {true, true, false});
  EXPECT_EQ(native.residuals, by_pose.residuals);
  EXPECT_EQ(native.jacobians[0], by_pose.jacobians[0]);
  EXPECT_EQ(native.jacobians[1], by_pose.jacobians[1]);
  const TermValues fixed_camera = VisitCameraModel(camera.model_id, [&](auto model) {
    const FixedCameraReprojectionCost<decltype(model)> cost({300.5, 250.25}, params.data());
    return EvaluateTerm(cost, {pose.data(), point.data()}, {true, true});
  });
  EXPECT_LT((fixed_camera.residuals - by_pose.residuals).norm(), 1e-9);
  EXPECT_LT((fixed_camera.jacobians[0] - by_pose.jacobians[0]).norm(), 1e-9 * by_pose.jacobians[0].norm());
  EXPECT_LT((fixed_camera.jacobians[1] - by_pose.jacobians[1]).norm(), 1e-9 * by_pose.jacobians[1].norm());
}

// The pose manifold moves the rotation on the unit sphere and the translation as a vector; the
// gauge's holds the chosen coordinate of the translation.
TEST(PoseBlockCost, ThePoseManifoldsStepTheRotationAndTranslation) {
  const std::unique_ptr<ceres::Manifold> manifold(PoseManifold());
  const std::unique_ptr<ceres::Manifold> gauge(PoseManifoldHoldingTranslation(1));
  ASSERT_EQ(manifold->AmbientSize(), 7);
  ASSERT_EQ(manifold->TangentSize(), 6);
  ASSERT_EQ(gauge->TangentSize(), 5);
  const std::vector<double> pose{0, 0, 0, 1, 1, 2, 3};
  std::vector<double> stepped(7);
  const std::vector<double> delta{0, 0, 0.2, 0.5, -0.5, 0.25};
  ASSERT_TRUE(manifold->Plus(pose.data(), delta.data(), stepped.data()));
  EXPECT_NEAR(Eigen::Map<const Eigen::Quaterniond>(stepped.data()).angularDistance(Eigen::Quaterniond::Identity()), 0.4, 1e-12);
  EXPECT_EQ(std::vector<double>(stepped.begin() + 4, stepped.end()), (std::vector<double>{1.5, 1.5, 3.25}));
  const std::vector<double> gauge_delta{0, 0, 0, 0.5, 0.25};
  ASSERT_TRUE(gauge->Plus(pose.data(), gauge_delta.data(), stepped.data()));
  EXPECT_EQ(std::vector<double>(stepped.begin() + 4, stepped.end()), (std::vector<double>{1.5, 2, 3.25}));
}

}  // namespace
}  // namespace uwsfm
