#include "dense/dense_stage.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <unordered_map>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/logging.h"
#include "core/median.h"
#include "core/progress.h"
#include "core/thread_pool.h"
#include "dense/depth_map_file.h"
#include "dense/undistortion.h"
#include "geometry/plane.h"
#include "io/atomic_file.h"
#include "io/colmap_model.h"
#include "io/database.h"
#include "io/geo_frame.h"
#include "io/image_list.h"
#include "io/image_reader.h"
#include "io/ply.h"

namespace uwsfm {
namespace {

// The most recently used values by image id, loaded on demand (outside the lock: two threads
// may load the same one, and one copy is kept) and shared while in use.
template <typename Value>
class ViewCache {
 public:
  using Loader = std::function<std::shared_ptr<const Value>(image_t)>;
  ViewCache(std::size_t capacity, Loader load) : capacity_(std::max<std::size_t>(1, capacity)), load_(std::move(load)) {}

  std::shared_ptr<const Value> Get(image_t image_id) {
    {
      std::lock_guard lock(mutex_);
      if (const auto found = entries_.find(image_id); found != entries_.end()) {
        order_.splice(order_.begin(), order_, found->second.second);
        return found->second.first;
      }
    }
    std::shared_ptr<const Value> value = load_(image_id);
    std::lock_guard lock(mutex_);
    if (const auto found = entries_.find(image_id); found != entries_.end()) return found->second.first;
    order_.push_front(image_id);
    entries_[image_id] = {value, order_.begin()};
    while (entries_.size() > capacity_) {
      entries_.erase(order_.back());
      order_.pop_back();
    }
    return value;
  }

 private:
  const std::size_t capacity_;
  const Loader load_;
  std::mutex mutex_;
  std::list<image_t> order_;  // most recent first
  std::unordered_map<image_t, std::pair<std::shared_ptr<const Value>, std::list<image_t>::iterator>> entries_;
};

// An image as the depth maps see it: undistorted to its pinhole camera, in colour (BGR) and in
// grey (CV_32F, 0..1); empty where it could not be read.
struct ViewImages {
  cv::Mat colour, grey;
  std::string error;
};

struct DenseCamera {
  Camera pinhole;
  Undistorter undistorter;
  Eigen::Matrix3d K;
};

Eigen::Matrix3d Intrinsics(const Camera& pinhole) {
  Eigen::Matrix3d K;
  K << pinhole.params[0], 0, pinhole.params[2], 0, pinhole.params[1], pinhole.params[3], 0, 0, 1;
  return K;
}

bool SameCamera(const StoredDepthMap& stored, const Eigen::Matrix3d& K, const Rigid3d& cam_from_world) {
  return (stored.K - K).norm() < 1e-6 &&
         stored.cam_from_world.rotation.angularDistance(cam_from_world.rotation) < 1e-9 &&
         (stored.cam_from_world.translation - cam_from_world.translation).norm() < 1e-9;
}

// The depth range and the seafloor's plane of an image, from the sparse points it sees.
std::optional<DepthInitialization> InitializationFor(const Reconstruction& model, const Image& image,
                                                     const DenseOptions& options, double* median_depth) {
  std::vector<Eigen::Vector3d> points;
  std::vector<double> depths;
  for (const Point2D& point2D : image.points2D) {
    if (!point2D.HasPoint3D()) continue;
    const Eigen::Vector3d in_camera = image.cam_from_world * model.GetPoint3D(point2D.point3D_id).xyz;
    if (!(in_camera.z() > 0)) continue;
    points.push_back(in_camera);
    depths.push_back(in_camera.z());
  }
  if (static_cast<int>(points.size()) < options.min_sparse_points) return std::nullopt;
  std::sort(depths.begin(), depths.end());
  const double low = depths[depths.size() / 50], high = depths[depths.size() - 1 - depths.size() / 50];
  *median_depth = depths[depths.size() / 2];
  DepthInitialization initialization;
  initialization.min_depth = low * (1 - options.depth_margin);
  initialization.max_depth = high * (1 + options.depth_margin);
  const std::optional<RobustPlane> plane = FitPlaneRobustly(points, 0.05 * *median_depth);
  if (plane && plane->inliers.size() >= options.min_plane_inliers * points.size()) {
    initialization.plane_in_camera = plane->plane;
  }
  return initialization;
}

// The streamed cloud's DEM: the mean height of the points in each cell.
class DemAccumulator {
 public:
  explicit DemAccumulator(const RasterGrid& grid)
      : grid_(grid), sums_(static_cast<std::size_t>(grid.cols) * grid.rows, 0.0), counts_(sums_.size(), 0) {}
  void Add(const Eigen::Vector3d& utm) {
    const int col = static_cast<int>(std::floor((utm.x() - grid_.west) / grid_.cell));
    const int row = static_cast<int>(std::floor((grid_.north - utm.y()) / grid_.cell));
    if (col < 0 || row < 0 || col >= grid_.cols || row >= grid_.rows) return;
    const std::size_t cell = static_cast<std::size_t>(row) * grid_.cols + col;
    sums_[cell] += utm.z();
    ++counts_[cell];
  }
  DemRaster Dem(int min_points) const {
    DemRaster dem{grid_, std::vector<float>(sums_.size(), kNoData)};
    for (std::size_t cell = 0; cell < sums_.size(); ++cell) {
      if (counts_[cell] >= min_points) dem.heights[cell] = static_cast<float>(sums_[cell] / counts_[cell]);
    }
    return dem;
  }

