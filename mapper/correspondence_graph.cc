#include "mapper/correspondence_graph.h"

#include <algorithm>
#include <tuple>

#include "io/database.h"

namespace uwsfm {

void CorrespondenceGraph::AddPair(image_t image_id1, image_t image_id2, const std::vector<FeatureMatch>& matches) {
  for (const FeatureMatch& match : matches) {
    pending_.push_back({{image_id1, match.point2D_idx1}, {image_id2, match.point2D_idx2}});
    pending_.push_back({{image_id2, match.point2D_idx2}, {image_id1, match.point2D_idx1}});
  }
}

void CorrespondenceGraph::Finalize() {
  std::sort(pending_.begin(), pending_.end(), [](const auto& a, const auto& b) {
    return std::tie(a.first.image_id, a.first.point2D_idx, a.second.image_id, a.second.point2D_idx) <
           std::tie(b.first.image_id, b.first.point2D_idx, b.second.image_id, b.second.point2D_idx);
  });
  pending_.erase(std::unique(pending_.begin(), pending_.end()), pending_.end());
  ranges_.clear();
  from_idx_.resize(pending_.size());
  elements_.resize(pending_.size());
  for (std::size_t k = 0; k < pending_.size(); ++k) {
    from_idx_[k] = pending_[k].first.point2D_idx;
    elements_[k] = pending_[k].second;
    ranges_.try_emplace(pending_[k].first.image_id, k, k).first->second.second = k + 1;
  }
  pending_.clear();
  pending_.shrink_to_fit();
}

std::span<const TrackElement> CorrespondenceGraph::Matches(image_t image_id, point2D_t idx) const {
  const auto range = ranges_.find(image_id);
  if (range == ranges_.end()) return {};
  const auto begin = from_idx_.begin() + range->second.first, end = from_idx_.begin() + range->second.second;
  const auto [first, last] = std::equal_range(begin, end, idx);
  return {elements_.data() + (first - from_idx_.begin()), static_cast<std::size_t>(last - first)};
}

bool CorrespondenceGraph::IsTwoViewObservation(image_t image_id, point2D_t idx) const {
  const auto matches = Matches(image_id, idx);
  return matches.size() == 1 && Matches(matches[0].image_id, matches[0].point2D_idx).size() == 1;
}

CorrespondenceGraph ReadCorrespondenceGraph(const Database& database, const std::set<image_t>& images, int min_inliers) {
  CorrespondenceGraph graph;
  const ViewGraph view_graph = database.ReadViewGraph();
  for (const auto& [pair_id, pair] : view_graph.Pairs()) {
    if (pair.num_inliers < min_inliers) continue;
    if (!images.empty() && (!images.count(pair.image_id1) || !images.count(pair.image_id2))) continue;
    if (const auto geometry = database.ReadTwoViewGeometry(pair.image_id1, pair.image_id2)) {
      graph.AddPair(pair.image_id1, pair.image_id2, geometry->inlier_matches);
    }
  }
  graph.Finalize();
  return graph;
}

}  // namespace uwsfm
