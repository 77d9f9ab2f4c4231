#include "sim/terrain.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "core/angles.h"
#include "core/thread_pool.h"
#include "sim/noise.h"

namespace uwsfm::sim {
namespace {

// Scattered round features: the plane is cut into square cells, each holding one feature with
// the given probability, at a hashed position and with a hashed radius. Evaluating a point
// needs only the 3x3 cells around it, so albedo and height agree without storing the features.
struct Feature {
  double x, y, radius;
  std::uint64_t hash;
};

// The feature of cell (i, j), if it has one: presence, position and radius all from the 16-bit
// fields of one hash, since this runs for nine cells at every pixel.
std::optional<Feature> CellFeature(std::uint64_t seed, std::int64_t i, std::int64_t j, double cell_size,
                                   double probability, double min_radius, double max_radius) {
  const std::uint64_t h = Hash(seed, i, j);
  const auto field = [h](int k) { return ((h >> (16 * k)) & 0xffff) * (1.0 / 65536.0); };
  if (field(0) >= probability) return std::nullopt;
  return Feature{(i + field(1)) * cell_size, (j + field(2)) * cell_size,
                 min_radius + (max_radius - min_radius) * field(3), Hash(h)};
}

template <typename F>
void ForEachFeatureNear(double x, double y, double cell_size, double probability, double min_radius,
                        double max_radius, std::uint64_t seed, F&& visit) {
  const std::int64_t cx = static_cast<std::int64_t>(std::floor(x / cell_size));
  const std::int64_t cy = static_cast<std::int64_t>(std::floor(y / cell_size));
  for (std::int64_t j = cy - 1; j <= cy + 1; ++j) {
    for (std::int64_t i = cx - 1; i <= cx + 1; ++i) {
      const std::optional<Feature> feature = CellFeature(seed, i, j, cell_size, probability, min_radius, max_radius);
      if (!feature) continue;
      const double dx = x - feature->x, dy = y - feature->y;
      if (dx * dx + dy * dy < feature->radius * feature->radius) visit(*feature, std::sqrt(dx * dx + dy * dy));
    }
  }
}

// Features per square metre -> (cell size, probability), at most one feature per cell.
std::pair<double, double> CellsFor(double per_m2) {
  const double probability = 0.7;
  return {std::sqrt(probability / per_m2), probability};
}

constexpr double kBoulderMinRadius = 0.2, kBoulderMaxRadius = 0.7;
constexpr double kNoduleMinRadius = 0.02, kNoduleMaxRadius = 0.08;
constexpr double kBoulderHeightRatio = 0.6, kNoduleHeightRatio = 0.5;  // a dome's height over its radius

}  // namespace

Terrain::Terrain(const TerrainOptions& options, const Eigen::Vector2d& min_xy, const Eigen::Vector2d& max_xy,
                 double base_height_m, std::uint64_t seed, int threads)
    : options_(options), min_xy_(min_xy), max_xy_(max_xy), base_height_m_(base_height_m), seed_(seed) {
  const double resolution = options_.grid_resolution_m;
  cols_ = static_cast<int>(std::ceil((max_xy.x() - min_xy.x()) / resolution)) + 2;
  rows_ = static_cast<int>(std::ceil((max_xy.y() - min_xy.y()) / resolution)) + 2;
  heights_.resize(static_cast<std::size_t>(cols_) * rows_);
  ParallelFor(rows_, threads, [&](std::size_t row) {
    for (int col = 0; col < cols_; ++col) {
      heights_[row * cols_ + col] =
          static_cast<float>(ProceduralHeight(min_xy.x() + col * resolution, min_xy.y() + row * resolution));
    }
  });
  RasteriseBumps();
}

double Terrain::ProceduralHeight(double x, double y) const {
  double height = options_.relief_amplitude_m * FractalNoise(seed_ + 11, x, y, options_.relief_wavelength_m, 6, 0.45);
  const double azimuth = options_.slope_azimuth_deg * kDegToRad;
  height += std::tan(options_.slope_deg * kDegToRad) * (std::sin(azimuth) * x + std::cos(azimuth) * y);
  if (options_.ripple_amplitude_m > 0) {
    const double ripple_azimuth = options_.ripple_azimuth_deg * kDegToRad;
    const double along = std::sin(ripple_azimuth) * x + std::cos(ripple_azimuth) * y;
    // Ripple crests wander and fade, as they do on real sand.
    const double phase = 2 * std::numbers::pi * along / options_.ripple_wavelength_m +
                         2.0 * FractalNoise(seed_ + 12, x, y, 4.0, 2);
    const double strength = 0.6 + 0.4 * FractalNoise(seed_ + 13, x, y, 10.0, 2);
    height += options_.ripple_amplitude_m * strength * std::sin(phase);
  }
  return height;
}

namespace {

// Every feature of a kind whose cell lies within (or next to) the rectangle.
template <typename F>
void ForEachFeatureIn(const Eigen::Vector2d& min_xy, const Eigen::Vector2d& max_xy, double per_m2, double min_radius,
                      double max_radius, std::uint64_t seed, F&& visit) {
  if (per_m2 <= 0) return;
  const auto [cell_size, probability] = CellsFor(per_m2);
  const std::int64_t i0 = static_cast<std::int64_t>(std::floor(min_xy.x() / cell_size)) - 1;
  const std::int64_t i1 = static_cast<std::int64_t>(std::floor(max_xy.x() / cell_size)) + 1;
  const std::int64_t j0 = static_cast<std::int64_t>(std::floor(min_xy.y() / cell_size)) - 1;
  const std::int64_t j1 = static_cast<std::int64_t>(std::floor(max_xy.y() / cell_size)) + 1;
  for (std::int64_t j = j0; j <= j1; ++j) {
    for (std::int64_t i = i0; i <= i1; ++i) {
      if (const std::optional<Feature> feature = CellFeature(seed, i, j, cell_size, probability, min_radius, max_radius)) {
        visit(*feature);
      }
    }
  }
}

}  // namespace

void Terrain::RasteriseBumps() {
  const double resolution = options_.grid_resolution_m;
  // Domes of height ratio 0.6 (boulders) and 0.5 (nodules), added to the grid cells they cover.
  const auto rasterise = [&](const Feature& feature, double height_ratio) {
    const double fx = feature.x, fy = feature.y, radius = feature.radius;
    const int c0 = std::max(0, static_cast<int>((fx - radius - min_xy_.x()) / resolution));
    const int c1 = std::min(cols_ - 1, static_cast<int>((fx + radius - min_xy_.x()) / resolution) + 1);
    const int r0 = std::max(0, static_cast<int>((fy - radius - min_xy_.y()) / resolution));
    const int r1 = std::min(rows_ - 1, static_cast<int>((fy + radius - min_xy_.y()) / resolution) + 1);
    for (int r = r0; r <= r1; ++r) {
      for (int c = c0; c <= c1; ++c) {
        const double dx = min_xy_.x() + c * resolution - fx, dy = min_xy_.y() + r * resolution - fy;
        const double q = 1.0 - (dx * dx + dy * dy) / (radius * radius);
        if (q > 0) heights_[static_cast<std::size_t>(r) * cols_ + c] += static_cast<float>(height_ratio * radius * std::sqrt(q));
      }
    }
  };
  ForEachFeatureIn(min_xy_, max_xy_, options_.boulders_per_100m2 / 100.0, kBoulderMinRadius, kBoulderMaxRadius,
                   seed_ + 21, [&](const Feature& feature) { rasterise(feature, kBoulderHeightRatio); });
  ForEachFeatureIn(min_xy_, max_xy_, options_.nodules_per_m2, kNoduleMinRadius, kNoduleMaxRadius, seed_ + 22,
                   [&](const Feature& feature) { rasterise(feature, kNoduleHeightRatio); });
}

std::vector<Boulder> Terrain::Boulders() const {
  std::vector<Boulder> boulders;
  ForEachFeatureIn(min_xy_, max_xy_, options_.boulders_per_100m2 / 100.0, kBoulderMinRadius, kBoulderMaxRadius,
                   seed_ + 21, [&](const Feature& feature) {
                     if (feature.x < min_xy_.x() || feature.y < min_xy_.y() || feature.x > max_xy_.x() ||
                         feature.y > max_xy_.y()) {
                       return;
                     }
                     boulders.push_back({Eigen::Vector2d(feature.x, feature.y), feature.radius,
                                         kBoulderHeightRatio * feature.radius, Height(feature.x, feature.y)});
                   });
  return boulders;
}

double Terrain::Height(double x, double y) const {
  const double resolution = options_.grid_resolution_m;
  const double u = std::clamp((x - min_xy_.x()) / resolution, 0.0, cols_ - 1.001);
  const double v = std::clamp((y - min_xy_.y()) / resolution, 0.0, rows_ - 1.001);
  const int c = static_cast<int>(u), r = static_cast<int>(v);
  const double tu = u - c, tv = v - r;
  const float* row0 = &heights_[static_cast<std::size_t>(r) * cols_ + c];
  const float* row1 = row0 + cols_;
  const double top = row0[0] + tu * (row0[1] - row0[0]);
  const double bottom = row1[0] + tu * (row1[1] - row1[0]);
  return base_height_m_ + top + tv * (bottom - top);
}

Eigen::Vector3d Terrain::Normal(double x, double y) const {
  const double step = options_.grid_resolution_m;
  const double dzdx = (Height(x + step, y) - Height(x - step, y)) / (2 * step);
  const double dzdy = (Height(x, y + step) - Height(x, y - step)) / (2 * step);
  return Eigen::Vector3d(-dzdx, -dzdy, 1.0).normalized();
}

Eigen::Vector3f Terrain::Albedo(double x, double y) const {
  // Nearly featureless patches (mud, sea grass): where a slow noise field passes a threshold.
  double plain = 0.0;
  if (options_.featureless_fraction > 0) {
    const double field = FractalNoise(seed_ + 31, x, y, 18.0, 3);
    const double threshold = 0.55 - 1.1 * options_.featureless_fraction;  // field spans about [-0.55, 0.55]
    plain = std::clamp((field - threshold) / 0.08, 0.0, 1.0);
  }
  const double contrast = options_.texture_contrast * (1.0 - 0.93 * plain);
  const double mottling = FractalNoise(seed_ + 32, x, y, 1.5, 7, 0.62);
  const double grain = ValueNoise(seed_ + 33, x / 0.015, y / 0.015);
  Eigen::Vector3d albedo = options_.sediment_rgb * (1.0 + contrast * (0.85 * mottling + 0.25 * grain));
  // A greenish-brown tint varying over metres, as biofilm and sediment type change.
  albedo.y() *= 1.0 + 0.06 * FractalNoise(seed_ + 34, x, y, 6.0, 2);

  const double feature_strength = 1.0 - 0.9 * plain;
  if (options_.small_features_per_m2 > 0 && feature_strength > 0.05) {
    const auto [cell, probability] = CellsFor(options_.small_features_per_m2);
    ForEachFeatureNear(x, y, cell, probability, 0.008, 0.04, seed_ + 41, [&](const Feature& f, double r) {
      const double edge = std::clamp(4.0 * (1.0 - r / f.radius), 0.0, 1.0);  // soft border
      const double kind = HashToUnit(f.hash);
      double factor;
      if (kind < 0.45) {
        factor = 0.45 + 0.4 * HashToUnit(Hash(f.hash + 1));  // stone, darker
      } else if (kind < 0.75) {
        factor = r < 0.6 * f.radius ? 0.25 : 1.25;  // burrow: dark hole, lighter rim
      } else {
        factor = 1.5 + 0.4 * HashToUnit(Hash(f.hash + 2));  // shell fragment, bright
      }
      albedo *= 1.0 + feature_strength * edge * (factor - 1.0);
    });
  }
  if (options_.nodules_per_m2 > 0) {
    const auto [cell, probability] = CellsFor(options_.nodules_per_m2);
    ForEachFeatureNear(x, y, cell, probability, kNoduleMinRadius, kNoduleMaxRadius, seed_ + 22,
                       [&](const Feature&, double) { albedo = Eigen::Vector3d(0.10, 0.085, 0.07) * (1.0 + 0.3 * grain); });
  }
  if (options_.boulders_per_100m2 > 0) {
    const auto [cell, probability] = CellsFor(options_.boulders_per_100m2 / 100.0);
    ForEachFeatureNear(x, y, cell, probability, kBoulderMinRadius, kBoulderMaxRadius, seed_ + 21,
                       [&](const Feature&, double) {
                         albedo = Eigen::Vector3d(0.32, 0.31, 0.30) * (1.0 + 0.5 * FractalNoise(seed_ + 35, x, y, 0.3, 4));
                       });
  }
  return albedo.cwiseMax(0.01).cwiseMin(1.0).cast<float>();
}

bool Terrain::Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, Eigen::Vector3d* hit) const {
  if (direction.z() >= -1e-6) return false;
  // Fixed point of t = (z_origin - H(x(t), y(t))) / -d_z, damped once the first steps are done.
  double t = (origin.z() - Height(origin.x(), origin.y())) / -direction.z();
  for (int iteration = 0; iteration < 24; ++iteration) {
    const Eigen::Vector3d point = origin + t * direction;
    const double next = (origin.z() - Height(point.x(), point.y())) / -direction.z();
    const double step = (iteration < 4 ? 1.0 : 0.5) * (next - t);
    t += step;
    if (std::abs(step) < 1e-5) break;
  }
  if (t <= 0) return false;
  *hit = origin + t * direction;
  return true;
}

}  // namespace uwsfm::sim
