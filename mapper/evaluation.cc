#include "mapper/evaluation.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <fmt/format.h>

#include "core/angles.h"
#include "core/median.h"
#include "core/natural_order.h"
#include "geometry/alignment.h"

namespace uwsfm {
namespace {

struct Correspondence {
  std::string name;
  Eigen::Vector3d model_centre, reference_centre;
  Eigen::Quaterniond model_rotation, reference_rotation;  // cam_from_world
};

std::optional<Sim3d> FitAlignment(const std::vector<Correspondence>& pairs, bool metric) {
  std::vector<Eigen::Vector3d> model, reference;
  for (const Correspondence& pair : pairs) {
    model.push_back(pair.model_centre);
    reference.push_back(pair.reference_centre);
  }
  if (metric) {
    const auto rigid = EstimateRigid3d(model, reference);
    if (!rigid) return std::nullopt;
    return Sim3d(1.0, rigid->rotation, rigid->translation);
  }
  return EstimateSim3d(model, reference);
}

// A similarity fitted again on the centres within three median residuals: one badly placed
// piece of a model without scale should not decide its alignment.
std::optional<Sim3d> FitRobustSimilarity(const std::vector<Correspondence>& pairs) {
  std::optional<Sim3d> alignment = FitAlignment(pairs, false);
  for (int round = 0; round < 3 && alignment; ++round) {
    std::vector<double> residuals;
    for (const Correspondence& pair : pairs) residuals.push_back(((*alignment) * pair.model_centre - pair.reference_centre).norm());
    const double threshold = 3.0 * Median(residuals) + 1e-9;
    std::vector<Correspondence> inliers;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      if (residuals[k] <= threshold) inliers.push_back(pairs[k]);
    }
    if (inliers.size() == pairs.size() || inliers.size() < 3) break;
    const auto refit = FitAlignment(inliers, false);
    if (!refit) break;
    alignment = refit;
  }
  return alignment;
}

double CentreRmse(const std::vector<Correspondence>& pairs, const Sim3d& alignment) {
  double squared = 0;
  for (const Correspondence& pair : pairs) {
    squared += (alignment * pair.model_centre - pair.reference_centre).squaredNorm();
  }
  return std::sqrt(squared / pairs.size());
}

double PathLength(const std::vector<Eigen::Vector3d>& path) {
  double length = 0;
  for (std::size_t k = 1; k < path.size(); ++k) length += (path[k] - path[k - 1]).norm();
  return length;
}

}  // namespace

std::optional<TrajectoryError> EvaluateTrajectory(const Reconstruction& model,
                                                  const std::map<std::string, Rigid3d>& reference_cams_from_world,
                                                  bool metric, bool with_rotation) {
  std::vector<Correspondence> pairs;
  for (const image_t image_id : model.RegisteredImageIds()) {
    const Image& image = model.GetImage(image_id);
    const auto reference = reference_cams_from_world.find(image.name);
    if (reference == reference_cams_from_world.end()) continue;
    pairs.push_back({image.name, image.CentreInWorld(), reference->second.InverseTranslation(),
                     image.cam_from_world.rotation, reference->second.rotation});
  }
  // Capture order: the order of the path and of the relative pose errors.
  std::sort(pairs.begin(), pairs.end(), [](const Correspondence& a, const Correspondence& b) {
    return NaturalLess(a.name, b.name);
  });
  const std::optional<Sim3d> alignment = metric ? FitAlignment(pairs, true) : FitRobustSimilarity(pairs);
  if (!alignment) return std::nullopt;
  const std::optional<Sim3d> free_similarity = metric ? FitAlignment(pairs, false) : alignment;
  const std::optional<Sim3d> robust_similarity = metric ? FitRobustSimilarity(pairs) : alignment;

  TrajectoryError error;
  error.compared = pairs.size();
  error.similarity = !metric;
  error.scale = free_similarity ? free_similarity->scale : 1.0;
  error.similarity_ate_m = robust_similarity ? CentreRmse(pairs, *robust_similarity) : NAN;
  if (metric) error.unaligned_ate_m = CentreRmse(pairs, Sim3d());
  double rotation = 0, rpe = 0;
  std::vector<Eigen::Vector3d> model_path, reference_path;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const Correspondence& pair = pairs[k];
    const double distance = ((*alignment) * pair.model_centre - pair.reference_centre).norm();
    error.max_m = std::max(error.max_m, distance);
    // cam_from_reference = cam_from_model * model_from_reference.
    const Eigen::Quaterniond aligned = pair.model_rotation * alignment->rotation.conjugate();
    rotation += aligned.angularDistance(pair.reference_rotation) * kRadToDeg;
    model_path.push_back(alignment->scale * (alignment->rotation * pair.model_centre));
    reference_path.push_back(pair.reference_centre);
    if (k > 0) {
      const Eigen::Vector3d model_step = model_path[k] - model_path[k - 1];
      const Eigen::Vector3d reference_step = reference_path[k] - reference_path[k - 1];
      rpe += (model_step - reference_step).squaredNorm();
    }
  }
  error.ate_m = CentreRmse(pairs, *alignment);
  error.rotation_deg = with_rotation ? rotation / pairs.size() : NAN;
  error.rpe_m = pairs.size() > 1 ? std::sqrt(rpe / (pairs.size() - 1)) : 0.0;
  const double reference_length = PathLength(reference_path);
  error.path_length_ratio = reference_length > 0 ? PathLength(model_path) / reference_length : NAN;
  return error;
}

