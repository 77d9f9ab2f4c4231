#include "features/extract_stage.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/logging.h"
#include "core/progress.h"
#include "core/thread_pool.h"
#include "io/database.h"
#include "io/image_reader.h"
#include "io/workspace_images.h"

namespace uwsfm {

int DetectionSize(int width, int height, const ExtractOptions& options) {
  const int larger = std::max(width, height), smaller = std::max(1, std::min(width, height));
  if (options.max_image_size < 0) return larger;
  if (options.max_image_size > 0) return std::min(larger, options.max_image_size);
  const double chosen = std::sqrt(options.sift.max_features * options.area_per_feature_px * larger / smaller);
  return std::min({larger, options.max_chosen_size, static_cast<int>(std::lround(chosen))});
}

ExtractSummary RunExtract(const ExtractOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const Workspace& workspace = options.workspace;
  Database database(workspace.Database().string());
  const std::vector<DatabaseImage> images =
      EnsureDatabaseImages(workspace, CameraModelId::kSimpleRadial, &database);
  std::map<camera_t, Camera> cameras;
  for (const Camera& camera : database.ReadAllCameras()) cameras[camera.camera_id] = camera;

  cv::Mat mask;
  if (!options.mask_path.empty()) {
    std::string error;
    mask = ReadImage(options.mask_path, cv::IMREAD_GRAYSCALE, &error);
    if (mask.empty()) throw InputError(options.mask_path + ": " + error);
  }
  const std::filesystem::path folder = options.use_normalized ? workspace.Normalized() : workspace.Images();
  if (!std::filesystem::is_directory(folder)) {
    throw InputError(folder.string() + ": folder not found" +
                     (options.use_normalized ? " (run `uwsfm normalize` first)" : ""));
  }

  ExtractSummary summary;
  summary.num_images = images.size();
  std::mutex mutex;
  double feature_sum = 0;
  Progress progress("extract", images.size(), "images");
  ParallelFor(images.size(), options.threads, [&](std::size_t i) {
    const DatabaseImage& image = images[i];
    if (!options.overwrite && database.ExistsKeypoints(image.image_id) && database.ExistsDescriptors(image.image_id)) {
      std::lock_guard lock(mutex);
      ++summary.already_done;
      progress.Advance();
      return;
    }
    const std::filesystem::path path = folder / image.name;
    std::string failure;
    const cv::Mat color = ReadImage(path, cv::IMREAD_COLOR, &failure);
    const Camera& camera = cameras.at(image.camera_id);
    if (!color.empty() && (color.cols != camera.width || color.rows != camera.height)) {
      failure = "image is " + std::to_string(color.cols) + "x" + std::to_string(color.rows) + ", its camera " +
                std::to_string(camera.width) + "x" + std::to_string(camera.height);
    }
    if (!failure.empty()) {
      spdlog::warn("{}: {}; skipped", path.string(), failure);
      std::lock_guard lock(mutex);
      summary.failed.push_back(image.name + ": " + failure);
      progress.Advance();
      return;
    }
    cv::Mat gray;
    cv::cvtColor(color, gray, cv::COLOR_BGR2GRAY);
    const int larger_side = std::max(gray.cols, gray.rows);
    const double downscale = double(DetectionSize(gray.cols, gray.rows, options)) / larger_side;
    if (downscale < 1.0) cv::resize(gray, gray, cv::Size(), downscale, downscale, cv::INTER_AREA);
    cv::Mat image_mask;
    if (!mask.empty()) {
      cv::resize(mask, image_mask, gray.size(), 0, 0, cv::INTER_NEAREST);  // a mask for another size: scaled
    }
    FeatureKeypoints keypoints;
    FeatureDescriptors descriptors;
    ExtractSift(gray, image_mask, options.sift, &keypoints, &descriptors);
    if (downscale < 1.0) {
      // Back to full-resolution pixels (both with the top-left pixel's centre at 0.5).
      const float x_scale = float(color.cols) / gray.cols, y_scale = float(color.rows) / gray.rows;
      for (FeatureKeypoint& keypoint : keypoints) {
        keypoint.x *= x_scale;
        keypoint.y *= y_scale;
        keypoint.a11 *= x_scale;
        keypoint.a12 *= x_scale;
        keypoint.a21 *= y_scale;
        keypoint.a22 *= y_scale;
      }
    }
    {
      Database::Transaction transaction(&database);
      database.WriteKeypoints(image.image_id, keypoints);
      database.WriteDescriptors(image.image_id, descriptors);
      transaction.Commit();
    }
    std::lock_guard lock(mutex);
    ++summary.extracted;
    feature_sum += keypoints.size();
    progress.Advance();
  });
  progress.Finish();
  std::sort(summary.failed.begin(), summary.failed.end());
  summary.mean_features = summary.extracted ? feature_sum / summary.extracted : 0;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (summary.extracted + summary.already_done == 0) {
    throw InputError(folder.string() + ": none of the " + std::to_string(images.size()) + " images could be read");
  }
  return summary;
}

}  // namespace uwsfm
