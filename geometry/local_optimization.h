#pragma once

#include <utility>
#include <vector>

namespace uwsfm {

// Local optimization after RANSAC (the minimal sample's model is only as good as its few
// points): refine on the inliers, take the refined model's inliers, and repeat while the inlier
// set grows, at most max_rounds times. refine(model, inliers) -> model;
// select_inliers(model) -> inlier indices.
template <typename Model, typename Refine, typename SelectInliers>
void LocallyOptimize(Model* model, std::vector<int>* inliers, int max_rounds, Refine&& refine,
                     SelectInliers&& select_inliers) {
  for (int round = 0; round < max_rounds; ++round) {
    const Model refined = refine(*model, *inliers);
    std::vector<int> refined_inliers = select_inliers(refined);
    if (refined_inliers.size() < inliers->size()) return;
    const bool converged = refined_inliers == *inliers;
    *model = refined;
    *inliers = std::move(refined_inliers);
    if (converged) return;
  }
}

// Indices whose distance is below the threshold.
inline std::vector<int> IndicesBelow(const std::vector<double>& distances, double threshold) {
  std::vector<int> indices;
  for (std::size_t i = 0; i < distances.size(); ++i) {
    if (distances[i] < threshold) indices.push_back(static_cast<int>(i));
  }
  return indices;
}

}  // namespace uwsfm
