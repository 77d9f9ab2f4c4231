#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "dense/patch_match.h"

namespace uwsfm {

// A view's depth map with what fusion needs of it: the camera it was computed in (and its pose),
// and optionally its colour image (CV_8UC3, BGR, the depth map's size; another is not used) for
// the points' colours.
struct DepthView {
  StereoCamera camera;
  Rigid3d cam_from_world;
  DepthMap depth;
  cv::Mat colour;
  std::vector<int> neighbours;  // indices of the views its points are checked against
};

struct FusionOptions {
  // A point is kept where this many views' depth maps (its own included) agree on it.
  int min_consistent_views = 2;
  double max_depth_difference = 0.01;  // relative, between the point and a neighbour's depth there
  // Between their normals. PatchMatch's normals are noisy where texture is weak (a smooth
  // boulder's top at 8 mm a pixel): 10 degrees, COLMAP's, left the largest boulders' tops out of
  // the DEM; 30 keeps them and raises completeness at the same accuracy (RESULTS.md).
  double max_normal_angle_deg = 30.0;
  int threads = 0;
};

struct FusedPoint {
  Eigen::Vector3f xyz = Eigen::Vector3f::Zero();     // world frame, the mean of the agreeing views'
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();  // world frame, unit
  Eigen::Matrix<std::uint8_t, 3, 1> colour = Eigen::Matrix<std::uint8_t, 3, 1>::Zero();  // RGB
  int views = 0;                                     // that agree on it
};

// Geometric consistency and fusion: each valid pixel of each view becomes a 3D point, checked
// in its neighbours' depth maps (the depth they see along the point's pixel in them within
// `max_depth_difference`, the normal within `max_normal_angle_deg`). A point enough views agree
// on is kept at the mean of their points, once: by the lowest-numbered view among those that
// agree, so that a surface seen by five views is not written five times. Views in parallel;
// the points in view order and, within a view, in pixel order whatever the thread count.
std::vector<FusedPoint> FuseDepthMaps(const std::vector<DepthView>& views, const FusionOptions& options = {});

// One view's part of it, for views streamed from disk: the points of `view` (number `index` in
// the views' order) that its `neighbours` (each with its number) agree on and that no
// lower-numbered one among them keeps. A view should be among the neighbours of its neighbours,
// or a point the lower one cannot confirm is kept by neither.
std::vector<FusedPoint> FuseView(const DepthView& view, std::size_t index,
                                 const std::vector<std::pair<std::size_t, const DepthView*>>& neighbours,
                                 const FusionOptions& options = {});

}  // namespace uwsfm
