#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace uwsfm {

// A rigid transform b_from_a: x_b = rotation * x_a + translation.
// Name every instance by its direction (cam_from_world, body_from_camera), so that a product
// reads right to left: cam_from_world = cam_from_body * body_from_world.
struct Rigid3d {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // unit quaternion
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Rigid3d() = default;
  Rigid3d(const Eigen::Quaterniond& rotation, const Eigen::Vector3d& translation)
      : rotation(rotation.normalized()), translation(translation) {}

  static Rigid3d FromMatrix(const Eigen::Matrix<double, 3, 4>& matrix);
  Eigen::Matrix<double, 3, 4> ToMatrix() const;

  Rigid3d Inverse() const;
  // For cam_from_world: the camera centre in world coordinates.
  Eigen::Vector3d InverseTranslation() const { return -(rotation.inverse() * translation); }

  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const { return rotation * x + translation; }
};

// c_from_a = c_from_b * b_from_a.
Rigid3d operator*(const Rigid3d& c_from_b, const Rigid3d& b_from_a);

// Interpolation between two poses at t in [0, 1]: slerp of the rotation, linear translation.
Rigid3d Interpolate(const Rigid3d& at_0, const Rigid3d& at_1, double t);

// [v]x: the matrix with [v]x w = v x w.
Eigen::Matrix3d CrossProductMatrix(const Eigen::Vector3d& v);

// E = [t]x R of a relative pose, with t scaled to unit length: x2^T E x1 = 0 for the bearings
// x1, x2 of one point in cameras 1 and 2.
Eigen::Matrix3d EssentialMatrix(const Rigid3d& cam2_from_cam1);

// Rotation angle of a's rotation relative to b's, in radians.
double RotationDistance(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

}  // namespace uwsfm
