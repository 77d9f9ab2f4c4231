#include "dense/orthomosaic.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <flann/flann.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/angles.h"
#include "core/logging.h"
#include "core/median.h"
#include "core/progress.h"
#include "core/thread_pool.h"
#include "io/image_reader.h"

namespace uwsfm {
namespace {

// Where an orthomosaic cell is seen: the image (index into the registered images), the pixel,
// the view's blend weight, and the colour sampled there (RGB).
struct CellView {
  std::uint32_t image;
  std::uint32_t cell;  // within its band of rows
  float u, v, weight;
  std::array<std::uint8_t, 3> rgb;
};

}  // namespace

Orthomosaic RenderOrthomosaic(const Reconstruction& model, const GeoFrame& frame, const DemRaster& dem,
                              const std::filesystem::path& image_root, const OrthomosaicOptions& options, int threads) {
  // The orthomosaic's cell: the median ground sampling distance of the images.
  const std::vector<image_t> image_ids = model.RegisteredImageIds();
  std::vector<Eigen::Vector3d> utm_centres;  // of the images, converted once: every cell asks for them
  for (const image_t image_id : image_ids) {
    utm_centres.push_back(frame.UtmFromWorld(model.GetImage(image_id).CentreInWorld()));
  }
  std::vector<double> gsd;
  double seafloor = 0;
  for (const float height : dem.heights) seafloor += height == kNoData ? 0.0 : height;
  seafloor /= std::max<std::size_t>(1, dem.Cells());
  for (std::size_t k = 0; k < image_ids.size(); ++k) {
    const double height = utm_centres[k].z() - seafloor;
    gsd.push_back(std::abs(height) / model.GetCamera(model.GetImage(image_ids[k]).camera_id).MeanFocalLength());
  }
  const double ortho_cell = options.cell_m > 0 ? options.cell_m : Median(gsd);
  const RasterGrid& extent = dem.grid;
  const double east = extent.west + extent.cols * extent.cell, south = extent.north - extent.rows * extent.cell;
  Orthomosaic orthomosaic;
  orthomosaic.grid = GridOver(extent.west, east, south, extent.north, ortho_cell, options.max_raster_side, frame.UtmEpsg());
  const RasterGrid& grid = orthomosaic.grid;

  // Camera centres on the ground plane, for the nearest-above search (exact k-d tree).
  std::vector<float> centres;
  for (const Eigen::Vector3d& utm : utm_centres) {
    centres.push_back(static_cast<float>(utm.x() - grid.west));
    centres.push_back(static_cast<float>(grid.north - utm.y()));
  }
  flann::Matrix<float> dataset(centres.data(), image_ids.size(), 2);
  flann::Index<flann::L2<float>> index(dataset, flann::KDTreeSingleIndexParams(8));
  index.buildIndex();
  const int candidates = std::min<int>(6, image_ids.size());

  // A view's weight: 1 for the most nadir of the cell's views (the one whose centre is nearest
  // above, as a true orthomosaic wants), falling to 0 over blend_band of tan(off-nadir angle)
  // for the others, and within feather_px of an image's border: the seam between two images is
  // a smooth transition, not a cut. Views more oblique to the DEM than max_incidence_deg are
  // left out (a cell seen only so, at the border of the survey or on a steep edge, stays empty).
  const double cos_max_incidence = std::cos(options.max_incidence_deg * kDegToRad);
  const auto tan_off_nadir = [&](std::size_t candidate, const Eigen::Vector3d& utm) {
    const Eigen::Vector3d& centre = utm_centres[candidate];
    return (centre - utm).head<2>().norm() / std::max(1e-9, std::abs(centre.z() - utm.z()));
  };

  // The grid in bands of rows, so that the views held at once are those of one band: each band's
  // cells find their views, each image seen in the band is read once and sampled, and the views
  // are blended in image order (the same result on any number of threads).
  std::vector<std::uint8_t>& rgba = orthomosaic.rgba;
  rgba.assign(static_cast<std::size_t>(grid.cols) * grid.rows * 4, 0);
  const int band_rows = std::max(1, options.band_cells / std::max(1, grid.cols));
  Progress rows_progress("orthomosaic rows", grid.rows, "rows");
  for (int band = 0; band < grid.rows; band += band_rows) {
    const int rows = std::min(band_rows, grid.rows - band);
    std::vector<std::vector<CellView>> views_of_row(rows);
    ParallelFor(rows, threads, [&](std::size_t r) {
      const int row = band + static_cast<int>(r);
      std::vector<CellView>& views = views_of_row[r];
      std::vector<float> query(2);
      std::vector<std::vector<std::size_t>> indices;
      std::vector<std::vector<float>> distances;
      std::vector<std::pair<double, CellView>> seen;  // tan(off-nadir) and the view
      for (int col = 0; col < grid.cols; ++col) {
        const Eigen::Vector2d centre = grid.CellCentre(col, row);
        const double easting = centre.x(), northing = centre.y();
        const std::optional<double> height = dem.HeightAt(easting, northing);
        if (!height) continue;
        const Eigen::Vector3d utm(easting, northing, *height);
        const Eigen::Vector3d world = frame.WorldFromUtm(utm);
        const Eigen::Vector3d normal = dem.NormalAt(easting, northing);
        query = {static_cast<float>(easting - grid.west), static_cast<float>(grid.north - northing)};
        index.knnSearch(flann::Matrix<float>(query.data(), 1, 2), indices, distances, candidates, flann::SearchParams());
        seen.clear();
        for (const std::size_t candidate : indices[0]) {
          const Image& image = model.GetImage(image_ids[candidate]);
          const Camera& camera = model.GetCamera(image.camera_id);
          const std::optional<Eigen::Vector2d> pixel = camera.ImgFromPoint(image.cam_from_world * world);
          if (!pixel || pixel->x() < 1 || pixel->y() < 1 || pixel->x() > camera.width - 1 ||
              pixel->y() > camera.height - 1) {
            continue;
          }
          const Eigen::Vector3d to_camera = (utm_centres[candidate] - utm).normalized();
          if (to_camera.dot(normal) < cos_max_incidence) continue;
          const double border = std::min({pixel->x(), pixel->y(), camera.width - pixel->x(), camera.height - pixel->y()});
          const float feather = static_cast<float>(std::clamp(border / options.feather_px, 0.0, 1.0));
          seen.push_back({tan_off_nadir(candidate, utm),
                          {static_cast<std::uint32_t>(candidate), static_cast<std::uint32_t>(r * grid.cols + col),
                           static_cast<float>(pixel->x()), static_cast<float>(pixel->y()), feather, {}}});
        }
        if (seen.empty()) continue;
        const double most_nadir = std::min_element(seen.begin(), seen.end(), [](const auto& a, const auto& b) {
                                    return a.first < b.first;
                                  })->first;
        for (auto& [tan, view] : seen) {
          view.weight *= static_cast<float>(std::max(0.0, 1.0 - (tan - most_nadir) / options.blend_band));
        }
        std::sort(seen.begin(), seen.end(), [](const auto& a, const auto& b) { return a.second.weight > b.second.weight; });
        for (std::size_t k = 0; k < seen.size() && static_cast<int>(k) < options.blend_views; ++k) {
          if (seen[k].second.weight > 0) views.push_back(seen[k].second);
        }
      }
      rows_progress.Advance();
    });

    std::vector<std::vector<CellView>> views_of_image(image_ids.size());
    for (std::vector<CellView>& views : views_of_row) {
      for (const CellView& view : views) views_of_image[view.image].push_back(view);
      std::vector<CellView>().swap(views);
    }
    ParallelFor(image_ids.size(), threads, [&](std::size_t candidate) {
      std::vector<CellView>& views = views_of_image[candidate];
      if (views.empty()) return;
      std::string error;
      const cv::Mat pixels = ReadImage(image_root / model.GetImage(image_ids[candidate]).name, cv::IMREAD_COLOR, &error);
      if (pixels.empty()) {
        spdlog::warn("orthomosaic: {}", error);
        views.clear();
        return;
      }
      for (CellView& view : views) {
        cv::Mat patch;
        cv::getRectSubPix(pixels, {1, 1}, {view.u - 0.5f, view.v - 0.5f}, patch);
        const cv::Vec3b bgr = patch.at<cv::Vec3b>(0, 0);
        view.rgb = {bgr[2], bgr[1], bgr[0]};
      }
    });
    std::vector<std::array<float, 4>> sums(static_cast<std::size_t>(rows) * grid.cols, {0, 0, 0, 0});
    for (const std::vector<CellView>& views : views_of_image) {
      for (const CellView& view : views) {
        std::array<float, 4>& sum = sums[view.cell];
        for (int c = 0; c < 3; ++c) sum[c] += view.weight * view.rgb[c];
        sum[3] += view.weight;
      }
    }
    for (std::size_t cell = 0; cell < sums.size(); ++cell) {
      if (sums[cell][3] <= 0) continue;
      std::uint8_t* out = &rgba[4 * (static_cast<std::size_t>(band) * grid.cols + cell)];
      for (int c = 0; c < 3; ++c) out[c] = static_cast<std::uint8_t>(std::lround(sums[cell][c] / sums[cell][3]));
      out[3] = 255;
    }
  }
  rows_progress.Finish();
  for (std::size_t cell = 0; cell < rgba.size() / 4; ++cell) orthomosaic.cells += rgba[4 * cell + 3] > 0;
  return orthomosaic;
}

}  // namespace uwsfm
