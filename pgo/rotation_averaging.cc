#include "pgo/rotation_averaging.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <set>

#include <ceres/ceres.h>
#include <Eigen/SVD>
#include <Eigen/SparseCholesky>

#include "core/angles.h"
namespace uwsfm {
namespace {

// DESIGN.md's rotation difference 2 vec(q) of q = measured * inverse(estimate), w >= 0: the small
// rotation (radians) from the estimate to the measurement.
template <typename T>
Eigen::Matrix<T, 3, 1> RotationError(const Eigen::Quaternion<T>& measured, const Eigen::Quaternion<T>& estimate) {
  Eigen::Quaternion<T> error = measured * estimate.conjugate();
  if (error.w() < T(0)) error.coeffs() = -error.coeffs();
  return T(2) * error.vec();
}

struct RelativeRotationCost {
  Eigen::Quaterniond cam2_from_cam1;
  double weight;  // 1 / its standard deviation (rad)
  template <typename T>
  bool operator()(const T* q1, const T* q2, T* residuals) const {
    const Eigen::Map<const Eigen::Quaternion<T>> r1(q1), r2(q2);
    Eigen::Map<Eigen::Matrix<T, 3, 1>> out(residuals);
    out = T(weight) * RotationError<T>(cam2_from_cam1.cast<T>(), r2 * r1.conjugate());
    return true;
  }
};

struct RotationPriorCost {
  Eigen::Quaterniond prior;
  Eigen::Matrix3d sqrt_information;
  template <typename T>
  bool operator()(const T* q, T* residuals) const {
    const Eigen::Map<const Eigen::Quaternion<T>> rotation(q);
    Eigen::Map<Eigen::Matrix<T, 3, 1>> out(residuals);
    out = sqrt_information.cast<T>() * RotationError<T>(prior.cast<T>(), Eigen::Quaternion<T>(rotation));
    return true;
  }
};

Eigen::Matrix3d RotationCovariance(const PosePrior& prior) { return prior.covariance.topLeftCorner<3, 3>(); }

// The attitude priors the solve may use: finite, positive definite rotation covariance.
std::map<image_t, const PosePrior*> AttitudePriors(const std::map<image_t, PosePrior>& priors, bool use) {
  std::map<image_t, const PosePrior*> attitude;
  if (!use) return attitude;
  for (const auto& [image_id, prior] : priors) {
    const Eigen::Matrix3d covariance = RotationCovariance(prior);
    if (prior.HasRotation() && covariance.allFinite() && covariance.llt().info() == Eigen::Success) {
      attitude.emplace(image_id, &prior);
    }
  }
  return attitude;
}

// The vertices the edges connect to the seeds (the images with an attitude prior, or else the
// image with the most edges).
std::set<image_t> Reachable(const std::vector<RelativeRotation>& edges, const std::set<image_t>& seeds) {
  std::map<image_t, std::vector<image_t>> neighbours;
  for (const RelativeRotation& edge : edges) {
    neighbours[edge.image_id1].push_back(edge.image_id2);
    neighbours[edge.image_id2].push_back(edge.image_id1);
  }
  std::set<image_t> reached(seeds.begin(), seeds.end());
  std::vector<image_t> frontier(seeds.begin(), seeds.end());
  while (!frontier.empty()) {
    const image_t image_id = frontier.back();
    frontier.pop_back();
    for (const image_t other : neighbours[image_id]) {
      if (reached.insert(other).second) frontier.push_back(other);
    }
  }
  return reached;
}

// Chordal initialization: the rotation matrices that best satisfy R2 = R12 R1 over all edges in
// the least-squares sense (a sparse linear problem, one per column, sharing its matrix), with
// the priors' rotations (or the gauge vertex at identity) as further rows, each projected onto
// SO(3). Outlier edges bias it by degrees, not more: their chordal error is bounded.
std::map<image_t, Eigen::Quaterniond> ChordalRotations(const std::vector<RelativeRotation>& edges,
                                                       const std::vector<image_t>& vertices,
                                                       const std::map<image_t, Eigen::Quaterniond>& anchors) {
  std::map<image_t, int> index;
  for (const image_t image_id : vertices) index.emplace(image_id, static_cast<int>(index.size()));
  const int n = 3 * static_cast<int>(vertices.size());
  std::vector<Eigen::Triplet<double>> normal;  // of A^T A, built edge by edge
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, 3);
  const auto add_block = [&](int row, int col, const Eigen::Matrix3d& block) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) normal.emplace_back(3 * row + r, 3 * col + c, block(r, c));
    }
  };
  for (const RelativeRotation& edge : edges) {
    const auto a = index.find(edge.image_id1), b = index.find(edge.image_id2);
    if (a == index.end() || b == index.end()) continue;
    // Row block [-R12, I] on (x1, x2) for each column x of the rotations: its normal equations.
    const Eigen::Matrix3d r12 = edge.cam2_from_cam1.toRotationMatrix();
    add_block(a->second, a->second, r12.transpose() * r12);
    add_block(b->second, b->second, Eigen::Matrix3d::Identity());
    add_block(a->second, b->second, -r12.transpose());
    add_block(b->second, a->second, -r12);
  }
  for (const auto& [image_id, rotation] : anchors) {
    const int k = index.at(image_id);
    add_block(k, k, Eigen::Matrix3d::Identity());
    rhs.middleRows<3>(3 * k) += rotation.toRotationMatrix();
  }
  Eigen::SparseMatrix<double> matrix(n, n);
  matrix.setFromTriplets(normal.begin(), normal.end());
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(matrix);
  const Eigen::MatrixXd solution = solver.solve(rhs);
  std::map<image_t, Eigen::Quaterniond> rotations;
  for (const auto& [image_id, k] : index) {
    const Eigen::Matrix3d nearest = solution.middleRows<3>(3 * k);
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(nearest, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
    d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
    rotations[image_id] = Eigen::Quaterniond(svd.matrixU() * d * svd.matrixV().transpose()).normalized();
  }
  return rotations;
}

