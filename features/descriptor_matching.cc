#include "features/descriptor_matching.h"

#include <cblas.h>

#include <flann/flann.hpp>

#include <cmath>
#include <limits>
#include <vector>

#include "core/error.h"

namespace uwsfm {
namespace {

constexpr int kBlockRows = 1024;  // rows of the first image per product: 1024 x n floats at a time

}  // namespace

DescriptorMatrix NormalizedDescriptors(const FeatureDescriptors& descriptors) {
  DescriptorMatrix normalized = descriptors.cast<float>();
  for (Eigen::Index r = 0; r < normalized.rows(); ++r) {
    const float norm = normalized.row(r).norm();
    if (norm > 0) normalized.row(r) /= norm;
  }
  return normalized;
}

DescriptorMatchOptions::Method DescriptorMatchMethodFromName(const std::string& name) {
  if (name == "exact") return DescriptorMatchOptions::Method::kExact;
  if (name == "flann") return DescriptorMatchOptions::Method::kFlann;
  throw InputError("unknown matcher '" + name + "' (exact, flann)");
}

namespace {

// The two nearest neighbours in `data` of every row of `queries` (squared L2 distances).
void FlannTwoNearest(const DescriptorMatrix& data, const DescriptorMatrix& queries, const DescriptorMatchOptions& options,
                     std::vector<int>* indices, std::vector<float>* squared_distances) {
  const int dims = static_cast<int>(data.cols());
  flann::Index<flann::L2<float>> index(
      flann::Matrix<float>(const_cast<float*>(data.data()), data.rows(), dims), flann::KDTreeIndexParams(options.flann_trees));
  index.buildIndex();
  indices->assign(queries.rows() * 2, -1);
  squared_distances->assign(queries.rows() * 2, 0.0f);
  flann::Matrix<int> index_matrix(indices->data(), queries.rows(), 2);
  flann::Matrix<float> distance_matrix(squared_distances->data(), queries.rows(), 2);
  flann::SearchParams search(options.flann_checks);
  search.cores = 1;  // pairs run in parallel already
  index.knnSearch(flann::Matrix<float>(const_cast<float*>(queries.data()), queries.rows(), dims), index_matrix,
                  distance_matrix, 2, search);
}

FeatureMatches MatchWithFlann(const DescriptorMatrix& descriptors1, const DescriptorMatrix& descriptors2,
                              const DescriptorMatchOptions& options) {
  std::vector<int> forward, backward;
  std::vector<float> forward_distances, backward_distances;
  FlannTwoNearest(descriptors2, descriptors1, options, &forward, &forward_distances);
  if (options.cross_check) FlannTwoNearest(descriptors1, descriptors2, options, &backward, &backward_distances);
  FeatureMatches matches;
  for (Eigen::Index r = 0; r < descriptors1.rows(); ++r) {
    const int c = forward[2 * r];
    if (c < 0) continue;
    const float best = std::sqrt(forward_distances[2 * r]), second = std::sqrt(forward_distances[2 * r + 1]);
    if (best > options.max_distance || best > options.max_ratio * second) continue;
    if (options.cross_check && backward[2 * c] != r) continue;
    matches.push_back({static_cast<point2D_t>(r), static_cast<point2D_t>(c)});
  }
  return matches;
}

}  // namespace

FeatureMatches MatchDescriptors(const DescriptorMatrix& descriptors1, const DescriptorMatrix& descriptors2,
                                const DescriptorMatchOptions& options) {
  const Eigen::Index n1 = descriptors1.rows(), n2 = descriptors2.rows();
  FeatureMatches matches;
  if (n1 == 0 || n2 < 2) return matches;
  if (options.method == DescriptorMatchOptions::Method::kFlann && n1 >= 2) {
    return MatchWithFlann(descriptors1, descriptors2, options);
  }
  // For unit vectors ||a - b||^2 = 2 - 2 a.b: the largest dot products are the nearest.
  std::vector<int> best_of_row(n1, -1);
  std::vector<float> best_dot_of_row(n1), second_dot_of_row(n1);
  std::vector<int> best_of_column(n2, -1);
  std::vector<float> best_dot_of_column(n2, -std::numeric_limits<float>::infinity());
  const int dims = static_cast<int>(descriptors1.cols());
  std::vector<float> dots(static_cast<std::size_t>(std::min<Eigen::Index>(kBlockRows, n1)) * n2);
  for (Eigen::Index start = 0; start < n1; start += kBlockRows) {
    const Eigen::Index rows = std::min<Eigen::Index>(kBlockRows, n1 - start);
    // dots = block1 * descriptors2^T (row-major), by OpenBLAS's sgemm.
    cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, static_cast<int>(rows), static_cast<int>(n2), dims, 1.0f,
                descriptors1.data() + start * dims, dims, descriptors2.data(), dims, 0.0f, dots.data(),
                static_cast<int>(n2));
    for (Eigen::Index r = 0; r < rows; ++r) {
      float best = -std::numeric_limits<float>::infinity(), second = best;
      int best_index = -1;
      const float* row = dots.data() + r * n2;
      for (Eigen::Index c = 0; c < n2; ++c) {
        const float dot = row[c];
        if (dot > best) {
          second = best;
          best = dot;
          best_index = static_cast<int>(c);
        } else if (dot > second) {
          second = dot;
        }
        if (dot > best_dot_of_column[c]) {
          best_dot_of_column[c] = dot;
          best_of_column[c] = static_cast<int>(start + r);
        }
      }
      best_of_row[start + r] = best_index;
      best_dot_of_row[start + r] = best;
      second_dot_of_row[start + r] = second;
    }
  }
  const auto distance = [](float dot) { return std::sqrt(std::max(0.0f, 2.0f - 2.0f * dot)); };
  for (Eigen::Index r = 0; r < n1; ++r) {
    const int c = best_of_row[r];
    if (c < 0) continue;
    const float best = distance(best_dot_of_row[r]), second = distance(second_dot_of_row[r]);
    if (best > options.max_distance || best > options.max_ratio * second) continue;
    if (options.cross_check && best_of_column[c] != r) continue;
    matches.push_back({static_cast<point2D_t>(r), static_cast<point2D_t>(c)});
  }
  return matches;
}

}  // namespace uwsfm
