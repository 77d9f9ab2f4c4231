#pragma once

#include <Eigen/Core>

#include "core/pose_prior.h"
#include "core/rigid3.h"
#include "io/navigation.h"

namespace uwsfm {

struct CameraPriorOptions {
  // Used where nav.csv has no std columns. A fused AUV navigation is typically good to about a
  // metre horizontally (USBL/DVL), to decimetres in depth (pressure sensor), and to a degree or
  // two in heading, less in pitch and roll.
  Eigen::Vector3d default_position_std_m{1.0, 1.0, 0.2};     // east, north, up
  Eigen::Vector3d default_attitude_std_deg{2.0, 0.5, 0.5};   // yaw, pitch, roll
  // A DVL's altitude is good to about 1% of the range (centimetres at survey altitude).
  double altitude_std_fraction = 0.01;
  double min_altitude_std_m = 0.02;
};

// The camera's prior pose from a navigation record and the rig:
//   cam_from_world' = inverse(body_from_camera) * inverse(world_from_body),
// with the 6x6 covariance of PosePrior's error vector propagated from the navigation's
// position std (world axes) and attitude std (about the vehicle's axes) through
// body_from_camera, lever arm included. Without attitude the prior is position-only (see
// PosePrior), its position variance widened by the unknown lever arm. The record's altitude
// becomes the camera's (the lever arm's vertical part taken off where the attitude is known).
PosePrior CameraPriorFromNav(const NavRecord& record, const Rigid3d& body_from_camera,
                             const CameraPriorOptions& options = {});

// The camera centre's standard deviation along the world axes (m) and the rotation's about the
// prior camera's axes (deg; infinite for a position-only prior): what priors.csv reports.
Eigen::Vector3d PriorCentreStd(const PosePrior& prior);
Eigen::Vector3d PriorRotationStdDeg(const PosePrior& prior);

}  // namespace uwsfm
