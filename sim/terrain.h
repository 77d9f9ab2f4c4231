#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace uwsfm::sim {

struct TerrainOptions {
  double relief_amplitude_m = 0.25;   // fractal relief, peak amplitude
  double relief_wavelength_m = 12.0;  // largest relief octave
  double slope_deg = 1.5;             // a regional slope...
  double slope_azimuth_deg = 30.0;    // ...rising towards this heading (clockwise from north)
  double ripple_amplitude_m = 0.0;    // sand ripples
  double ripple_wavelength_m = 0.7;
  double ripple_azimuth_deg = 70.0;
  double boulders_per_100m2 = 1.0;    // boulders of 0.2-0.7 m radius
  double nodules_per_m2 = 0.0;        // manganese-nodule-like stones of 2-8 cm radius
  // Texture of the sediment: contrast of the multi-scale albedo, density of small features
  // (stones, burrows, shells), and the fraction of the floor that is nearly featureless
  // (fine mud or sea grass).
  double texture_contrast = 0.6;
  double small_features_per_m2 = 40.0;
  double featureless_fraction = 0.0;
  Eigen::Vector3d sediment_rgb{0.55, 0.50, 0.42};  // linear reflectance
  double grid_resolution_m = 0.02;                  // height-field sampling
};

// A boulder as the terrain has it: a dome of `height` over the relief about its centre, its top
// at world z `top_z`.
struct Boulder {
  Eigen::Vector2d centre;
  double radius = 0, height = 0, top_z = 0;
};

// A seafloor: a height field with boulders and nodules rasterised into it, and a procedural
// albedo, over a rectangle of the local ENU frame. Heights are relative to `base_height_m`
// (the world z of the mean seafloor, i.e. minus its depth).
class Terrain {
 public:
  // Its grid is sampled on `threads` threads (0: all); the same terrain whatever the count.
  Terrain(const TerrainOptions& options, const Eigen::Vector2d& min_xy, const Eigen::Vector2d& max_xy,
          double base_height_m, std::uint64_t seed, int threads = 0);

  // World z of the seafloor at (x, y); bilinear in the grid, clamped at its border.
  double Height(double x, double y) const;
  // Upward unit normal, from the height gradient.
  Eigen::Vector3d Normal(double x, double y) const;
  // Linear RGB reflectance in [0, 1].
  Eigen::Vector3f Albedo(double x, double y) const;

  // A point of the seafloor seen along a ray (origin above the floor), by fixed-point iteration
  // on the height field; false where the ray does not reach it.
  bool Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, Eigen::Vector3d* hit) const;

  // The boulders whose centres lie on the terrain.
  std::vector<Boulder> Boulders() const;

  // The height grid: samples every GridResolution() m from MinXY (x along a row, rows along
  // y), relative to BaseHeight.
  int GridCols() const { return cols_; }
  int GridRows() const { return rows_; }
  double GridResolution() const { return options_.grid_resolution_m; }
  const std::vector<float>& GridHeights() const { return heights_; }

  const Eigen::Vector2d& MinXY() const { return min_xy_; }
  const Eigen::Vector2d& MaxXY() const { return max_xy_; }
  double BaseHeight() const { return base_height_m_; }

 private:
  double ProceduralHeight(double x, double y) const;
  void RasteriseBumps();

  TerrainOptions options_;
  Eigen::Vector2d min_xy_, max_xy_;
  double base_height_m_;
  std::uint64_t seed_;
  int cols_ = 0, rows_ = 0;
  std::vector<float> heights_;  // row-major, relative to base_height_m_
};

}  // namespace uwsfm::sim
