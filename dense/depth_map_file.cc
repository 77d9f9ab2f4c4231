#include "dense/depth_map_file.h"

#include <cstdint>
#include <cstring>
#include <fstream>

#include "io/atomic_file.h"

namespace uwsfm {
namespace {

constexpr char kMagic[8] = {'U', 'W', 'S', 'F', 'M', 'D', 'M', '1'};
constexpr int kMaxSide = 1 << 16;

template <typename T>
void Put(std::ostream& out, const T& value) {
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}

template <typename T>
bool Get(std::istream& in, T* value) {
  return static_cast<bool>(in.read(reinterpret_cast<char*>(value), sizeof(T)));
}

}  // namespace

void WriteDepthMapFile(const std::filesystem::path& path, const StoredDepthMap& stored) {
  const DepthMap& map = stored.map;
  const std::size_t pixels = static_cast<std::size_t>(map.width) * map.height;
  if (map.depth.size() != pixels || map.normal.size() != pixels) {
    throw std::invalid_argument(path.string() + ": depth map of inconsistent size");
  }
  WriteFileAtomically(path, [&](std::ostream& out) {
    out.write(kMagic, sizeof(kMagic));
    Put<std::int32_t>(out, map.width);
    Put<std::int32_t>(out, map.height);
    for (const double value : {stored.K(0, 0), stored.K(1, 1), stored.K(0, 2), stored.K(1, 2)}) Put(out, value);
    const Eigen::Quaterniond& q = stored.cam_from_world.rotation;
    const Eigen::Vector3d& t = stored.cam_from_world.translation;
    for (const double value : {q.w(), q.x(), q.y(), q.z(), t.x(), t.y(), t.z()}) Put(out, value);
    out.write(reinterpret_cast<const char*>(map.depth.data()), static_cast<std::streamsize>(pixels * sizeof(float)));
    for (const Eigen::Vector3f& normal : map.normal) {
      for (int k = 0; k < 3; ++k) Put(out, normal[k]);
    }
  });
}

std::optional<StoredDepthMap> ReadDepthMapFile(const std::filesystem::path& path, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path.string() + ": cannot open";
    return std::nullopt;
  }
  char magic[sizeof(kMagic)];
  std::int32_t width = 0, height = 0;
  if (!in.read(magic, sizeof(magic)) || std::memcmp(magic, kMagic, sizeof(kMagic)) != 0) {
    *error = path.string() + ": not a uwsfm depth map";
    return std::nullopt;
  }
  double values[11];
  if (!Get(in, &width) || !Get(in, &height) || width <= 0 || height <= 0 || width > kMaxSide || height > kMaxSide ||
      !in.read(reinterpret_cast<char*>(values), sizeof(values))) {
    *error = path.string() + ": truncated or corrupt header";
    return std::nullopt;
  }
  StoredDepthMap stored;
  stored.K << values[0], 0, values[2], 0, values[1], values[3], 0, 0, 1;
  stored.cam_from_world = Rigid3d(Eigen::Quaterniond(values[4], values[5], values[6], values[7]),
                                  Eigen::Vector3d(values[8], values[9], values[10]));
  DepthMap& map = stored.map;
  map.width = width;
  map.height = height;
  const std::size_t pixels = static_cast<std::size_t>(width) * height;
  map.depth.resize(pixels);
  map.normal.resize(pixels);
  std::vector<float> normals(3 * pixels);
  if (!in.read(reinterpret_cast<char*>(map.depth.data()), static_cast<std::streamsize>(pixels * sizeof(float))) ||
      !in.read(reinterpret_cast<char*>(normals.data()), static_cast<std::streamsize>(normals.size() * sizeof(float)))) {
    *error = path.string() + ": truncated (" + std::to_string(width) + "x" + std::to_string(height) + " pixels expected)";
    return std::nullopt;
  }
  for (std::size_t i = 0; i < pixels; ++i) map.normal[i] = Eigen::Vector3f(normals[3 * i], normals[3 * i + 1], normals[3 * i + 2]);
  return stored;
}

}  // namespace uwsfm
