#include "mapper/model_merging.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "geometry/triangulation.h"

namespace uwsfm {
namespace {

std::uint64_t ObservationKey(image_t image_id, point2D_t idx) { return (std::uint64_t{image_id} << 32) | idx; }

class UnionFind {
 public:
  std::uint64_t Find(std::uint64_t x) {
    std::uint64_t root = x;
    for (auto it = parent_.find(root); it != parent_.end() && it->second != root; it = parent_.find(root)) {
      root = it->second;
    }
    while (x != root) {  // path compression
      const std::uint64_t next = parent_[x];
      parent_[x] = root;
      x = next;
    }
    return root;
  }
  void Union(std::uint64_t a, std::uint64_t b) {
    a = Find(a);
    b = Find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);  // the smaller key as root: deterministic
  }

 private:
  std::unordered_map<std::uint64_t, std::uint64_t> parent_;
};

}  // namespace

std::vector<RelativePoseEdge> RelativeEdges(const std::vector<const Reconstruction*>& sub_models,
                                            int min_shared_points) {
  std::vector<RelativePoseEdge> edges;
  for (const Reconstruction* model : sub_models) {
    std::map<std::pair<image_t, image_t>, int> shared;
    for (const auto& [point_id, point] : model->Points3D()) {
      std::vector<image_t> seen;
      for (const TrackElement& element : point.track) seen.push_back(element.image_id);
      std::sort(seen.begin(), seen.end());
      seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
      for (std::size_t a = 0; a < seen.size(); ++a) {
        for (std::size_t b = a + 1; b < seen.size(); ++b) ++shared[{seen[a], seen[b]}];
      }
    }
    for (const auto& [pair, count] : shared) {
      if (count < min_shared_points) continue;
      const Rigid3d& cam1 = model->GetImage(pair.first).cam_from_world;
      const Rigid3d& cam2 = model->GetImage(pair.second).cam_from_world;
      edges.push_back({pair.first, pair.second, cam2 * cam1.Inverse(), count});
    }
  }
  return edges;
}

Reconstruction MergeSubModels(const std::vector<const Reconstruction*>& sub_models,
                              const std::map<image_t, Rigid3d>& poses, const MergeOptions& options) {
  Reconstruction merged;
  UnionFind tracks;
  for (const Reconstruction* model : sub_models) {
    for (const auto& [camera_id, camera] : model->Cameras()) {
      if (!merged.HasCamera(camera_id)) merged.AddCamera(camera);
    }
    for (const image_t image_id : model->RegisteredImageIds()) {
      if (merged.HasImage(image_id) || !poses.count(image_id)) continue;
      Image image = model->GetImage(image_id);
      for (Point2D& point2D : image.points2D) point2D.point3D_id = kInvalidPoint3DId;
      image.registered = false;
      image.cam_from_world = poses.at(image_id);
      merged.AddImage(std::move(image));
      merged.RegisterImage(image_id);
    }
    for (const auto& [point_id, point] : model->Points3D()) {
      for (std::size_t k = 1; k < point.track.size(); ++k) {
        tracks.Union(ObservationKey(point.track[0].image_id, point.track[0].point2D_idx),
                     ObservationKey(point.track[k].image_id, point.track[k].point2D_idx));
      }
    }
  }
  // Gather each merged track once (ordered by its root: deterministic), one keypoint per image.
  std::map<std::uint64_t, std::vector<TrackElement>> merged_tracks;
  for (const Reconstruction* model : sub_models) {
    for (const auto& [point_id, point] : model->Points3D()) {
      for (const TrackElement& element : point.track) {
        if (!merged.HasImage(element.image_id)) continue;
        merged_tracks[tracks.Find(ObservationKey(element.image_id, element.point2D_idx))].push_back(element);
      }
    }
  }
  for (auto& [root, track] : merged_tracks) {
    std::sort(track.begin(), track.end(), [](const TrackElement& a, const TrackElement& b) {
      return std::tie(a.image_id, a.point2D_idx) < std::tie(b.image_id, b.point2D_idx);
    });
    track.erase(std::unique(track.begin(), track.end()), track.end());
    // An image seen at two keypoints in one track: keep neither (which is right is unknown).
    std::vector<TrackElement> unique;
    for (std::size_t k = 0; k < track.size(); ++k) {
      const bool repeated = (k > 0 && track[k - 1].image_id == track[k].image_id) ||
                            (k + 1 < track.size() && track[k + 1].image_id == track[k].image_id);
      if (!repeated) unique.push_back(track[k]);
    }
    // Triangulate, drop what does not fit, and once more without it.
    for (int pass = 0; pass < 2 && unique.size() >= 2; ++pass) {
      std::vector<BearingObservation> observations;
      for (const TrackElement& element : unique) {
        const Image& image = merged.GetImage(element.image_id);
        const auto bearing = merged.GetCamera(image.camera_id).CamFromImg(image.points2D[element.point2D_idx].xy);
        observations.push_back({image.cam_from_world, bearing.value_or(Eigen::Vector3d::Constant(NAN))});
      }
      const auto xyz = TriangulatePoint(observations);
      if (!xyz || !xyz->allFinite()) break;
      std::vector<TrackElement> fitting;
      std::vector<Eigen::Vector3d> centres;
      for (std::size_t k = 0; k < unique.size(); ++k) {
        const Image& image = merged.GetImage(unique[k].image_id);
        const Camera& camera = merged.GetCamera(image.camera_id);
        const auto pixel = camera.ImgFromCam(image.cam_from_world * *xyz);
        if (!observations[k].bearing.allFinite() || !IsInFront(observations[k], *xyz) || !pixel ||
            (*pixel - image.points2D[unique[k].point2D_idx].xy).norm() > options.max_reprojection_error_px) {
          continue;
        }
        fitting.push_back(unique[k]);
        centres.push_back(image.CentreInWorld());
      }
      if (fitting.size() == unique.size()) {
        if (MaxTriangulationAngle(centres, *xyz) >= options.min_triangulation_angle_deg * M_PI / 180.0) {
          merged.AddPoint3D(*xyz, unique);
        }
        break;
      }
      unique = std::move(fitting);
    }
  }
  return merged;
}

}  // namespace uwsfm