 private:
  RasterGrid grid_;
  std::vector<double> sums_;
  std::vector<int> counts_;
};

// Where the DEM is gridded: (x, y, height) of a world point.
struct DemFrame {
  std::function<Eigen::Vector3d(const Eigen::Vector3d&)> from_world;
  int epsg = 0;  // 0: a local frame
};

DemFrame UtmDemFrame(const GeoFrame& frame) {
  return {[frame](const Eigen::Vector3d& world) { return frame.UtmFromWorld(world); }, frame.UtmEpsg()};
}

// Without a geodetic origin (a survey without navigation, up to a similarity): the sparse
// points' plane as the ground, z towards the cameras, x along the world's x projected on it.
std::optional<DemFrame> SeafloorDemFrame(const Reconstruction& model) {
  std::vector<Eigen::Vector3d> points;
  for (const auto& [id, point] : model.Points3D()) points.push_back(point.xyz);
  if (points.size() < 3) return std::nullopt;
  Eigen::Vector3d low = points.front(), high = points.front();
  for (const Eigen::Vector3d& point : points) low = low.cwiseMin(point), high = high.cwiseMax(point);
  const std::optional<RobustPlane> plane = FitPlaneRobustly(points, 0.02 * (high - low).norm());
  if (!plane) return std::nullopt;
  Eigen::Vector3d up = plane->plane.normal();
  Eigen::Vector3d cameras = Eigen::Vector3d::Zero();
  const std::vector<image_t> image_ids = model.RegisteredImageIds();
  for (const image_t image_id : image_ids) cameras += model.GetImage(image_id).CentreInWorld() / image_ids.size();
  if (plane->plane.signedDistance(cameras) < 0) up = -up;
  Eigen::Vector3d x_axis = Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX().dot(up) * up;
  if (x_axis.norm() < 0.1) x_axis = Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitY().dot(up) * up;
  x_axis.normalize();
  Eigen::Matrix3d dem_from_world;
  dem_from_world << x_axis.transpose(), up.cross(x_axis).transpose(), up.transpose();
  const Eigen::Vector3d origin = plane->plane.projection(Eigen::Vector3d::Zero());
  return DemFrame{[dem_from_world, origin](const Eigen::Vector3d& world) { return Eigen::Vector3d(dem_from_world * (world - origin)); },
                  0};
}

std::filesystem::path ImageRoot(const Workspace& workspace) {
  return std::filesystem::is_directory(workspace.Normalized()) ? workspace.Normalized() : workspace.Images();
}

}  // namespace

DenseSummary RunDense(const DenseOptions& options) {
  const Workspace& workspace = options.workspace;
  if (!HasModel(workspace.Sparse())) throw InputError(workspace.Sparse().string() + ": no model (run map first)");
  const std::filesystem::path image_root = ImageRoot(workspace);
  if (!std::filesystem::is_directory(image_root)) {
    throw InputError(workspace.Images().string() + ": no images (a geometry-only survey has no dense products)");
  }
  const Reconstruction model = ReadModel(workspace.Sparse());
  const std::filesystem::path dense = workspace.Dense();
  const std::filesystem::path depth_maps = dense / "depth_maps";
  std::filesystem::create_directories(depth_maps);
  const int threads = EffectiveNumThreads(options.threads);

  std::map<camera_t, DenseCamera> cameras;
  for (const auto& [camera_id, camera] : model.Cameras()) {
    const Camera pinhole = ScaledPinhole(UndistortedCamera(camera, options.fisheye_balance), options.max_image_size);
    const double range_m = camera.housing.IsRefractive() ? MedianPointRange(model, camera_id) : 0.0;
    cameras.emplace(camera_id, DenseCamera{pinhole, Undistorter(camera, pinhole, range_m), Intrinsics(pinhole)});
  }
  const auto load_images = [&](image_t image_id) {
    auto views = std::make_shared<ViewImages>();
    const Image& image = model.GetImage(image_id);
    const cv::Mat pixels = ReadImage(image_root / image.name, cv::IMREAD_COLOR, &views->error);
    if (pixels.empty()) return std::shared_ptr<const ViewImages>(views);
    const Camera& camera = model.GetCamera(image.camera_id);
    if (pixels.cols != camera.width || pixels.rows != camera.height) {
      views->error = (image_root / image.name).string() + ": " + std::to_string(pixels.cols) + "x" +
                     std::to_string(pixels.rows) + " pixels, its camera's are " + std::to_string(camera.width) + "x" +
                     std::to_string(camera.height);
      return std::shared_ptr<const ViewImages>(views);
    }
    views->colour = cameras.at(image.camera_id).undistorter.Apply(pixels);
    cv::Mat grey;
    cv::cvtColor(views->colour, grey, cv::COLOR_BGR2GRAY);
    grey.convertTo(views->grey, CV_32F, 1.0 / 255.0);
    return std::shared_ptr<const ViewImages>(views);
  };
  const std::size_t cached = static_cast<std::size_t>(2 * options.sources.max_sources + 2);
  ViewCache<ViewImages> images(cached, load_images);

  // Depth maps, one image at a time on every thread.
  DenseSummary summary;
  const std::vector<image_t> image_ids = model.RegisteredImageIds();
  summary.images = image_ids.size();
  std::map<image_t, std::vector<image_t>> sources_of;
  std::vector<double> gsd, valid;
  double compute_seconds = 0;
  Progress progress("dense depth maps", image_ids.size(), "images");
  for (const image_t image_id : image_ids) {
    const Image& image = model.GetImage(image_id);
    const DenseCamera& camera = cameras.at(image.camera_id);
    const std::filesystem::path path = PathInside(depth_maps, image.name + ".dmap");
    double median_depth = 0;
    const std::optional<DepthInitialization> initialization = InitializationFor(model, image, options, &median_depth);
    const auto fail = [&](const std::string& why) {
      summary.failed.push_back(image.name + ": " + why);
      std::filesystem::remove(path);
      progress.Advance();
    };
    if (!initialization) {
      fail("sees fewer than " + std::to_string(options.min_sparse_points) + " sparse points");
      continue;
    }
    gsd.push_back(median_depth / camera.pinhole.MeanFocalLength());
    std::vector<image_t>& sources = sources_of[image_id];
    for (const SourceView& source : SelectSourceViews(model, image_id, options.sources)) sources.push_back(source.image_id);
    if (sources.empty()) {
      fail("no source view shares enough points with parallax");
      continue;
    }
    std::string error;
    if (!options.overwrite && std::filesystem::exists(path)) {
      const std::optional<StoredDepthMap> stored = ReadDepthMapFile(path, &error);
      if (stored && SameCamera(*stored, camera.K, image.cam_from_world)) {
        ++summary.already_done;
        valid.push_back(static_cast<double>(stored->map.ValidPixels()) / stored->map.depth.size());
        progress.Advance();
        continue;
      }
    }
    const std::shared_ptr<const ViewImages> reference_images = images.Get(image_id);
    if (!reference_images->error.empty()) {
      fail(reference_images->error);
      continue;
    }
    const StereoView reference{reference_images->grey, camera.K, image.cam_from_world};
    std::vector<std::shared_ptr<const ViewImages>> held;  // the sources' images while in use
    std::vector<StereoView> source_views;
    for (const image_t source_id : sources) {
      held.push_back(images.Get(source_id));
      if (!held.back()->error.empty()) continue;
      const Image& source = model.GetImage(source_id);
      source_views.push_back({held.back()->grey, cameras.at(source.camera_id).K, source.cam_from_world});
    }
    if (source_views.empty()) {
      fail("none of its source views could be read");
      continue;
    }
    PatchMatchOptions patch_match = options.patch_match;
    patch_match.threads = threads;
    const auto start = std::chrono::steady_clock::now();
    StoredDepthMap stored{camera.K, image.cam_from_world, ComputeDepthMap(reference, source_views, *initialization, patch_match)};
    compute_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::filesystem::create_directories(path.parent_path());
    WriteDepthMapFile(path, stored);
    ++summary.computed;
    valid.push_back(static_cast<double>(stored.map.ValidPixels()) / stored.map.depth.size());
    progress.Advance();
  }
  progress.Finish();
  for (const std::string& failure : summary.failed) spdlog::warn("dense: no depth map for {}", failure);
  summary.seconds_per_image = summary.computed > 0 ? compute_seconds / summary.computed : 0;
  summary.gsd_m = gsd.empty() ? 0 : Median(gsd);
  for (const double fraction : valid) summary.valid_fraction += fraction / valid.size();

  // Fusion: the views with a depth map, each checked against its sources and the views it is a
  // source of (so that whichever of two keeps a point can confirm it).
  std::vector<image_t> fused_ids;
  std::set<image_t> with_map;
  for (const image_t image_id : image_ids) {
    if (std::filesystem::exists(PathInside(depth_maps, model.GetImage(image_id).name + ".dmap")) &&
        sources_of.count(image_id)) {
      fused_ids.push_back(image_id);
      with_map.insert(image_id);
    }
  }
  std::map<image_t, std::size_t> index_of;
  for (std::size_t i = 0; i < fused_ids.size(); ++i) index_of[fused_ids[i]] = i;
  std::map<image_t, std::set<image_t>> neighbours_of;
  for (const image_t image_id : fused_ids) {
    for (const image_t source : sources_of[image_id]) {
      if (!with_map.count(source)) continue;
      neighbours_of[image_id].insert(source);
      neighbours_of[source].insert(image_id);
    }
  }
  const auto load_depth_view = [&](image_t image_id) {
    auto view = std::make_shared<DepthView>();
    std::string error;
    std::optional<StoredDepthMap> stored =
        ReadDepthMapFile(PathInside(depth_maps, model.GetImage(image_id).name + ".dmap"), &error);
    if (!stored) throw std::runtime_error("dense fusion: " + error);
    view->K = stored->K;
    view->cam_from_world = stored->cam_from_world;
    view->depth = std::move(stored->map);
    view->colour = load_images(image_id)->colour;
    return std::shared_ptr<const DepthView>(view);
  };
  // The views fused at once (one a thread) and their neighbours (their sources and the views
  // they are a source of: about twice the sources) stay; a lawnmower's next line finds many of
  // its neighbours among the previous line's. Memory: the batch's working set, not the survey.
  const std::size_t batch = static_cast<std::size_t>(threads);
  ViewCache<DepthView> depth_views(batch * (2 * options.sources.max_sources + 2), load_depth_view);

  std::optional<GeoFrame> frame;
  if (std::filesystem::exists(workspace.Database())) {
    if (const auto origin = Database(workspace.Database().string(), Database::Access::kReadOnly).ReadWorldOrigin()) {
      frame.emplace(*origin);
    }
  }
  const std::optional<DemFrame> dem_frame = frame ? UtmDemFrame(*frame) : SeafloorDemFrame(model);
  std::optional<DemAccumulator> dem_sums;
  if (dem_frame) {
    // Over the sparse points, widened by half an image's footprint: the depth maps reach to
    // the images' borders.
    Eigen::Vector2d low = Eigen::Vector2d::Constant(1e300), high = -low;
    for (const auto& [id, point] : model.Points3D()) {
      const Eigen::Vector2d in_dem = dem_frame->from_world(point.xyz).head<2>();
      low = low.cwiseMin(in_dem), high = high.cwiseMax(in_dem);
    }
    int side = 1;
    for (const auto& [camera_id, camera] : cameras) side = std::max({side, camera.pinhole.width, camera.pinhole.height});
    const double margin = 0.5 * summary.gsd_m * side;
    const double cell = options.dem_cell_m > 0 ? options.dem_cell_m : 4 * std::max(summary.gsd_m, 1e-6);
    dem_sums.emplace(GridOver(low.x() - margin, high.x() + margin, low.y() - margin, high.y() + margin, cell,
                              options.orthomosaic_options.max_raster_side, dem_frame->epsg));
  }
  PlyStreamWriter cloud(dense / "points.ply");
  Progress fusion_progress("dense fusion", fused_ids.size(), "views");
  for (std::size_t first = 0; first < fused_ids.size(); first += batch) {
    const std::size_t count = std::min(batch, fused_ids.size() - first);
    std::vector<std::vector<FusedPoint>> points(count);
    ParallelFor(count, threads, [&](std::size_t k) {
      const image_t image_id = fused_ids[first + k];
      const std::shared_ptr<const DepthView> view = depth_views.Get(image_id);
      std::vector<std::shared_ptr<const DepthView>> held;
      std::vector<std::pair<std::size_t, const DepthView*>> neighbours;
      for (const image_t neighbour : neighbours_of[image_id]) {
        held.push_back(depth_views.Get(neighbour));
        neighbours.emplace_back(index_of.at(neighbour), held.back().get());
      }
      points[k] = FuseView(*view, first + k, neighbours, options.fusion);
      fusion_progress.Advance();
    });
    for (const std::vector<FusedPoint>& view_points : points) {
      for (const FusedPoint& point : view_points) {
        cloud.Add(point.xyz, point.normal, point.colour);
        if (dem_sums) dem_sums->Add(dem_frame->from_world(point.xyz.cast<double>()));
      }
    }
  }
  fusion_progress.Finish();
  cloud.Finish();
  summary.points = cloud.Count();

  if (dem_sums) {
    const DemRaster dem = dem_sums->Dem(options.dem_min_points);
    summary.dem = dem.grid;
    summary.dem_cells = dem.Cells();
    WriteGeoTiffFloat(dense / "dem.tif", dem.grid, dem.heights, kNoData);
    WriteShadedRelief(dense / "shaded_relief.png", dem);
    if (options.orthomosaic && frame && summary.dem_cells > 0) {
      const Orthomosaic orthomosaic =
          RenderOrthomosaic(model, *frame, dem, image_root, options.orthomosaic_options, options.threads);
      summary.orthomosaic = orthomosaic.grid;
      summary.orthomosaic_cells = orthomosaic.cells;
      WriteGeoTiffRgba(dense / "orthomosaic.tif", orthomosaic.grid, orthomosaic.rgba);
    }
  }
  if (!frame) {
    spdlog::info("dense: no geodetic origin in the database: the DEM is in the seafloor's own frame (x, y on the "
                 "sparse points' plane, z up from it; model units), and there is no orthomosaic");
  }
  return summary;
}

void WriteShadedRelief(const std::filesystem::path& path, const DemRaster& dem) {
  const RasterGrid& grid = dem.grid;
  cv::Mat shaded(grid.rows, grid.cols, CV_8UC4, cv::Scalar(0, 0, 0, 0));
  const Eigen::Vector3d sun = Eigen::Vector3d(-1, 1, std::sqrt(2.0)).normalized();  // north-west, 45 deg up
  const auto height = [&](int row, int col) {
    return dem.heights[static_cast<std::size_t>(std::clamp(row, 0, grid.rows - 1)) * grid.cols +
                       std::clamp(col, 0, grid.cols - 1)];
  };
  for (int row = 0; row < grid.rows; ++row) {
    for (int col = 0; col < grid.cols; ++col) {
      const float centre = height(row, col);
      if (centre == kNoData) continue;
      // Central differences, one-sided beside a cell without a height.
      const auto value = [&](int r, int c) {
        const float h = height(r, c);
        return h == kNoData ? centre : h;
      };
      const double dz_east = (value(row, col + 1) - value(row, col - 1)) / (2 * grid.cell);
      const double dz_north = (value(row - 1, col) - value(row + 1, col)) / (2 * grid.cell);
      const Eigen::Vector3d normal = Eigen::Vector3d(-dz_east, -dz_north, 1).normalized();
      const auto grey = static_cast<std::uint8_t>(std::lround(255 * std::clamp(normal.dot(sun), 0.0, 1.0)));
      shaded.at<cv::Vec4b>(row, col) = {grey, grey, grey, 255};
    }
  }
  std::vector<std::uint8_t> bytes;
  cv::imencode(".png", shaded, bytes);
  WriteFileAtomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace uwsfm
