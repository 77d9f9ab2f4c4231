#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "io/workspace.h"

namespace uwsfm {

// A DEM's heights against the true terrain: |error| over the cells with a height.
struct DemHeightError {
  std::size_t cells = 0;
  double median_m = 0, p90_m = 0;
};

// The dense products of a simulated survey against its true terrain (WS/gt_terrain.tif,
// gt_boulders.csv), in the truth's frame: the model is aligned to the true camera centres by a
// rigid motion (it is metric), as eval aligns it for the ATE.
struct DenseEvaluation {
  // WS/dense/points.ply: each point's distance to the true surface (along its normal); and
  // after a similarity instead (the shape: without the sparse model's scale error).
  std::size_t points = 0;
  double median_distance_m = 0, p90_distance_m = 0, shape_median_distance_m = 0;
  // Of the seafloor's cells (completeness_cell_m) seen by two or more registered images, those
  // holding a point within 1 cm of the surface (after the similarity).
  double completeness = 0, completeness_cell_m = 0;
  std::optional<DemHeightError> dense_dem, sparse_dem;  // WS/dense/dem.tif, WS/export/dem.tif
  // The boulders whose top two or more images see: the dense DEM's height on each top (the
  // median over its cells within a third of the radius of the centre) against the true terrain's
  // there; a top the DEM lost counts as not within 2 cm.
  std::size_t boulders = 0, boulders_within_2cm = 0;
  double boulder_median_error_m = 0;
  struct BoulderTop {
    double x = 0, y = 0, radius = 0;  // the truth's frame, m
    double error_m = 0;               // the DEM minus the truth (negative: low); NaN: the DEM lost it
  };
  std::vector<BoulderTop> boulder_tops;
};

// nullopt where the survey has no true terrain, no dense cloud, no model or no ground truth.
// Throws InputError naming a file it cannot read.
std::optional<DenseEvaluation> EvaluateDense(const Workspace& workspace);

nlohmann::json DenseEvaluationToJson(const DenseEvaluation& evaluation);

// `uwsfm eval`'s part for the dense products: EvaluateDense, written to WS/reports/dense_eval.json.
std::optional<DenseEvaluation> RunDenseEval(const Workspace& workspace);

// "dense: cloud 1.2 mm median (p90 3.4 mm) from the truth, 93% complete; DEM 2.1 mm (sparse 31 mm); boulders 4 of 5 within 2 cm"
std::string DenseEvaluationLine(const DenseEvaluation& evaluation);

}  // namespace uwsfm
