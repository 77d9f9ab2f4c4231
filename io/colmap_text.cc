// COLMAP 3.8's text model format: cameras.txt, images.txt, points3D.txt.

#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/colmap_model.h"
#include "io/colmap_model_checks.h"
#include "io/model_port_housings.h"

namespace uwsfm {
namespace {

// The model's lines are formatted by fmt into a buffer that goes to the file a megabyte at a time:
// iostream's double formatting (printf underneath) took half a second for a 300-image model, as
// did fmt's at COLMAP's 17 digits. A double is written as the shortest text that reads back to
// the same value (fmt's default), which is what those 17 digits are for: COLMAP reads the
// same model from it.
class TextWriter {
 public:
  explicit TextWriter(std::ostream& file) : file_(file) {}
  ~TextWriter() { Flush(); }

  template <typename... Args>
  void operator()(fmt::format_string<Args...> format, Args&&... args) {
    fmt::format_to(std::back_inserter(buffer_), format, std::forward<Args>(args)...);
    if (buffer_.size() > (1 << 20)) Flush();
  }

 private:
  void Flush() {
    file_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    buffer_.clear();
  }

  std::ostream& file_;
  fmt::memory_buffer buffer_;
};

void WriteCamerasText(const std::filesystem::path& path, const Reconstruction& reconstruction) {
  WriteFileAtomically(path, [&](std::ostream& file) {
    TextWriter write(file);
    write("# Camera list with one line of data per camera:\n"
          "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
          "# Number of cameras: {}\n",
          reconstruction.Cameras().size());
    for (const auto& [id, camera] : reconstruction.Cameras()) {
      write("{} {} {} {}", id, camera.ModelName(), camera.width, camera.height);
      for (const double param : camera.params) write(" {}", param);
      write("\n");
    }
  });
}

void WriteImagesText(const std::filesystem::path& path, const Reconstruction& reconstruction) {
  WriteFileAtomically(path, [&](std::ostream& file) {
    TextWriter write(file);
    write("# Image list with two lines of data per image:\n"
          "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
          "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
          "# Number of images: {}, mean observations per image: {}\n",
          reconstruction.NumRegisteredImages(), reconstruction.MeanObservationsPerRegisteredImage());
    for (const auto& [id, image] : reconstruction.Images()) {
      if (!image.registered) continue;
      const Eigen::Quaterniond& q = image.cam_from_world.rotation;
      const Eigen::Vector3d& t = image.cam_from_world.translation;
      write("{} {} {} {} {} {} {} {} {} {}\n", id, q.w(), q.x(), q.y(), q.z(),
            t.x(), t.y(), t.z(), image.camera_id, image.name);
      bool first = true;
      for (const Point2D& point : image.points2D) {
        const long long point3D_id = point.HasPoint3D() ? static_cast<long long>(point.point3D_id) : -1;
        write("{}{} {} {}", first ? "" : " ", point.xy.x(), point.xy.y(), point3D_id);
        first = false;
      }
      write("\n");
    }
  });
}

void WritePoints3DText(const std::filesystem::path& path, const Reconstruction& reconstruction) {
  WriteFileAtomically(path, [&](std::ostream& file) {
    TextWriter write(file);
    write("# 3D point list with one line of data per point:\n"
          "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
          "# Number of points: {}, mean track length: {}\n",
          reconstruction.Points3D().size(), reconstruction.MeanTrackLength());
    for (const point3D_t id : SortedPoint3DIds(reconstruction)) {
      const Point3D& point = reconstruction.GetPoint3D(id);
      write("{} {} {} {} {} {} {} {}", id, point.xyz.x(), point.xyz.y(), point.xyz.z(),
            int(point.color[0]), int(point.color[1]), int(point.color[2]), point.error);
      for (const TrackElement& element : point.track) write(" {} {}", element.image_id, element.point2D_idx);
      write("\n");
    }
  });
}

// Reads the data lines of a COLMAP text file (skipping '#' comments and blank lines), each with
// its line number.
std::vector<std::pair<int, std::string>> ReadDataLines(const std::filesystem::path& path) {
  std::ifstream file(path);
  if (!file) throw InputError(path.string(), 0, 0, "cannot open file");
  std::vector<std::pair<int, std::string>> lines;
  std::string line;
  for (int number = 1; std::getline(file, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::size_t start = line.find_first_not_of(" \t");
    if (start == std::string::npos || line[start] == '#') continue;
    lines.emplace_back(number, line);
  }
  return lines;
}

// A stream over one line that throws "file:line: expected <what>" when a read fails.
class LineReader {
 public:
  LineReader(const std::filesystem::path& path, int line, const std::string& text)
      : path_(path.string()), line_(line), stream_(text) {}

  template <typename T>
  T Read(const char* what) {
    T value;
    if (!(stream_ >> value)) throw InputError(path_, line_, 0, std::string("expected ") + what);
    return value;
  }
  double ReadFinite(const char* what) {
    const double value = Read<double>(what);
    if (!std::isfinite(value)) throw InputError(path_, line_, 0, std::string(what) + " is not finite");
    return value;
  }
  bool AtEnd() {
    stream_ >> std::ws;
    return stream_.eof();
  }
  std::string Rest() {
    std::string rest;
    std::getline(stream_ >> std::ws, rest);
    return rest;
  }
  [[noreturn]] void Fail(const std::string& message) const { throw InputError(path_, line_, 0, message); }

 private:
  std::string path_;
  int line_;
  std::istringstream stream_;
};

void ReadCamerasText(const std::filesystem::path& path, Reconstruction* reconstruction) {
  for (const auto& [number, text] : ReadDataLines(path)) {
    LineReader line(path, number, text);
    Camera camera;
    camera.camera_id = line.Read<camera_t>("CAMERA_ID");
    const std::string model = line.Read<std::string>("MODEL");
    const std::string where = path.string() + ":" + std::to_string(number);
    camera.model_id = RequireCameraModel(model, where);
    camera.width = line.Read<int>("WIDTH");
    camera.height = line.Read<int>("HEIGHT");
    while (!line.AtEnd()) camera.params.push_back(line.ReadFinite("PARAMS"));
    AddCheckedCamera(std::move(camera), where, reconstruction);
  }
}

void ReadImagesText(const std::filesystem::path& path, Reconstruction* reconstruction,
                    std::vector<ImagePointRefs>* point_refs) {
  std::ifstream file(path);
  if (!file) throw InputError(path.string(), 0, 0, "cannot open file");
  // Two lines per image, strictly: the image line, then its 2D points (an empty line if none).
  std::string text;
  for (int number = 1; std::getline(file, text); ++number) {
    if (!text.empty() && text.back() == '\r') text.pop_back();
    const std::size_t start = text.find_first_not_of(" \t");
    if (start == std::string::npos || text[start] == '#') continue;
    LineReader line(path, number, text);
    Image image;
    image.image_id = line.Read<image_t>("IMAGE_ID");
    const double qw = line.ReadFinite("QW"), qx = line.ReadFinite("QX"), qy = line.ReadFinite("QY"),
                 qz = line.ReadFinite("QZ");
    const double tx = line.ReadFinite("TX"), ty = line.ReadFinite("TY"), tz = line.ReadFinite("TZ");
    image.cam_from_world = Rigid3d(Eigen::Quaterniond(qw, qx, qy, qz), Eigen::Vector3d(tx, ty, tz));
    image.camera_id = line.Read<camera_t>("CAMERA_ID");
    image.name = line.Rest();
    if (image.name.empty()) line.Fail("expected NAME");
    image.registered = true;
    const std::string where = path.string() + ":" + std::to_string(number);
    ImagePointRefs refs{image.image_id, where, {}};
    std::string points_text;
    if (!std::getline(file, points_text)) throw InputError(path.string(), number + 1, 0, "missing POINTS2D line");
    ++number;
    LineReader points(path, number, points_text);
    while (!points.AtEnd()) {
      Point2D point;
      point.xy.x() = points.ReadFinite("X");
      point.xy.y() = points.ReadFinite("Y");
      const long long id = points.Read<long long>("POINT3D_ID");
      refs.point3D_ids.push_back(id < 0 ? kInvalidPoint3DId : static_cast<point3D_t>(id));
      image.points2D.push_back(point);
    }
    AddCheckedImage(std::move(image), where, reconstruction);
    point_refs->push_back(std::move(refs));
  }
}

void ReadPoints3DText(const std::filesystem::path& path, Reconstruction* reconstruction) {
  for (const auto& [number, text] : ReadDataLines(path)) {
    LineReader line(path, number, text);
    const point3D_t id = line.Read<point3D_t>("POINT3D_ID");
    Point3D point;
    point.xyz.x() = line.ReadFinite("X");
    point.xyz.y() = line.ReadFinite("Y");
    point.xyz.z() = line.ReadFinite("Z");
    for (int c = 0; c < 3; ++c) {
      const int value = line.Read<int>("R, G, B");
      if (value < 0 || value > 255) line.Fail("colour outside 0..255");
      point.color[c] = static_cast<std::uint8_t>(value);
    }
    point.error = line.Read<double>("ERROR");
    while (!line.AtEnd()) {
      TrackElement element;
      element.image_id = line.Read<image_t>("IMAGE_ID");
      element.point2D_idx = line.Read<point2D_t>("POINT2D_IDX");
      point.track.push_back(element);
    }
    AddCheckedPoint3D(id, std::move(point), path.string() + ":" + std::to_string(number), reconstruction);
  }
}

}  // namespace

void WriteModelText(const std::filesystem::path& directory, const Reconstruction& reconstruction) {
  std::filesystem::create_directories(directory);
  WriteCamerasText(directory / "cameras.txt", reconstruction);
  WriteImagesText(directory / "images.txt", reconstruction);
  WritePoints3DText(directory / "points3D.txt", reconstruction);
  WriteModelPortHousings(directory, reconstruction);
}

Reconstruction ReadModelText(const std::filesystem::path& directory) {
  Reconstruction reconstruction;
  std::vector<ImagePointRefs> point_refs;
  ReadCamerasText(directory / "cameras.txt", &reconstruction);
  ReadModelPortHousings(directory, &reconstruction);
  ReadImagesText(directory / "images.txt", &reconstruction, &point_refs);
  ReadPoints3DText(directory / "points3D.txt", &reconstruction);
  CheckPointRefs(point_refs, reconstruction);
  return reconstruction;
}

}  // namespace uwsfm
