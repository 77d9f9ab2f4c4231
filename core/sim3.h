#pragma once

#include "core/rigid3.h"

namespace uwsfm {

// A similarity b_from_a: x_b = scale * rotation * x_a + translation. Used to bring a model
// without metric scale (COLMAP's, or ours without navigation) into a metric frame.
struct Sim3d {
  double scale = 1.0;
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Sim3d() = default;
  Sim3d(double scale, const Eigen::Quaterniond& rotation, const Eigen::Vector3d& translation)
      : scale(scale), rotation(rotation.normalized()), translation(translation) {}

  // From the 4x4 (or 3x4) matrix [s*R t] that Eigen::umeyama returns.
  static Sim3d FromMatrix(const Eigen::Matrix4d& matrix);

  Sim3d Inverse() const;
  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const {
    return scale * (rotation * x) + translation;
  }
};

Sim3d operator*(const Sim3d& c_from_b, const Sim3d& b_from_a);

// Moves a camera pose along with its model: given cam_from_a and b_from_a, returns cam_from_b
// (the camera's centre moves by b_from_a, its orientation turns by b_from_a's rotation).
Rigid3d TransformPose(const Sim3d& b_from_a, const Rigid3d& cam_from_a);

}  // namespace uwsfm
