#include "mapper/eval_stage.h"

#include <fstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/colmap_model.h"
#include "io/database.h"
#include "io/ground_truth.h"

namespace uwsfm {
namespace {

nlohmann::json ToJson(const std::optional<TrajectoryError>& error) {
  if (!error) return nullptr;
  const auto finite = [](double value) { return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr); };
  return {{"compared", error->compared},
          {"ate_m", error->ate_m},
          {"similarity_ate_m", finite(error->similarity_ate_m)},
          {"unaligned_ate_m", finite(error->unaligned_ate_m)},
          {"max_m", error->max_m},
          {"rotation_deg", finite(error->rotation_deg)},
          {"scale", error->scale},
          {"path_length_ratio", finite(error->path_length_ratio)},
          {"rpe_m", error->rpe_m},
          {"alignment", error->similarity ? "similarity" : "rigid"}};
}

// What our mapper recorded of a model it wrote (a workspace's sparse/ folder, its report in the
// workspace's reports/map.json): whether it is metric, and its SfM time.
nlohmann::json ReadMapReport(const std::filesystem::path& model) {
  const std::filesystem::path folder = std::filesystem::absolute(model).lexically_normal();
  const std::filesystem::path path = folder.parent_path() / "reports" / "map.json";
  std::ifstream file(path);
  if (folder.filename() != "sparse" || !file) return nlohmann::json::object();
  try {
    return nlohmann::json::parse(file);
  } catch (const nlohmann::json::exception& error) {
    throw InputError(path.string() + ": " + error.what());
  }
}

}  // namespace

EvalResult RunEval(const EvalOptions& options) {
  const Workspace& workspace = options.workspace;
  if (!std::filesystem::exists(workspace.Database())) {
    throw InputError(workspace.Database().string() + ": no database (run priors, extract and match first)");
  }
  const Database database(workspace.Database().string());
  std::map<std::string, Rigid3d> navigation;
  const std::map<image_t, PosePrior> priors = database.ReadAllPosePriors();
  const std::vector<DatabaseImage> images = database.ReadAllImages();
  for (const DatabaseImage& image : images) {
    if (const auto prior = priors.find(image.image_id); prior != priors.end()) {
      navigation[image.name] = prior->second.cam_from_world;
    }
  }
  std::optional<std::map<std::string, Rigid3d>> truth;
  const std::filesystem::path truth_path = options.ground_truth.value_or(workspace.GroundTruth());
  if (options.ground_truth || std::filesystem::exists(truth_path)) truth = ReadGroundTruthPoses(truth_path.string());

  std::vector<std::filesystem::path> models = options.models;
  if (models.empty()) models.push_back(workspace.Sparse());
  EvalResult result;
  nlohmann::json json = nlohmann::json::array();
  for (const std::filesystem::path& directory : models) {
    if (!std::filesystem::exists(directory)) throw InputError(directory.string() + ": no such model folder");
    Reconstruction model = ReadModel(directory);
    const nlohmann::json map_report = ReadMapReport(directory);
    const bool metric = map_report.value("metric", false);
    ModelEvaluation row = EvaluateModel(directory.lexically_normal().string(), &model, images.size(), navigation,
                                        truth ? &*truth : nullptr, metric);
    if (map_report.contains("seconds")) {
      double seconds = 0;
      for (const auto& [phase, value] : map_report["seconds"].items()) seconds += value.get<double>();
      row.sfm_minutes = seconds / 60.0;
    }
    json.push_back({{"model", row.label},
                    {"N", row.num_images},
                    {"N_c", row.registered},
                    {"points", row.points},
                    {"L", row.mean_track_length},
                    {"RE_px", row.mean_reprojection_error_px},
                    {"T_min", row.sfm_minutes ? nlohmann::json(*row.sfm_minutes) : nlohmann::json(nullptr)},
                    {"metric", metric},
                    {"vs_navigation", ToJson(row.vs_navigation)},
                    {"vs_ground_truth", ToJson(row.vs_truth)}});
    result.rows.push_back(std::move(row));
  }
  result.table = EvaluationTable(result.rows);
  // The ablation our hierarchical mapper kept (map --ablation), for the workspace's model.
  nlohmann::json ablation = nullptr;
  const nlohmann::json ours = ReadMapReport(workspace.Sparse());
  if (ours.contains("hierarchical") && !ours["hierarchical"].value("ablation", nlohmann::json::array()).empty()) {
    std::string table =
        "\n| ablation (before the global BA) | N_c | points | L | RE (px) | RE, every observation (px) | dropped |\n"
        "|---|---:|---:|---:|---:|---:|---:|\n";
    for (const auto& row : ours["hierarchical"]["ablation"]) {
      table += fmt::format("| {} | {} | {} | {:.2f} | {:.3f} | {:.3f} | {:.1f}% |\n", row["method"].get<std::string>(),
                           row["registered"].get<std::size_t>(), row["points"].get<std::size_t>(),
                           row["mean_track_length"].get<double>(), row["mean_reprojection_error_px"].get<double>(),
                           row.value("mean_reprojection_error_all_px", NAN), 100 * row.value("dropped_fraction", NAN));
    }
    result.table += table;
    ablation = ours["hierarchical"]["ablation"];
  }
  std::filesystem::create_directories(workspace.Reports());
  WriteFileAtomically(workspace.Reports() / "eval.json", nlohmann::json{{"models", json}, {"ablation", ablation}, {"table", result.table}}.dump(2) + "\n");
  return result;
}

}  // namespace uwsfm
