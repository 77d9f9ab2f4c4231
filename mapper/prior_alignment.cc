#include "mapper/prior_alignment.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "core/median.h"
#include "geometry/alignment.h"

namespace uwsfm {
namespace {

// The mean of points and their covariance's eigen decomposition (ascending eigenvalues).
std::pair<Eigen::Vector3d, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>> Spread(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) scatter += (p - mean) * (p - mean).transpose();
  return {mean, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter / static_cast<double>(points.size()))};
}

}  // namespace

std::optional<Sim3d> WorldFromModelByPriorCentres(const Reconstruction& model, const std::map<image_t, PosePrior>& priors,
                                                  const PriorAlignmentOptions& options) {
  std::vector<Eigen::Vector3d> centres, prior_centres;
  std::vector<double> stds;
  Eigen::Vector3d image_down = Eigen::Vector3d::Zero();  // summed, in the model frame
  for (const image_t image_id : model.RegisteredImageIds()) {
    const auto prior = priors.find(image_id);
    if (prior == priors.end()) continue;
    const Image& image = model.GetImage(image_id);
    centres.push_back(image.CentreInWorld());
    prior_centres.push_back(prior->second.CentreInWorld());
    stds.push_back(std::sqrt(0.5 * (prior->second.covariance(3, 3) + prior->second.covariance(4, 4))));
    image_down += image.cam_from_world.rotation.conjugate() * Eigen::Vector3d::UnitY();
  }
  if (static_cast<int>(centres.size()) < std::max(3, options.min_images)) return std::nullopt;

  // The prior centres' spread along and across their main axis.
  const auto [mean, eigen] = Spread(prior_centres);
  // The fixes' noise adds its variance to the spread in every direction: without it.
  const double median_std = Median(stds);
  const double noise = median_std * median_std;
  const double along = std::sqrt(std::max(0.0, eigen.eigenvalues()[2] - noise));
  const double across = std::sqrt(std::max(0.0, eigen.eigenvalues()[1] - noise));
  // A uniform spread over a length L has std L / sqrt(12): the extent is about 3.5 std.
  if (!(std::sqrt(12.0) * along >= options.min_extent_stds * median_std)) return std::nullopt;

  const bool on_a_line = across < options.max_line_ratio * along;
  std::optional<Sim3d> world_from_model;
  if (!on_a_line) world_from_model = EstimateSim3d(centres, prior_centres);
  if (!world_from_model) {
    // On a line: the line onto the line (scale and a rotation taking the model's main axis to
    // the priors'), then the roll about it that best turns the image down to the world's down.
    const auto [model_mean, model_eigen] = Spread(centres);
    Eigen::Vector3d model_axis = model_eigen.eigenvectors().col(2);
    Eigen::Vector3d world_axis = eigen.eigenvectors().col(2);
    // Both axes pointing the same way along the sequence of images.
    double model_order = 0, world_order = 0;
    for (std::size_t k = 0; k < centres.size(); ++k) {
      model_order += (centres[k] - model_mean).dot(model_axis) * static_cast<double>(k);
      world_order += (prior_centres[k] - mean).dot(world_axis) * static_cast<double>(k);
    }
    if (model_order < 0) model_axis = -model_axis;
    if (world_order < 0) world_axis = -world_axis;
    // The scale by least squares of the positions along the axes.
    double uv = 0, uu = 0;
    for (std::size_t k = 0; k < centres.size(); ++k) {
      const double u = (centres[k] - model_mean).dot(model_axis);
      uv += u * (prior_centres[k] - mean).dot(world_axis);
      uu += u * u;
    }
    const double scale = uu > 0 ? uv / uu : 0;
    if (!(scale > 0)) return std::nullopt;
    const Eigen::Quaterniond onto_line = Eigen::Quaterniond::FromTwoVectors(model_axis, world_axis);
    const Eigen::Vector3d down = onto_line * image_down;
    const Eigen::Vector3d down_across = down - down.dot(world_axis) * world_axis;
    const Eigen::Vector3d world_down = -Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d world_down_across = world_down - world_down.dot(world_axis) * world_axis;
    double roll = 0;
    if (down_across.norm() > 1e-9 && world_down_across.norm() > 1e-9) {
      roll = std::atan2(world_axis.dot(down_across.cross(world_down_across)), down_across.dot(world_down_across));
    }
    const Eigen::Quaterniond rotation = Eigen::Quaterniond(Eigen::AngleAxisd(roll, world_axis)) * onto_line;
    world_from_model = Sim3d(scale, rotation, mean - scale * (rotation * model_mean));
  }
  return world_from_model;
}

void TransformReconstruction(const Sim3d& world_from_model, Reconstruction* model) {
  for (const image_t image_id : model->RegisteredImageIds()) {
    Image& image = model->GetImage(image_id);
    image.cam_from_world = TransformPose(world_from_model, image.cam_from_world);
  }
  std::vector<point3D_t> ids;
  for (const auto& [id, point] : model->Points3D()) ids.push_back(id);
  for (const point3D_t id : ids) {
    Point3D& point = model->GetPoint3D(id);
    point.xyz = world_from_model * point.xyz;
  }
}

}  // namespace uwsfm
