#include "mapper/late_registration.h"

#include <algorithm>
#include <cmath>

#include <spdlog/spdlog.h>

namespace uwsfm {

std::vector<image_t> RegisterImagesAgain(const CorrespondenceGraph& graph, const std::map<image_t, PosePrior>& priors,
                                         const LateRegistrationOptions& options, Reconstruction* model) {
  std::vector<image_t> posed;
  for (const image_t image_id : model->RegisteredImageIds()) {
    const Image& image = model->GetImage(image_id);
    if (static_cast<int>(image.NumPoints3D()) >= options.below_observations) continue;
    const Camera& camera = model->GetCamera(image.camera_id);
    // Each keypoint without a point, matched to a keypoint with one.
    std::vector<std::pair<point2D_t, point3D_t>> matches;
    std::vector<Ray3d> rays;
    std::vector<Eigen::Vector3d> points;
    for (point2D_t idx = 0; idx < image.points2D.size(); ++idx) {
      if (image.points2D[idx].HasPoint3D()) continue;
      const auto ray = camera.RayFromImg(image.points2D[idx].xy);
      if (!ray || !ray->direction.allFinite()) continue;
      for (const auto& [other, other_idx] : graph.Matches(image_id, idx)) {
        if (!model->HasImage(other) || !model->GetImage(other).registered) continue;
        const Point2D& other_point = model->GetImage(other).points2D[other_idx];
        if (!other_point.HasPoint3D()) continue;
        matches.push_back({idx, other_point.point3D_id});
        rays.push_back(*ray);
        points.push_back(model->GetPoint3D(other_point.point3D_id).xyz);
        break;
      }
    }
    const auto prior = priors.find(image_id);
    AbsolutePoseOptions pose_options = options.absolute_pose;
    if (prior != priors.end()) pose_options.min_inliers = std::min(pose_options.min_inliers, options.min_inliers_with_prior);
    pose_options.max_error_rad = camera.AngleOfPixels(options.max_error_px);
    if (static_cast<int>(matches.size()) < pose_options.min_inliers) {
      spdlog::debug("late registration: image {} ({} observations): {} matches to the model's points", image_id,
                    image.NumPoints3D(), matches.size());
      continue;
    }
    const auto pose = EstimateAbsolutePoseFromRays(rays, points, pose_options);
    if (!pose) {
      spdlog::debug("late registration: image {}: no pose from {} matches", image_id, matches.size());
      continue;
    }
    if (static_cast<int>(pose->inliers.size()) < options.absolute_pose.min_inliers &&
        !AgreesWithPrior(pose->cam_from_world, prior->second, options.prior_agreement_stds)) {
      spdlog::debug("late registration: image {}: {} of {} matches, away from its prior", image_id,
                    pose->inliers.size(), matches.size());
      continue;  // too few inliers to stand alone, and the prior does not vouch for them
    }
    model->GetImage(image_id).cam_from_world = pose->cam_from_world;
    for (const int k : pose->inliers) {
      const auto [idx, point3D_id] = matches[k];
      const auto& track = model->GetPoint3D(point3D_id).track;
      if (std::none_of(track.begin(), track.end(), [&](const TrackElement& e) { return e.image_id == image_id; })) {
        model->AddObservation(point3D_id, {image_id, idx});
      }
    }
    posed.push_back(image_id);
  }
  return posed;
}

}  // namespace uwsfm
