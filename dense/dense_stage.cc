#include "dense/dense_stage.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <set>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <spdlog/fmt/fmt.h>

#include "core/error.h"
#include "core/image_cache.h"
#include "core/logging.h"
#include "core/median.h"
#include "core/progress.h"
#include "core/thread_pool.h"
#include "dense/dem.h"
#include "dense/depth_map_file.h"
#include "dense/undistortion.h"
#include "geometry/plane.h"
#include "io/colmap_model.h"
#include "io/geo_frame.h"
#include "io/image_list.h"
#include "io/image_reader.h"
#include "io/ply.h"

namespace uwsfm {
namespace {

// An image as the depth maps see it: undistorted to its pinhole camera, in colour (BGR) and in
// grey (CV_32F, 0..1); empty where it could not be read.
struct ViewImages {
  cv::Mat colour, grey;
  std::string error;
};

struct DenseCamera {
  Camera pinhole;
  Undistorter undistorter;
  StereoCamera stereo;
};

// The undistorted pinhole of a camera and, behind a port, its images undistorted at the median
// range of the points it sees and the refraction about it sampled over a range wider than theirs.
DenseCamera MakeDenseCamera(const Reconstruction& model, const Camera& camera, const DenseOptions& options,
                            int threads) {
  const Camera pinhole = ScaledPinhole(UndistortedCamera(camera, options.fisheye_balance), options.max_image_size);
  if (!camera.housing.IsRefractive()) return {pinhole, Undistorter(camera, pinhole), PinholeIntrinsics(pinhole)};
  const PointRanges ranges = MeasurePointRanges(model, camera.camera_id);
  return {pinhole, Undistorter(camera, pinhole, ranges.median),
          StereoCamera::Refractive(PinholeIntrinsics(pinhole), pinhole.width, pinhole.height, camera.housing, ranges.median,
                                   0.5 * ranges.low, 2.0 * ranges.high, threads)};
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
  initialization.points_in_camera = std::move(points);
  return initialization;
}

// The stage's phases on one workspace: depth maps, then the cloud (and the DEM's sums), then
// the rasters.
class DenseStage {
 public:
  explicit DenseStage(const DenseOptions& options)
      : options_(options), workspace_(options.workspace), threads_(EffectiveNumThreads(options.threads)),
        model_(ReadModel(workspace_.Sparse())), image_root_(*workspace_.ProductImages()),
        depth_maps_(workspace_.Dense() / "depth_maps"),
        images_(static_cast<std::size_t>(2 * options.sources.max_sources + 2),
                [this](image_t image_id) { return LoadImages(image_id); }) {
    for (const auto& [camera_id, camera] : model_.Cameras()) {
      cameras_.emplace(camera_id, MakeDenseCamera(model_, camera, options, threads_));
    }
    if (const std::optional<GeodeticOrigin> origin = ReadWorkspaceOrigin(workspace_)) frame_.emplace(*origin);
  }

  DenseSummary Run() {
    std::filesystem::create_directories(depth_maps_);
    ComputeDepthMaps();
    const std::optional<DemFrame> dem_frame = frame_ ? UtmDemFrame(*frame_) : SeafloorDemFrame(model_);
    std::optional<DemAccumulator> dem_sums;
    if (dem_frame) dem_sums.emplace(DemGrid(*dem_frame));
    FuseIntoCloud(dem_frame, dem_sums ? &*dem_sums : nullptr);
    if (dem_sums) WriteRasters(dem_sums->Dem(options_.dem_min_points));
    if (!frame_) {
      spdlog::info("dense: no geodetic origin in the database: the DEM is in the seafloor's own frame (x, y on the "
                   "sparse points' plane, z up from it; model units), and there is no orthomosaic");
    }
    return summary_;
  }

 private:
  std::filesystem::path DepthMapPath(image_t image_id) const {
    return PathInside(depth_maps_, model_.GetImage(image_id).name + ".dmap");
  }

  std::shared_ptr<const ViewImages> LoadImages(image_t image_id) const {
    auto views = std::make_shared<ViewImages>();
    const Image& image = model_.GetImage(image_id);
    const cv::Mat pixels = ReadImage(image_root_ / image.name, cv::IMREAD_COLOR, &views->error);
    if (pixels.empty()) return views;
    const Camera& camera = model_.GetCamera(image.camera_id);
    if (pixels.cols != camera.width || pixels.rows != camera.height) {
      views->error = fmt::format("{}: {}x{} pixels, its camera's are {}x{}", (image_root_ / image.name).string(),
                                 pixels.cols, pixels.rows, camera.width, camera.height);
      return views;
    }
    views->colour = cameras_.at(image.camera_id).undistorter.Apply(pixels);
    cv::Mat grey;
    cv::cvtColor(views->colour, grey, cv::COLOR_BGR2GRAY);
    grey.convertTo(views->grey, CV_32F, 1.0 / 255.0);
    return views;
  }

