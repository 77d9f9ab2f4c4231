#include "pgo/pose_graph.h"

#include <chrono>
#include <cmath>
#include <memory>
#include <set>

#include "core/thread_pool.h"
#include "pgo/pose_graph_costs.h"

namespace uwsfm {

PoseGraphReport OptimizePoseGraph(const PoseGraphOptions& options, PoseGraph* graph) {
  const auto start = std::chrono::steady_clock::now();
  PoseGraphReport report;
  // The vertices posed by vision (a sub-model) on entry. One without a relative edge (it shares
  // too few points with any other image) keeps its pose: only a vertex without one is isolated.
  std::set<image_t> vision_posed;
  for (const auto& [image_id, pose] : graph->cams_from_world) vision_posed.insert(image_id);
  // Every vertex needs a start: its sub-model pose, else its prior, else its predecessor's.
  const Rigid3d* previous = nullptr;
  for (const image_t image_id : graph->capture_order) {
    if (!graph->cams_from_world.count(image_id)) {
      if (const auto prior = graph->priors.find(image_id); prior != graph->priors.end()) {
        graph->cams_from_world[image_id] = prior->second.cam_from_world;
      } else if (previous) {
        graph->cams_from_world[image_id] = *previous;
      } else {
        continue;
      }
    }
    previous = &graph->cams_from_world.at(image_id);
  }

  const std::unique_ptr<ceres::LossFunction> loss(new ceres::CauchyLoss(options.loss_scale));
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  const auto blocks = [&](image_t image_id) {
    Rigid3d& pose = graph->cams_from_world.at(image_id);
    return std::pair{pose.rotation.coeffs().data(), pose.translation.data()};
  };

  std::set<image_t> with_edges;
  std::vector<ceres::ResidualBlockId> relative_blocks;
  for (const RelativePoseEdge& edge : graph->edges) {
    if (!graph->cams_from_world.count(edge.image_id1) || !graph->cams_from_world.count(edge.image_id2)) continue;
    const auto [q1, t1] = blocks(edge.image_id1);
    const auto [q2, t2] = blocks(edge.image_id2);
    relative_blocks.push_back(problem.AddResidualBlock(
        RelativePoseCost::Create(edge.cam2_from_cam1, std::sqrt(options.rho_rel)), loss.get(), q1, t1, q2, t2));
    with_edges.insert(edge.image_id1);
    with_edges.insert(edge.image_id2);
    ++report.relative_edges;
  }
  bool any_prior = false;
  for (const auto& [image_id, prior] : graph->priors) {
    if (!graph->cams_from_world.count(image_id)) continue;
    if (vision_posed.count(image_id) && !with_edges.count(image_id)) continue;  // nothing else moves it
    const auto [q, t] = blocks(image_id);
    problem.AddResidualBlock(AbsolutePoseCost::Create(prior.cam_from_world, prior.HasRotation(), std::sqrt(options.rho_abs)),
                             nullptr, q, t);
    any_prior = true;
  }
  const std::vector<image_t>& order = graph->capture_order;
  for (std::size_t k = 0; k < order.size(); ++k) {
    if (vision_posed.count(order[k]) || !graph->cams_from_world.count(order[k])) continue;
    report.isolated.push_back(order[k]);
    if (k == 0 || k + 1 == order.size()) continue;
    if (!graph->cams_from_world.count(order[k - 1]) || !graph->cams_from_world.count(order[k + 1])) continue;
    const auto [q0, t0] = blocks(order[k - 1]);
    const auto [q1, t1] = blocks(order[k]);
    const auto [q2, t2] = blocks(order[k + 1]);
    problem.AddResidualBlock(SmoothMotionCost::Create(std::sqrt(options.rho_sm)), nullptr, q0, t0, q1, t1, q2, t2);
    ++report.smooth_motion_terms;
  }
  for (const auto& [image_id, pose] : graph->cams_from_world) {
    if (problem.HasParameterBlock(pose.rotation.coeffs().data())) {
      problem.SetManifold(const_cast<double*>(pose.rotation.coeffs().data()), new ceres::EigenQuaternionManifold);
      // A vision pose without edges that a neighbour's smooth-motion term reaches: held there.
      if (vision_posed.count(image_id) && !with_edges.count(image_id)) {
        problem.SetParameterBlockConstant(const_cast<double*>(pose.rotation.coeffs().data()));
        problem.SetParameterBlockConstant(const_cast<double*>(pose.translation.data()));
      }
    }
  }
  report.vertices = graph->cams_from_world.size();
  if (problem.NumResidualBlocks() == 0) {
    report.message = "nothing to optimize";
    return report;
  }
  if (!any_prior) {
    // Without navigation the first posed vertex holds the gauge (the scale is the sub-models').
    for (const image_t image_id : order) {
      if (!with_edges.count(image_id)) continue;
      const auto [q, t] = blocks(image_id);
      problem.SetParameterBlockConstant(q);
      problem.SetParameterBlockConstant(t);
      break;
    }
  }

  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  solver.max_num_iterations = options.max_iterations;
  solver.num_threads = EffectiveNumThreads(options.threads);
  solver.logging_type = ceres::SILENT;
  const std::map<image_t, Rigid3d> initial_poses = graph->cams_from_world;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  report.initial_cost = summary.initial_cost;
  if (options.outlier_threshold > 0 && options.rho_rel > 0) {
    for (const ceres::ResidualBlockId block : relative_blocks) {
      Eigen::Matrix<double, 6, 1> residual;
      problem.EvaluateResidualBlock(block, /*apply_loss_function=*/false, nullptr, residual.data(), nullptr);
      if (residual.norm() > options.outlier_threshold * std::sqrt(options.rho_rel)) {
        problem.RemoveResidualBlock(block);
        ++report.rejected_edges;
      }
    }
    // Again from the start: the weak priors alone would take many iterations to undo the bend.
    if (report.rejected_edges > 0) {
      for (auto& [image_id, pose] : graph->cams_from_world) pose = initial_poses.at(image_id);
      ceres::Solve(solver, &problem, &summary);
    }
  }
  for (auto& [image_id, pose] : graph->cams_from_world) pose.rotation.normalize();
  report.final_cost = summary.final_cost;
  report.iterations = static_cast<int>(summary.iterations.size());
  report.message = summary.BriefReport();
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace uwsfm
