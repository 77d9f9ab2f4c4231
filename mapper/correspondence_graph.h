#pragma once

#include <set>
#include <span>
#include <unordered_map>
#include <utility>
#include <vector>

#include "core/feature_types.h"
#include "core/reconstruction.h"

namespace uwsfm {

class Database;

// A verified pair with fewer inliers links no tracks: too few to trust that its geometry is right.
inline constexpr int kMinTrackPairInliers = 15;

// Every 2D point's verified matches: the keypoints of other images that a verified pair's
// two-view geometry keeps as its inliers. A mapper's tracks are chains of these. Stored flat and
// sorted, 12 bytes per match and direction, nothing per unmatched keypoint: a whole survey's fit.
class CorrespondenceGraph {
 public:
  // Adds a verified pair's inlier matches (both directions); then Finalize, once, before any lookup.
  void AddPair(image_t image_id1, image_t image_id2, const std::vector<FeatureMatch>& matches);
  void Finalize();

  // The keypoints matched to keypoint `idx` of `image_id`, by image (none where it has no match).
  std::span<const TrackElement> Matches(image_t image_id, point2D_t idx) const;
  // Keypoint `idx` has one match, whose only match it is: a feature seen in two images only.
  bool IsTwoViewObservation(image_t image_id, point2D_t idx) const;
  std::size_t NumMatches() const { return elements_.size() / 2; }

 private:
  // Until Finalize: each pair's images and its range of pending_matches_.
  struct PendingPair {
    image_t image_id1 = 0, image_id2 = 0;
    std::size_t begin = 0, end = 0;
  };
  std::vector<PendingPair> pending_pairs_;
  std::vector<FeatureMatch> pending_matches_;
  // Sorted by (from image, from keypoint, to): each image's range, its keypoints, their matches.
  std::unordered_map<image_t, std::pair<std::size_t, std::size_t>> ranges_;
  std::vector<point2D_t> from_idx_;
  std::vector<TrackElement> elements_;
};

// The verified pairs of the database between images of `images` (empty: all) with at least
// `min_inliers` inliers.
CorrespondenceGraph ReadCorrespondenceGraph(const Database& database, const std::set<image_t>& images, int min_inliers);

}  // namespace uwsfm