// The robust solve from `rotations`, in place; `gauge` held where no prior term fixes the frame.
std::string Refine(const std::vector<RelativeRotation>& edges, const std::map<image_t, const PosePrior*>& priors,
                   double loss_scale_rad, const RotationAveragingOptions& options, image_t gauge,
                   std::map<image_t, Eigen::Quaterniond>* rotations) {
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  // Residuals in standard deviations, beside the priors' (their covariance).
  const double weight = 1.0 / (options.relative_rotation_std_deg * kDegToRad);
  const std::unique_ptr<ceres::LossFunction> loss(new ceres::CauchyLoss(weight * loss_scale_rad));
  for (const RelativeRotation& edge : edges) {
    const auto a = rotations->find(edge.image_id1), b = rotations->find(edge.image_id2);
    if (a == rotations->end() || b == rotations->end()) continue;
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RelativeRotationCost, 3, 4, 4>(
                                 new RelativeRotationCost{edge.cam2_from_cam1, weight}),
                             loss.get(), a->second.coeffs().data(), b->second.coeffs().data());
  }
  bool has_prior_term = false;
  for (const auto& [image_id, prior] : priors) {
    const auto rotation = rotations->find(image_id);
    if (rotation == rotations->end()) continue;
    const Eigen::Matrix3d information = RotationCovariance(*prior).inverse();
    const Eigen::Matrix3d sqrt_information = information.llt().matrixU();
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RotationPriorCost, 3, 4>(
                                 new RotationPriorCost{prior->cam_from_world.rotation, sqrt_information}),
                             nullptr, rotation->second.coeffs().data());
    has_prior_term = true;
  }
  for (auto& [image_id, rotation] : *rotations) {
    if (!problem.HasParameterBlock(rotation.coeffs().data())) continue;
    problem.SetManifold(rotation.coeffs().data(), new ceres::EigenQuaternionManifold);
  }
  if (!has_prior_term && rotations->count(gauge) && problem.HasParameterBlock(rotations->at(gauge).coeffs().data())) {
    problem.SetParameterBlockConstant(rotations->at(gauge).coeffs().data());
  }
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver.max_num_iterations = options.max_iterations;
  solver.num_threads = options.threads > 0 ? options.threads : 1;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  for (auto& [image_id, rotation] : *rotations) rotation.normalize();
  return summary.BriefReport();
}

}  // namespace

