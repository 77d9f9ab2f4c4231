#include "pgo/global_positioning.h"

#include <chrono>
#include <stdexcept>

#include <ceres/ceres.h>
#include <fmt/format.h>
#include <Eigen/Cholesky>

namespace uwsfm {
namespace {

// The chord between an observation's world bearing and the direction from camera to point.
struct BearingCost {
  Eigen::Vector3d world_bearing;
  double weight;  // 1 / its standard deviation
  template <typename T>
  bool operator()(const T* centre, const T* point, T* residuals) const {
    const Eigen::Matrix<T, 3, 1> ray = Eigen::Map<const Eigen::Matrix<T, 3, 1>>(point) -
                                       Eigen::Map<const Eigen::Matrix<T, 3, 1>>(centre);
    const T length = ray.norm();
    if (!(length > T(1e-12))) return false;
    Eigen::Map<Eigen::Matrix<T, 3, 1>> out(residuals);
    out = T(weight) * (ray / length - world_bearing.cast<T>());
    return true;
  }
};

// A camera centre against its prior: the offset along the prior camera's axes, whitened.
struct CentrePriorCost {
  Eigen::Vector3d prior_centre;
  Eigen::Matrix3d sqrt_information_in_world;  // S R' of S (prior axes) and R' (cam_from_world)
  template <typename T>
  bool operator()(const T* centre, T* residuals) const {
    Eigen::Map<Eigen::Matrix<T, 3, 1>> out(residuals);
    out = sqrt_information_in_world.cast<T>() *
          (Eigen::Map<const Eigen::Matrix<T, 3, 1>>(centre) - prior_centre.cast<T>());
    return true;
  }
};

// The point nearest to the rays (least squares on their perpendicular distances).
std::optional<Eigen::Vector3d> MidpointOfRays(const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& rays) {
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const auto& [origin, direction] : rays) {
    const Eigen::Matrix3d across = Eigen::Matrix3d::Identity() - direction * direction.transpose();
    a += across;
    b += across * origin;
  }
  const Eigen::LDLT<Eigen::Matrix3d> solver(a);
  if (solver.info() != Eigen::Success || std::abs(a.determinant()) < 1e-12) return std::nullopt;
  return solver.solve(b);
}

// The bearings fix the centres and points only up to a scale and a translation (the rotations
// are held), which the priors alone decide. Their cost is small beside the bearings', so a solve
// stopped at a loose tolerance leaves those directions unconverged (on a deep survey with 3 m
// fixes, 4% of scale). They have a closed form: the s > 0 and t minimising the priors' cost of
// s c + t, a linear least-squares problem in (s, t); applied to centres and points alike, it
// leaves every bearing residual as it was.
struct CentrePrior {
  Eigen::Vector3d* centre;
  const CentrePriorCost* cost;
};
void FitScaleAndTranslationToPriors(const std::vector<CentrePrior>& priors, GlobalPositions* positions) {
  Eigen::Matrix4d normal = Eigen::Matrix4d::Zero();
  Eigen::Vector4d rhs = Eigen::Vector4d::Zero();
  for (const auto& [centre, cost] : priors) {
    Eigen::Matrix<double, 3, 4> a;  // residual = a * (s, t) - b
    a.col(0) = cost->sqrt_information_in_world * *centre;
    a.rightCols<3>() = cost->sqrt_information_in_world;
    normal += a.transpose() * a;
    rhs += a.transpose() * (cost->sqrt_information_in_world * cost->prior_centre);
  }
  const Eigen::LDLT<Eigen::Matrix4d> solver(normal);
  if (solver.info() != Eigen::Success) return;
  const Eigen::Vector4d st = solver.solve(rhs);
  if (!st.allFinite() || !(st[0] > 0)) return;
  const auto move = [&](Eigen::Vector3d& x) { x = st[0] * x + st.tail<3>(); };
  for (auto& [image_id, centre] : positions->centres) move(centre);
  for (auto& point : positions->points) {
    if (point) move(*point);
  }
}

}  // namespace

