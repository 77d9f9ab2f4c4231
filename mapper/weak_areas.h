#pragma once

#include <map>
#include <set>
#include <vector>

#include "core/reconstruction.h"
#include "core/view_graph.h"

namespace uwsfm {

struct WeakAreaOptions {
  double min_shared_fraction = 0.2;  // a pair is weak if its shared 3D points N_p < this * N_m ...
  int min_matches = 60;              // ... and its verified matches N_m exceed this (the paper's mu)
  int revisit_cluster_images = 30;   // a weak area and its strongest neighbours, up to this many images
  // Rounds of revisits: each retries every image still weak or unregistered after the last, in
  // a neighbourhood this many times the last round's (more context for what failed with less).
  int rounds = 2;
  double neighbourhood_growth = 2.0;
  // A revisit's global result is kept where it registers this fraction of the job's connected
  // images (a cluster's check asks GlobalResultCheck's 0.9): a revisit is there for the points
  // its images share, and they are mostly registered in the clusters already. On 1,982 images
  // the five revisit jobs whose global results registered 83-88% fell back to the incremental
  // solver, which took half the revisit's time for a shape 0.5% finer (1% at 3,973 images;
  // RESULTS.md, seventh session).
  double min_registered_fraction = 0.8;
};

// The 3D points each pair of images (smaller id first) shares in one model.
using SharedPoints = std::map<std::pair<image_t, image_t>, int>;
SharedPoints SharedPointsPerPair(const Reconstruction& model);

// How many 3D points an image shares with each other image of the model.
std::map<image_t, int> SharedPointsWith(const Reconstruction& model, image_t image_id);

// The upgraded view graph: for every image pair, N_p = the 3D points it shares in any sub-model
// (the largest count over the sub-models, which overlap), from each sub-model's SharedPointsPerPair.
std::map<pair_t, int> SharedPointCounts(const std::vector<const SharedPoints*>& sub_models);

struct WeakAreas {
  std::vector<ImagePair> weak_pairs;
  std::vector<image_t> unregistered;  // in the graph, registered in no sub-model
  // The images of weak pairs and the unregistered ones, grouped where the view graph links them.
  std::vector<std::vector<image_t>> areas;
};

WeakAreas FindWeakAreas(const ViewGraph& graph, const std::map<pair_t, int>& shared_points,
                        const std::set<image_t>& registered, const std::vector<image_t>& images,
                        const WeakAreaOptions& options);

// A small cluster centred on each weak area: the area (a large one in pieces) and, breadth-first
// by the strongest edges, its surrounding images, up to options.revisit_cluster_images times
// neighbourhood_growth to the power `round` (0 for the first round).
std::vector<std::vector<image_t>> RevisitClusters(const ViewGraph& graph, const WeakAreas& areas,
                                                  const WeakAreaOptions& options, int round = 0);

}  // namespace uwsfm
