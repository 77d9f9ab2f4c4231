#include "features/sift.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <opencv2/features2d.hpp>

#include "core/angles.h"

namespace uwsfm {
namespace {

// Rows of float descriptors -> COLMAP's uint8 (L2-normalized values x 512, saturated).
FeatureDescriptors ToUnsignedByte(const cv::Mat& descriptors, bool root_sift) {
  FeatureDescriptors result(descriptors.rows, descriptors.cols);
  for (int r = 0; r < descriptors.rows; ++r) {
    const float* row = descriptors.ptr<float>(r);
    std::vector<double> values(row, row + descriptors.cols);
    if (root_sift) {
      const double l1 = std::accumulate(values.begin(), values.end(), 0.0, [](double s, double v) { return s + std::abs(v); });
      for (double& v : values) v = std::sqrt(std::abs(v) / std::max(l1, 1e-12));
    } else {
      const double l2 = std::sqrt(std::inner_product(values.begin(), values.end(), values.begin(), 0.0));
      for (double& v : values) v /= std::max(l2, 1e-12);
    }
    for (int c = 0; c < descriptors.cols; ++c) {
      result(r, c) = static_cast<std::uint8_t>(std::min(255.0, std::round(512.0 * values[c])));
    }
  }
  return result;
}

// OpenCV's packed pyramid level (octave | layer << 8) for a keypoint of this size, from which
// its descriptor is computed: size / 2 = sigma * 2^(octave + layer / octave_layers). A keypoint
// rescaled for domain-size pooling must move to its new level (OpenCV 4.6 corrupts its buffers
// for a keypoint far smaller than its level), and stay within the octaves an image of this size
// has (OpenCV builds as many as the keypoints name).
int PyramidLevel(float size, const SiftOptions& options, cv::Size image_size) {
  const int max_octave =
      std::max(0, static_cast<int>(std::lround(std::log2(std::min(image_size.width, image_size.height)) - 2)) - 2);
  const double level = std::log2(size / (2.0 * options.sigma));
  int octave = static_cast<int>(std::floor(level));
  int layer = static_cast<int>(std::lround((level - octave) * options.octave_layers));
  if (layer < 1) {  // layer 0 of an octave is the top layer of the one below
    layer += options.octave_layers;
    --octave;
  }
  layer = std::clamp(layer, 1, options.octave_layers);
  if (octave > max_octave) {
    octave = max_octave;
    layer = options.octave_layers;
  }
  if (octave < -1) {  // the first octave is the doubled image
    octave = -1;
    layer = 1;
  }
  return (octave & 255) | (layer << 8);
}

// The smallest keypoint size the pyramid has: its first octave's first layer.
float MinDescriptorSize(const SiftOptions& options) {
  return static_cast<float>(2.0 * options.sigma * std::pow(2.0, -1.0 + 1.0 / options.octave_layers));
}

}  // namespace

std::vector<cv::KeyPoint> SelectSpreadKeypoints(const std::vector<cv::KeyPoint>& keypoints, int max_features,
                                                cv::Size image_size, int grid_cols, int grid_rows) {
  std::vector<int> order(keypoints.size());
  std::iota(order.begin(), order.end(), 0);
  // Strongest first; ties broken by position so the choice never depends on input order.
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (keypoints[a].response != keypoints[b].response) return keypoints[a].response > keypoints[b].response;
    if (keypoints[a].pt.y != keypoints[b].pt.y) return keypoints[a].pt.y < keypoints[b].pt.y;
    return keypoints[a].pt.x < keypoints[b].pt.x;
  });
  if (static_cast<int>(keypoints.size()) <= max_features) {
    std::vector<cv::KeyPoint> all;
    for (const int i : order) all.push_back(keypoints[i]);
    return all;
  }
  const int cells = grid_cols * grid_rows;
  const int quota = std::max(1, max_features / cells);
  std::vector<int> taken(cells, 0);
  std::vector<char> selected(keypoints.size(), 0);
  int count = 0;
  for (const int i : order) {  // first pass: each cell up to its quota
    const int cx = std::clamp(static_cast<int>(keypoints[i].pt.x * grid_cols / image_size.width), 0, grid_cols - 1);
    const int cy = std::clamp(static_cast<int>(keypoints[i].pt.y * grid_rows / image_size.height), 0, grid_rows - 1);
    if (taken[cy * grid_cols + cx] < quota && count < max_features) {
      ++taken[cy * grid_cols + cx];
      selected[i] = 1;
      ++count;
    }
  }
  for (const int i : order) {  // second pass: what is left, by strength
    if (count >= max_features) break;
    if (!selected[i]) {
      selected[i] = 1;
      ++count;
    }
  }
  std::vector<cv::KeyPoint> result;
  for (const int i : order) {
    if (selected[i]) result.push_back(keypoints[i]);
  }
  return result;
}

