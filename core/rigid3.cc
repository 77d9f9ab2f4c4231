#include "core/rigid3.h"

#include <cmath>

namespace uwsfm {

Rigid3d Rigid3d::FromMatrix(const Eigen::Matrix<double, 3, 4>& matrix) {
  return Rigid3d(Eigen::Quaterniond(Eigen::Matrix3d(matrix.leftCols<3>())), matrix.col(3));
}

Eigen::Matrix<double, 3, 4> Rigid3d::ToMatrix() const {
  Eigen::Matrix<double, 3, 4> matrix;
  matrix.leftCols<3>() = rotation.toRotationMatrix();
  matrix.col(3) = translation;
  return matrix;
}

Rigid3d Rigid3d::Inverse() const {
  const Eigen::Quaterniond inverse_rotation = rotation.inverse();
  return Rigid3d(inverse_rotation, -(inverse_rotation * translation));
}

Rigid3d operator*(const Rigid3d& c_from_b, const Rigid3d& b_from_a) {
  return Rigid3d((c_from_b.rotation * b_from_a.rotation).normalized(),
                 c_from_b.rotation * b_from_a.translation + c_from_b.translation);
}

Rigid3d Interpolate(const Rigid3d& at_0, const Rigid3d& at_1, double t) {
  return Rigid3d(at_0.rotation.slerp(t, at_1.rotation),
                 (1.0 - t) * at_0.translation + t * at_1.translation);
}

Eigen::Matrix3d CrossProductMatrix(const Eigen::Vector3d& v) {
  Eigen::Matrix3d matrix;
  matrix << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return matrix;
}

Eigen::Matrix3d EssentialMatrix(const Rigid3d& cam2_from_cam1) {
  return CrossProductMatrix(cam2_from_cam1.translation.normalized()) * cam2_from_cam1.rotation.toRotationMatrix();
}

double RotationDistance(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b);
}

}  // namespace uwsfm
