#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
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

// Every vertex's x y z of a binary little-endian PLY (ours, COLMAP's, MeshLab's: any vertex
// properties of fixed size, the vertex element first), streamed. Throws InputError naming the
// file for one it cannot read.
void ForEachPlyVertex(const std::filesystem::path& path, const std::function<void(const Eigen::Vector3f&)>& visit);

// A cloud too large to hold, written as it is made: float x y z, float nx ny nz and uchar red
// green blue per vertex. The vertices go to a temporary file beside `path`; Finish writes the
// header and them to `path` atomically. A writer destroyed without Finish leaves nothing there
// (and a killed process only a temporary file, which RemoveStaleTemporaryFiles takes).
class PlyStreamWriter {
 public:
  explicit PlyStreamWriter(std::filesystem::path path);
  ~PlyStreamWriter();
  PlyStreamWriter(const PlyStreamWriter&) = delete;
  PlyStreamWriter& operator=(const PlyStreamWriter&) = delete;

  void Add(const Eigen::Vector3f& xyz, const Eigen::Vector3f& normal, const Eigen::Matrix<std::uint8_t, 3, 1>& rgb);
  std::size_t Count() const { return count_; }
  void Finish();

 private:
  std::filesystem::path path_, body_path_;
  std::ofstream body_;
  std::size_t count_ = 0;
  bool finished_ = false;
};

}  // namespace uwsfm
