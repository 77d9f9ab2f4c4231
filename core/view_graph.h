#pragma once

#include <map>
#include <set>
#include <vector>

#include "core/types.h"

namespace uwsfm {

// An edge of the view graph: two images, their descriptor matches and the matches that
// survived geometric verification (the edge weight for clustering).
struct ImagePair {
  image_t image_id1 = 0;  // the smaller id
  image_t image_id2 = 0;
  int num_matches = 0;
  int num_inliers = 0;
};

class ViewGraph {
 public:
  // Adds or replaces the edge between two images (any order).
  void AddPair(image_t image_id1, image_t image_id2, int num_matches, int num_inliers);
  const ImagePair* FindPair(image_t image_id1, image_t image_id2) const;
  const std::map<pair_t, ImagePair>& Pairs() const { return pairs_; }
  std::size_t NumPairs() const { return pairs_.size(); }

  // The pairs of at least min_inliers verified matches whose two images are both in `images`
  // (every such pair where it is empty), by pair id: a cluster's pairs without a pass over the
  // survey's.
  std::vector<ImagePair> PairsWithin(const std::set<image_t>& images, int min_inliers) const;
  // Images linked to image_id by at least min_inliers verified matches, by ascending id.
  std::vector<image_t> Neighbours(image_t image_id, int min_inliers = 1) const;
  // Groups of images connected through edges of at least min_inliers; each group sorted,
  // groups by decreasing size. Images without such an edge are not listed.
  std::vector<std::vector<image_t>> ConnectedComponents(int min_inliers = 1) const;

 private:
  std::map<pair_t, ImagePair> pairs_;
  std::map<image_t, std::vector<image_t>> adjacency_;
};

}  // namespace uwsfm
