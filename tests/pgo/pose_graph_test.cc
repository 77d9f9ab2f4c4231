#include "pgo/pose_graph.h"

#include <gtest/gtest.h>

#include <functional>
#include <random>

#include <Eigen/Dense>

namespace uwsfm {
namespace {

double RotationErrorDeg(const Rigid3d& a, const Rigid3d& b) {
  return a.rotation.angularDistance(b.rotation) * 180 / M_PI;
}

// Ten downward cameras along a line at 0.5 m spacing, turning slowly about the vertical.
Rigid3d TruePose(int i) {
  const Eigen::Quaterniond world_from_cam(Eigen::AngleAxisd(0.02 * i, Eigen::Vector3d::UnitZ()) *
                                          Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  const Eigen::Vector3d centre(0.5 * i, 0.1 * i, -47);
  return Rigid3d(world_from_cam.inverse(), -(world_from_cam.inverse() * centre));
}

// The line's vertices in capture order, each with a prior `prior_offset(id)` off the truth (its
// translation, metres) of unit covariance; no poses, no edges yet.
PoseGraph TenCameraLine(const std::function<Eigen::Vector3d(image_t)>& prior_offset) {
  PoseGraph graph;
  for (image_t id = 1; id <= 10; ++id) {
    graph.capture_order.push_back(id);
    PosePrior prior;
    prior.cam_from_world = TruePose(id);
    prior.cam_from_world.translation += prior_offset(id);
    prior.covariance = Matrix6d::Identity();
    graph.priors[id] = prior;
  }
  return graph;
}

TEST(OptimizePoseGraph, RelativeEdgesShapeTheGraphAndSmoothMotionPosesTheIsolated) {
  const image_t isolated = 6;
  // Navigation off by decimetres, the isolated image by half a metre.
  PoseGraph graph = TenCameraLine([&](image_t id) -> Eigen::Vector3d {
    const double offset = id == isolated ? 0.5 : 0.2 * std::sin(3.0 * id);
    return Eigen::Vector3d(offset, -offset, 0.0);
  });
  for (image_t id = 1; id <= 10; ++id) {
    if (id != isolated) graph.cams_from_world[id] = graph.priors.at(id).cam_from_world;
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
  for (image_t id = 1; id < 10; ++id) {
    if (id == isolated || id + 1 == isolated) continue;
    const Rigid3d measured = graph.cams_from_world.at(id + 1) * graph.cams_from_world.at(id).Inverse();
    const Rigid3d truth = TruePose(id + 1) * TruePose(id).Inverse();
    EXPECT_LT((measured.translation - truth.translation).norm(), 2e-3) << id;
    EXPECT_LT(RotationErrorDeg(measured, truth), 0.035) << id;  // 0.017 next to the isolated image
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

// A vertex posed by vision that shares too few points with any other image for an edge is not
// isolated: it keeps its pose, although smooth motion would put it elsewhere.
TEST(OptimizePoseGraph, AVisionPoseWithoutEdgesIsKept) {
  const image_t lonely = 6;
  PoseGraph graph = TenCameraLine([](image_t) -> Eigen::Vector3d { return Eigen::Vector3d::Zero(); });
  for (image_t id = 1; id <= 10; ++id) graph.cams_from_world[id] = TruePose(id);
  // The vehicle lurched at image 6: vision saw it 0.3 m off the line's constant velocity. Image
  // 7 has no pose from vision: the smooth-motion term through it reaches image 6.
  graph.cams_from_world[lonely].translation += Eigen::Vector3d(0.3, 0, 0);
  graph.cams_from_world.erase(lonely + 1);
  const Rigid3d seen = graph.cams_from_world.at(lonely);
  for (image_t id = 1; id < 10; ++id) {
    if (id + 1 == lonely || id == lonely || id == lonely + 1) continue;  // no edge reaches 6 or 7
    graph.edges.push_back({id, id + 1, TruePose(id + 1) * TruePose(id).Inverse(), 100});
  }
  const PoseGraphReport report = OptimizePoseGraph(PoseGraphOptions{}, &graph);
  EXPECT_EQ(report.isolated, std::vector<image_t>{lonely + 1});
  EXPECT_EQ(report.smooth_motion_terms, 1u);
  EXPECT_LT((graph.cams_from_world.at(lonely).translation - seen.translation).norm(), 1e-12);
  EXPECT_LT(RotationErrorDeg(graph.cams_from_world.at(lonely), seen), 1e-9);
}

// The ten-camera line with its exact relative edges, priors decimetres off, and one wrong edge
// (from a sub-model that mismatched a repeated texture): 40 degrees and 1.5 m off.
PoseGraph LineWithOneOutlierEdge() {
  // The lambda returns a vector, not Eigen's expression of a temporary (which would dangle).
  PoseGraph graph = TenCameraLine([](image_t id) -> Eigen::Vector3d {
    return 0.2 * Eigen::Vector3d(std::sin(3.0 * id), std::cos(2.0 * id), 0);
  });
  for (image_t id = 1; id <= 10; ++id) graph.cams_from_world[id] = graph.priors.at(id).cam_from_world;
  for (image_t id = 1; id < 10; ++id) graph.edges.push_back({id, id + 1, TruePose(id + 1) * TruePose(id).Inverse(), 100});
  Rigid3d wrong = TruePose(8) * TruePose(2).Inverse();
  wrong.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(40 * M_PI / 180, Eigen::Vector3d::UnitY())) * wrong.rotation;
  wrong.translation += Eigen::Vector3d(1.5, 0, 0);
  graph.edges.push_back({2, 8, wrong, 100});
  return graph;
}

// The worst relative pose of consecutive vertices against the truth: metres and degrees.
std::pair<double, double> WorstConsecutiveError(const PoseGraph& graph) {
  double metres = 0, degrees = 0;
  for (image_t id = 1; id < 10; ++id) {
    const Rigid3d measured = graph.cams_from_world.at(id + 1) * graph.cams_from_world.at(id).Inverse();
    const Rigid3d truth = TruePose(id + 1) * TruePose(id).Inverse();
    metres = std::max(metres, (measured.translation - truth.translation).norm());
    degrees = std::max(degrees, RotationErrorDeg(measured, truth));
  }
  return {metres, degrees};
}

TEST(OptimizePoseGraph, AWrongEdgeIsRejectedAndDoesNotBendTheGraph) {
  PoseGraph graph = LineWithOneOutlierEdge();
  const PoseGraphReport report = OptimizePoseGraph(PoseGraphOptions{}, &graph);
  EXPECT_EQ(report.rejected_edges, 1u);
  const auto [metres, degrees] = WorstConsecutiveError(graph);
  // Achieved: 0.2 mm and 0.004 degrees (what the priors' 0.2 m errors leave after the edges).
  EXPECT_LT(metres, 5e-4);
  EXPECT_LT(degrees, 0.01);
  // Every vertex where the graph without the wrong edge puts it (the line turned by the priors'
  // position errors, 0.9 degrees: the weights trade radians for metres alike).
  PoseGraph without = LineWithOneOutlierEdge();
  without.edges.pop_back();
  OptimizePoseGraph(PoseGraphOptions{}, &without);
  for (image_t id = 1; id <= 10; ++id) {
    EXPECT_LT((graph.cams_from_world.at(id).translation - without.cams_from_world.at(id).translation).norm(), 1e-4) << id;
    EXPECT_LT(RotationErrorDeg(graph.cams_from_world.at(id), without.cams_from_world.at(id)), 1e-3) << id;
  }

  // The Cauchy loss alone holds most of it back (least squares bends the line by 11 degrees and
  // 0.24 m an edge), but not all: 0.38 degrees and 4 mm an edge, every vertex a degree off.
  PoseGraphOptions robust_only;
  robust_only.outlier_threshold = 0;
  PoseGraph robust = LineWithOneOutlierEdge();
  OptimizePoseGraph(robust_only, &robust);
  PoseGraphOptions least_squares = robust_only;
  least_squares.loss_scale = 1e3;
  PoseGraph quadratic = LineWithOneOutlierEdge();
  OptimizePoseGraph(least_squares, &quadratic);
  const auto [robust_metres, robust_degrees] = WorstConsecutiveError(robust);
  const auto [bent_metres, bent_degrees] = WorstConsecutiveError(quadratic);
  std::printf("worst consecutive error: rejected %.2g m %.2g deg, Cauchy only %.2g m %.2g deg, least squares %.2g m %.2g deg\n",
              metres, degrees, robust_metres, robust_degrees, bent_metres, bent_degrees);
  EXPECT_GT(robust_degrees, 0.1);
  EXPECT_GT(bent_degrees, 5.0);
  EXPECT_LT(robust_degrees, 0.2 * bent_degrees);
}

// Three vertices of one attitude in a row, the middle one without an edge: every term is linear in
// the translations, so the optimum is the solution of the normal equations of
//   rho_abs * sum_j (t_j - p_j)^2 + rho_rel * (t_3 - t_1 - m)^2 + rho_sm * (2 t_2 - t_1 - t_3)^2,
// per axis. Each weight moves the answer, and the optimizer must find it for each setting.
TEST(OptimizePoseGraph, EachWeightMovesTheOptimumToTheNormalEquationsSolution) {
  const Rigid3d down = TruePose(0);
  // Centimetres from the origin: a rotation then moves a translation residual by its angle
  // times a few centimetres, so the rotations' part in the optimum is below the tolerance.
  const Eigen::Vector3d p[3] = {{0, 0, 0}, {0.015, 0.003, 0}, {0.02, 0, 0.001}};  // priors' translations
  const Eigen::Vector3d m(0.024, -0.002, 0);                                     // edge 1 -> 3
  struct Weights {
    double rho_abs, rho_rel, rho_sm;
  };
  for (const Weights w : {Weights{0.001, 1, 2}, Weights{1, 1, 2}, Weights{0.001, 1, 0.01}, Weights{0.5, 0.05, 2}}) {
    PoseGraph graph;
    for (image_t id = 1; id <= 3; ++id) {
      graph.capture_order.push_back(id);
      PosePrior prior;
      prior.cam_from_world = Rigid3d(down.rotation, p[id - 1]);
      prior.covariance = Matrix6d::Identity();
      graph.priors[id] = prior;
    }
    graph.edges.push_back({1, 3, Rigid3d(Eigen::Quaterniond::Identity(), m), 100});
    PoseGraphOptions options;
    options.rho_abs = w.rho_abs;
    options.rho_rel = w.rho_rel;
    options.rho_sm = w.rho_sm;
    options.loss_scale = 1e3;  // quadratic: the closed form has no robust loss
    const PoseGraphReport report = OptimizePoseGraph(options, &graph);
    ASSERT_EQ(report.smooth_motion_terms, 1u);

    Eigen::Matrix3d normal = w.rho_abs * Eigen::Matrix3d::Identity();
    normal += w.rho_rel * Eigen::Vector3d(-1, 0, 1) * Eigen::RowVector3d(-1, 0, 1);
    normal += w.rho_sm * Eigen::Vector3d(-1, 2, -1) * Eigen::RowVector3d(-1, 2, -1);
    for (int axis = 0; axis < 3; ++axis) {
      const Eigen::Vector3d rhs = w.rho_abs * Eigen::Vector3d(p[0][axis], p[1][axis], p[2][axis]) +
                                  w.rho_rel * m[axis] * Eigen::Vector3d(-1, 0, 1);
      const Eigen::Vector3d expected = normal.ldlt().solve(rhs);
      for (image_t id = 1; id <= 3; ++id) {
        // Within 10 um of optima that differ by millimetres from one setting to the next.
        EXPECT_NEAR(graph.cams_from_world.at(id).translation[axis], expected[id - 1], 1e-5)
            << "rho_abs " << w.rho_abs << " rho_rel " << w.rho_rel << " rho_sm " << w.rho_sm << " vertex " << id;
      }
    }
    EXPECT_LT(RotationErrorDeg(graph.cams_from_world.at(2), down), 0.01);
  }
}

// A lawnmower of 4 lines of 80 downward images 0.5 m apart, 6 m between lines, posed by vision
// (sub-models good to millimetres: relative edges to the next two images and across to the
// neighbouring line, 3 mm and 0.02 degrees of noise), with a navigation that is the truth plus
// a random walk of 0.02 m/sqrt(m) (the simulator's `random-walk`: 0.2 m over the survey) and
// 1 cm of white noise, stated at 0.5 m and 2 degrees. Each line is a sub-model, placed where the
// navigation has it on average.
struct DriftingSurvey {
  PoseGraph graph;
  std::map<image_t, Rigid3d> truth;
  double navigation_rmse_m = 0;
};

DriftingSurvey LawnmowerWithDriftingNavigation(unsigned seed) {
  std::mt19937 random(seed);
  std::normal_distribution<double> normal;
  const auto noise = [&](double std) { return Eigen::Vector3d(std * normal(random), std * normal(random), std * normal(random)); };
  DriftingSurvey survey;
  Eigen::Vector3d drift = Eigen::Vector3d::Zero();
  const int lines = 4, per_line = 80;
  for (int i = 0; i < lines * per_line; ++i) {
    const int line = i / per_line, along = i % per_line;
    const Eigen::Vector3d centre(6.0 * line, 0.5 * (line % 2 ? per_line - 1 - along : along), -47.0);
    const Eigen::Quaterniond world_from_cam(Eigen::AngleAxisd(line % 2 ? M_PI : 0.0, Eigen::Vector3d::UnitZ()) *
                                            Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
    const image_t id = static_cast<image_t>(i + 1);
    const Rigid3d pose(world_from_cam.inverse(), -(world_from_cam.inverse() * centre));
    survey.truth[id] = pose;
    // 0.5 m a step, 6 m at a turn.
    const double step = along == 0 && line > 0 ? 6.0 : 0.5;
    if (i > 0) drift += 0.02 * std::sqrt(step) * Eigen::Vector3d(normal(random), normal(random), 0);
    const Eigen::Vector3d navigated = centre + drift + Eigen::Vector3d(0.01 * normal(random), 0.01 * normal(random), 0);
    survey.navigation_rmse_m += (navigated - centre).squaredNorm();
    const Eigen::Vector3d tilt = noise(0.2 * M_PI / 180);
    const Eigen::Quaterniond attitude = Eigen::Quaterniond(Eigen::AngleAxisd(tilt.norm(), tilt.normalized())) * world_from_cam;
    PosePrior prior;
    prior.cam_from_world = Rigid3d(attitude.inverse(), -(attitude.inverse() * navigated));
    prior.covariance = Matrix6d::Identity();
    prior.covariance.diagonal().head<3>().setConstant(std::pow(2 * M_PI / 180, 2));
    prior.covariance.diagonal().tail<3>().setConstant(0.25);
    prior.time_s = i;
    survey.graph.priors[id] = prior;
    survey.graph.capture_order.push_back(id);
  }
  // Each line a sub-model: its shape the truth's, its place the navigation's over the line.
  for (int line = 0; line < lines; ++line) {
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
    for (int along = 0; along < per_line; ++along) {
      const image_t id = static_cast<image_t>(line * per_line + along + 1);
      offset += survey.graph.priors.at(id).CentreInWorld() - survey.truth.at(id).InverseTranslation();
    }
    offset /= per_line;
    for (int along = 0; along < per_line; ++along) {
      const image_t id = static_cast<image_t>(line * per_line + along + 1);
      const Rigid3d& pose = survey.truth.at(id);
      survey.graph.cams_from_world[id] = Rigid3d(pose.rotation, pose.translation - pose.rotation * offset);
    }
  }
  survey.navigation_rmse_m = std::sqrt(survey.navigation_rmse_m / (lines * per_line));
  const auto add_edge = [&](image_t a, image_t b) {
    Rigid3d measured = survey.truth.at(b) * survey.truth.at(a).Inverse();
    const Eigen::Vector3d turn = noise(0.02 * M_PI / 180);
    measured.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(turn.norm(), turn.normalized())) * measured.rotation;
    measured.translation += noise(0.003);
    survey.graph.edges.push_back({a, b, measured, 100});
  };
  for (int i = 0; i < lines * per_line; ++i) {
    const int line = i / per_line, along = i % per_line;
    for (int next = 1; next <= 2; ++next) {
      if (along + next < per_line) add_edge(i + 1, i + next + 1);
    }
    // The image beside it on the next line, which runs the other way.
    if (line + 1 < lines) add_edge(i + 1, (line + 1) * per_line + (per_line - 1 - along) + 1);
  }
  return survey;
}

// The centres' RMSE against the truth: as they are (metric), and after the best similarity (shape).
std::pair<double, double> CentreErrors(const PoseGraph& graph, const std::map<image_t, Rigid3d>& truth) {
  Eigen::Matrix3Xd estimated(3, truth.size()), reference(3, truth.size());
  int column = 0;
  for (const auto& [id, pose] : truth) {
    estimated.col(column) = graph.cams_from_world.at(id).InverseTranslation();
    reference.col(column++) = pose.InverseTranslation();
  }
  const double metric = std::sqrt((estimated - reference).colwise().squaredNorm().mean());
  const Eigen::Matrix4d similarity = Eigen::umeyama(estimated, reference, true);
  const Eigen::Matrix3Xd aligned = (similarity.topLeftCorner<3, 3>() * estimated).colwise() + similarity.topRightCorner<3, 1>();
  return {metric, std::sqrt((aligned - reference).colwise().squaredNorm().mean())};
}

// The navigation's drift pulls a pose graph of independent priors along it; under the drift
// model the shape is the edges' own (issue #29), and the metric frame still the navigation's.
TEST(OptimizePoseGraph, UnderTheDriftModelANavigationsRandomWalkDoesNotBendTheGraph) {
  double independent_sum = 0, drift_sum = 0, edges_sum = 0;
  for (const unsigned seed : {1u, 2u, 3u}) {
    const DriftingSurvey survey = LawnmowerWithDriftingNavigation(seed);
    PoseGraphOptions options;
    options.navigation_error.kind = NavigationErrorModel::Kind::kIndependent;
    PoseGraph independent = survey.graph;
    OptimizePoseGraph(options, &independent);
    options.navigation_error.kind = NavigationErrorModel::Kind::kDrift;
    PoseGraph drift = survey.graph;
    const PoseGraphReport report = OptimizePoseGraph(options, &drift);
    ASSERT_TRUE(report.drift.has_value()) << report.message;
    // The edges alone: their shape, the gauge at the first vertex's true pose.
    PoseGraph edges_only = survey.graph;
    edges_only.priors.clear();
    edges_only.cams_from_world.begin()->second = survey.truth.begin()->second;
    OptimizePoseGraph(options, &edges_only);
    const auto [independent_metric, independent_shape] = CentreErrors(independent, survey.truth);
    const auto [drift_metric, drift_shape] = CentreErrors(drift, survey.truth);
    const double edges_shape = CentreErrors(edges_only, survey.truth).second;
    std::printf("seed %u: navigation %.3f m; shape: independent %.2f mm, drift %.2f mm, edges alone %.2f mm; metric: "
                "independent %.3f m, drift %.3f m; %s\n",
                seed, survey.navigation_rmse_m, 1e3 * independent_shape, 1e3 * drift_shape, 1e3 * edges_shape,
                independent_metric, drift_metric, report.message.c_str());
    independent_sum += independent_shape;
    drift_sum += drift_shape;
    edges_sum += edges_shape;
    // The frame from the launch through the walk: 0.06-0.16x the navigation's error (independent
    // priors: 0.8x, the drift's mean).
    EXPECT_LT(drift_metric, 0.25 * survey.navigation_rmse_m) << seed;
  }
  // Achieved: 0.84x the edges' own shape (16.4 against 19.6 mm over the three), 0.66x the
  // independent priors' (24.7 mm).
  EXPECT_LT(drift_sum, 1.05 * edges_sum);
  EXPECT_LT(drift_sum, 0.8 * independent_sum);
}

}  // namespace
}  // namespace uwsfm
