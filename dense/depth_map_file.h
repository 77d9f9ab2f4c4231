#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "core/rigid3.h"
#include "dense/patch_match.h"

namespace uwsfm {

// A depth map as the dense stage keeps it (WS/dense/depth_maps/<image>.dmap): the pinhole camera
// it was computed in (K, pose), so that fusion needs nothing else and a resumed run can tell a map
// of an older model, and per pixel the depth and the normal (the costs are not kept).
struct StoredDepthMap {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Rigid3d cam_from_world;
  DepthMap map;
};

// Little-endian binary: "UWSFMDM1", int32 width and height, float64 fx fy cx cy, qw qx qy qz
// tx ty tz, then float32 depths and float32 normals (x y z) in row-major pixel order. Written
// whole or not at all.
void WriteDepthMapFile(const std::filesystem::path& path, const StoredDepthMap& stored);

// nullopt, and why in `error`, for a missing, truncated or foreign file.
std::optional<StoredDepthMap> ReadDepthMapFile(const std::filesystem::path& path, std::string* error);

}  // namespace uwsfm
