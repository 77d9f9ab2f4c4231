#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <unordered_map>
#include <vector>

#include "core/reconstruction.h"
#include "mapper/weak_areas.h"
#include "pgo/pose_graph.h"

namespace uwsfm {

// Every image pair that shares at least min_shared_points 3D points in a sub-model, with the
// sub-model's relative pose: the relative edges of the pose graph (one per sub-model and pair).
// An image in no such pair keeps its pairs down to min_shared_points_alone. `shared`: each
// sub-model's SharedPointsPerPair.
std::vector<RelativePoseEdge> RelativeEdges(const std::vector<const Reconstruction*>& sub_models,
                                            const std::vector<const SharedPoints*>& shared, int min_shared_points,
                                            int min_shared_points_alone);

// Feature tracks as the connected components of linked observations (union-find on image and
// keypoint): from sub-models' tracks, or from verified matches.
class TrackBuilder {
 public:
  void Link(const TrackElement& a, const TrackElement& b);
  // Each track once, sorted, ordered by its smallest observation (deterministic); an image seen
  // at two keypoints of one track keeps neither (which of them is right is unknown).
  std::vector<std::vector<TrackElement>> Tracks();

 private:
  // Observations are numbered as first seen; the forest is over those numbers, each root its
  // tree's smallest observation.
  std::uint32_t Index(std::uint64_t key);
  std::uint32_t Find(std::uint32_t index);
  std::unordered_map<std::uint64_t, std::uint32_t> index_;
  std::vector<std::uint64_t> key_;
  std::vector<std::uint32_t> parent_;
};

// The tracks of all sub-models, merged through their shared observations.
std::vector<std::vector<TrackElement>> SubModelTracks(const std::vector<const Reconstruction*>& sub_models);

struct MergeOptions {
  double max_reprojection_error_px = 4.0;
  double min_triangulation_angle_deg = 1.5;
  int threads = 1;  // that triangulate the tracks (0: all hardware threads); the mappers set theirs
};

// A model of the images registered in any sub-model (cameras and keypoints from there) posed at
// `poses`, without points.
Reconstruction PosedImages(const std::vector<const Reconstruction*>& sub_models, const std::map<image_t, Rigid3d>& poses);

// Triangulates each track on bearings into `model`, whose images hold the poses: observations
// that do not fit (behind the camera, reprojecting worse than the threshold) leave their track,
// which is triangulated again without them; points with too little parallax are dropped.
// The tracks' observations (in registered images, with a bearing) before any was dropped, and
// their reprojection errors at each track's first triangulation from all of them: the error of
// triangulating every observation, which the threshold then cuts.
struct TriangulationStats {
  std::size_t observations = 0;   // in tracks of two or more
  std::size_t kept = 0;           // in the points added
  std::size_t unprojected = 0;    // behind a camera at the first triangulation, or none made
  double sum_error_px = 0;        // over the others
  double MeanErrorAllPx() const { return observations > unprojected ? sum_error_px / (observations - unprojected) : 0; }
  double DroppedFraction() const { return observations ? 1.0 - static_cast<double>(kept) / observations : 0; }
};
void TriangulateTracks(const std::vector<std::vector<TrackElement>>& tracks, const MergeOptions& options,
                       Reconstruction* model, TriangulationStats* stats = nullptr);

// One model from the sub-models: their images at `poses` (the pose graph's) and their tracks
// merged and re-triangulated there.
Reconstruction MergeSubModels(const std::vector<const Reconstruction*>& sub_models,
                              const std::map<image_t, Rigid3d>& poses, const MergeOptions& options);

}  // namespace uwsfm
