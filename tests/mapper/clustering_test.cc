#include "mapper/clustering.h"

#include <set>

#include <gtest/gtest.h>

#include "mapper/weak_areas.h"

namespace uwsfm {
namespace {

// Two survey lines of `n` images each: strong edges along a line, one weak one across every
// `cross_every` images.
ViewGraph TwoLines(int n, image_t first_id = 1, int cross_every = 3) {
  ViewGraph graph;
  for (int line = 0; line < 2; ++line) {
    for (int i = 0; i < n; ++i) {
      const image_t id = first_id + line * n + i;
      for (int k = 1; k <= 3 && i + k < n; ++k) graph.AddPair(id, id + k, 400, 300 / k);
    }
  }
  for (int i = 0; i < n; i += cross_every) graph.AddPair(first_id + i, first_id + n + i, 60, 20);
  return graph;
}

double CutWeight(const ViewGraph& graph, const std::vector<image_t>& side) {
  const std::set<image_t> inside(side.begin(), side.end());
  double cut = 0;
  for (const auto& [pair_id, pair] : graph.Pairs()) {
    if (inside.count(pair.image_id1) != inside.count(pair.image_id2)) cut += pair.num_inliers;
  }
  return cut;
}

TEST(ClusterViewGraph, CutsBetweenBarelyLinkedLines) {
  const ViewGraph graph = TwoLines(30, 1, 6);
  ClusteringOptions options;
  options.max_cluster_images = 40;
  options.overlap = 0;
  const auto clusters = ClusterViewGraph(graph, {}, options);
  ASSERT_EQ(clusters.size(), 2u);
  for (const auto& cluster : clusters) {
    EXPECT_EQ(cluster.size(), 30u);
    const bool first_line = cluster.front() <= 30;
    for (const image_t id : cluster) EXPECT_EQ(id <= 30, first_line) << id;  // one whole line each
  }
}

TEST(ClusterViewGraph, RecursesUntilSmallEnoughThenGrowsByOverlap) {
  const ViewGraph graph = TwoLines(50);
  ClusteringOptions options;
  options.max_cluster_images = 20;
  options.overlap = 0.2;
  const auto clusters = ClusterViewGraph(graph, {}, options);
  std::set<image_t> covered;
  std::size_t total = 0;
  for (const auto& cluster : clusters) {
    EXPECT_LE(cluster.size(), 20u + 4u);
    covered.insert(cluster.begin(), cluster.end());
    total += cluster.size();
  }
  EXPECT_EQ(covered.size(), 100u);  // every image in some cluster
  EXPECT_GT(total, 100u);           // and the clusters overlap
  EXPECT_EQ(ClusterViewGraph(graph, {}, options), clusters);  // deterministic
}

TEST(ClusterViewGraph, DisconnectedComponentsAreSeparateClusters) {
  ViewGraph graph = TwoLines(10);
  graph.AddPair(100, 101, 300, 200);
  graph.AddPair(101, 102, 300, 200);
  graph.AddPair(200, 201, 300, 10);  // below min_edge_inliers: not part of the graph
  const auto clusters = ClusterViewGraph(graph, {}, ClusteringOptions{});
  ASSERT_EQ(clusters.size(), 2u);
  EXPECT_EQ(clusters[1], (std::vector<image_t>{100, 101, 102}));
}

TEST(ClusterViewGraph, LongLinesAreCutAcrossOnTheSparsePath) {
  // 2 x 200 images (above the dense solver's limit): lines this long are cheaper to cut across
  // than apart, as a lawnmower survey is, into two compact blocks: each line cut once.
  const ViewGraph graph = TwoLines(200);
  ClusteringOptions options;
  options.max_cluster_images = 250;
  options.overlap = 0;
  const auto clusters = ClusterViewGraph(graph, {}, options);
  ASSERT_EQ(clusters.size(), 2u);
  EXPECT_GE(clusters[0].size(), 100u);
  EXPECT_GE(clusters[1].size(), 100u);
  EXPECT_LE(CutWeight(graph, clusters[0]), 2 * 900 + 200);  // 900 to cut a line once
}

TEST(WeakAreas, PairsSharingFewPointsAndUnregisteredImages) {
  ViewGraph graph;
  graph.AddPair(1, 2, 300, 200);
  graph.AddPair(2, 3, 300, 200);
  graph.AddPair(3, 4, 300, 40);  // too few matches to be weak
  graph.AddPair(4, 5, 300, 150);
  const std::map<pair_t, int> shared = {{PairId(1, 2), 150}, {PairId(2, 3), 20}, {PairId(4, 5), 100}};
  const WeakAreas areas = FindWeakAreas(graph, shared, {1, 2, 3, 4, 5}, {1, 2, 3, 4, 5, 6}, WeakAreaOptions{});
  ASSERT_EQ(areas.weak_pairs.size(), 1u);
  EXPECT_EQ(areas.weak_pairs[0].image_id1, 2u);
  EXPECT_EQ(areas.unregistered, (std::vector<image_t>{6}));
  EXPECT_EQ(areas.areas, (std::vector<std::vector<image_t>>{{2, 3}, {6}}));
  WeakAreaOptions options;
  options.revisit_cluster_images = 4;
  const auto clusters = RevisitClusters(graph, areas, options);
  ASSERT_EQ(clusters.size(), 1u);  // image 6 has no neighbour: nothing to revisit it with
  EXPECT_EQ(clusters[0], (std::vector<image_t>{1, 2, 3, 4}));
  // The next round retries the area in a neighbourhood twice as large.
  const auto second_round = RevisitClusters(graph, areas, options, 1);
  ASSERT_EQ(second_round.size(), 1u);
  EXPECT_EQ(second_round[0], (std::vector<image_t>{1, 2, 3, 4, 5}));
}

}  // namespace
}  // namespace uwsfm
