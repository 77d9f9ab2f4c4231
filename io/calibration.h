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
// Throws InputError naming the file and field for a missing file or field, an unknown model
// (listing the known ones) or parameters that do not fit the model.
Camera ReadCameraYaml(const std::string& path);
void WriteCameraYaml(const std::string& path, const Camera& camera);

// rig.yaml: body_from_camera_rotation [qw, qx, qy, qz] and body_from_camera_translation
// [x, y, z] (m). The rotation must be a unit quaternion to within 1e-3 (then normalized).
Rigid3d ReadRigYaml(const std::string& path);
void WriteRigYaml(const std::string& path, const Rigid3d& body_from_camera);

}  // namespace uwsfm
