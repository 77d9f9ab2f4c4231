#include "mapper/clustering.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCore>
#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymEigsSolver.h>

namespace uwsfm {
namespace {

using Adjacency = std::map<image_t, std::map<image_t, double>>;

// The connected components of the subgraph induced by `nodes`, each sorted.
std::vector<std::vector<image_t>> Components(const Adjacency& adjacency, const std::vector<image_t>& nodes) {
  const std::set<image_t> inside(nodes.begin(), nodes.end());
  std::set<image_t> seen;
  std::vector<std::vector<image_t>> components;
  for (const image_t start : nodes) {
    if (seen.count(start)) continue;
    std::vector<image_t> component, stack{start};
    seen.insert(start);
    while (!stack.empty()) {
      const image_t node = stack.back();
      stack.pop_back();
      component.push_back(node);
      for (const auto& [other, weight] : adjacency.at(node)) {
        if (inside.count(other) && seen.insert(other).second) stack.push_back(other);
      }
    }
    std::sort(component.begin(), component.end());
    components.push_back(std::move(component));
  }
  return components;
}

// D^-1/2 times the second eigenvector of D^-1/2 W D^-1/2 (the Fiedler vector of the
// normalized Laplacian I - D^-1/2 W D^-1/2) of a connected graph.
Eigen::VectorXd FiedlerVector(const Adjacency& adjacency, const std::vector<image_t>& nodes) {
  const int n = static_cast<int>(nodes.size());
  std::map<image_t, int> index;
  for (int i = 0; i < n; ++i) index[nodes[i]] = i;
  Eigen::VectorXd degree = Eigen::VectorXd::Zero(n);
  std::vector<Eigen::Triplet<double>> triplets;
  for (int i = 0; i < n; ++i) {
    for (const auto& [other, weight] : adjacency.at(nodes[i])) {
      const auto j = index.find(other);
      if (j == index.end()) continue;
      triplets.emplace_back(i, j->second, weight);
      degree[i] += weight;
    }
  }
  const Eigen::VectorXd inv_sqrt_degree = degree.cwiseSqrt().cwiseInverse();
  for (auto& triplet : triplets) {
    triplet = Eigen::Triplet<double>(triplet.row(), triplet.col(),
                                     triplet.value() * inv_sqrt_degree[triplet.row()] * inv_sqrt_degree[triplet.col()]);
  }
  Eigen::SparseMatrix<double> normalized(n, n);
  normalized.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::VectorXd second;
  constexpr int kDenseBelow = 300;
  if (n < kDenseBelow) {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver{Eigen::MatrixXd(normalized)};
    second = solver.eigenvectors().col(n - 2);  // eigenvalues ascending: the largest is trivial
  } else {
    Spectra::SparseSymMatProd<double> product(normalized);
    Spectra::SymEigsSolver<Spectra::SparseSymMatProd<double>> solver(product, 2, std::min(n, 40));
    solver.init();
    solver.compute(Spectra::SortRule::LargestAlge, 2000, 1e-8);
    if (solver.info() != Spectra::CompInfo::Successful) {
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> dense{Eigen::MatrixXd(normalized)};
      second = dense.eigenvectors().col(n - 2);
    } else {
      second = solver.eigenvectors().col(1);
    }
  }
  // A sign convention, so that the order of the sweep does not depend on the solver.
  if (second.sum() < 0) second = -second;
  return second.cwiseProduct(inv_sqrt_degree);
}

// Splits a connected graph at the sweep of its Fiedler vector with the least Ncut.
std::pair<std::vector<image_t>, std::vector<image_t>> Bisect(const Adjacency& adjacency,
                                                             const std::vector<image_t>& nodes,
                                                             const ClusteringOptions& options) {
  const Eigen::VectorXd fiedler = FiedlerVector(adjacency, nodes);
  const int n = static_cast<int>(nodes.size());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return fiedler[a] < fiedler[b]; });
  std::map<image_t, int> position;  // in the sweep
  for (int k = 0; k < n; ++k) position[nodes[order[k]]] = k;
  double total_volume = 0;
  std::vector<double> volume(n, 0);
  for (int k = 0; k < n; ++k) {
    for (const auto& [other, weight] : adjacency.at(nodes[order[k]])) {
      if (position.count(other)) volume[k] += weight;
    }
    total_volume += volume[k];
  }
  // Moving node k to the left side: its edges to the left stop being cut, those to the right start.
  const int min_side = std::max(1, static_cast<int>(std::ceil(options.min_side_fraction * n)));
  double cut = 0, left_volume = 0, best_ncut = INFINITY;
  int best = min_side;
  for (int k = 0; k + 1 < n; ++k) {
    for (const auto& [other, weight] : adjacency.at(nodes[order[k]])) {
      const auto p = position.find(other);
      if (p == position.end()) continue;
      cut += p->second < k ? -weight : (p->second > k ? weight : 0.0);
    }
    left_volume += volume[k];
    const int left = k + 1;
    if (left < min_side || n - left < min_side) continue;
    const double ncut = cut / left_volume + cut / (total_volume - left_volume);
    if (ncut < best_ncut) {
      best_ncut = ncut;
      best = left;
    }
  }
  std::vector<image_t> left, right;
  for (int k = 0; k < n; ++k) (k < best ? left : right).push_back(nodes[order[k]]);
  std::sort(left.begin(), left.end());
  std::sort(right.begin(), right.end());
  return {left, right};
}