  // One image at a time on every thread: its sources, then its map (or the one an earlier run
  // wrote of the same camera and pose).
  void ComputeDepthMaps() {
    const std::vector<image_t> image_ids = model_.RegisteredImageIds();
    summary_.images = image_ids.size();
    std::vector<double> gsd, valid;
    double compute_seconds = 0;
    Progress progress("dense depth maps", image_ids.size(), "images");
    for (const image_t image_id : image_ids) {
      const Image& image = model_.GetImage(image_id);
      const DenseCamera& camera = cameras_.at(image.camera_id);
      const std::filesystem::path path = DepthMapPath(image_id);
      const auto fail = [&](const std::string& why) {
        summary_.failed.push_back(image.name + ": " + why);
        std::filesystem::remove(path);  // an older run's map of it would be fused
        progress.Advance();
      };
      double median_depth = 0;
      const std::optional<DepthInitialization> initialization = InitializationFor(model_, image, options_, &median_depth);
      if (!initialization) {
        fail("sees fewer than " + std::to_string(options_.min_sparse_points) + " sparse points");
        continue;
      }
      gsd.push_back(median_depth / camera.pinhole.MeanFocalLength());
      std::vector<image_t>& sources = sources_of_[image_id];
      for (const SourceView& source : SelectSourceViews(model_, image_id, options_.sources)) sources.push_back(source.image_id);
      if (sources.empty()) {
        fail("no source view shares enough points with parallax");
        continue;
      }
      std::string error;
      if (!options_.overwrite && std::filesystem::exists(path)) {
        const std::optional<StoredDepthMap> stored = ReadDepthMapFile(path, &error);
        if (stored && SameCamera(*stored, camera.stereo.K(), image.cam_from_world)) {
          ++summary_.already_done;
          valid.push_back(static_cast<double>(stored->map.ValidPixels()) / stored->map.depth.size());
          progress.Advance();
          continue;
        }
      }
      const std::shared_ptr<const ViewImages> reference_images = images_.Get(image_id);
      if (!reference_images->error.empty()) {
        fail(reference_images->error);
        continue;
      }
      const StereoView reference{reference_images->grey, camera.stereo, image.cam_from_world};
      std::vector<std::shared_ptr<const ViewImages>> held;  // the sources' images while in use
      std::vector<StereoView> source_views;
      for (const image_t source_id : sources) {
        held.push_back(images_.Get(source_id));
        if (!held.back()->error.empty()) continue;
        const Image& source = model_.GetImage(source_id);
        source_views.push_back({held.back()->grey, cameras_.at(source.camera_id).stereo, source.cam_from_world});
      }
      if (source_views.empty()) {
        fail("none of its source views could be read");
        continue;
      }
      PatchMatchOptions patch_match = options_.patch_match;
      patch_match.threads = threads_;
      const auto start = std::chrono::steady_clock::now();
      const StoredDepthMap stored{camera.stereo.K(), image.cam_from_world,
                                  ComputeDepthMap(reference, source_views, *initialization, patch_match)};
      compute_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::filesystem::create_directories(path.parent_path());
      WriteDepthMapFile(path, stored);
      ++summary_.computed;
      valid.push_back(static_cast<double>(stored.map.ValidPixels()) / stored.map.depth.size());
      progress.Advance();
    }
    progress.Finish();
    for (const std::string& failure : summary_.failed) spdlog::warn("dense: no depth map for {}", failure);
    summary_.seconds_per_image = summary_.computed > 0 ? compute_seconds / summary_.computed : 0;
    summary_.gsd_m = gsd.empty() ? 0 : Median(gsd);
    for (const double fraction : valid) summary_.valid_fraction += fraction / valid.size();
  }

  // Over the sparse points, widened by half an image's footprint (the depth maps reach to the
  // images' borders), in cells of 4 GSD unless set.
  RasterGrid DemGrid(const DemFrame& dem_frame) const {
    Eigen::Vector2d low = Eigen::Vector2d::Constant(1e300), high = -low;
    for (const auto& [id, point] : model_.Points3D()) {
      const Eigen::Vector2d in_dem = dem_frame.from_world(point.xyz).head<2>();
      low = low.cwiseMin(in_dem), high = high.cwiseMax(in_dem);
    }
    int side = 1;
    for (const auto& [camera_id, camera] : cameras_) side = std::max({side, camera.pinhole.width, camera.pinhole.height});
    const double margin = 0.5 * summary_.gsd_m * side;
    const double cell = options_.dem_cell_m > 0 ? options_.dem_cell_m : 4 * std::max(summary_.gsd_m, 1e-6);
    return GridOver(low.x() - margin, high.x() + margin, low.y() - margin, high.y() + margin, cell,
                    options_.orthomosaic_options.max_raster_side, dem_frame.epsg);
  }

