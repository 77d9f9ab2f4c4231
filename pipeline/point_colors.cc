#include "pipeline/point_colors.h"

#include <algorithm>
#include <atomic>

#include <opencv2/imgcodecs.hpp>

#include "core/logging.h"
#include "core/thread_pool.h"
#include "io/color_ramp.h"
#include "io/image_reader.h"

namespace uwsfm {

std::size_t ColorPointsFromImages(const std::filesystem::path& image_root, int threads, Reconstruction* model) {
  std::map<image_t, std::vector<point3D_t>> points_of_image;  // by each point's first observation
  for (const auto& [point3D_id, point] : model->Points3D()) {
    const auto first = std::min_element(point.track.begin(), point.track.end(),
                                        [](const TrackElement& a, const TrackElement& b) { return a.image_id < b.image_id; });
    if (first != point.track.end()) points_of_image[first->image_id].push_back(point3D_id);
  }
  std::vector<image_t> image_ids;
  for (const auto& [image_id, points] : points_of_image) image_ids.push_back(image_id);
  std::atomic<std::size_t> colored{0};
  // Each image colours points of its own: no two threads touch the same point.
  ParallelFor(image_ids.size(), threads, [&](std::size_t index) {
    const Image& image = model->GetImage(image_ids[index]);
    std::string error;
    const cv::Mat pixels = ReadImage(image_root / image.name, cv::IMREAD_COLOR, &error);
    if (pixels.empty()) {
      spdlog::warn("colours: {}", error);
      return;
    }
    for (const point3D_t point3D_id : points_of_image.at(image.image_id)) {
      Point3D& point = model->GetPoint3D(point3D_id);
      for (const TrackElement& element : point.track) {
        if (element.image_id != image.image_id) continue;
        const Eigen::Vector2d& xy = image.points2D[element.point2D_idx].xy;
        const int col = std::clamp(static_cast<int>(xy.x()), 0, pixels.cols - 1);
        const int row = std::clamp(static_cast<int>(xy.y()), 0, pixels.rows - 1);
        const cv::Vec3b bgr = pixels.at<cv::Vec3b>(row, col);
        point.color << bgr[2], bgr[1], bgr[0];
        ++colored;
        break;
      }
    }
  });
  return colored;
}

void ColorPointsByHeight(Reconstruction* model) {
  double low = std::numeric_limits<double>::max(), high = std::numeric_limits<double>::lowest();
  for (const auto& [point3D_id, point] : model->Points3D()) {
    low = std::min(low, point.xyz.z());
    high = std::max(high, point.xyz.z());
  }
  const double range = std::max(high - low, 1e-9);
  for (const auto& [point3D_id, point] : model->Points3D()) {
    model->GetPoint3D(point3D_id).color = RampColor((point.xyz.z() - low) / range);
  }
}

}  // namespace uwsfm
