#include "pipeline/undistorted_workspace.h"

#include <algorithm>
#include <atomic>
#include <fstream>
#include <map>
#include <mutex>

#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/logging.h"
#include "core/progress.h"
#include "core/thread_pool.h"
#include "dense/undistortion.h"
#include "io/atomic_file.h"
#include "io/colmap_model.h"
#include "io/image_list.h"
#include "io/image_reader.h"

namespace uwsfm {

std::size_t ExportUndistortedWorkspace(const Reconstruction& model, const std::filesystem::path& image_root,
                                       double balance, const std::filesystem::path& directory, int threads) {
  // The pinhole cameras and their maps.
  Reconstruction undistorted;
  std::map<camera_t, Undistorter> undistorters;
  for (const auto& [camera_id, camera] : model.Cameras()) {
    const Camera pinhole = UndistortedCamera(camera, balance);
    double range_m = 0;  // unused without a port
    if (camera.housing.IsRefractive()) {
      range_m = MeasurePointRanges(model, camera_id).median;
      spdlog::info("export openmvs: camera {} behind a {}: undistorted as a central camera in water, exact at {:.2f} m "
                   "(the points' median distance)",
                   camera_id, PortTypeName(camera.housing.type), range_m);
    }
    undistorters.emplace(camera_id, Undistorter(camera, pinhole, range_m));
    undistorted.AddCamera(pinhole);
  }
  // The model, its 2D points moved to where the pinhole cameras see them.
  for (const auto& [image_id, image] : model.Images()) {
    if (!image.registered) continue;
    Image copy = image;
    const Camera& camera = model.GetCamera(image.camera_id);
    const Camera& pinhole = undistorted.GetCamera(image.camera_id);
    for (Point2D& point : copy.points2D) {
      point.point3D_id = kInvalidPoint3DId;
      const std::optional<Eigen::Vector3d> ray = ViewDirection(camera, point.xy);
      const std::optional<Eigen::Vector2d> pixel = ray ? pinhole.ImgFromCam(*ray) : std::nullopt;
      point.xy = pixel.value_or(Eigen::Vector2d(-1, -1));
    }
    undistorted.AddImage(std::move(copy));
    undistorted.RegisterImage(image_id);
  }
  for (const auto& [point3D_id, point] : model.Points3D()) {
    std::vector<TrackElement> track;
    for (const TrackElement& element : point.track) {
      if (undistorted.GetImage(element.image_id).points2D[element.point2D_idx].xy.x() >= 0) track.push_back(element);
    }
    if (track.size() < 2) continue;
    Point3D copy = point;
    copy.track.clear();
    undistorted.AddPoint3DWithId(point3D_id, copy);
    for (const TrackElement& element : track) undistorted.AddObservation(point3D_id, element);
  }
  undistorted.UpdatePointErrors();

  // The images, rendered through the maps.
  const std::vector<image_t> image_ids = undistorted.RegisteredImageIds();
  std::atomic<std::size_t> written{0};
  std::mutex failures_mutex;
  std::vector<std::string> failures;
  Progress progress("export openmvs", image_ids.size(), "images");
  ParallelFor(image_ids.size(), threads, [&](std::size_t index) {
    const Image& image = undistorted.GetImage(image_ids[index]);
    std::string error;
    const cv::Mat source = ReadImage(image_root / image.name, cv::IMREAD_COLOR, &error);
    if (source.empty()) {
      std::lock_guard lock(failures_mutex);
      failures.push_back(error);
    } else {
      const cv::Mat result = undistorters.at(image.camera_id).Apply(source);
      std::vector<std::uint8_t> bytes;
      const std::filesystem::path output = PathInside(directory / "images", image.name);
      std::filesystem::create_directories(output.parent_path());
      cv::imencode(output.extension().string(), result, bytes, {cv::IMWRITE_JPEG_QUALITY, 95});
      WriteFileAtomically(output, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
      ++written;
    }
    progress.Advance();
  });
  progress.Finish();
  for (const std::string& failure : failures) spdlog::warn("export openmvs: skipped {}", failure);

  WriteModelText(directory / "sparse", undistorted);
  WriteModelBinary(directory / "sparse", undistorted);
  // COLMAP's stereo folder: each image with its most covisible sources picked automatically.
  for (const char* folder : {"depth_maps", "normal_maps", "consistency_graphs"}) {
    std::filesystem::create_directories(directory / "stereo" / folder);
  }
  std::string patch_match, fusion;
  for (const image_t image_id : image_ids) {
    const std::string& name = undistorted.GetImage(image_id).name;
    patch_match += name + "\n__auto__, 20\n";
    fusion += name + "\n";
  }
  WriteFileAtomically(directory / "stereo" / "patch-match.cfg", patch_match);
  WriteFileAtomically(directory / "stereo" / "fusion.cfg", fusion);
  return written;
}

}  // namespace uwsfm
