// COLMAP 3.8's binary model format (little-endian): cameras.bin, images.bin, points3D.bin.

#include <bit>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/colmap_model.h"
#include "io/colmap_model_checks.h"
#include "io/model_port_housings.h"

namespace uwsfm {
namespace {

static_assert(std::endian::native == std::endian::little, "COLMAP binaries are little-endian");

template <typename T>
void Put(std::ostream& out, T value) {
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}

// Reads fixed-size values and refuses counts that cannot fit in what is left of the file, so
// a corrupt count fails with a message instead of an allocation of terabytes.
class BinaryReader {
 public:
  explicit BinaryReader(const std::filesystem::path& path) : path_(path.string()), file_(path, std::ios::binary) {
    if (!file_) throw InputError(path_, 0, 0, "cannot open file");
    file_.seekg(0, std::ios::end);
    size_ = static_cast<std::uint64_t>(file_.tellg());
    file_.seekg(0);
  }

  // `where` names the file and record for messages.
  template <typename T>
  T Get(const std::string& where) {
    T value;
    if (!file_.read(reinterpret_cast<char*>(&value), sizeof(T))) {
      throw InputError(where + ": file is truncated");
    }
    return value;
  }
  std::uint64_t Count(std::uint64_t bytes_per_item, const std::string& where) {
    const std::uint64_t count = Get<std::uint64_t>(where);
    const std::uint64_t left = size_ - static_cast<std::uint64_t>(file_.tellg());
    if (bytes_per_item > 0 && count > left / bytes_per_item) {
      // A cut anywhere in a record ends up here as often as in Get(): name both causes.
      throw InputError(where + ": count " + std::to_string(count) + " exceeds the file size (" + std::to_string(left) +
                       " bytes left; file is truncated or corrupt)");
    }
    return count;
  }
  std::string NulTerminated(const std::string& where) {
    std::string text;
    if (!std::getline(file_, text, '\0')) throw InputError(where + ": file is truncated");
    return text;
  }
  void ExpectEnd() {
    if (file_.peek() != std::char_traits<char>::eof()) {
      throw InputError(path_ + ": trailing bytes after the last record");
    }
  }
  const std::string& Path() const { return path_; }

