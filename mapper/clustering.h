#pragma once

#include <vector>

#include "core/types.h"
#include "core/view_graph.h"

namespace uwsfm {

struct ClusteringOptions {
  int max_cluster_images = 100;  // a cluster larger than this is cut in two, again and again
  double overlap = 0.2;          // then each grows by this fraction of its size across its cuts
  int min_edge_inliers = 15;     // weaker edges are not part of the graph
  double min_side_fraction = 0.25;  // a cut leaves at least this fraction of the images on each side
};

// The view graph (images as nodes, verified inliers as edge weights) partitioned by normalized
// cut (Shi & Malik): each connected component is bisected at the sweep of its Fiedler vector
// (second eigenvector of the normalized Laplacian, dense below a few hundred images, Spectra's
// Lanczos above) that minimizes the cut's Ncut, recursively until no part holds more than
// max_cluster_images; then every cluster takes in the outside images with the strongest edges
// into it. `images` restricts the graph (empty: all); images without an edge are in no cluster.
// Clusters are sorted and listed by their first image id: deterministic.
std::vector<std::vector<image_t>> ClusterViewGraph(const ViewGraph& graph, const std::vector<image_t>& images,
                                                   const ClusteringOptions& options);

}  // namespace uwsfm
