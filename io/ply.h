#pragma once

#include <filesystem>
#include <vector>

#include <Eigen/Core>

#include "core/reconstruction.h"

namespace uwsfm {

// Binary little-endian PLY with float x, y, z and uchar red, green, blue per vertex, as
// COLMAP, MeshLab, CloudCompare and QGIS read it. Written atomically.
void WritePly(const std::filesystem::path& path, const std::vector<Eigen::Vector3d>& points,
              const std::vector<Eigen::Matrix<std::uint8_t, 3, 1>>& colors);
// The reconstruction's 3D points, in id order.
void WritePly(const std::filesystem::path& path, const Reconstruction& reconstruction);

}  // namespace uwsfm