GlobalPositions PositionGlobally(const std::map<image_t, Eigen::Quaterniond>& cams_from_world,
                                 const std::vector<BearingTrack>& tracks, const std::map<image_t, PosePrior>& priors,
                                 const std::map<image_t, Eigen::Vector3d>& initial_centres,
                                 const GlobalPositioningOptions& options, GlobalPositioningReport* report) {
  GlobalPositioningReport local_report;
  if (!report) report = &local_report;
  *report = {};
  const auto start = std::chrono::steady_clock::now();
  GlobalPositions positions;
  for (const auto& [image_id, rotation] : cams_from_world) {
    const auto initial = initial_centres.find(image_id);
    if (initial != initial_centres.end()) positions.centres[image_id] = initial->second;
  }
  positions.points.resize(tracks.size());

  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  const double weight = 1.0 / options.bearing_std;
  // Wide first, narrowed after (a scaled loss whose scale can be changed between solves).
  ceres::LossFunctionWrapper loss(new ceres::CauchyLoss(20 * weight * options.loss_scale), ceres::TAKE_OWNERSHIP);
  for (std::size_t k = 0; k < tracks.size(); ++k) {
    std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> rays;  // centre, world bearing
    std::vector<image_t> images;
    for (const auto& [image_id, bearing] : tracks[k]) {
      const auto centre = positions.centres.find(image_id);
      if (centre == positions.centres.end() || !bearing.allFinite()) continue;
      rays.push_back({centre->second, (cams_from_world.at(image_id).conjugate() * bearing).normalized()});
      images.push_back(image_id);
    }
    if (rays.size() < 2) continue;
    positions.points[k] = MidpointOfRays(rays);
    if (!positions.points[k]) continue;
    for (std::size_t i = 0; i < rays.size(); ++i) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<BearingCost, 3, 3, 3>(new BearingCost{rays[i].second, weight}), &loss,
          positions.centres.at(images[i]).data(), positions.points[k]->data());
      ++report->observations;
    }
    ++report->points;
  }
  std::vector<CentrePrior> prior_terms;
  for (auto& [image_id, centre] : positions.centres) {
    const auto prior = priors.find(image_id);
    if (prior == priors.end() || !problem.HasParameterBlock(centre.data())) continue;
    const Eigen::Matrix3d covariance = prior->second.covariance.bottomRightCorner<3, 3>();
    const Eigen::LLT<Eigen::Matrix3d> information(covariance.inverse());
    if (!covariance.allFinite() || information.info() != Eigen::Success) continue;
    const Eigen::Matrix3d sqrt_information = information.matrixU();
    auto* cost = new CentrePriorCost{prior->second.CentreInWorld(),
                                     sqrt_information * prior->second.cam_from_world.rotation.toRotationMatrix()};
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<CentrePriorCost, 3, 3>(cost), nullptr, centre.data());
    prior_terms.push_back({&centre, cost});
  }
  if (prior_terms.size() < 2) throw std::invalid_argument("global positioning: fewer than two cameras with a position prior");
  for (const auto& [image_id, centre] : positions.centres) report->cameras += problem.HasParameterBlock(centre.data());

  ceres::Solver::Options solver;
  solver.linear_solver_type =
      static_cast<int>(report->cameras) < options.dense_below_cameras ? ceres::DENSE_SCHUR : ceres::SPARSE_SCHUR;
  solver.max_num_iterations = options.max_iterations;
  solver.function_tolerance = options.function_tolerance;
  solver.num_threads = options.threads > 0 ? options.threads : 1;
  ceres::Solver::Summary wide, narrow;
  ceres::Solve(solver, &problem, &wide);
  loss.Reset(new ceres::CauchyLoss(weight * options.loss_scale), ceres::TAKE_OWNERSHIP);
  ceres::Solve(solver, &problem, &narrow);
  FitScaleAndTranslationToPriors(prior_terms, &positions);
  report->message = fmt::format("{} iterations with the wide loss, then {}", wide.iterations.size(), narrow.BriefReport());
  report->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return positions;
}

}  // namespace uwsfm
