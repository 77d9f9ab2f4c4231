#include "pipeline/undistorted_workspace.h"

#include <algorithm>
#include <atomic>
#include <fstream>
#include <mutex>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/logging.h"
#include "core/median.h"
#include "core/progress.h"
#include "core/thread_pool.h"
#include "io/atomic_file.h"
#include "io/colmap_model.h"
#include "io/image_list.h"
#include "io/image_reader.h"

namespace uwsfm {
namespace {

constexpr double kMaxFisheyeTangent = 2.75;  // tan(70 deg)

// The direction a pixel sees along: its bearing, or behind a port its ray's in water (the
// virtual central camera the undistorted views are of).
std::optional<Eigen::Vector3d> Direction(const Camera& camera, const Eigen::Vector2d& pixel) {
  const std::optional<Ray3d> ray = camera.RayFromImg(pixel);
  return ray ? std::optional<Eigen::Vector3d>(ray->direction) : std::nullopt;
}

// Normalized image-plane coordinates (x/z, y/z) of a pixel; nullopt where it sees nothing in front.
std::optional<Eigen::Vector2d> ImagePlane(const Camera& camera, const Eigen::Vector2d& pixel) {
  const std::optional<Eigen::Vector3d> ray = Direction(camera, pixel);
  if (!ray || ray->z() <= 1e-6) return std::nullopt;
  Eigen::Vector2d plane = ray->head<2>() / ray->z();
  if (plane.cwiseAbs().maxCoeff() > kMaxFisheyeTangent) plane *= kMaxFisheyeTangent / plane.cwiseAbs().maxCoeff();
  return plane;
}

// The per-pixel source coordinates of the undistorted view (cv::remap's maps). Behind a port,
// the pixel that sees the point `range_m` along the pinhole's ray: the port's refraction removed
// exactly at that distance, nearly so about it.
void UndistortionMaps(const Camera& camera, const Camera& pinhole, double range_m, cv::Mat* map_x, cv::Mat* map_y) {
  map_x->create(pinhole.height, pinhole.width, CV_32F);
  map_y->create(pinhole.height, pinhole.width, CV_32F);
  const double fx = pinhole.params[0], fy = pinhole.params[1], cx = pinhole.params[2], cy = pinhole.params[3];
  for (int row = 0; row < pinhole.height; ++row) {
    for (int col = 0; col < pinhole.width; ++col) {
      const Eigen::Vector3d ray((col + 0.5 - cx) / fx, (row + 0.5 - cy) / fy, 1.0);
      const std::optional<Eigen::Vector2d> pixel =
          camera.housing.IsRefractive() ? camera.ImgFromPoint(range_m * ray.normalized()) : camera.ImgFromCam(ray);
      map_x->at<float>(row, col) = pixel ? static_cast<float>(pixel->x() - 0.5) : -1.f;
      map_y->at<float>(row, col) = pixel ? static_cast<float>(pixel->y() - 0.5) : -1.f;
    }
  }
}

}  // namespace

Camera UndistortedCamera(const Camera& camera, double balance) {
  // The image border, seen on the image plane: the inner rectangle lies inside it everywhere,
  // the outer one holds all of it.
  double inner_left = -1e9, inner_right = 1e9, inner_top = -1e9, inner_bottom = 1e9;
  double outer_left = 1e9, outer_right = -1e9, outer_top = 1e9, outer_bottom = -1e9;
  const int steps = 64;
  for (int i = 0; i <= steps; ++i) {
    const double u = camera.width * i / double(steps), v = camera.height * i / double(steps);
    const auto left = ImagePlane(camera, {0.0, v}), right = ImagePlane(camera, {double(camera.width), v});
    const auto top = ImagePlane(camera, {u, 0.0}), bottom = ImagePlane(camera, {u, double(camera.height)});
    if (left) inner_left = std::max(inner_left, left->x()), outer_left = std::min(outer_left, left->x());
    if (right) inner_right = std::min(inner_right, right->x()), outer_right = std::max(outer_right, right->x());
    if (top) inner_top = std::max(inner_top, top->y()), outer_top = std::min(outer_top, top->y());
    if (bottom) inner_bottom = std::min(inner_bottom, bottom->y()), outer_bottom = std::max(outer_bottom, bottom->y());
    for (const auto& point : {left, right, top, bottom}) {
      if (!point) continue;
      outer_left = std::min(outer_left, point->x()), outer_right = std::max(outer_right, point->x());
      outer_top = std::min(outer_top, point->y()), outer_bottom = std::max(outer_bottom, point->y());
    }
  }
  if (!(inner_left < inner_right && inner_top < inner_bottom)) {
    throw std::runtime_error("camera " + std::to_string(camera.camera_id) + ": its border cannot be undistorted");
  }
  const double b = std::clamp(balance, 0.0, 1.0);
  const double left = inner_left + b * (outer_left - inner_left), right = inner_right + b * (outer_right - inner_right);
  const double top = inner_top + b * (outer_top - inner_top), bottom = inner_bottom + b * (outer_bottom - inner_bottom);
  Camera pinhole;
  pinhole.camera_id = camera.camera_id;
  pinhole.model_id = CameraModelId::kPinhole;
  pinhole.width = camera.width;
  pinhole.height = camera.height;
  const double fx = camera.width / (right - left), fy = camera.height / (bottom - top);
  pinhole.params = {fx, fy, -left * fx, -top * fy};
  pinhole.has_prior_focal_length = true;
  return pinhole;
}

double MedianRange(const Reconstruction& model, camera_t camera_id) {
  std::vector<double> ranges;
  for (const image_t image_id : model.RegisteredImageIds()) {
    const Image& image = model.GetImage(image_id);
    if (image.camera_id != camera_id) continue;
    for (const Point2D& point : image.points2D) {
      if (point.HasPoint3D()) ranges.push_back((image.cam_from_world * model.GetPoint3D(point.point3D_id).xyz).norm());
    }
  }
  return ranges.empty() ? 3.0 : Median(ranges);
}

std::size_t ExportUndistortedWorkspace(const Reconstruction& model, const std::filesystem::path& image_root,
                                       double balance, const std::filesystem::path& directory, int threads) {
  // The pinhole cameras and their maps.
  Reconstruction undistorted;
  std::map<camera_t, std::pair<cv::Mat, cv::Mat>> maps;
  for (const auto& [camera_id, camera] : model.Cameras()) {
    const Camera pinhole = UndistortedCamera(camera, balance);
    double range_m = 0;  // unused without a port
    if (camera.housing.IsRefractive()) {
      range_m = MedianRange(model, camera_id);
      spdlog::info("export openmvs: camera {} behind a {}: undistorted as a central camera in water, exact at {:.2f} m "
                   "(the points' median distance)",
                   camera_id, PortTypeName(camera.housing.type), range_m);
    }
    UndistortionMaps(camera, pinhole, range_m, &maps[camera_id].first, &maps[camera_id].second);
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
      const std::optional<Eigen::Vector3d> ray = Direction(camera, point.xy);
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
      const auto& [map_x, map_y] = maps.at(image.camera_id);
      cv::Mat result;
      cv::remap(source, result, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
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
