#include "mapper/weak_areas.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <set>

namespace uwsfm {

SharedPoints SharedPointsPerPair(const Reconstruction& model) {
  // Every pair a point's track sees, as one sortable key, counted by a sort: the assessments of
  // a survey's sub-models count millions.
  std::vector<std::uint64_t> keys;
  std::vector<image_t> seen;
  for (const auto& [point_id, point] : model.Points3D()) {
    seen.clear();
    for (const TrackElement& element : point.track) seen.push_back(element.image_id);
    std::sort(seen.begin(), seen.end());
    seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
    for (std::size_t a = 0; a < seen.size(); ++a) {
      for (std::size_t b = a + 1; b < seen.size(); ++b) keys.push_back(std::uint64_t{seen[a]} << 32 | seen[b]);
    }
  }
  std::sort(keys.begin(), keys.end());
  SharedPoints shared;
  for (std::size_t begin = 0, end = 0; begin < keys.size(); begin = end) {
    while (end < keys.size() && keys[end] == keys[begin]) ++end;
    const auto pair = std::pair{static_cast<image_t>(keys[begin] >> 32), static_cast<image_t>(keys[begin] & 0xffffffffu)};
    shared.emplace_hint(shared.end(), pair, static_cast<int>(end - begin));
  }
  return shared;
}

std::map<image_t, int> SharedPointsWith(const Reconstruction& model, image_t image_id) {
  std::map<image_t, int> shared;
  for (const Point2D& point2D : model.GetImage(image_id).points2D) {
    if (!point2D.HasPoint3D()) continue;
    for (const TrackElement& element : model.GetPoint3D(point2D.point3D_id).track) {
      if (element.image_id != image_id) ++shared[element.image_id];
    }
  }
  return shared;
}

std::map<pair_t, int> SharedPointCounts(const std::vector<const SharedPoints*>& sub_models) {
  std::map<pair_t, int> shared;
  for (const SharedPoints* model : sub_models) {
    for (const auto& [pair, count] : *model) {
      int& most = shared[PairId(pair.first, pair.second)];
      most = std::max(most, count);
    }
  }
  return shared;
}

WeakAreas FindWeakAreas(const ViewGraph& graph, const std::map<pair_t, int>& shared_points,
                        const std::set<image_t>& registered, const std::vector<image_t>& images,
                        const WeakAreaOptions& options) {
  WeakAreas areas;
  const std::set<image_t> wanted(images.begin(), images.end());
  std::set<image_t> weak_images;
  for (const auto& [pair_id, pair] : graph.Pairs()) {
    if (!wanted.count(pair.image_id1) || !wanted.count(pair.image_id2) || pair.num_inliers <= options.min_matches) continue;
    const auto shared = shared_points.find(pair_id);
    const int num_shared = shared == shared_points.end() ? 0 : shared->second;
    if (num_shared < options.min_shared_fraction * pair.num_inliers) {
      areas.weak_pairs.push_back(pair);
      weak_images.insert(pair.image_id1);
      weak_images.insert(pair.image_id2);
    }
  }
  for (const image_t image_id : images) {
    if (!registered.count(image_id)) {
      areas.unregistered.push_back(image_id);
      weak_images.insert(image_id);
    }
  }
  // Group the weak images that the view graph links directly (union-find).
  std::map<image_t, image_t> parent;
  for (const image_t image_id : weak_images) parent[image_id] = image_id;
  const auto find = [&](image_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const image_t image_id : weak_images) {
    for (const image_t other : graph.Neighbours(image_id, options.min_matches)) {
      if (parent.count(other)) parent[find(image_id)] = find(other);
    }
  }
  std::map<image_t, std::vector<image_t>> groups;
  for (const image_t image_id : weak_images) groups[find(image_id)].push_back(image_id);
  for (auto& [root, group] : groups) areas.areas.push_back(std::move(group));
  std::sort(areas.areas.begin(), areas.areas.end());
  return areas;
}

namespace {

// The images of an area breadth-first from its first, the strongest links first: consecutive
// pieces of this order are compact patches holding both images of their weak pairs.
std::vector<image_t> BreadthFirst(const ViewGraph& graph, const std::vector<image_t>& area) {
  const std::set<image_t> inside(area.begin(), area.end());
  std::set<image_t> seen;
  std::vector<image_t> order;
  for (const image_t start : area) {
    if (!seen.insert(start).second) continue;
    order.push_back(start);
    for (std::size_t k = order.size() - 1; k < order.size(); ++k) {
      std::vector<std::pair<int, image_t>> ranked;
      for (const image_t other : graph.Neighbours(order[k])) {
        if (inside.count(other) && !seen.count(other)) ranked.push_back({-graph.FindPair(order[k], other)->num_inliers, other});
      }
      std::sort(ranked.begin(), ranked.end());
      for (const auto& [weight, other] : ranked) {
        if (seen.insert(other).second) order.push_back(other);
      }
    }
  }
  return order;
}

}  // namespace

std::vector<std::vector<image_t>> RevisitClusters(const ViewGraph& graph, const WeakAreas& areas,
                                                  const WeakAreaOptions& options, int round) {
  const std::size_t limit =
      static_cast<std::size_t>(std::lround(options.revisit_cluster_images * std::pow(options.neighbourhood_growth, round)));
  std::vector<std::vector<image_t>> clusters;
  for (const std::vector<image_t>& unordered : areas.areas) {
    const std::vector<image_t> area = BreadthFirst(graph, unordered);
    // A large area is revisited in pieces of the limit (its images are each other's context).
    for (std::size_t begin = 0; begin < area.size(); begin += std::max<std::size_t>(1, limit)) {
      const std::size_t end = std::min(area.size(), begin + std::max<std::size_t>(1, limit));
      std::vector<image_t> members(area.begin() + begin, area.begin() + end);
      std::set<image_t> inside(members.begin(), members.end());
      // Breadth-first around the area, the strongest links first.
      for (std::size_t k = 0; k < members.size() && members.size() < limit; ++k) {
        std::vector<std::pair<int, image_t>> ranked;
        for (const image_t other : graph.Neighbours(members[k])) {
          if (!inside.count(other)) ranked.push_back({-graph.FindPair(members[k], other)->num_inliers, other});
        }
        std::sort(ranked.begin(), ranked.end());
        for (const auto& [weight, other] : ranked) {
          if (members.size() >= limit) break;
          if (inside.insert(other).second) members.push_back(other);
        }
      }
      std::sort(members.begin(), members.end());
      if (members.size() >= 3) clusters.push_back(std::move(members));
    }
  }
  return clusters;
}

}  // namespace uwsfm
