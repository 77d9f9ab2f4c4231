#pragma once

#include <vector>

#include <Eigen/Core>
#include <opencv2/core/types.hpp>

namespace uwsfm {

// Matched bearings as points on each camera's normalized image plane (z = 1), what OpenCV's
// homography takes. A pair is left out where either bearing is not well ahead of its camera
// (z < 0.1, over 84 degrees off the axis): the plane has no point for it, or one far out.
struct NormalizedPlaneMatches {
  std::vector<cv::Point2d> points1, points2;

  void Add(const Eigen::Vector3d& bearing1, const Eigen::Vector3d& bearing2) {
    if (bearing1.z() < 0.1 || bearing2.z() < 0.1) return;
    points1.emplace_back(bearing1.x() / bearing1.z(), bearing1.y() / bearing1.z());
    points2.emplace_back(bearing2.x() / bearing2.z(), bearing2.y() / bearing2.z());
  }
  int size() const { return static_cast<int>(points1.size()); }
};

}  // namespace uwsfm
