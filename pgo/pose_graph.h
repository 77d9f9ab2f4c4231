#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/pose_prior.h"
#include "core/rigid3.h"
#include "core/types.h"
#include "pgo/navigation_drift.h"

namespace uwsfm {

// A relative pose between two images measured by a sub-model: cam2_from_cam1.
struct RelativePoseEdge {
  image_t image_id1 = 0, image_id2 = 0;
  Rigid3d cam2_from_cam1;
  int shared_points = 0;  // 3D points the two images share in that sub-model
};

// The global pose graph of the hierarchical mapper (DESIGN.md): every image a vertex, every
// pair sharing points in a sub-model an edge, a weak absolute prior on every vertex, and a
// smooth-motion term through vertices no edge reaches. Under the drift model (issue #29) a
// vertex's prior is its navigation less the drift there, held to its process as in the bundle
// adjustments (navigation_drift.h), the whole of it weighted by rho_abs.
struct PoseGraph {
  std::map<image_t, Rigid3d> cams_from_world;  // initial values in, optimized poses out
  std::map<image_t, PosePrior> priors;
  std::vector<RelativePoseEdge> edges;
  std::vector<image_t> capture_order;  // every vertex, in acquisition order
};

struct PoseGraphOptions {
  // The weights of DESIGN.md's PGO cost on d = [2 vec(q); t] (radians and metres).
  double rho_rel = 1.0;   // relative edges
  double rho_abs = 0.001; // the absolute prior of every vertex
  double rho_sm = 2.0;    // constant velocity through vertices without a pose from vision
  double loss_scale = 0.1;  // Cauchy scale on the relative edges' residuals (about 5 degrees / 0.1 m)
  // After a first robust solve (with independent priors), an edge still this far from its
  // optimum (|d|, about 17 degrees or 0.3 m) is a wrong sub-model pose: the solve that counts
  // goes without it, since the Cauchy loss alone leaves a single wrong edge on a chain of images
  // bending it by tenths of a degree. 0: keep every edge.
  double outlier_threshold = 0.3;
  int max_iterations = 200;
  // Under the drift model the solve stops at this relative change of the cost (its undamped
  // steps converge linearly under the robust loss, a tenth per iteration: at 1e-8 the last step
  // moves the vertices by micrometres, and the bundle adjustment that follows starts there). The
  // first solve, which only measures the drift, stops at drift_estimate_function_tolerance.
  double function_tolerance = 1e-8;
  double drift_estimate_function_tolerance = 1e-6;
  int threads = 0;
  // How the navigation errs (navigation_drift.h): the hierarchical mapper passes its global
  // BA's, so that one setting rules both. The drift's terms are whitened and scaled so that a
  // vertex's white error weighs rho_abs per metre squared, as an independent prior does.
  NavigationErrorModel navigation_error;
};

struct PoseGraphReport {
  std::size_t vertices = 0, relative_edges = 0, smooth_motion_terms = 0;
  std::size_t rejected_edges = 0;  // beyond outlier_threshold after the first, robust solve
  // Vertices without a pose from vision on entry: posed by smooth motion and their prior. (A
  // vertex with a pose but no relative edge keeps its pose.)
  std::vector<image_t> isolated;
  // The drift as the graph took it (estimated from the vision-posed vertices or given), where
  // it did; the jumps where it started again.
  std::optional<DriftParameters> drift;
  std::size_t navigation_jumps = 0;
  // Of the solve that counts (under the drift model it starts where the drift estimate's ended).
  double initial_cost = 0, final_cost = 0;
  int iterations = 0;
  double seconds = 0;
  std::string message;
};

// Optimizes the vertex poses in place (Ceres, quaternion manifold).
PoseGraphReport OptimizePoseGraph(const PoseGraphOptions& options, PoseGraph* graph);

}  // namespace uwsfm
