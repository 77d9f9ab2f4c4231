#pragma once

#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/reconstruction.h"
#include "core/rigid3.h"

namespace uwsfm {

// How far a model's camera poses are from a reference trajectory (navigation or ground truth),
// over the images both know, matched by name.
struct TrajectoryError {
  std::size_t compared = 0;
  double ate_m = 0;            // RMSE of camera centres after the alignment
  // RMSE after the robust similarity a model without scale is aligned by: a metric model's
  // error of shape with its error of scale taken out, to compare with such a model's ate_m.
  double similarity_ate_m = 0;
  // A metric, geo-referenced model's RMSE of camera centres with no alignment at all: the error
  // a user gets in the world frame. NaN for a model without scale.
  double unaligned_ate_m = NAN;
  double max_m = 0;            // largest centre error after the alignment
  double rotation_deg = 0;     // mean rotation error after the alignment
  double scale = 1;            // reference/model scale of a free similarity (1: metric and right)
  double path_length_ratio = 1;  // model/reference length of the trajectory in capture order
  double rpe_m = 0;            // RMSE of consecutive relative translations (capture order)
  bool similarity = false;     // aligned by a robust similarity (model without metric scale)
};

// The paper's Table 1 row of one model, plus the errors against ground truth where known.
struct ModelEvaluation {
  std::string label;
  std::size_t num_images = 0;  // N: images in the survey
  std::size_t registered = 0;  // N_c
  std::size_t points = 0;
  double mean_track_length = 0;            // L
  double mean_reprojection_error_px = 0;   // RE
  std::optional<double> sfm_minutes;       // T
  std::optional<TrajectoryError> vs_navigation, vs_truth;
};

// Aligns the model's camera centres to the reference's and measures what is left. `metric`
// models get a rigid alignment (their scale is theirs to get right); others a similarity fitted
// robustly (re-fitted on the centres within 3 median deviations, a few rounds).
std::optional<TrajectoryError> EvaluateTrajectory(const Reconstruction& model,
                                                  const std::map<std::string, Rigid3d>& reference_cams_from_world,
                                                  bool metric, bool with_rotation);

// Recomputes the points' reprojection errors, so every model is measured alike.
ModelEvaluation EvaluateModel(const std::string& label, Reconstruction* model, std::size_t num_images,
                              const std::map<std::string, Rigid3d>& navigation,
                              const std::map<std::string, Rigid3d>* truth, bool metric);

// A Markdown table of the rows (the columns of the paper's Table 1, then ground-truth errors).
std::string EvaluationTable(const std::vector<ModelEvaluation>& rows);

}  // namespace uwsfm
