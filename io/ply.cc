#include "io/ply.h"

#include <cstring>
#include <map>
#include <sstream>
#include <stdexcept>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/colmap_model_checks.h"

namespace uwsfm {
namespace {

// A binary little-endian header of `count` vertices: float x y z, float nx ny nz where
// `normals`, uchar red green blue.
void WriteHeader(std::ostream& out, std::size_t count, bool normals) {
  out << "ply\nformat binary_little_endian 1.0\n"
      << "element vertex " << count << "\n"
      << "property float x\nproperty float y\nproperty float z\n";
  if (normals) out << "property float nx\nproperty float ny\nproperty float nz\n";
  out << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      << "end_header\n";
}

}  // namespace

void WritePly(const std::filesystem::path& path, const std::vector<Eigen::Vector3d>& points,
              const std::vector<Eigen::Matrix<std::uint8_t, 3, 1>>& colors) {
  if (points.size() != colors.size()) throw std::invalid_argument("WritePly: one colour per point needed");
  WriteFileAtomically(path, [&](std::ostream& out) {
    WriteHeader(out, points.size(), false);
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

void ForEachPlyVertex(const std::filesystem::path& path, const std::function<void(const Eigen::Vector3f&)>& visit) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open");
  const auto fail = [&](const std::string& why) { throw InputError(path.string() + ": " + why); };
  std::string line;
  if (!std::getline(in, line) || line != "ply") fail("not a PLY file");
  std::size_t vertices = 0, stride = 0;
  int x = -1, y = -1, z = -1;  // byte offsets in a vertex, of float properties
  bool in_vertex = false, binary = false;
  while (std::getline(in, line) && line != "end_header") {
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword == "format") {
      std::string format;
      words >> format;
      binary = format == "binary_little_endian";
    } else if (keyword == "element") {
      std::string name;
      words >> name;
      if (name == "vertex" && stride == 0 && !in_vertex) {
        words >> vertices;
        in_vertex = true;
      } else {
        if (!in_vertex && vertices == 0) fail("its first element is not 'vertex'");
        in_vertex = false;
      }
    } else if (keyword == "property" && in_vertex) {
      std::string type, name;
      words >> type >> name;
      static const std::map<std::string, std::size_t> kSizes{
          {"char", 1},   {"uchar", 1}, {"int8", 1},   {"uint8", 1},   {"short", 2},  {"ushort", 2}, {"int16", 2},
          {"uint16", 2}, {"int", 4},   {"uint", 4},   {"int32", 4},   {"uint32", 4}, {"float", 4},  {"float32", 4},
          {"double", 8}, {"float64", 8}};
      const auto size = kSizes.find(type);
      if (size == kSizes.end()) fail("vertex property '" + name + "' of type '" + type + "' (lists are not read)");
      const bool is_float = type == "float" || type == "float32";
      if (name == "x" || name == "y" || name == "z") {
        if (!is_float) fail("vertex " + name + " is not a float");
        (name == "x" ? x : name == "y" ? y : z) = static_cast<int>(stride);
      }
      stride += size->second;
    }
  }
  if (line != "end_header") fail("no end_header");
  if (!binary) fail("only binary_little_endian PLY is read");
  if (x < 0 || y < 0 || z < 0) fail("its vertices have no float x, y, z");
  std::vector<char> vertex(stride);
  for (std::size_t i = 0; i < vertices; ++i) {
    if (!in.read(vertex.data(), static_cast<std::streamsize>(stride))) {
      fail("truncated: " + std::to_string(i) + " of " + std::to_string(vertices) + " vertices");
    }
    Eigen::Vector3f xyz;
    std::memcpy(&xyz.x(), vertex.data() + x, 4);
    std::memcpy(&xyz.y(), vertex.data() + y, 4);
    std::memcpy(&xyz.z(), vertex.data() + z, 4);
    visit(xyz);
  }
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
    WriteHeader(out, count_, true);
    if (count_ > 0) out << body.rdbuf();
  });
  body.close();
  std::filesystem::remove(body_path_);
  finished_ = true;
}

}  // namespace uwsfm
