#include "mapper/local_solver.h"

#include "core/error.h"
#include "core/logging.h"
#include "mapper/incremental_models.h"

namespace uwsfm {

std::string LocalSolverName(LocalSolver solver) {
  return solver == LocalSolver::kGlobal ? "global" : "incremental";
}

LocalSolver ParseLocalSolver(const std::string& name) {
  if (name == "global") return LocalSolver::kGlobal;
  if (name == "incremental") return LocalSolver::kIncremental;
  throw InputError("local solver '" + name + "': unknown (global or incremental)");
}

Reconstruction SolveLocally(const Database& database, const std::map<image_t, PosePrior>& priors,
                            const std::vector<image_t>& images, const LocalSolverOptions& options,
                            LocalSolverReport* report, RigExtrinsic* rig) {
  *report = {};
  if (options.solver == LocalSolver::kGlobal) {
    GlobalMapperReport global;
    Reconstruction model = RunGlobalMapper(database, priors, images, options.global, &global, rig);
    report->seconds = global.seconds;
    if (global.passed) {
      report->solver = "global";
      report->num_images = global.num_images;
      report->registered = global.registered;
      report->points = global.points;
      report->mean_track_length = global.mean_track_length;
      report->mean_reprojection_error_px = global.mean_reprojection_error_px;
      report->unregistered = global.unregistered;
      return model;
    }
    report->fallback = global.failure;
    spdlog::warn("map: the global solve of {} images failed its check ({}): the incremental solver instead",
                 global.num_images, global.failure);
  }
  report->solver = "incremental";
  IncrementalModelsReport models;
  Reconstruction model = RunIncrementalModels(database, priors, images, options.incremental, &models, nullptr, rig);
  for (const auto& [phase, seconds] : models.total.seconds) report->seconds[phase] += seconds;
  report->num_images = models.total.num_images;
  report->registered = models.total.registered;
  report->points = models.total.points;
  report->mean_track_length = models.total.mean_track_length;
  report->mean_reprojection_error_px = models.total.mean_reprojection_error_px;
  report->unregistered = models.total.unregistered;
  return model;
}

}  // namespace uwsfm