void ExtractSift(const cv::Mat& gray, const cv::Mat& mask, const SiftOptions& options, FeatureKeypoints* keypoints,
                 FeatureDescriptors* descriptors) {
  const cv::Ptr<cv::SIFT> sift =
      cv::SIFT::create(0, options.octave_layers, options.contrast_threshold, options.edge_threshold, options.sigma);
  std::vector<cv::KeyPoint> detected;
  sift->detect(gray, detected, mask);
  if (options.upright) {
    // One keypoint per location and scale, with orientation 0.
    for (cv::KeyPoint& keypoint : detected) keypoint.angle = 0;
    std::sort(detected.begin(), detected.end(), [](const cv::KeyPoint& a, const cv::KeyPoint& b) {
      return std::tie(a.pt.x, a.pt.y, a.size, b.response) < std::tie(b.pt.x, b.pt.y, b.size, a.response);
    });
    detected.erase(std::unique(detected.begin(), detected.end(),
                               [](const cv::KeyPoint& a, const cv::KeyPoint& b) {
                                 return a.pt == b.pt && a.size == b.size;
                               }),
                   detected.end());
  }
  std::vector<cv::KeyPoint> selected =
      SelectSpreadKeypoints(detected, options.max_features, gray.size(), options.grid_cols, options.grid_rows);

  cv::Mat pooled;
  if (options.domain_size_pooling && options.dsp_num_scales > 1) {
    // Average of the raw descriptors over domain sizes, then normalized as usual.
    for (int k = 0; k < options.dsp_num_scales; ++k) {
      const double scale = options.dsp_min_scale +
                           (options.dsp_max_scale - options.dsp_min_scale) * k / (options.dsp_num_scales - 1);
      std::vector<cv::KeyPoint> scaled = selected;
      for (cv::KeyPoint& keypoint : scaled) {
        keypoint.size = std::max(MinDescriptorSize(options), static_cast<float>(keypoint.size * scale));
        keypoint.octave = PyramidLevel(keypoint.size, options, gray.size());
      }
      cv::Mat descriptor;
      sift->compute(gray, scaled, descriptor);
      CV_Assert(scaled.size() == selected.size());
      if (pooled.empty()) {
        pooled = cv::Mat::zeros(descriptor.size(), CV_32F);
      }
      pooled += descriptor;
    }
  } else {
    sift->compute(gray, selected, pooled);
  }

  keypoints->clear();
  keypoints->reserve(selected.size());
  for (const cv::KeyPoint& keypoint : selected) {
    // OpenCV's size is the diameter, twice the sigma; its angle is in degrees.
    const float scale = keypoint.size / 2.0f, angle = keypoint.angle * static_cast<float>(kDegToRad);
    keypoints->push_back({keypoint.pt.x + 0.5f, keypoint.pt.y + 0.5f, scale * std::cos(angle), -scale * std::sin(angle),
                          scale * std::sin(angle), scale * std::cos(angle)});
  }
  *descriptors = pooled.empty() ? FeatureDescriptors(0, 128) : ToUnsignedByte(pooled, options.root_sift);
}

}  // namespace uwsfm
