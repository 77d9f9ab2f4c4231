#pragma once

#include <Eigen/Geometry>

#include "core/rigid3.h"

namespace uwsfm::testing {

// A camera at `centre` looking straight down (camera z = world -z), turned by `yaw` (rad).
inline Rigid3d LookingDownFrom(const Eigen::Vector3d& centre, double yaw) {
  const Eigen::Matrix3d world_from_cam =
      Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * Eigen::Vector3d(1, -1, -1).asDiagonal();
  const Eigen::Quaterniond cam_from_world(Eigen::Matrix3d(world_from_cam.transpose()));
  return Rigid3d(cam_from_world, -(cam_from_world * centre));
}

}  // namespace uwsfm::testing
