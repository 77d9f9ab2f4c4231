#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "core/rigid3.h"
#include "core/types.h"

namespace uwsfm {

// A keypoint with its affine shape, as COLMAP stores it (6 floats: x, y, a11, a12, a21, a22).
// For a plain SIFT keypoint of scale s and orientation o: [a11 a12; a21 a22] = s * R(o).
struct FeatureKeypoint {
  float x = 0, y = 0;  // px, top-left pixel centre at (0.5, 0.5)
  float a11 = 1, a12 = 0, a21 = 0, a22 = 1;
};
using FeatureKeypoints = std::vector<FeatureKeypoint>;

// One descriptor per row (128 uint8 for SIFT).
using FeatureDescriptors =
    Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct FeatureMatch {
  point2D_t point2D_idx1 = 0;
  point2D_t point2D_idx2 = 0;
  bool operator==(const FeatureMatch&) const = default;
};
using FeatureMatches = std::vector<FeatureMatch>;

// The verified relation between two images, with COLMAP's configuration codes.
struct TwoViewGeometry {
  enum Config : int {
    kUndefined = 0,
    kDegenerate = 1,
    kCalibrated = 2,    // essential matrix, relative pose known
    kUncalibrated = 3,  // fundamental matrix only
    kPlanar = 4,        // homography of a plane (the flat seafloor)
    kPanoramic = 5,     // homography of a pure rotation
    kPlanarOrPanoramic = 6,
    kWatermark = 7,
    kMultiple = 8,
  };
  int config = kUndefined;
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d F = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  Rigid3d cam2_from_cam1;  // translation of unit length where estimated from two views
  FeatureMatches inlier_matches;
};

}  // namespace uwsfm
