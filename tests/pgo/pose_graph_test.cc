#include "pgo/pose_graph.h"

#include <gtest/gtest.h>

namespace uwsfm {
namespace {

// Ten downward cameras along a line at 0.5 m spacing, turning slowly about the vertical.
Rigid3d TruePose(int i) {
  const Eigen::Quaterniond world_from_cam(Eigen::AngleAxisd(0.02 * i, Eigen::Vector3d::UnitZ()) *
                                          Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  const Eigen::Vector3d centre(0.5 * i, 0.1 * i, -47);
  return Rigid3d(world_from_cam.inverse(), -(world_from_cam.inverse() * centre));
}

TEST(OptimizePoseGraph, RelativeEdgesShapeTheGraphAndSmoothMotionPosesTheIsolated) {
  PoseGraph graph;
  const image_t isolated = 6;
  for (image_t id = 1; id <= 10; ++id) {
    graph.capture_order.push_back(id);
    PosePrior prior;
    prior.cam_from_world = TruePose(id);
    // Navigation off by decimetres, the isolated image by half a metre.
    const double offset = id == isolated ? 0.5 : 0.2 * std::sin(3.0 * id);
    prior.cam_from_world.translation += Eigen::Vector3d(offset, -offset, 0.0);
    prior.covariance = Matrix6d::Identity();
    graph.priors[id] = prior;
    if (id != isolated) graph.cams_from_world[id] = prior.cam_from_world;
  }
  for (image_t id = 1; id < 10; ++id) {
    const image_t next = id + 1 == isolated ? id + 2 : id + 1;
    if (id == isolated || next > 10) continue;
    graph.edges.push_back({id, next, TruePose(next) * TruePose(id).Inverse(), 100});
  }
  const PoseGraphReport report = OptimizePoseGraph(PoseGraphOptions{}, &graph);
  EXPECT_EQ(report.vertices, 10u);
  EXPECT_EQ(report.isolated, std::vector<image_t>{isolated});
  EXPECT_EQ(report.smooth_motion_terms, 1u);
  EXPECT_LT(report.final_cost, report.initial_cost);
  for (image_t id = 1; id < 10; ++id) {
    if (id == isolated || id + 1 == isolated) continue;
    const Rigid3d measured = graph.cams_from_world.at(id + 1) * graph.cams_from_world.at(id).Inverse();
    const Rigid3d truth = TruePose(id + 1) * TruePose(id).Inverse();
    EXPECT_LT((measured.translation - truth.translation).norm(), 2e-3) << id;
  }
  // The isolated image sits between its neighbours, not at its half-metre-off prior.
  const Eigen::Vector3d midpoint = 0.5 * (graph.cams_from_world.at(isolated - 1).InverseTranslation() +
                                          graph.cams_from_world.at(isolated + 1).InverseTranslation());
  EXPECT_LT((graph.cams_from_world.at(isolated).InverseTranslation() - midpoint).norm(), 0.03);
}

TEST(OptimizePoseGraph, WithoutPriorsTheFirstVertexHoldsTheGauge) {
  PoseGraph graph;
  for (image_t id = 1; id <= 4; ++id) {
    graph.capture_order.push_back(id);
    graph.cams_from_world[id] = TruePose(1);  // all start at the first pose
  }
  for (image_t id = 1; id < 4; ++id) graph.edges.push_back({id, id + 1, TruePose(id + 1) * TruePose(id).Inverse(), 50});
  OptimizePoseGraph(PoseGraphOptions{}, &graph);
  for (image_t id = 1; id <= 4; ++id) {
    EXPECT_LT((graph.cams_from_world.at(id).InverseTranslation() - TruePose(id).InverseTranslation()).norm(), 1e-4);
  }
}

}  // namespace
}  // namespace uwsfm
