#pragma once

#include <string>

#include <Eigen/Core>

#include "core/feature_types.h"

namespace uwsfm {

using DescriptorMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct DescriptorMatchOptions {
  // exact: nearest neighbours by blocked matrix products (deterministic, the default);
  // flann: FLANN's randomized k-d trees, approximate and faster for many thousands of features
  // per image, but Debian's FLANN seeds them from std::random_device, so results vary slightly
  // between runs.
  enum class Method { kExact, kFlann };
  Method method = Method::kExact;
  int flann_trees = 4;
  int flann_checks = 128;
  double max_ratio = 0.8;      // Lowe's ratio of the best to the second-best distance
  double max_distance = 0.7;   // of unit descriptors (L2), beyond which no match is credible
  bool cross_check = true;     // keep only mutual nearest neighbours
};

// Unit-length float rows from COLMAP's uint8 descriptors, as the matcher compares them.
DescriptorMatrix NormalizedDescriptors(const FeatureDescriptors& descriptors);
DescriptorMatchOptions::Method DescriptorMatchMethodFromName(const std::string& name);

// Nearest neighbours by L2 distance of unit descriptors, exactly through blocked matrix
// products (OpenBLAS; memory stays bounded at any feature count) or approximately with FLANN;
// ratio test and mutual check.
FeatureMatches MatchDescriptors(const DescriptorMatrix& descriptors1, const DescriptorMatrix& descriptors2,
                                const DescriptorMatchOptions& options);

}  // namespace uwsfm
