#pragma once

#include <string>

#include "core/camera.h"
#include "core/rigid3.h"

namespace uwsfm {

// camera.yaml (OpenCV FileStorage, DESIGN.md "Inputs"):
//   %YAML:1.0
//   ---
//   model: OPENCV_FISHEYE
//   width: 1024
//   height: 750
//   params: [fx, fy, cx, cy, k1, k2, k3, k4]
// and, for a camera behind a port (DESIGN.md "Conventions"; camera frame, metres), either
//   housing: FLAT_PORT
//   interface_normal: [0, 0, 1]     # unit, into the water
//   interface_distance: 0.02        # camera centre to the inner glass surface
//   glass_thickness: 0.012
// or
//   housing: DOME_PORT
//   dome_centre: [0, 0, 0.005]      # offset from the camera centre; 0: a centred dome
//   dome_radius: 0.05               # inner surface
//   glass_thickness: 0.008
// with optional n_air, n_glass, n_water (1.0, 1.49, 1.334). The model and params are then the
// camera inside the housing.
// Throws InputError naming the file and field for a missing file or field, an unknown model
// (listing the known ones), parameters that do not fit the model, an unknown port, a port's
// field missing, out of range or given for the other port type.
Camera ReadCameraYaml(const std::string& path);
void WriteCameraYaml(const std::string& path, const Camera& camera);

// rig.yaml: body_from_camera_rotation [qw, qx, qy, qz] and body_from_camera_translation
// [x, y, z] (m). The rotation must be a unit quaternion to within 1e-3 (then normalized).
Rigid3d ReadRigYaml(const std::string& path);
void WriteRigYaml(const std::string& path, const Rigid3d& body_from_camera);

}  // namespace uwsfm
