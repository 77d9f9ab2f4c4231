#pragma once

#include <Eigen/Core>

#include "core/feature_types.h"

namespace uwsfm {

using DescriptorMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct DescriptorMatchOptions {
  double max_ratio = 0.8;      // Lowe's ratio of the best to the second-best distance
  double max_distance = 0.7;   // of unit descriptors (L2), beyond which no match is credible
  bool cross_check = true;     // keep only mutual nearest neighbours
};

// Unit-length float rows from COLMAP's uint8 descriptors, as the matcher compares them.
DescriptorMatrix NormalizedDescriptors(const FeatureDescriptors& descriptors);

// Exact nearest neighbours by L2 distance of unit descriptors, through blocked matrix products (OpenBLAS)
// (so memory stays bounded at any feature count); ratio test and mutual check. Deterministic.
FeatureMatches MatchDescriptors(const DescriptorMatrix& descriptors1, const DescriptorMatrix& descriptors2,
                                const DescriptorMatchOptions& options);

}  // namespace uwsfm
