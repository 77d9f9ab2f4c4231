#include "mapper/correspondence_graph.h"

#include <algorithm>
#include <map>
#include <tuple>
#include <utility>

#include "io/database.h"

namespace uwsfm {

void CorrespondenceGraph::AddPair(image_t image_id1, image_t image_id2, const std::vector<FeatureMatch>& matches) {
  pending_pairs_.push_back({image_id1, image_id2, pending_matches_.size(), pending_matches_.size() + matches.size()});
  pending_matches_.insert(pending_matches_.end(), matches.begin(), matches.end());
}

void CorrespondenceGraph::Finalize() {
  // Each image's matches placed in its own range (a counting sort by image), then sorted there
  // by keypoint and target: one survey-wide sort of every match, as it was, took 5% of the
  // clusters' time in a profile of a 988-image map.
  // Each image's count of matches, then where its next match goes. Ordered: the ranges follow
  // the image ids.
  std::map<image_t, std::size_t> next;
  for (const PendingPair& pair : pending_pairs_) {
    next[pair.image_id1] += pair.end - pair.begin;
    next[pair.image_id2] += pair.end - pair.begin;
  }
  ranges_.clear();
  std::size_t total = 0;
  for (auto& [image_id, position] : next) {
    const std::size_t count = std::exchange(position, total);
    ranges_[image_id] = {total, total + count};
    total += count;
  }
  struct Entry {
    point2D_t from_idx;
    TrackElement to;
  };
  std::vector<Entry> entries(total);
  for (const PendingPair& pair : pending_pairs_) {
    std::size_t& next1 = next.at(pair.image_id1);
    std::size_t& next2 = next.at(pair.image_id2);
    for (std::size_t k = pair.begin; k < pair.end; ++k) {
      const FeatureMatch& match = pending_matches_[k];
      entries[next1++] = {match.point2D_idx1, {pair.image_id2, match.point2D_idx2}};
      entries[next2++] = {match.point2D_idx2, {pair.image_id1, match.point2D_idx1}};
    }
  }
  pending_pairs_ = {};
  pending_matches_ = {};
  // Sorted and without repeats within each range, moved down over the repeats removed.
  const auto less = [](const Entry& a, const Entry& b) {
    return std::tie(a.from_idx, a.to.image_id, a.to.point2D_idx) < std::tie(b.from_idx, b.to.image_id, b.to.point2D_idx);
  };
  const auto same = [](const Entry& a, const Entry& b) { return a.from_idx == b.from_idx && a.to == b.to; };
  from_idx_.resize(total);
  elements_.resize(total);
  std::size_t kept = 0;
  for (const auto& image : next) {
    auto& range = ranges_.at(image.first);
    const auto begin = entries.begin() + range.first, end = entries.begin() + range.second;
    std::sort(begin, end, less);
    const auto last = std::unique(begin, end, same);
    range = {kept, kept + (last - begin)};
    for (auto it = begin; it != last; ++it, ++kept) {
      from_idx_[kept] = it->from_idx;
      elements_[kept] = it->to;
    }
  }
  from_idx_.resize(kept);
  elements_.resize(kept);
  from_idx_.shrink_to_fit();
  elements_.shrink_to_fit();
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
  for (const ImagePair& pair : database.ReadImagePairsWithin(images, min_inliers)) {
    if (const auto geometry = database.ReadTwoViewGeometry(pair.image_id1, pair.image_id2)) {
      graph.AddPair(pair.image_id1, pair.image_id2, geometry->inlier_matches);
    }
  }
  graph.Finalize();
  return graph;
}

}  // namespace uwsfm
