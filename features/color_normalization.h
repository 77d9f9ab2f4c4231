#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "io/workspace.h"

namespace uwsfm {

// Removes the lighting of artificially lit deep-sea images, after Köser et al. 2021 ("Robustly
// removing deep sea lighting effects for visual mapping of abyssal plains"): the seafloor is
// assumed to have one dominant colour, so at each pixel and channel the image sequence's median
// is the additive nuisance (backscatter) plus the multiplicative one (light cone x attenuation x
// vignetting) times that colour, and its spread (inter-quartile range) the multiplicative one
// times the albedo's spread. Each pixel is then mapped to
//   target_mean + target_std * (I - median) / spread,
// which removes both. The statistics are gathered in histograms on a coarse grid over the frame
// (the nuisances vary smoothly), optionally binned by altitude as the light pattern changes with
// it, so thousands of 12-megapixel images never sit in memory together.
struct NormalizeOptions {
  Workspace workspace;
  int grid_cols = 64;                // statistics cells across the frame (rows by the aspect ratio)
  int altitude_bins = 1;             // > 1: statistics per altitude bin (nav.csv's altitude), interpolated
  double target_mean = 128.0;        // 8-bit grey of the dominant colour after normalization
  double target_std = 40.0;          // and of one spread (IQR / 1.349)
  bool overwrite = false;            // rewrite images normalized by an earlier run
  // `uwsfm run` leaves out this stage where the priors are EXIF GPS fixes: such images were taken
  // in air, lit by the sun, and there the one-colour model fails (a uniform sky's tiny spread
  // multiplies its noise into features: on the lund street images, verified matches fell by a
  // third). false: normalize them too.
  bool skip_for_exif_gps = true;
  int threads = 0;
};

struct NormalizeSummary {
  std::size_t num_images = 0, written = 0, already_done = 0;
  std::vector<std::string> failed;   // "name: why", skipped
  int altitude_bins = 1;
  // Illumination non-uniformity: the coefficient of variation of the grey level over an 8 x 6
  // grid of blocks of the sequence's mean image (where the albedo averages out and the lighting
  // remains): 0 for perfectly even lighting.
  double uniformity_before = 0, uniformity_after = 0;
  double seconds = 0;
};

NormalizeSummary RunNormalize(const NormalizeOptions& options);

// The coefficient of variation of the block means (8 x 6 blocks) of a grey image.
double IlluminationNonUniformity(const cv::Mat& mean_image);

}  // namespace uwsfm
