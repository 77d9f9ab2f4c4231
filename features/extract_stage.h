#pragma once

#include <string>
#include <vector>

#include "features/sift.h"
#include "io/workspace.h"

namespace uwsfm {

struct ExtractOptions {
  Workspace workspace;
  SiftOptions sift;
  bool use_normalized = false;  // read WS/normalized/ (uwsfm normalize) instead of WS/images/
  std::string mask_path;        // optional 8-bit image: features only where it is non-zero
  // Larger images are scaled down for detection (keypoints are given in full-resolution
  // pixels), as COLMAP does: SIFT on a 12-megapixel frame costs much and finds mostly noise.
  // px, the larger side. 0 (the default): chosen from the image and the feature budget, see
  // DetectionSize; -1: full resolution.
  int max_image_size = 0;
  // For the chosen size: the image area each of the max_features keypoints has (one per 18 x 18
  // px: a 4008x2672 frame is detected at 1,995 px for 8,192 features; 640x480 at full size),
  // so that the budget holds features of a few pixels' scale over the whole frame rather than
  // the finest, noisiest scales of a part of it; never more than max_chosen_size.
  double area_per_feature_px = 324;
  int max_chosen_size = 3200;
  bool overwrite = false;       // re-extract images that already have features
  int threads = 0;              // 0: all hardware threads
};

struct ExtractSummary {
  std::size_t num_images = 0;
  std::size_t extracted = 0;
  std::size_t already_done = 0;           // kept from an earlier run
  std::vector<std::string> failed;        // "name: why", skipped
  double mean_features = 0;
  double seconds = 0;
};

// The larger side at which an image of width x height is detected (at most its own).
int DetectionSize(int width, int height, const ExtractOptions& options);

// `uwsfm extract`: SIFT (or DSP-SIFT) features of every image of the workspace into the
// database, in parallel over images, one transaction per image so an interrupted run keeps
// what it finished and resumes there. Unreadable images and images whose size differs from
// their camera's are named in a warning and skipped; the run goes on.
ExtractSummary RunExtract(const ExtractOptions& options);

}  // namespace uwsfm
