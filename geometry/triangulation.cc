#include "geometry/triangulation.h"

#include <cmath>
#include <utility>

#include <Eigen/SVD>

namespace uwsfm {

namespace {

// The null vector of the stacked [b]x [R t-o] rows: A's right singular vector of the smallest
// singular value. Four columns known at compile time (and six rows for a pair of observations,
// the robust triangulation's every hypothesis) let Eigen unroll the SVD.
template <typename Matrix>
std::optional<Eigen::Vector3d> NullPoint(const std::vector<BearingObservation>& observations, Matrix A) {
  for (std::size_t i = 0; i < observations.size(); ++i) {
    Eigen::Matrix<double, 3, 4> projection = observations[i].cam_from_world.ToMatrix();
    projection.col(3) -= observations[i].origin;
    A.template block<3, 4>(3 * i, 0) = CrossProductMatrix(observations[i].bearing) * projection;
  }
  const Eigen::JacobiSVD<Matrix> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d homogeneous = svd.matrixV().col(3);
  if (std::abs(homogeneous[3]) < 1e-12 * homogeneous.head<3>().norm()) return std::nullopt;  // at infinity
  const Eigen::Vector3d point = homogeneous.head<3>() / homogeneous[3];
  if (!point.allFinite()) return std::nullopt;
  return point;
}

}  // namespace

std::optional<Eigen::Vector3d> TriangulatePoint(const std::vector<BearingObservation>& observations) {
  if (observations.size() < 2) return std::nullopt;
  // Each observation: [b]x [R t-o] X_h = 0, two independent rows of three.
  if (observations.size() == 2) return NullPoint(observations, Eigen::Matrix<double, 6, 4>());
  return NullPoint(observations, Eigen::Matrix<double, Eigen::Dynamic, 4>(3 * observations.size(), 4));
}

double MaxTriangulationAngle(const std::vector<Eigen::Vector3d>& centres, const Eigen::Vector3d& point) {
  // The widest pair is the one whose unit rays have the least dot product; its angle is taken by
  // atan2 once (accurate at small angles too), not for each of the n(n-1)/2 pairs.
  std::vector<Eigen::Vector3d> rays;
  rays.reserve(centres.size());
  for (const Eigen::Vector3d& centre : centres) rays.push_back((point - centre).normalized());
  double least_dot = 2;
  std::size_t widest_i = 0, widest_j = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    for (std::size_t j = i + 1; j < rays.size(); ++j) {
      const double dot = rays[i].dot(rays[j]);
      if (dot < least_dot) {
        least_dot = dot;
        widest_i = i;
        widest_j = j;
      }
    }
  }
  if (least_dot > 1.5) return 0;  // fewer than two rays
  return std::atan2(rays[widest_i].cross(rays[widest_j]).norm(), least_dot);
}

double AngularError(const BearingObservation& observation, const Eigen::Vector3d& point) {
  const Eigen::Vector3d direction = observation.cam_from_world * point - observation.origin;
  return std::atan2(direction.cross(observation.bearing).norm(), direction.dot(observation.bearing));
}

bool IsInFront(const BearingObservation& observation, const Eigen::Vector3d& point) {
  return (observation.cam_from_world * point - observation.origin).dot(observation.bearing) > 0;
}

namespace {

// The observations in front of the point within max_error_rad, and their summed error.
std::pair<std::vector<int>, double> Agreeing(const std::vector<BearingObservation>& observations,
                                             const Eigen::Vector3d& point, double max_error_rad) {
  std::vector<int> inliers;
  double error_sum = 0;
  for (std::size_t k = 0; k < observations.size(); ++k) {
    if (!IsInFront(observations[k], point)) continue;
    const double error = AngularError(observations[k], point);
    if (error < max_error_rad) {
      inliers.push_back(static_cast<int>(k));
      error_sum += error;
    }
  }
  return {inliers, error_sum};
}

double AngleOf(const std::vector<BearingObservation>& observations, const std::vector<int>& indices,
               const Eigen::Vector3d& point) {
  std::vector<Eigen::Vector3d> centres;
  for (const int k : indices) centres.push_back(observations[k].cam_from_world.Inverse() * observations[k].origin);
  return MaxTriangulationAngle(centres, point);
}

}  // namespace

std::optional<RobustTriangulation> TriangulateRobustly(const std::vector<BearingObservation>& observations,
                                                       double max_error_rad, double min_angle_rad, int max_pairs) {
  std::optional<RobustTriangulation> best;
  double best_error = 0;
  int tried = 0;
  for (std::size_t a = 0; a < observations.size() && tried < max_pairs; ++a) {
    for (std::size_t b = a + 1; b < observations.size() && tried < max_pairs; ++b) {
      ++tried;
      const auto xyz = TriangulatePoint({observations[a], observations[b]});
      if (!xyz || AngleOf(observations, {static_cast<int>(a), static_cast<int>(b)}, *xyz) < min_angle_rad) continue;
      auto [inliers, error] = Agreeing(observations, *xyz, max_error_rad);
      if (inliers.size() < 2) continue;
      if (!best || inliers.size() > best->inliers.size() || (inliers.size() == best->inliers.size() && error < best_error)) {
        best = RobustTriangulation{*xyz, std::move(inliers)};
        best_error = error;
      }
    }
  }
  // Two agreeing observations: the pair's own point is it. More: once more on all of them, which
  // must still agree and hold the parallax.
  if (!best || best->inliers.size() == 2) return best;
  std::vector<BearingObservation> agreeing;
  for (const int k : best->inliers) agreeing.push_back(observations[k]);
  const auto refined = TriangulatePoint(agreeing);
  if (refined) {
    auto [inliers, error] = Agreeing(observations, *refined, max_error_rad);
    if (inliers.size() >= best->inliers.size() && AngleOf(observations, inliers, *refined) >= min_angle_rad) {
      return RobustTriangulation{*refined, std::move(inliers)};
    }
  }
  return best;
}

}  // namespace uwsfm