std::map<image_t, Eigen::Quaterniond> AverageRotations(const std::vector<RelativeRotation>& all_edges,
                                                       const std::map<image_t, PosePrior>& all_priors,
                                                       const RotationAveragingOptions& options,
                                                       RotationAveragingReport* report) {
  RotationAveragingReport local_report;
  if (!report) report = &local_report;
  *report = {};
  const auto start = std::chrono::steady_clock::now();
  const std::map<image_t, const PosePrior*> priors = AttitudePriors(all_priors, options.use_priors);

  // 1. Edges that contradict the navigation's attitude are left out.
  std::vector<RelativeRotation> edges;
  for (const RelativeRotation& edge : all_edges) {
    const auto p1 = priors.find(edge.image_id1), p2 = priors.find(edge.image_id2);
    if (p1 != priors.end() && p2 != priors.end()) {
      const Eigen::Quaterniond predicted =
          p2->second->cam_from_world.rotation * p1->second->cam_from_world.rotation.conjugate();
      const double std_rad = std::sqrt(RotationCovariance(*p1->second).diagonal().maxCoeff() +
                                       RotationCovariance(*p2->second).diagonal().maxCoeff());
      const double bound =
          std::max(options.min_prior_disagreement_deg * kDegToRad, options.prior_disagreement_stds * std_rad);
      if (edge.cam2_from_cam1.angularDistance(predicted) > bound) {
        report->rejected_by_priors.push_back({edge.image_id1, edge.image_id2});
        continue;
      }
    }
    edges.push_back(edge);
  }

  // 2. The vertices that the priors or the gauge vertex reach through the edges.
  std::map<image_t, int> degree;
  for (const RelativeRotation& edge : edges) ++degree[edge.image_id1], ++degree[edge.image_id2];
  std::set<image_t> seeds;
  for (const auto& [image_id, prior] : priors) {
    if (degree.count(image_id)) seeds.insert(image_id);
  }
  image_t gauge = 0;
  for (const auto& [image_id, count] : degree) {
    if (gauge == 0 || count > degree[gauge]) gauge = image_id;
  }
  if (seeds.empty() && gauge != 0) seeds.insert(gauge);
  const std::set<image_t> reached = Reachable(edges, seeds);
  report->unreached = degree.size() - reached.size();
  const std::vector<image_t> vertices(reached.begin(), reached.end());
  report->vertices = vertices.size();
  report->edges = edges.size();
  if (vertices.empty()) return {};

  // 3. Chordal start, then the robust solve: wide first (the start is degrees off), then at scale.
  std::map<image_t, Eigen::Quaterniond> anchors;
  for (const image_t image_id : seeds) {
    const auto prior = priors.find(image_id);
    anchors[image_id] = prior != priors.end() ? prior->second->cam_from_world.rotation : Eigen::Quaterniond::Identity();
  }
  std::map<image_t, Eigen::Quaterniond> rotations = ChordalRotations(edges, vertices, anchors);
  const double scale = options.loss_scale_deg * kDegToRad;
  Refine(edges, priors, 5 * scale, options, gauge, &rotations);
  report->message = Refine(edges, priors, scale, options, gauge, &rotations);

  // 4. The edges that still disagree are outliers: solved again without them.
  const double threshold = options.outlier_threshold_deg * kDegToRad;
  std::vector<RelativeRotation> inliers;
  for (const RelativeRotation& edge : edges) {
    const auto a = rotations.find(edge.image_id1), b = rotations.find(edge.image_id2);
    if (a == rotations.end() || b == rotations.end()) continue;
    if (edge.cam2_from_cam1.angularDistance(b->second * a->second.conjugate()) > threshold) {
      report->outliers.push_back({edge.image_id1, edge.image_id2});
    } else {
      inliers.push_back(edge);
    }
  }
  if (!report->outliers.empty()) report->message = Refine(inliers, priors, scale, options, gauge, &rotations);
  report->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return rotations;
}

}  // namespace uwsfm
