#include "core/sim3.h"

#include <cmath>

namespace uwsfm {

Sim3d Sim3d::FromMatrix(const Eigen::Matrix4d& matrix) {
  const Eigen::Matrix3d scaled_rotation = matrix.topLeftCorner<3, 3>();
  const double scale = std::cbrt(scaled_rotation.determinant());
  return Sim3d(scale, Eigen::Quaterniond(Eigen::Matrix3d(scaled_rotation / scale)),
               matrix.topRightCorner<3, 1>());
}

Sim3d Sim3d::Inverse() const {
  const Eigen::Quaterniond inverse_rotation = rotation.inverse();
  return Sim3d(1.0 / scale, inverse_rotation, -(inverse_rotation * translation) / scale);
}

Sim3d operator*(const Sim3d& c_from_b, const Sim3d& b_from_a) {
  return Sim3d(c_from_b.scale * b_from_a.scale, (c_from_b.rotation * b_from_a.rotation).normalized(),
               c_from_b.scale * (c_from_b.rotation * b_from_a.translation) + c_from_b.translation);
}

Rigid3d TransformPose(const Sim3d& b_from_a, const Rigid3d& cam_from_a) {
  // world_from_cam in frame b: centre c_b = s R c_a + t, orientation R_b_from_cam = R * R_a_from_cam.
  const Eigen::Vector3d centre_in_b = b_from_a * cam_from_a.InverseTranslation();
  const Eigen::Quaterniond cam_from_b_rotation = cam_from_a.rotation * b_from_a.rotation.inverse();
  return Rigid3d(cam_from_b_rotation, -(cam_from_b_rotation * centre_in_b));
}

}  // namespace uwsfm
