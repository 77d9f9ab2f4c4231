#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/rigid3.h"
#include "sim/terrain.h"

namespace uwsfm::sim {

// Image formation under water with a co-moving artificial light (after the models the paper's
// colour normalization inverts): per channel,
//   I = gain * vignetting * [ albedo * E_light * exp(-c * (d_light + d_camera)) + B * (1 - exp(-b * d_camera)) ]
// with E_light = cone(angle off the light axis) * max(0, n . l) / d_light^2, c the attenuation
// per metre (red strongest: the blue-green cast), b the backscatter coefficient (turbidity),
// then sensor noise, gamma and 8 bits.
struct AppearanceOptions {
  Eigen::Vector3d attenuation_per_m{0.30, 0.09, 0.11};  // R, G, B
  double backscatter_per_m = 0.02;                       // turbidity
  Eigen::Vector3d backscatter_rgb{0.05, 0.22, 0.25};
  Eigen::Vector3d light_in_camera_m{0.0, -0.6, 0.0};     // light beside the camera, camera frame
  double light_cone_half_angle_deg = 50.0;               // where the light falls off
  double light_cone_softness_deg = 15.0;
  double vignetting = 0.35;                              // relative darkening at the image corners
  double noise_dn = 1.5;                                 // sensor noise std, 8-bit digital numbers
  double exposure_altitude_m = 3.0;                      // the gain puts mid-grey at this altitude
  // Murky patches: extra backscatter in discs of the survey area, where little can be matched.
  double murky_patches_per_1000m2 = 0.0;
  double murky_patch_radius_m = 5.0;
  double murky_backscatter_per_m = 0.3;
};

// Renders one image. Each pixel's ray comes from the camera model and its port, so fisheye
// distortion and refraction are exact. Noise is a hash of (noise_seed, pixel), so an image is
// the same whatever the thread.
class Renderer {
 public:
  Renderer(const Terrain& terrain, const Camera& camera, const AppearanceOptions& options, std::uint64_t seed);
  // BGR 8-bit, as cv::imwrite expects.
  cv::Mat Render(const Rigid3d& cam_from_world, std::uint64_t noise_seed) const;

 private:
  double MurkyBackscatter(double x, double y) const;

  const Terrain& terrain_;
  Camera camera_;
  AppearanceOptions options_;
  std::uint64_t seed_;
  std::vector<Eigen::Vector3f> bearings_;  // per pixel, camera frame; NaN where invalid
  std::vector<Eigen::Vector3f> origins_;   // per pixel, on the port's glass; empty for a central camera
  std::vector<float> vignetting_;
  std::vector<double> gamma_;  // linear [0, 1] -> 8-bit encoded
  double gain_ = 1.0;
};

}  // namespace uwsfm::sim
