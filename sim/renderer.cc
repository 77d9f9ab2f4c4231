#include "sim/renderer.h"

#include <algorithm>
#include <cmath>

#include "core/angles.h"
#include "sim/noise.h"

namespace uwsfm::sim {
namespace {

double SmoothStep(double edge0, double edge1, double x) {
  const double t = std::clamp((x - edge0) / (edge1 - edge0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

}  // namespace

Renderer::Renderer(const Terrain& terrain, const Camera& camera, const AppearanceOptions& options, std::uint64_t seed)
    : terrain_(terrain), camera_(camera), options_(options), seed_(seed) {
  const int width = camera.width, height = camera.height;
  bearings_.resize(static_cast<std::size_t>(width) * height);
  vignetting_.resize(bearings_.size());
  const Eigen::Vector2d centre = camera.PrincipalPoint();
  const double corner = centre.norm();
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const Eigen::Vector2d pixel(x + 0.5, y + 0.5);
      const auto ray = camera.RayFromImg(pixel);
      bearings_[y * width + x] = ray ? Eigen::Vector3f(ray->direction.cast<float>()) : Eigen::Vector3f::Constant(NAN);
      if (camera.housing.IsRefractive()) {
        if (origins_.empty()) origins_.resize(bearings_.size());
        origins_[y * width + x] = ray ? Eigen::Vector3f(ray->origin.cast<float>()) : Eigen::Vector3f::Zero();
      }
      const double r = (pixel - centre).norm() / corner;
      vignetting_[y * width + x] = static_cast<float>(1.0 - options.vignetting * r * r);
    }
  }
  // sRGB-like gamma 1/2.2 in 8-bit units, tabulated finely enough that no level is skipped.
  gamma_.resize(8192);
  for (std::size_t i = 0; i < gamma_.size(); ++i) gamma_[i] = 255.0 * std::pow(i / double(gamma_.size() - 1), 1.0 / 2.2);
  // Exposure: an albedo of 0.5 straight below at the nominal altitude maps to 0.45 (before gamma).
  const double d = options.exposure_altitude_m;
  const Eigen::Vector3d transmitted = (-options.attenuation_per_m * 2 * d).array().exp();
  gain_ = 0.45 / (0.5 * transmitted.mean() / (d * d));
}

double Renderer::MurkyBackscatter(double x, double y) const {
  if (options_.murky_patches_per_1000m2 <= 0) return 0.0;
  const double cell = std::sqrt(1000.0 / options_.murky_patches_per_1000m2);
  const std::int64_t cx = static_cast<std::int64_t>(std::floor(x / cell));
  const std::int64_t cy = static_cast<std::int64_t>(std::floor(y / cell));
  double extra = 0;
  for (std::int64_t j = cy - 1; j <= cy + 1; ++j) {
    for (std::int64_t i = cx - 1; i <= cx + 1; ++i) {
      const std::uint64_t h = Hash(seed_ + 77, i, j);
      const double px = (i + HashToUnit(Hash(h + 1))) * cell, py = (j + HashToUnit(Hash(h + 2))) * cell;
      const double r = std::hypot(x - px, y - py) / options_.murky_patch_radius_m;
      extra = std::max(extra, options_.murky_backscatter_per_m * (1.0 - SmoothStep(0.5, 1.0, r)));
    }
  }
  return extra;
}

cv::Mat Renderer::Render(const Rigid3d& cam_from_world, std::uint64_t noise_seed) const {
  const int width = camera_.width, height = camera_.height;
  cv::Mat image(height, width, CV_8UC3);
  const Rigid3d world_from_cam = cam_from_world.Inverse();
  const Eigen::Matrix3d world_from_cam_rotation = world_from_cam.rotation.toRotationMatrix();
  const Eigen::Vector3d origin = world_from_cam.translation;
  const Eigen::Vector3d light = world_from_cam * options_.light_in_camera_m;
  const Eigen::Vector3d light_axis = world_from_cam_rotation.col(2);  // the light points along the optical axis
  const double cone = options_.light_cone_half_angle_deg * kDegToRad;
  const double softness = options_.light_cone_softness_deg * kDegToRad;
  // Turbidity of the water column: constant over one image (evaluated below the camera).
  const double backscatter = options_.backscatter_per_m + MurkyBackscatter(origin.x(), origin.y());
  const Eigen::Array3d veil = options_.backscatter_rgb.array();

  for (int y = 0; y < height; ++y) {
    auto* row = image.ptr<cv::Vec3b>(y);
    for (int x = 0; x < width; ++x) {
      const std::size_t index = static_cast<std::size_t>(y) * width + x;
      Eigen::Array3d value = Eigen::Array3d::Zero();
      const Eigen::Vector3f& bearing = bearings_[index];
      Eigen::Vector3d hit;
      double camera_distance = 30.0;  // a ray that meets no floor sees only the veil of 30 m of water
      const Eigen::Vector3d ray_origin =
          origins_.empty() ? origin : origin + world_from_cam_rotation * origins_[index].cast<double>();
      if (std::isfinite(bearing.x()) &&
          terrain_.Intersect(ray_origin, world_from_cam_rotation * bearing.cast<double>(), &hit)) {
        camera_distance = (hit - ray_origin).norm();
        const Eigen::Vector3d to_light = light - hit;
        const double light_distance = to_light.norm();
        const Eigen::Vector3d l = to_light / light_distance;
        const double off_axis = std::acos(std::clamp(-l.dot(light_axis), -1.0, 1.0));
        const double cone_factor = 1.0 - SmoothStep(cone - softness, cone + softness, off_axis);
        const double lambert = std::max(0.0, terrain_.Normal(hit.x(), hit.y()).dot(l));
        const Eigen::Array3d transmission =
            (-options_.attenuation_per_m.array() * (light_distance + camera_distance)).exp();
        const Eigen::Array3d albedo = terrain_.Albedo(hit.x(), hit.y()).cast<double>().array();
        value = albedo * transmission * (cone_factor * lambert / (light_distance * light_distance));
      }
      value += veil * (1.0 - std::exp(-backscatter * camera_distance)) * (1.0 / (options_.exposure_altitude_m * options_.exposure_altitude_m));
      value *= gain_ * vignetting_[index];
      const std::uint64_t pixel_hash = Hash(noise_seed, static_cast<std::int64_t>(index), 0);
      for (int c = 0; c < 3; ++c) {
        const double noise = options_.noise_dn * HashToApproxNormal(Hash(pixel_hash + c));
        const double level = std::clamp(value[c], 0.0, 1.0) * (gamma_.size() - 1);
        const double encoded = gamma_[static_cast<std::size_t>(level + 0.5)] + noise;
        row[x][2 - c] = static_cast<std::uint8_t>(std::clamp(std::lround(encoded), 0L, 255L));
      }
    }
  }
  return image;
}

}  // namespace uwsfm::sim
