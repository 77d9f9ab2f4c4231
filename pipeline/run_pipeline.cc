#include "pipeline/run_pipeline.h"

#include <chrono>
#include <ctime>
#include <fstream>

#include <nlohmann/json.hpp>
#include <spdlog/fmt/fmt.h>

#include "core/error.h"
#include "core/logging.h"
#include "dense/dense_evaluation.h"
#include "io/atomic_file.h"
#include "io/colmap_model.h"
#include "mapper/cluster_stage.h"
#include "pipeline/export_stage.h"
#include "pipeline/peak_memory.h"
#include "pipeline/report_stage.h"
#include "pipeline/run_state.h"

namespace uwsfm {
namespace {

std::string UtcNow() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

std::string FailedList(const std::vector<std::string>& failed) {
  return failed.empty() ? "" : fmt::format(", {} skipped (first: {})", failed.size(), failed.front());
}

// An images stage's options for this run: its workspace, threads, and whether to redo what an
// earlier run stored.
template <typename StageOptions>
StageOptions ForRun(StageOptions stage, const RunOptions& options, bool redo) {
  stage.workspace = options.workspace;
  stage.threads = options.threads;
  stage.overwrite |= redo;
  return stage;
}

// Colour normalization is for artificially lit underwater images, not for those with GPS fixes.
bool NormalizeApplies(const RunConfig& config) {
  return !(config.priors.from_exif && config.normalize.skip_for_exif_gps);
}

// One stage's work on the workspace; `redo` where earlier results must not be kept.
std::string RunStage(std::string_view stage, const RunOptions& options, bool redo) {
  const RunConfig& config = options.config;
  const Workspace& workspace = options.workspace;
  if (stage == "priors") {
    PriorsOptions priors = config.priors;
    priors.workspace = workspace;
    const PriorsSummary summary = RunPriors(priors);
    return fmt::format("{} images, {} with a prior ({} with attitude), {} without", summary.num_images,
                       summary.with_prior, summary.with_attitude, summary.images_without_prior.size());
  }
  if (stage == "normalize") {
    const NormalizeSummary summary = RunNormalize(ForRun(config.normalize, options, redo));
    return fmt::format("{} images, {} written, {} kept{}; non-uniformity {:.3f} -> {:.3f}", summary.num_images,
                       summary.written, summary.already_done, FailedList(summary.failed), summary.uniformity_before,
                       summary.uniformity_after);
  }
  if (stage == "extract") {
    ExtractOptions extract = ForRun(config.extract, options, redo);
    // Normalized images where the normalize stage applies (it ran before this one).
    extract.use_normalized &= NormalizeApplies(options.config) && std::filesystem::exists(workspace.Normalized());
    const ExtractSummary summary = RunExtract(extract);
    return fmt::format("{} images, {} extracted ({:.0f} features each), {} kept{}", summary.num_images,
                       summary.extracted, summary.mean_features, summary.already_done, FailedList(summary.failed));
  }
  if (stage == "match") {
    const MatchSummary summary = RunMatch(ForRun(config.match, options, redo));
    return fmt::format("{} pairs, {} matched, {} kept, {} verified ({:.0f} inliers each); {} images without a "
                       "verified pair",
                       summary.pairs, summary.matched, summary.already_done, summary.verified, summary.mean_inliers,
                       summary.images_without_verified_pair.size());
  }
  if (stage == "cluster") {
    const ClusterSummary summary = RunCluster({workspace, config.map.hierarchical.clustering});
    return fmt::format("{} cluster jobs of {} to {} images ({} of {} images in one)", summary.sizes.size(),
                       summary.sizes.empty() ? 0 : *std::min_element(summary.sizes.begin(), summary.sizes.end()),
                       summary.sizes.empty() ? 0 : *std::max_element(summary.sizes.begin(), summary.sizes.end()),
                       summary.clustered, summary.images);
  }
  if (stage == "map") {
    MapOptions map = config.map;
    map.workspace = workspace;
    map.threads = options.threads;
    const MapSummary summary = RunMap(map);
    return fmt::format("{}: {} of {} images registered, {} points, L {:.2f}, RE {:.3f} px", summary.mode,
                       summary.registered, summary.num_images, summary.points, summary.mean_track_length,
                       summary.mean_reprojection_error_px);
  }
  if (stage == "dense") {
    const DenseSummary summary = RunDense(ForRun(config.dense, options, redo));
    std::string line = fmt::format("{} depth maps ({} computed, {:.1f} s each; {} kept{}), {} fused points",
                                   summary.computed + summary.already_done, summary.computed,
                                   summary.seconds_per_image, summary.already_done, FailedList(summary.failed),
                                   summary.points);
    if (summary.dem_cells > 0) line += fmt::format("; DEM of {:.3f} m cells", summary.dem.cell);
    if (summary.orthomosaic_cells > 0) line += fmt::format(", orthomosaic of {:.4f} m", summary.orthomosaic.cell);
    return line;
  }
  if (stage == "eval") {
    EvalOptions eval = config.eval;
    eval.workspace = workspace;
    const EvalResult result = RunEval(eval);
    if (result.rows.empty()) return "no model";
    const ModelEvaluation& row = result.rows.front();
    std::string line = fmt::format("N_c {} of {}", row.registered, row.num_images);
    if (row.vs_navigation) line += fmt::format(", ATE against the navigation {:.3f} m", row.vs_navigation->ate_m);
    if (row.vs_truth) line += fmt::format(", against the truth {:.3f} m", row.vs_truth->ate_m);
    if (const std::optional<DenseEvaluation> dense = RunDenseEval(workspace)) line += "; " + DenseEvaluationLine(*dense);
    return line;
  }
  if (stage == "report") return RunReport(workspace, config.report).summary;
  if (stage == "export") return RunExport(workspace, config.exports, options.threads).summary;
  throw std::logic_error("unknown stage");
}

// The registered images of the workspace's model: the count map.json gives beside it, or the
// model's own (a model from elsewhere) without reading its points when it does.
std::size_t RegisteredImages(const Workspace& workspace) {
  const std::filesystem::path map_json = workspace.Reports() / "map.json";
  if (std::filesystem::exists(map_json)) {
    std::ifstream in(map_json);
    const nlohmann::json map = nlohmann::json::parse(in, nullptr, false);
    if (map.is_object() && map.contains("registered") && map["registered"].is_number_unsigned()) {
      return map["registered"].get<std::size_t>();
    }
  }
  return ReadModel(workspace.Sparse()).RegisteredImageIds().size();
}

// Why a stage cannot apply to this workspace, or empty.
std::string NotApplicable(std::string_view stage, const Workspace& workspace, const RunConfig& config) {
  const bool navigation = config.priors.from_exif || std::filesystem::exists(workspace.Navigation());
  if (stage == "cluster" && (config.map.mode != "hierarchical" || !config.map.use_priors || !navigation)) {
    return "the incremental mapper takes no clusters (mode incremental, or no navigation)";
  }
  const bool images_stage = stage == "normalize" || stage == "extract" || stage == "match";
  if (images_stage && !std::filesystem::is_directory(workspace.Images())) {
    return "no images/ folder: the database's features and matches are used";
  }
  if (stage == "normalize" && !NormalizeApplies(config)) {
    return "priors from EXIF GPS: images taken in air (normalize.skip_for_exif_gps)";
  }
  if (stage == "dense") {
    if (!std::filesystem::is_directory(workspace.Images())) return "no images/ folder: no dense products";
    if (config.dense.run_max_images <= 0) return "dense.run_max_images is 0: run `uwsfm dense`";
    if (HasModel(workspace.Sparse())) {
      const std::size_t registered = RegisteredImages(workspace);
      if (registered > static_cast<std::size_t>(config.dense.run_max_images)) {
        return fmt::format("{} registered images, more than dense.run_max_images ({}): run `uwsfm dense`", registered,
                           config.dense.run_max_images);
      }
    }
  }
  if (stage == "priors" && !navigation) {
    return "no nav.csv: the model will be up to a similarity";
  }
  return "";
}

}  // namespace

bool RunSummary::NothingToDo() const {
  for (const StageOutcome& stage : stages) {
    if (stage.status == StageOutcome::Status::kRan) return false;
  }
  return true;
}

RunSummary RunPipeline(const RunOptions& options, const std::function<void(const StageOutcome&)>& on_stage) {
  const Workspace& workspace = options.workspace;
  if (!std::filesystem::is_directory(workspace.root)) {
    throw InputError(workspace.root.string() + ": no such workspace folder");
  }
  if (options.from &&
      std::find(kRunStages.begin(), kRunStages.end(), std::string_view(*options.from)) == kRunStages.end()) {
    throw InputError("--from " + *options.from + ": unknown stage (priors, normalize, extract, match, cluster, map, "
                     "dense, eval, report, export)");
  }
  const nlohmann::json config = RunConfigToJson(options.config);
  if (const int stale = RemoveStaleTemporaryFiles(workspace.root); stale > 0) {
    spdlog::info("run: removed {} temporary files an interrupted run left", stale);
  }
  RunState state = ReadRunState(workspace);
  RunSummary summary;
  bool redo = false;  // an earlier stage ran again (or --from reached): every later one redoes its work
  for (const std::string_view stage_name : kRunStages) {
    const std::string stage(stage_name);
    if (options.from && *options.from == stage) redo = true;
    StageOutcome outcome;
    outcome.stage = stage;
    const auto record = state.stages.find(stage);
    const bool finished = record != state.stages.end();
    const bool same_options = finished && record->second.config == StageConfig(config, stage);
    if (const std::string reason = NotApplicable(stage, workspace, options.config); !reason.empty()) {
      outcome.status = StageOutcome::Status::kNotApplicable;
      outcome.summary = reason;
      if (finished) state.stages.erase(stage);
    } else if (finished && same_options && !redo) {
      outcome.status = StageOutcome::Status::kSkipped;
      outcome.summary = "finished " + record->second.finished + ": " + record->second.summary;
      outcome.seconds = record->second.seconds;
      outcome.peak_memory_mb = record->second.peak_memory_mb;
    } else {
      // Not finished: it resumes its own partial work. Finished, but with other options (or
      // before an earlier stage ran again): nothing of that run is kept.
      redo = redo || finished;
      state.stages.erase(stage);
      WriteRunState(workspace, state);
      spdlog::info("run: {} ...", stage);
      ResetPeakMemory();
      const auto start = std::chrono::steady_clock::now();
      outcome.summary = RunStage(stage, options, redo);
      outcome.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      outcome.peak_memory_mb = PeakMemoryMb();
      state.stages[stage] = {StageConfig(config, stage), UtcNow(), outcome.seconds, outcome.peak_memory_mb, outcome.summary};
      WriteRunState(workspace, state);
      WriteStageLog(workspace, state);
      redo = true;  // what follows used this stage's output
    }
    if (on_stage) on_stage(outcome);
    summary.stages.push_back(outcome);
  }
  return summary;
}

}  // namespace uwsfm
