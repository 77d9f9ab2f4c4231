#pragma once

#include <opencv2/core.hpp>

#include "core/feature_types.h"

namespace uwsfm {

struct SiftOptions {
  int max_features = 8192;          // strongest kept, spread over the image
  int octave_layers = 3;
  // OpenCV's contrast threshold (default there 0.04): hazy, unevenly lit underwater images need
  // far less to find features at all.
  double contrast_threshold = 0.02;
  double edge_threshold = 10.0;
  double sigma = 1.6;
  bool upright = false;             // one orientation, 0: for a level downward camera
  bool root_sift = true;            // L1 normalization + square root (Arandjelovic & Zisserman)
  // DSP-SIFT: the descriptor pooled over domain sizes (Dong & Soatto), COLMAP's defaults.
  bool domain_size_pooling = false;
  double dsp_min_scale = 1.0 / 6.0;
  double dsp_max_scale = 3.0;
  int dsp_num_scales = 10;
  int grid_cols = 8, grid_rows = 6;  // the spread: each cell keeps its share of the strongest
};

// SIFT features of an 8-bit grey image (an optional 8-bit mask: non-zero where features may
// be). Keypoints follow COLMAP's conventions: the top-left pixel's centre at (0.5, 0.5) and the
// affine shape scale * R(orientation), scale the Gaussian sigma. Descriptors are uint8 as
// COLMAP stores them (normalized values x 512, saturated).
void ExtractSift(const cv::Mat& gray, const cv::Mat& mask, const SiftOptions& options, FeatureKeypoints* keypoints,
                 FeatureDescriptors* descriptors);

// The strongest `max_features` keypoints, distributed over a grid of cells so that a bright,
// textured corner does not take them all: each cell keeps the same share, what a cell cannot
// use goes to the others by strength. Keeps the order by response.
std::vector<cv::KeyPoint> SelectSpreadKeypoints(const std::vector<cv::KeyPoint>& keypoints, int max_features,
                                                cv::Size image_size, int grid_cols, int grid_rows);

}  // namespace uwsfm
