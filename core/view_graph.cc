#include "core/view_graph.h"

#include <algorithm>
#include <set>

namespace uwsfm {

void ViewGraph::AddPair(image_t image_id1, image_t image_id2, int num_matches, int num_inliers) {
  if (image_id1 > image_id2) std::swap(image_id1, image_id2);
  const auto [it, inserted] =
      pairs_.insert_or_assign(PairId(image_id1, image_id2),
                              ImagePair{image_id1, image_id2, num_matches, num_inliers});
  if (inserted) {
    adjacency_[image_id1].push_back(image_id2);
    adjacency_[image_id2].push_back(image_id1);
  }
}

const ImagePair* ViewGraph::FindPair(image_t image_id1, image_t image_id2) const {
  const auto it = pairs_.find(PairId(image_id1, image_id2));
  return it == pairs_.end() ? nullptr : &it->second;
}

std::vector<ImagePair> ViewGraph::PairsWithin(const std::set<image_t>& images, int min_inliers) const {
  std::vector<ImagePair> within;
  const auto keep = [&](const ImagePair& pair) {
    if (pair.num_inliers >= min_inliers) within.push_back(pair);
  };
  if (images.empty()) {
    for (const auto& [pair_id, pair] : pairs_) keep(pair);
    return within;
  }
  for (const image_t image_id : images) {
    const auto it = adjacency_.find(image_id);
    if (it == adjacency_.end()) continue;
    for (const image_t other : it->second) {
      if (other > image_id && images.count(other)) keep(*FindPair(image_id, other));
    }
  }
  std::sort(within.begin(), within.end(), [](const ImagePair& a, const ImagePair& b) {
    return PairId(a.image_id1, a.image_id2) < PairId(b.image_id1, b.image_id2);
  });
  return within;
}

std::vector<image_t> ViewGraph::Neighbours(image_t image_id, int min_inliers) const {
  std::vector<image_t> neighbours;
  const auto it = adjacency_.find(image_id);
  if (it == adjacency_.end()) return neighbours;
  for (const image_t other : it->second) {
    if (FindPair(image_id, other)->num_inliers >= min_inliers) neighbours.push_back(other);
  }
  std::sort(neighbours.begin(), neighbours.end());
  return neighbours;
}

std::vector<std::vector<image_t>> ViewGraph::ConnectedComponents(int min_inliers) const {
  std::vector<std::vector<image_t>> components;
  std::set<image_t> visited;
  for (const auto& [start, unused] : adjacency_) {
    if (visited.count(start) || Neighbours(start, min_inliers).empty()) continue;
    std::vector<image_t> component, stack{start};
    visited.insert(start);
    while (!stack.empty()) {
      const image_t image_id = stack.back();
      stack.pop_back();
      component.push_back(image_id);
      for (const image_t other : Neighbours(image_id, min_inliers)) {
        if (visited.insert(other).second) stack.push_back(other);
      }
    }
    std::sort(component.begin(), component.end());
    components.push_back(std::move(component));
  }
  std::stable_sort(components.begin(), components.end(),
                   [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return components;
}

}  // namespace uwsfm
