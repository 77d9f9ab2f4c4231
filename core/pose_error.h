#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace uwsfm {

// DESIGN.md's pose difference d(T, T') = [2 vec(q_rel); t_rel] of T_rel = T' * inverse(T), for
// poses given as (q, t), templated for Ceres' automatic derivatives: the bundle adjustment's
// prior term and every term of the pose graph use it.
template <typename T>
Eigen::Matrix<T, 6, 1> PoseError(const Eigen::Quaternion<T>& q, const Eigen::Matrix<T, 3, 1>& t,
                                 const Eigen::Quaternion<T>& q_reference, const Eigen::Matrix<T, 3, 1>& t_reference) {
  Eigen::Quaternion<T> q_rel = q_reference * q.conjugate();
  if (q_rel.w() < T(0)) q_rel.coeffs() = -q_rel.coeffs();  // q and -q: the same rotation
  Eigen::Matrix<T, 6, 1> error;
  error.template head<3>() = T(2) * q_rel.vec();
  error.template tail<3>() = t_reference - q_rel * t;
  return error;
}

}  // namespace uwsfm