 private:
  std::string path_;
  std::ifstream file_;
  std::uint64_t size_ = 0;
};

void WriteCamerasBinary(const std::filesystem::path& path, const Reconstruction& reconstruction) {
  WriteFileAtomically(path, [&](std::ostream& out) {
    Put<std::uint64_t>(out, reconstruction.Cameras().size());
    for (const auto& [id, camera] : reconstruction.Cameras()) {
      Put<std::uint32_t>(out, id);
      Put<std::int32_t>(out, static_cast<std::int32_t>(camera.model_id));
      Put<std::uint64_t>(out, camera.width);
      Put<std::uint64_t>(out, camera.height);
      for (const double param : camera.params) Put<double>(out, param);
    }
  });
}

void WriteImagesBinary(const std::filesystem::path& path, const Reconstruction& reconstruction) {
  WriteFileAtomically(path, [&](std::ostream& out) {
    Put<std::uint64_t>(out, reconstruction.NumRegisteredImages());
    for (const auto& [id, image] : reconstruction.Images()) {
      if (!image.registered) continue;
      Put<std::uint32_t>(out, id);
      const Eigen::Quaterniond& q = image.cam_from_world.rotation;
      for (const double value : {q.w(), q.x(), q.y(), q.z()}) Put<double>(out, value);
      for (int k = 0; k < 3; ++k) Put<double>(out, image.cam_from_world.translation[k]);
      Put<std::uint32_t>(out, image.camera_id);
      out.write(image.name.c_str(), image.name.size() + 1);
      Put<std::uint64_t>(out, image.points2D.size());
      for (const Point2D& point : image.points2D) {
        Put<double>(out, point.xy.x());
        Put<double>(out, point.xy.y());
        Put<std::uint64_t>(out, point.point3D_id);
      }
    }
  });
}

void WritePoints3DBinary(const std::filesystem::path& path, const Reconstruction& reconstruction) {
  WriteFileAtomically(path, [&](std::ostream& out) {
    Put<std::uint64_t>(out, reconstruction.Points3D().size());
    for (const point3D_t id : SortedPoint3DIds(reconstruction)) {
      const Point3D& point = reconstruction.GetPoint3D(id);
      Put<std::uint64_t>(out, id);
      for (int k = 0; k < 3; ++k) Put<double>(out, point.xyz[k]);
      for (int k = 0; k < 3; ++k) Put<std::uint8_t>(out, point.color[k]);
      Put<double>(out, point.error);
      Put<std::uint64_t>(out, point.track.size());
      for (const TrackElement& element : point.track) {
        Put<std::uint32_t>(out, element.image_id);
        Put<std::uint32_t>(out, element.point2D_idx);
      }
    }
  });
}

void ReadCamerasBinary(const std::filesystem::path& path, Reconstruction* reconstruction) {
  BinaryReader in(path);
  const std::uint64_t count = in.Count(24, in.Path() + ": header");
  for (std::uint64_t i = 0; i < count; ++i) {
    const std::string where = in.Path() + ": camera record " + std::to_string(i + 1);
    Camera camera;
    camera.camera_id = in.Get<std::uint32_t>(where);
    camera.model_id = RequireCameraModel(in.Get<std::int32_t>(where), where);
    const std::uint64_t width = in.Get<std::uint64_t>(where), height = in.Get<std::uint64_t>(where);
    if (width > 1u << 20 || height > 1u << 20) throw InputError(where + ": implausible image size");
    camera.width = static_cast<int>(width);
    camera.height = static_cast<int>(height);
    camera.params.resize(CameraModelNumParams(camera.model_id));
    for (double& param : camera.params) param = in.Get<double>(where);
    AddCheckedCamera(std::move(camera), where, reconstruction);
  }
  in.ExpectEnd();
}

void ReadImagesBinary(const std::filesystem::path& path, Reconstruction* reconstruction,
                      std::vector<ImagePointRefs>* point_refs) {
  BinaryReader in(path);
  const std::uint64_t count = in.Count(72, in.Path() + ": header");
  for (std::uint64_t i = 0; i < count; ++i) {
    const std::string where = in.Path() + ": image record " + std::to_string(i + 1);
    Image image;
    image.image_id = in.Get<std::uint32_t>(where);
    double q[4], t[3];
    for (double& value : q) value = in.Get<double>(where);
    for (double& value : t) value = in.Get<double>(where);
    const Eigen::Quaterniond rotation(q[0], q[1], q[2], q[3]);
    const Eigen::Vector3d translation(t[0], t[1], t[2]);
    if (!rotation.coeffs().allFinite() || !translation.allFinite() || rotation.norm() < 1e-12) {
      throw InputError(where + ": pose is not finite");
    }
    image.cam_from_world = Rigid3d(rotation, translation);
    image.camera_id = in.Get<std::uint32_t>(where);
    image.name = in.NulTerminated(where);
    image.registered = true;
    ImagePointRefs refs{image.image_id, where, {}};
    const std::uint64_t num_points = in.Count(24, where);
    image.points2D.resize(num_points);
    refs.point3D_ids.resize(num_points);
    for (std::uint64_t k = 0; k < num_points; ++k) {
      image.points2D[k].xy.x() = in.Get<double>(where);
      image.points2D[k].xy.y() = in.Get<double>(where);
      refs.point3D_ids[k] = in.Get<std::uint64_t>(where);
    }
    AddCheckedImage(std::move(image), where, reconstruction);
    point_refs->push_back(std::move(refs));
  }
  in.ExpectEnd();
}

void ReadPoints3DBinary(const std::filesystem::path& path, Reconstruction* reconstruction) {
  BinaryReader in(path);
  const std::uint64_t count = in.Count(51, in.Path() + ": header");
  for (std::uint64_t i = 0; i < count; ++i) {
    const std::string where = in.Path() + ": point record " + std::to_string(i + 1);
    const point3D_t id = in.Get<std::uint64_t>(where);
    Point3D point;
    for (int k = 0; k < 3; ++k) point.xyz[k] = in.Get<double>(where);
    for (int k = 0; k < 3; ++k) point.color[k] = in.Get<std::uint8_t>(where);
    point.error = in.Get<double>(where);
    const std::uint64_t track_length = in.Count(8, where);
    point.track.resize(track_length);
    for (TrackElement& element : point.track) {
      element.image_id = in.Get<std::uint32_t>(where);
      element.point2D_idx = in.Get<std::uint32_t>(where);
    }
    AddCheckedPoint3D(id, std::move(point), where, reconstruction);
  }
  in.ExpectEnd();
}

}  // namespace

void WriteModelBinary(const std::filesystem::path& directory, const Reconstruction& reconstruction) {
  std::filesystem::create_directories(directory);
  WriteCamerasBinary(directory / "cameras.bin", reconstruction);
  WriteImagesBinary(directory / "images.bin", reconstruction);
  WritePoints3DBinary(directory / "points3D.bin", reconstruction);
  WriteModelPortHousings(directory, reconstruction);
}

Reconstruction ReadModelBinary(const std::filesystem::path& directory) {
  Reconstruction reconstruction;
  std::vector<ImagePointRefs> point_refs;
  ReadCamerasBinary(directory / "cameras.bin", &reconstruction);
  ReadModelPortHousings(directory, &reconstruction);
  ReadImagesBinary(directory / "images.bin", &reconstruction, &point_refs);
  ReadPoints3DBinary(directory / "points3D.bin", &reconstruction);
  CheckPointRefs(point_refs, reconstruction);
  return reconstruction;
}

bool HasModel(const std::filesystem::path& directory) {
  return std::filesystem::exists(directory / "cameras.bin") || std::filesystem::exists(directory / "cameras.txt");
}

Reconstruction ReadModel(const std::filesystem::path& directory) {
  if (std::filesystem::exists(directory / "cameras.bin")) return ReadModelBinary(directory);
  if (HasModel(directory)) return ReadModelText(directory);
  throw InputError(directory.string() + ": no COLMAP model (cameras.bin or cameras.txt) in this folder");
}

}  // namespace uwsfm