void Partition(const Adjacency& adjacency, const std::vector<image_t>& nodes, const ClusteringOptions& options,
               std::vector<std::vector<image_t>>* clusters) {
  for (const std::vector<image_t>& component : Components(adjacency, nodes)) {
    if (static_cast<int>(component.size()) <= options.max_cluster_images || component.size() < 2) {
      clusters->push_back(component);
      continue;
    }
    const auto [left, right] = Bisect(adjacency, component, options);
    Partition(adjacency, left, options, clusters);
    Partition(adjacency, right, options, clusters);
  }
}

}  // namespace

std::vector<std::vector<image_t>> ClusterViewGraph(const ViewGraph& graph, const std::vector<image_t>& images,
                                                   const ClusteringOptions& options) {
  const std::set<image_t> wanted(images.begin(), images.end());
  Adjacency adjacency;
  for (const auto& [pair_id, pair] : graph.Pairs()) {
    if (pair.num_inliers < options.min_edge_inliers || pair.image_id1 == pair.image_id2) continue;
    if (!wanted.empty() && (!wanted.count(pair.image_id1) || !wanted.count(pair.image_id2))) continue;
    adjacency[pair.image_id1][pair.image_id2] = pair.num_inliers;
    adjacency[pair.image_id2][pair.image_id1] = pair.num_inliers;
  }
  std::vector<image_t> nodes;
  for (const auto& [node, edges] : adjacency) nodes.push_back(node);
  std::vector<std::vector<image_t>> clusters;
  Partition(adjacency, nodes, options, &clusters);

  // Overlap: each cluster takes in the outside images most strongly linked to it.
  std::vector<std::vector<image_t>> grown;
  for (const std::vector<image_t>& cluster : clusters) {
    const std::set<image_t> inside(cluster.begin(), cluster.end());
    std::map<image_t, double> links;
    for (const image_t node : cluster) {
      for (const auto& [other, weight] : adjacency.at(node)) {
        if (!inside.count(other)) links[other] += weight;
      }
    }
    std::vector<std::pair<double, image_t>> ranked;
    for (const auto& [other, weight] : links) ranked.push_back({-weight, other});
    std::sort(ranked.begin(), ranked.end());
    const std::size_t extra = std::min(ranked.size(), static_cast<std::size_t>(std::ceil(options.overlap * cluster.size())));
    std::vector<image_t> members = cluster;
    for (std::size_t k = 0; k < extra; ++k) members.push_back(ranked[k].second);
    std::sort(members.begin(), members.end());
    grown.push_back(std::move(members));
  }
  std::sort(grown.begin(), grown.end());
  return grown;
}

}  // namespace uwsfm
