#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/rigid3.h"
#include "dense/stereo_camera.h"

namespace uwsfm {

// One view as PatchMatch stereo sees it: an undistorted grey image (CV_32F, 0..1), its camera
// (a pinhole K, pixel centres at +0.5 as everywhere in uwsfm, and behind a port its refraction)
// and its pose.
struct StereoView {
  cv::Mat image;
  StereoCamera camera;
  Rigid3d cam_from_world;
};

struct PatchMatchOptions {
  // The patch compared between views: (2 r + 1)^2 pixels about each, sampled every `window_step`.
  int window_radius = 5;
  int window_step = 2;
  int iterations = 3;  // red-black sweeps (each updates every pixel once) at the coarsest level
  // Coarse to fine: the map is found first on the views halved until their longer side is at
  // most `coarsest_side` px (while the half keeps 8 windows across), so that a window there
  // spans about the same floor whatever the images' size (some 17 cm at 3 m): weak texture
  // still matches and a plane spreads far in a sweep. Every pixel of the next level starts
  // from the plane of the coarse pixel over it, and `fine_iterations` sweeps refine it (no
  // random restarts: the perturbations go on shrinking). 0: the full size only. 640x480: two
  // levels, 1.6x faster and more accurate; 1600x1200: three (RESULTS.md).
  int coarsest_side = 400;
  int fine_iterations = 2;
  // At the finer levels, a pixel's new plane is offered to its neighbours again (in the sweeps
  // after the level's first) only where it lowered the pixel's cost, 1 - NCC, by more than this.
  // The perturbations refine nearly every pixel a little in every sweep, and each of those
  // offers costs its neighbours a score each; left out, a second fine sweep costs a fraction of
  // the first, while a plane that is new where it matters (a boulder's top reached) still
  // spreads. The coarsest level, which converges by such small steps, offers every change.
  // 0: every change everywhere. 640x480: two sweeps find 6 of 6 boulders' tops within 2 cm
  // (one: 5) at 1.3x one sweep's time, against 1.6x with 0 (RESULTS.md).
  double min_propagated_gain = 0.01;
  // A pixel's cost is the mean of its best `best_sources` sources' 1 - NCC: a point hidden
  // from some sources (behind a boulder, outside their frame) is still matched in the others.
  int best_sources = 2;
  double max_cost = 0.4;  // 1 - NCC above which a pixel keeps no depth
  // Reference patches whose grey levels spread less than this (of 0..1) carry no depth: NCC on
  // featureless mud is noise.
  double min_patch_std = 0.005;
  std::uint64_t seed = 1;
  int threads = 0;  // 0: all hardware threads
};

// A depth (along the optical axis, m) and a normal (camera frame, facing the camera) per
// pixel, and the photo-consistency cost they were chosen by; depth 0 where none was kept.
struct DepthMap {
  int width = 0, height = 0;
  std::vector<float> depth;
  std::vector<Eigen::Vector3f> normal;
  std::vector<float> cost;

  float DepthAt(int x, int y) const { return depth[static_cast<std::size_t>(y) * width + x]; }
  std::size_t ValidPixels() const;
};

// What the sparse model knows of the reference view's scene, to start from: the search range,
// the seafloor's plane in its camera frame (each pixel of the coarsest level starts on it;
// without one, at random) and the sparse points the view sees (camera frame): each of those
// pixels also tries the plane through the one nearest it in the image, parallel to the
// seafloor's (or facing the camera), so that relief the plane misses (a boulder's top, tens of
// centimetres above it) starts near its own depth instead of waiting for a random draw.
struct DepthInitialization {
  double min_depth = 0, max_depth = 0;
  std::optional<Eigen::Hyperplane<double, 3>> plane_in_camera;
  std::vector<Eigen::Vector3d> points_in_camera;
};

// PatchMatch stereo with a slanted plane per pixel (Bleyer et al. 2011) against the source
// views, by photo-consistency (normalized cross-correlation, which a change of lighting between
// views leaves alone), each plane mapped into a source by the homography it induces (behind a
// port, the window's centre by its ray in water and the source's port, its shape by the
// homography about it). The sweeps
// are red-black (Galliani et al. 2015): a pixel takes the best of its own plane, its
// neighbours' at 1 and 3 pixels of the other colour, and random perturbations of decreasing
// size, so every pixel of a colour updates in parallel from the other colour's planes, and the
// result is the same on any number of threads (random draws hashed from the seed and pixel).
DepthMap ComputeDepthMap(const StereoView& reference, const std::vector<StereoView>& sources,
                         const DepthInitialization& initialization, const PatchMatchOptions& options = {});

}  // namespace uwsfm
