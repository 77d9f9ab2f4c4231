#include "io/ply.h"

#include <stdexcept>

#include "io/atomic_file.h"
#include "io/colmap_model_checks.h"

namespace uwsfm {

void WritePly(const std::filesystem::path& path, const std::vector<Eigen::Vector3d>& points,
              const std::vector<Eigen::Matrix<std::uint8_t, 3, 1>>& colors) {
  if (points.size() != colors.size()) throw std::invalid_argument("WritePly: one colour per point needed");
  WriteFileAtomically(path, [&](std::ostream& out) {
    out << "ply\nformat binary_little_endian 1.0\n"
        << "element vertex " << points.size() << "\n"
        << "property float x\nproperty float y\nproperty float z\n"
        << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
        << "end_header\n";
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3f xyz = points[i].cast<float>();
      out.write(reinterpret_cast<const char*>(xyz.data()), 3 * sizeof(float));
      out.write(reinterpret_cast<const char*>(colors[i].data()), 3);
    }
  });
}

void WritePly(const std::filesystem::path& path, const Reconstruction& reconstruction) {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Matrix<std::uint8_t, 3, 1>> colors;
  for (const point3D_t id : SortedPoint3DIds(reconstruction)) {
    const Point3D& point = reconstruction.GetPoint3D(id);
    points.push_back(point.xyz);
    colors.push_back(point.color);
  }
  WritePly(path, points, colors);
}

PlyStreamWriter::PlyStreamWriter(std::filesystem::path path)
    : path_(std::move(path)), body_path_(TemporaryPathFor(path_)), body_(body_path_, std::ios::binary) {
  if (!body_) throw std::runtime_error(body_path_.string() + ": cannot write");
}

PlyStreamWriter::~PlyStreamWriter() {
  if (finished_) return;
  body_.close();
  std::error_code ignored;
  std::filesystem::remove(body_path_, ignored);
}

void PlyStreamWriter::Add(const Eigen::Vector3f& xyz, const Eigen::Vector3f& normal,
                          const Eigen::Matrix<std::uint8_t, 3, 1>& rgb) {
  body_.write(reinterpret_cast<const char*>(xyz.data()), 3 * sizeof(float));
  body_.write(reinterpret_cast<const char*>(normal.data()), 3 * sizeof(float));
  body_.write(reinterpret_cast<const char*>(rgb.data()), 3);
  ++count_;
}

void PlyStreamWriter::Finish() {
  body_.close();
  if (!body_) throw std::runtime_error(body_path_.string() + ": write failed (disk full?)");
  std::ifstream body(body_path_, std::ios::binary);
  WriteFileAtomically(path_, [&](std::ostream& out) {
    out << "ply\nformat binary_little_endian 1.0\n"
        << "element vertex " << count_ << "\n"
        << "property float x\nproperty float y\nproperty float z\n"
        << "property float nx\nproperty float ny\nproperty float nz\n"
        << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
        << "end_header\n";
    if (count_ > 0) out << body.rdbuf();
  });
  body.close();
  std::filesystem::remove(body_path_);
  finished_ = true;
}

}  // namespace uwsfm
