#include "mapper/model_merging.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "core/angles.h"
#include "core/thread_pool.h"
#include "geometry/triangulation.h"
#include "mapper/weak_areas.h"

namespace uwsfm {
namespace {

// An observation as one sortable key (image id, then keypoint), and back.
std::uint64_t ObservationKey(image_t image_id, point2D_t idx) { return (std::uint64_t{image_id} << 32) | idx; }
TrackElement ObservationOf(std::uint64_t key) {
  return {static_cast<image_t>(key >> 32), static_cast<point2D_t>(key & 0xffffffffu)};
}

}  // namespace

std::vector<RelativePoseEdge> RelativeEdges(const std::vector<const Reconstruction*>& sub_models,
                                            const std::vector<const SharedPoints*>& shared, int min_shared_points,
                                            int min_shared_points_alone) {
  std::vector<RelativePoseEdge> edges;
  const auto edge = [&](std::size_t k, const std::pair<image_t, image_t>& pair, int count) {
    const Rigid3d& cam1 = sub_models[k]->GetImage(pair.first).cam_from_world;
    const Rigid3d& cam2 = sub_models[k]->GetImage(pair.second).cam_from_world;
    edges.push_back({pair.first, pair.second, cam2 * cam1.Inverse(), count});
  };
  std::set<image_t> joined;
  for (std::size_t k = 0; k < sub_models.size(); ++k) {
    for (const auto& [pair, count] : *shared[k]) {
      if (count < min_shared_points) continue;
      edge(k, pair, count);
      joined.insert(pair.first);
      joined.insert(pair.second);
    }
  }
  // An image no pair joins keeps its weaker pairs: without an edge its pose stays the
  // sub-model's while its neighbours move, and its tracks no longer fit them at the merge.
  for (std::size_t k = 0; k < sub_models.size(); ++k) {
    for (const auto& [pair, count] : *shared[k]) {
      if (count >= min_shared_points || count < min_shared_points_alone) continue;
      if (!joined.count(pair.first) || !joined.count(pair.second)) edge(k, pair, count);
    }
  }
  return edges;
}

void TrackBuilder::Link(const TrackElement& a, const TrackElement& b) {
  const std::uint32_t root_a = Find(Index(ObservationKey(a.image_id, a.point2D_idx)));
  const std::uint32_t root_b = Find(Index(ObservationKey(b.image_id, b.point2D_idx)));
  if (root_a == root_b) return;
  // The smaller observation as root: deterministic.
  if (key_[root_a] < key_[root_b]) {
    parent_[root_b] = root_a;
  } else {
    parent_[root_a] = root_b;
  }
}

std::uint32_t TrackBuilder::Index(std::uint64_t key) {
  const auto [it, inserted] = index_.try_emplace(key, static_cast<std::uint32_t>(key_.size()));
  if (inserted) {
    key_.push_back(key);
    parent_.push_back(it->second);
  }
  return it->second;
}

std::uint32_t TrackBuilder::Find(std::uint32_t index) {
  std::uint32_t root = index;
  while (parent_[root] != root) root = parent_[root];
  while (parent_[index] != root) index = std::exchange(parent_[index], root);  // path compression
  return root;
}

std::vector<std::vector<TrackElement>> TrackBuilder::Tracks() {
  // (root, observation) sorted: each track's observations together and in order, the tracks
  // ordered by their roots, which are their smallest observations.
  std::vector<std::pair<std::uint64_t, std::uint64_t>> members;
  members.reserve(key_.size());
  for (std::uint32_t index = 0; index < key_.size(); ++index) members.emplace_back(key_[Find(index)], key_[index]);
  std::sort(members.begin(), members.end());
  std::vector<std::vector<TrackElement>> tracks;
  for (std::size_t begin = 0, end = 0; begin < members.size(); begin = end) {
    while (end < members.size() && members[end].first == members[begin].first) ++end;
    std::vector<TrackElement> unique;
    for (std::size_t k = begin; k < end; ++k) {
      const image_t image_id = ObservationOf(members[k].second).image_id;
      const bool repeated = (k > begin && ObservationOf(members[k - 1].second).image_id == image_id) ||
                            (k + 1 < end && ObservationOf(members[k + 1].second).image_id == image_id);
      if (!repeated) unique.push_back(ObservationOf(members[k].second));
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

namespace {

// One track triangulated at the model's poses: its point and the observations that fit it (no
// point where it was dropped), and its share of the statistics.
struct TriangulatedTrack {
  std::optional<Eigen::Vector3d> xyz;
  std::vector<TrackElement> track;
  TriangulationStats stats;
};

TriangulatedTrack TriangulateTrack(const std::vector<TrackElement>& all, const MergeOptions& options,
                                   const Reconstruction& model) {
  TriangulatedTrack result;
  TriangulationStats& counted = result.stats;
  // The observations in registered images whose keypoint has a bearing (a keypoint where the
  // lens model does not invert is left out, not the whole track).
  std::vector<TrackElement> track;
  std::vector<BearingObservation> observations;
  for (const TrackElement& element : all) {
    if (!model.HasImage(element.image_id) || !model.GetImage(element.image_id).registered) continue;
    const Image& image = model.GetImage(element.image_id);
    const auto ray = model.GetCamera(image.camera_id).RayFromImg(image.points2D[element.point2D_idx].xy);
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
      const Image& image = model.GetImage(track[k].image_id);
      const auto pixel = model.GetCamera(image.camera_id).ImgFromPoint(image.cam_from_world * *xyz);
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
        result.xyz = *xyz;
        result.track = std::move(track);
        counted.kept += result.track.size();
      }
      break;
    }
    track = std::move(fitting);
    observations = std::move(fitting_observations);
  }
  return result;
}

}  // namespace

void TriangulateTracks(const std::vector<std::vector<TrackElement>>& tracks, const MergeOptions& options,
                       Reconstruction* model, TriangulationStats* stats) {
  // The tracks are independent: triangulated concurrently in blocks, added in their order (the
  // points' ids do not depend on the thread count).
  std::vector<TriangulatedTrack> triangulated(tracks.size());
  constexpr std::size_t kBlock = 512;
  ParallelFor((tracks.size() + kBlock - 1) / kBlock, options.threads, [&](std::size_t block) {
    for (std::size_t k = block * kBlock; k < std::min(tracks.size(), (block + 1) * kBlock); ++k) {
      triangulated[k] = TriangulateTrack(tracks[k], options, *model);
    }
  });
  TriangulationStats counted;
  for (TriangulatedTrack& result : triangulated) {
    counted.observations += result.stats.observations;
    counted.kept += result.stats.kept;
    counted.unprojected += result.stats.unprojected;
    counted.sum_error_px += result.stats.sum_error_px;
    if (result.xyz) model->AddPoint3D(*result.xyz, std::move(result.track));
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