ModelEvaluation EvaluateModel(const std::string& label, Reconstruction* model, std::size_t num_images,
                              const std::map<std::string, Rigid3d>& navigation,
                              const std::map<std::string, Rigid3d>* truth, bool metric) {
  model->UpdatePointErrors();
  ModelEvaluation row;
  row.label = label;
  row.num_images = num_images;
  row.registered = model->NumRegisteredImages();
  row.points = model->Points3D().size();
  row.mean_track_length = model->MeanTrackLength();
  row.mean_reprojection_error_px = model->MeanReprojectionError();
  row.vs_navigation = EvaluateTrajectory(*model, navigation, metric, false);
  if (truth) row.vs_truth = EvaluateTrajectory(*model, *truth, metric, true);
  return row;
}

std::string EvaluationTable(const std::vector<ModelEvaluation>& rows) {
  const auto number = [](const std::optional<double>& value, const char* format) {
    return value && std::isfinite(*value) ? fmt::format(fmt::runtime(format), *value) : std::string("-");
  };
  std::ostringstream table;
  // Against the truth: after the alignment, with none (metric models), and after a similarity (the shape).
  table << "| model | N | N_c | points | L | RE (px) | ATE nav (m) | T (min) | ATE gt (m) | unaligned gt (m) | "
           "shape gt (mm) | rot gt (deg) | RPE gt (m) | scale gt |\n";
  table << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const ModelEvaluation& row : rows) {
    const auto nav = row.vs_navigation;
    const auto gt = row.vs_truth;
    const auto of_truth = [&](double TrajectoryError::*field, double unit = 1.0) {
      return gt ? std::optional(gt.value().*field * unit) : std::nullopt;
    };
    table << "| " << row.label << " | " << row.num_images << " | " << row.registered << " | " << row.points << " | "
          << number(row.mean_track_length, "{:.2f}") << " | " << number(row.mean_reprojection_error_px, "{:.3f}")
          << " | " << number(nav ? std::optional(nav->ate_m) : std::nullopt, "{:.3f}") << " | "
          << number(row.sfm_minutes, "{:.2f}") << " | " << number(of_truth(&TrajectoryError::ate_m), "{:.3f}") << " | "
          << number(of_truth(&TrajectoryError::unaligned_ate_m), "{:.3f}") << " | "
          << number(of_truth(&TrajectoryError::similarity_ate_m, 1000.0), "{:.2f}") << " | "
          << number(of_truth(&TrajectoryError::rotation_deg), "{:.3f}") << " | "
          << number(of_truth(&TrajectoryError::rpe_m), "{:.4f}") << " | "
          << number(of_truth(&TrajectoryError::scale), "{:.4f}") << " |\n";
  }
  return table.str();
}

}  // namespace uwsfm
