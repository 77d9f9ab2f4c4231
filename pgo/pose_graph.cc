#include "pgo/pose_graph.h"

#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <set>

#include "core/angles.h"
#include "core/logging.h"
#include "core/thread_pool.h"
#include "core/types.h"
#include "pgo/pose_graph_costs.h"

namespace uwsfm {

namespace {

// The navigation's drift over a pose graph's weighed priors (navigation_drift.h).
struct GraphDrift {
  DriftParameters parameters;
  DriftKnots knots;
  double white_std_m = 0;  // a vertex's horizontal std without the drift (WhiteCovariance's)
  std::size_t jumps = 0;
};

// The drift model over the weighed priors, its parameters from the vertices with relative edges
// (an isolated vertex carries no offset from vision) at `poses`, at least min_images of them;
// its jumps where no edge but a `wrong` one joins two images.
std::optional<GraphDrift> GraphDriftFor(const NavigationErrorModel& model, const std::map<image_t, PosePrior>& priors,
                                        const std::map<image_t, Rigid3d>& poses,
                                        const std::vector<RelativePoseEdge>& edges, const std::vector<bool>& wrong,
                                        const std::set<image_t>& with_edges) {
  CameraCentres centres;
  std::vector<image_t> measured, images;
  for (const auto& [image_id, prior] : priors) {
    images.push_back(image_id);
    if (!with_edges.count(image_id)) continue;
    centres.emplace(image_id, poses.at(image_id).InverseTranslation());
    measured.push_back(image_id);
  }
  if (static_cast<int>(measured.size()) < model.min_images) return std::nullopt;
  const std::map<image_t, double> along_track = AlongTrackDistances(priors);
  const DriftParameters parameters = DriftParametersFor(model, centres, priors, along_track);
  std::set<pair_t> joined;
  for (std::size_t k = 0; k < edges.size(); ++k) {
    if (!wrong[k]) joined.insert(PairId(edges[k].image_id1, edges[k].image_id2));
  }
  const std::set<image_t> jumps = NavigationJumps(centres, priors, measured, along_track,
                                                  [&](image_t a, image_t b) { return joined.count(PairId(a, b)) > 0; });
  return GraphDrift{parameters, DriftKnots(images, priors, along_track, model.knot_spacing_m, jumps),
                    WhiteHorizontalStd(parameters, model.knot_spacing_m), jumps.size()};
}

// Every vertex needs a start: its sub-model pose, else its prior, else its predecessor's.
void StartVertices(PoseGraph* graph) {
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
}

// The vertices some relative edge reaches.
std::set<image_t> WithEdges(const PoseGraph& graph) {
  std::set<image_t> with_edges;
  for (const RelativePoseEdge& edge : graph.edges) {
    if (!graph.cams_from_world.count(edge.image_id1) || !graph.cams_from_world.count(edge.image_id2)) continue;
    with_edges.insert(edge.image_id1);
    with_edges.insert(edge.image_id2);
  }
  return with_edges;
}

// The priors that enter: every vertex's with a start but a vision pose that nothing else moves.
std::map<image_t, PosePrior> WeighedPriors(const PoseGraph& graph, const std::set<image_t>& vision_posed,
                                           const std::set<image_t>& with_edges) {
  std::map<image_t, PosePrior> weighed;
  for (const auto& [image_id, prior] : graph.priors) {
    if (!graph.cams_from_world.count(image_id)) continue;
    if (vision_posed.count(image_id) && !with_edges.count(image_id)) continue;
    weighed.emplace(image_id, prior);
  }
  return weighed;
}

// The edges farther than `threshold` (|d|, unweighted) from `poses`: wrong sub-model poses.
std::vector<bool> WrongEdges(const std::vector<RelativePoseEdge>& edges, const std::map<image_t, Rigid3d>& poses,
                             double threshold, std::size_t* count) {
  std::vector<bool> wrong(edges.size(), false);
  *count = 0;
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const auto pose1 = poses.find(edges[k].image_id1), pose2 = poses.find(edges[k].image_id2);
    if (pose1 == poses.end() || pose2 == poses.end()) continue;
    const Rigid3d& cam1 = pose1->second;
    const Rigid3d& cam2 = pose2->second;
    Eigen::Matrix<double, 6, 1> d;
    RelativePoseCost(edges[k].cam2_from_cam1, 1.0)(cam1.rotation.coeffs().data(), cam1.translation.data(),
                                                    cam2.rotation.coeffs().data(), cam2.translation.data(), d.data());
    wrong[k] = d.norm() > threshold;
    *count += wrong[k];
  }
  return wrong;
}

// The graph's cost built and solved once, its priors independent or under `drift`, without the
// edges marked in `wrong` (one flag an edge); the vertices posed by vision on entry are
// `vision_posed`, those some edge reached on entry `with_edges`.
PoseGraphReport SolveGraph(const PoseGraphOptions& options, const std::set<image_t>& vision_posed,
                           const std::set<image_t>& with_edges, const std::optional<GraphDrift>& drift,
                           const std::vector<bool>& wrong, PoseGraph* graph) {
  PoseGraphReport report;
  const std::unique_ptr<ceres::LossFunction> loss(new ceres::CauchyLoss(options.loss_scale));
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  const auto blocks = [&](image_t image_id) {
    Rigid3d& pose = graph->cams_from_world.at(image_id);
    return std::pair{pose.rotation.coeffs().data(), pose.translation.data()};
  };

  for (std::size_t k = 0; k < graph->edges.size(); ++k) {
    const RelativePoseEdge& edge = graph->edges[k];
    if (!graph->cams_from_world.count(edge.image_id1) || !graph->cams_from_world.count(edge.image_id2)) continue;
    ++report.relative_edges;
    if (wrong[k]) {
      ++report.rejected_edges;
      continue;
    }
    const auto [q1, t1] = blocks(edge.image_id1);
    const auto [q2, t2] = blocks(edge.image_id2);
    problem.AddResidualBlock(RelativePoseCost::Create(edge.cam2_from_cam1, std::sqrt(options.rho_rel)), loss.get(), q1,
                             t1, q2, t2);
  }
  const std::map<image_t, PosePrior> weighed_priors = WeighedPriors(*graph, vision_posed, with_edges);
  // Knots (east, north) then dead reckoning's scale error and heading bias: sized once, since
  // the problem holds pointers into it.
  std::vector<double> drift_values(drift ? 2 * drift->knots.size() + 2 : 0, 0.0);
  const auto knot = [&](int k) { return drift_values.data() + 2 * k; };
  const double prior_weight = std::sqrt(options.rho_abs);
  for (const auto& [image_id, prior] : weighed_priors) {
    const auto [q, t] = blocks(image_id);
    if (drift) {
      const DriftKnots::Place& place = drift->knots.PlaceOf(image_id);
      problem.AddResidualBlock(
          AbsolutePoseDriftCost::Create(prior.cam_from_world, prior.HasRotation(), prior_weight, place), nullptr, q, t,
          knot(place.knot), knot(place.knot + 1), knot(drift->knots.size()));
    } else {
      problem.AddResidualBlock(AbsolutePoseCost::Create(prior.cam_from_world, prior.HasRotation(), prior_weight), nullptr,
                               q, t);
    }
  }
  const bool any_prior = !weighed_priors.empty();
  if (drift) {
    // The process's terms whitened, then scaled as a vertex's white error is: an independent
    // prior of std sigma weighs rho_abs per metre squared, so 1 / std becomes sqrt(rho_abs) sigma / std.
    AddDriftProcessTerms(drift->parameters, drift->knots, graph->priors, options.navigation_error,
                         prior_weight * drift->white_std_m, drift_values.data(), nullptr, nullptr,
                         [&](ceres::CostFunction* cost, ceres::LossFunction* loss_function, auto*... blocks) {
                           problem.AddResidualBlock(cost, loss_function, blocks...);
                         });
    report.drift = drift->parameters;
    report.navigation_jumps = drift->jumps;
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
  if (options.navigation_error.kind == NavigationErrorModel::Kind::kDrift) {
    // Under the drift model (both its solves, and a graph too small for it alike) the frame is
    // held by the launch and the fixes alone, at rho_abs times their weight: a direction of tiny
    // curvature beside the edges'. Levenberg-Marquardt's damping
    // at its usual start (a trust region of 1e4) crawls along it and stopped with the model
    // 0.2-0.7 m from its optimum at the default tolerances. The vertices start near the optimum
    // (at their sub-model poses, or where the drift estimate's solve ended), where undamped steps
    // converge: 7 iterations at 10,000 vertices where the damped ones took 14 (at a 1e-12 stop).
    solver.initial_trust_region_radius = 1e14;
    solver.function_tolerance = options.function_tolerance;
    solver.parameter_tolerance = 1e-12;
    solver.gradient_tolerance = 1e-16;
  }
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  // Where a solve's time goes (bundle adjustment's debug line says the same of its own).
  spdlog::debug("pose graph solve: {} residual blocks, {} iterations, {:.3f} s (preprocess {:.3f}, evaluate {:.3f}, "
                "jacobians {:.3f}, linear solver {:.3f})",
                problem.NumResidualBlocks(), summary.iterations.size(), summary.total_time_in_seconds,
                summary.preprocessor_time_in_seconds, summary.residual_evaluation_time_in_seconds,
                summary.jacobian_evaluation_time_in_seconds, summary.linear_solver_time_in_seconds);
  report.initial_cost = summary.initial_cost;
  for (auto& [image_id, pose] : graph->cams_from_world) pose.rotation.normalize();
  report.final_cost = summary.final_cost;
  report.iterations = static_cast<int>(summary.iterations.size());
  report.message = summary.BriefReport();
  if (drift) {
    const double* dead_reckoning = knot(drift->knots.size());
    report.message += "; " + DescribeDrift(drift->parameters, drift->jumps, dead_reckoning[0], dead_reckoning[1] * kRadToDeg);
  }
  return report;
}

}  // namespace

PoseGraphReport OptimizePoseGraph(const PoseGraphOptions& options, PoseGraph* graph) {
  const auto start = std::chrono::steady_clock::now();
  // The vertices posed by vision (a sub-model) on entry. One without a relative edge (it shares
  // too few points with any other image) keeps its pose: only a vertex without one is isolated.
  std::set<image_t> vision_posed;
  for (const auto& [image_id, pose] : graph->cams_from_world) vision_posed.insert(image_id);
  StartVertices(graph);
  const std::set<image_t> with_edges = WithEdges(*graph);
  const bool under_drift = options.navigation_error.kind == NavigationErrorModel::Kind::kDrift;

  // A first, robust solve with independent priors. The edges still far from its optimum are wrong
  // sub-model poses: the Cauchy loss alone leaves a single wrong edge on a chain of images
  // bending it by tenths of a degree. The solve that counts goes without them. The first solves
  // the graph in place: independent priors need the starting poses again.
  std::map<image_t, Rigid3d> start_poses;
  if (!under_drift) start_poses = graph->cams_from_world;
  PoseGraphOptions first_options = options;
  if (under_drift) first_options.function_tolerance = options.drift_estimate_function_tolerance;
  std::size_t wrong_count = 0;
  std::vector<bool> wrong(graph->edges.size(), false);
  PoseGraphReport robust = SolveGraph(first_options, vision_posed, with_edges, std::nullopt, wrong, graph);
  if (options.outlier_threshold > 0 && options.rho_rel > 0) {
    wrong = WrongEdges(graph->edges, graph->cams_from_world, options.outlier_threshold, &wrong_count);
  }
  std::optional<GraphDrift> drift;
  if (under_drift && robust.relative_edges > 0) {
    // The drift's parameters from the first solve: the sub-models, each placed by its own
    // priors, do not show the drift between them. The robust loss alone is enough for the
    // offsets it measures.
    const auto drift_start = std::chrono::steady_clock::now();
    drift = GraphDriftFor(options.navigation_error, WeighedPriors(*graph, vision_posed, with_edges),
                          graph->cams_from_world, graph->edges, wrong, with_edges);
    spdlog::debug("pose graph: the drift model in {:.3f} s",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - drift_start).count());
    // The solve that counts starts where this one ended: the edges agree there, and only the
    // priors' drift and the wrong edges' pull are left to undo, which undamped steps do in a few
    // iterations (4, where 9 from the sub-models' poses, on a 988-image survey, to the same model
    // to eval's digits).
  } else if (!under_drift) {
    if (wrong_count == 0) {
      robust.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      return robust;
    }
    // Independent priors start again from the sub-models' poses: damped steps with the weak
    // priors alone would take many iterations to undo the wrong edges' bend.
    graph->cams_from_world = std::move(start_poses);
  }
  PoseGraphReport report = SolveGraph(options, vision_posed, with_edges, drift, wrong, graph);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace uwsfm
