#include "geometry/triangulation.h"

#include <cmath>

#include <Eigen/SVD>

namespace uwsfm {

std::optional<Eigen::Vector3d> TriangulatePoint(const std::vector<BearingObservation>& observations) {
  if (observations.size() < 2) return std::nullopt;
  // Each observation: [b]x [R t] X_h = 0, two independent rows of three.
  Eigen::MatrixXd A(3 * observations.size(), 4);
  for (std::size_t i = 0; i < observations.size(); ++i) {
    A.block<3, 4>(3 * i, 0) = CrossProductMatrix(observations[i].bearing) * observations[i].cam_from_world.ToMatrix();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d homogeneous = svd.matrixV().col(3);
  if (std::abs(homogeneous[3]) < 1e-12 * homogeneous.head<3>().norm()) return std::nullopt;  // at infinity
  const Eigen::Vector3d point = homogeneous.head<3>() / homogeneous[3];
  if (!point.allFinite()) return std::nullopt;
  return point;
}

double MaxTriangulationAngle(const std::vector<Eigen::Vector3d>& centres, const Eigen::Vector3d& point) {
  double max_angle = 0;
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const Eigen::Vector3d ray_i = (point - centres[i]).normalized();
    for (std::size_t j = i + 1; j < centres.size(); ++j) {
      const Eigen::Vector3d ray_j = (point - centres[j]).normalized();
      max_angle = std::max(max_angle, std::atan2(ray_i.cross(ray_j).norm(), ray_i.dot(ray_j)));
    }
  }
  return max_angle;
}

double AngularError(const BearingObservation& observation, const Eigen::Vector3d& point) {
  const Eigen::Vector3d direction = observation.cam_from_world * point;
  return std::atan2(direction.cross(observation.bearing).norm(), direction.dot(observation.bearing));
}

bool IsInFront(const BearingObservation& observation, const Eigen::Vector3d& point) {
  return (observation.cam_from_world * point).dot(observation.bearing) > 0;
}

}  // namespace uwsfm
