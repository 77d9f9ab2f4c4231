#include "mapper/model_merging.h"

#include <algorithm>
#include <cmath>

#include "core/angles.h"
#include "geometry/triangulation.h"
#include "mapper/weak_areas.h"

namespace uwsfm {
namespace {

std::uint64_t ObservationKey(image_t image_id, point2D_t idx) { return (std::uint64_t{image_id} << 32) | idx; }

}  // namespace

std::vector<RelativePoseEdge> RelativeEdges(const std::vector<const Reconstruction*>& sub_models,
                                            int min_shared_points) {
  std::vector<RelativePoseEdge> edges;
  for (const Reconstruction* model : sub_models) {
    for (const auto& [pair, count] : SharedPointsPerPair(*model)) {
      if (count < min_shared_points) continue;
      const Rigid3d& cam1 = model->GetImage(pair.first).cam_from_world;
      const Rigid3d& cam2 = model->GetImage(pair.second).cam_from_world;
      edges.push_back({pair.first, pair.second, cam2 * cam1.Inverse(), count});
    }
  }
  return edges;
}

void TrackBuilder::Link(const TrackElement& a, const TrackElement& b) {
  const std::uint64_t root_a = Find(ObservationKey(a.image_id, a.point2D_idx));
  const std::uint64_t root_b = Find(ObservationKey(b.image_id, b.point2D_idx));
  // The smaller key as root: deterministic.
  if (root_a != root_b) parent_[std::max(root_a, root_b)] = std::min(root_a, root_b);
}

std::uint64_t TrackBuilder::Find(std::uint64_t key) {
  parent_.try_emplace(key, key);  // every observation seen is listed, roots too
  std::uint64_t root = key;
  for (auto it = parent_.find(root); it != parent_.end() && it->second != root; it = parent_.find(root)) root = it->second;
  while (key != root) {  // path compression
    const std::uint64_t next = parent_[key];
    parent_[key] = root;
    key = next;
  }
  return root;
}

std::vector<std::vector<TrackElement>> TrackBuilder::Tracks() {
  std::map<std::uint64_t, std::vector<TrackElement>> groups;
  std::vector<std::uint64_t> keys;
  for (const auto& [key, parent] : parent_) keys.push_back(key);
  for (const std::uint64_t key : keys) {
    groups[Find(key)].push_back({static_cast<image_t>(key >> 32), static_cast<point2D_t>(key & 0xffffffffu)});
  }
  std::vector<std::vector<TrackElement>> tracks;
  for (auto& [root, track] : groups) {
    std::sort(track.begin(), track.end(), [](const TrackElement& a, const TrackElement& b) {
      return std::tie(a.image_id, a.point2D_idx) < std::tie(b.image_id, b.point2D_idx);
    });
    std::vector<TrackElement> unique;
    for (std::size_t k = 0; k < track.size(); ++k) {
      const bool repeated = (k > 0 && track[k - 1].image_id == track[k].image_id) ||
                            (k + 1 < track.size() && track[k + 1].image_id == track[k].image_id);
      if (!repeated) unique.push_back(track[k]);
    }
    if (unique.size() >= 2) tracks.push_back(std::move(unique));
  }
  return tracks;
}

std::vector<std::vector<TrackElement>> SubModelTracks(const std::vector<const Reconstruction*>& sub_models) {
  TrackBuilder builder;
  for (const Reconstruction* model : sub_models) {
    for (const auto& [point_id, point] : model->Points3D()) {
      for (std::size_t k = 1; k < point.track.size(); ++k) builder.Link(point.track[0], point.track[k]);
    }
  }
  return builder.Tracks();
}

Reconstruction PosedImages(const std::vector<const Reconstruction*>& sub_models, const std::map<image_t, Rigid3d>& poses) {
  Reconstruction posed;
  for (const Reconstruction* model : sub_models) {
    for (const auto& [camera_id, camera] : model->Cameras()) {
      if (!posed.HasCamera(camera_id)) posed.AddCamera(camera);
    }
    for (const image_t image_id : model->RegisteredImageIds()) {
      if (posed.HasImage(image_id) || !poses.count(image_id)) continue;
      Image image = model->GetImage(image_id);
      for (Point2D& point2D : image.points2D) point2D.point3D_id = kInvalidPoint3DId;
      image.registered = false;
      image.cam_from_world = poses.at(image_id);
      posed.AddImage(std::move(image));
      posed.RegisterImage(image_id);
    }
  }
  return posed;
}

void TriangulateTracks(const std::vector<std::vector<TrackElement>>& tracks, const MergeOptions& options,
                       Reconstruction* model, TriangulationStats* stats) {
  TriangulationStats counted;
  for (const std::vector<TrackElement>& all : tracks) {
    // The observations in registered images whose keypoint has a bearing (a keypoint where the
    // lens model does not invert is left out, not the whole track).
    std::vector<TrackElement> track;
    std::vector<BearingObservation> observations;
    for (const TrackElement& element : all) {
      if (!model->HasImage(element.image_id) || !model->GetImage(element.image_id).registered) continue;
      const Image& image = model->GetImage(element.image_id);
      const auto ray = model->GetCamera(image.camera_id).RayFromImg(image.points2D[element.point2D_idx].xy);
      if (!ray || !ray->direction.allFinite()) continue;
      track.push_back(element);
      observations.push_back({image.cam_from_world, ray->direction, ray->origin});
    }
    if (track.size() >= 2) counted.observations += track.size();
    // Triangulate, drop what does not fit, and once more without it.
    for (int pass = 0; pass < 2 && track.size() >= 2; ++pass) {
      const auto xyz = TriangulatePoint(observations);
      if (!xyz || !xyz->allFinite()) {
        if (pass == 0) counted.unprojected += track.size();
        break;
      }
      std::vector<TrackElement> fitting;
      std::vector<BearingObservation> fitting_observations;
      std::vector<Eigen::Vector3d> centres;
      for (std::size_t k = 0; k < track.size(); ++k) {
        const Image& image = model->GetImage(track[k].image_id);
        const auto pixel = model->GetCamera(image.camera_id).ImgFromPoint(image.cam_from_world * *xyz);
        if (pass == 0) {
          if (IsInFront(observations[k], *xyz) && pixel) {
            counted.sum_error_px += (*pixel - image.points2D[track[k].point2D_idx].xy).norm();
          } else {
            ++counted.unprojected;
          }
        }
        if (!IsInFront(observations[k], *xyz) || !pixel ||
            (*pixel - image.points2D[track[k].point2D_idx].xy).norm() > options.max_reprojection_error_px) {
          continue;
        }
        fitting.push_back(track[k]);
        fitting_observations.push_back(observations[k]);
        centres.push_back(image.CentreInWorld());
      }
      if (fitting.size() == track.size()) {
        if (MaxTriangulationAngle(centres, *xyz) >= options.min_triangulation_angle_deg * kDegToRad) {
          model->AddPoint3D(*xyz, track);
          counted.kept += track.size();
        }
        break;
      }
      track = std::move(fitting);
      observations = std::move(fitting_observations);
    }
  }
  if (stats) *stats = counted;
}

Reconstruction MergeSubModels(const std::vector<const Reconstruction*>& sub_models,
                              const std::map<image_t, Rigid3d>& poses, const MergeOptions& options) {
  Reconstruction merged = PosedImages(sub_models, poses);
  TriangulateTracks(SubModelTracks(sub_models), options, &merged);
  return merged;
}

}  // namespace uwsfm
