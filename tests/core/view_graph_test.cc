#include "core/view_graph.h"

#include <gtest/gtest.h>

namespace uwsfm {
namespace {

TEST(PairId, IsCOLMAPsEncoding) {
  EXPECT_EQ(PairId(3, 7), 2147483647ull * 3 + 7);
  EXPECT_EQ(PairId(7, 3), PairId(3, 7));
  EXPECT_EQ(ImagesFromPairId(PairId(9, 4)), std::make_pair(image_t{4}, image_t{9}));
}

TEST(ViewGraph, NeighboursAndComponents) {
  ViewGraph graph;
  graph.AddPair(2, 1, 100, 80);
  graph.AddPair(2, 3, 50, 40);
  graph.AddPair(5, 6, 30, 5);
  graph.AddPair(7, 8, 30, 0);  // matched but not verified
  EXPECT_EQ(graph.FindPair(1, 2)->num_inliers, 80);
  EXPECT_EQ(graph.FindPair(2, 1)->image_id1, 1u);
  EXPECT_EQ(graph.Neighbours(2), (std::vector<image_t>{1, 3}));
  EXPECT_EQ(graph.Neighbours(2, 50), (std::vector<image_t>{1}));
  const auto components = graph.ConnectedComponents();
  ASSERT_EQ(components.size(), 2u);
  EXPECT_EQ(components[0], (std::vector<image_t>{1, 2, 3}));
  EXPECT_EQ(components[1], (std::vector<image_t>{5, 6}));
  EXPECT_EQ(graph.ConnectedComponents(10).size(), 1u);
  graph.AddPair(1, 2, 10, 9);  // replaces
  EXPECT_EQ(graph.NumPairs(), 4u);
  EXPECT_EQ(graph.FindPair(1, 2)->num_matches, 10);
}

// A cluster's pairs: those with both images in it and enough inliers, in the survey graph's
// (pair id) order, whatever order they were added in.
TEST(ViewGraph, PairsWithinASubsetInPairIdOrder) {
  ViewGraph graph;
  graph.AddPair(4, 9, 60, 50);
  graph.AddPair(1, 4, 60, 50);
  graph.AddPair(2, 4, 60, 3);  // too few inliers
  graph.AddPair(1, 9, 60, 20);
  graph.AddPair(4, 5, 60, 50);  // 5 is outside
  const auto ids = [](const std::vector<ImagePair>& pairs) {
    std::vector<std::pair<image_t, image_t>> ids;
    for (const ImagePair& pair : pairs) ids.emplace_back(pair.image_id1, pair.image_id2);
    return ids;
  };
  using Ids = std::vector<std::pair<image_t, image_t>>;
  EXPECT_EQ(ids(graph.PairsWithin({9, 4, 2, 1}, 15)), (Ids{{1, 4}, {1, 9}, {4, 9}}));
  EXPECT_EQ(ids(graph.PairsWithin({9, 4, 2, 1}, 30)), (Ids{{1, 4}, {4, 9}}));
  EXPECT_EQ(ids(graph.PairsWithin({}, 15)), (Ids{{1, 4}, {1, 9}, {4, 5}, {4, 9}}));
  EXPECT_TRUE(graph.PairsWithin({2, 5}, 1).empty());
}

}  // namespace
}  // namespace uwsfm