  // The views with a depth map, each checked against its sources and the views it is a source
  // of (so that whichever of two keeps a point can confirm it), a batch of one view a thread at a
  // time; the points go to points.ply and the DEM's sums in view order.
  void FuseIntoCloud(const std::optional<DemFrame>& dem_frame, DemAccumulator* dem_sums) {
    std::vector<image_t> fused_ids;
    for (const auto& [image_id, sources] : sources_of_) {
      if (std::filesystem::exists(DepthMapPath(image_id))) fused_ids.push_back(image_id);
    }
    std::map<image_t, std::size_t> index_of;
    for (std::size_t i = 0; i < fused_ids.size(); ++i) index_of[fused_ids[i]] = i;
    std::map<image_t, std::set<image_t>> neighbours_of;
    for (const image_t image_id : fused_ids) {
      for (const image_t source : sources_of_.at(image_id)) {
        if (!index_of.count(source)) continue;
        neighbours_of[image_id].insert(source);
        neighbours_of[source].insert(image_id);
      }
    }
    // The batch's views and their neighbours (about twice the sources) stay; a lawnmower's next
    // line finds many of its neighbours among the previous line's. Memory: the batch's working
    // set, not the survey.
    const std::size_t batch = static_cast<std::size_t>(threads_);
    ImageCache<DepthView> depth_views(batch * (2 * options_.sources.max_sources + 2), [this](image_t image_id) {
      std::string error;
      std::optional<StoredDepthMap> stored = ReadDepthMapFile(DepthMapPath(image_id), &error);
      if (!stored) throw std::runtime_error("dense fusion: " + error);
      auto view = std::make_shared<DepthView>();
      // The stage's camera: a map kept from an earlier run is of the same pinhole (SameCamera).
      view->camera = cameras_.at(model_.GetImage(image_id).camera_id).stereo;
      view->cam_from_world = stored->cam_from_world;
      view->depth = std::move(stored->map);
      view->colour = LoadImages(image_id)->colour;
      return std::shared_ptr<const DepthView>(view);
    });
    PlyStreamWriter cloud(workspace_.Dense() / "points.ply");
    Progress progress("dense fusion", fused_ids.size(), "views");
    for (std::size_t first = 0; first < fused_ids.size(); first += batch) {
      const std::size_t count = std::min(batch, fused_ids.size() - first);
      std::vector<std::vector<FusedPoint>> points(count);
      ParallelFor(count, threads_, [&](std::size_t k) {
        const image_t image_id = fused_ids[first + k];
        const std::shared_ptr<const DepthView> view = depth_views.Get(image_id);
        std::vector<std::shared_ptr<const DepthView>> held;
        std::vector<std::pair<std::size_t, const DepthView*>> neighbours;
        for (const image_t neighbour : neighbours_of[image_id]) {
          held.push_back(depth_views.Get(neighbour));
          neighbours.emplace_back(index_of.at(neighbour), held.back().get());
        }
        points[k] = FuseView(*view, first + k, neighbours, options_.fusion);
        progress.Advance();
      });
      for (const std::vector<FusedPoint>& view_points : points) {
        for (const FusedPoint& point : view_points) {
          cloud.Add(point.xyz, point.normal, point.colour);
          if (dem_sums) dem_sums->Add(dem_frame->from_world(point.xyz.cast<double>()));
        }
      }
    }
    progress.Finish();
    cloud.Finish();
    summary_.points = cloud.Count();
  }

  void WriteRasters(const DemRaster& dem) {
    const std::filesystem::path dense = workspace_.Dense();
    summary_.dem = dem.grid;
    summary_.dem_cells = dem.Cells();
    WriteGeoTiffFloat(dense / "dem.tif", dem.grid, dem.heights, kNoData);
    WriteShadedRelief(dense / "shaded_relief.png", dem);
    if (!options_.orthomosaic || !frame_ || summary_.dem_cells == 0) return;
    const Orthomosaic orthomosaic =
        RenderOrthomosaic(model_, *frame_, dem, image_root_, options_.orthomosaic_options, threads_);
    summary_.orthomosaic = orthomosaic.grid;
    summary_.orthomosaic_cells = orthomosaic.cells;
    WriteGeoTiffRgba(dense / "orthomosaic.tif", orthomosaic.grid, orthomosaic.rgba);
  }

  const DenseOptions& options_;
  const Workspace& workspace_;
  const int threads_;
  const Reconstruction model_;
  const std::filesystem::path image_root_, depth_maps_;
  std::map<camera_t, DenseCamera> cameras_;
  std::optional<GeoFrame> frame_;
  ImageCache<ViewImages> images_;
  std::map<image_t, std::vector<image_t>> sources_of_;  // of the images that have sources
  DenseSummary summary_;
};

}  // namespace

DenseSummary RunDense(const DenseOptions& options) {
  const Workspace& workspace = options.workspace;
  if (!HasModel(workspace.Sparse())) throw InputError(workspace.Sparse().string() + ": no model (run map first)");
  if (!workspace.ProductImages()) {
    throw InputError(workspace.Images().string() + ": no images (a geometry-only survey has no dense products)");
  }
  return DenseStage(options).Run();
}

}  // namespace uwsfm
