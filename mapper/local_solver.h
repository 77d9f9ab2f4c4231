#pragma once

// The local SfM of a set of images (a cluster, a revisit area): images and priors in, a
// sub-model in the world frame and its report out. Cluster jobs, the revisit, MPI ranks and
// batch jobs call SolveLocally and never need to know which solver is behind it.

#include <map>
#include <string>
#include <vector>

#include "core/pose_prior.h"
#include "core/reconstruction.h"
#include "mapper/global_mapper.h"
#include "mapper/incremental_mapper.h"

namespace uwsfm {

class Database;

enum class LocalSolver {
  kGlobal,       // rotation averaging, global positioning from the navigation, one BA (RunGlobalMapper)
  kIncremental,  // the paper's navigation-aided incremental SfM (RunIncrementalModels)
};

// "global" or "incremental"; the parser throws InputError naming the value.
std::string LocalSolverName(LocalSolver solver);
LocalSolver ParseLocalSolver(const std::string& name);

struct LocalSolverOptions {
  LocalSolver solver = LocalSolver::kGlobal;
  IncrementalMapperOptions incremental;  // also where a global result fails its check
  GlobalMapperOptions global;
};

struct LocalSolverReport {
  std::string solver;    // what made the model: "global" or "incremental"
  std::string fallback;  // the global result's failure, where the incremental solver then ran
  std::size_t num_images = 0, registered = 0, points = 0;
  double mean_track_length = 0, mean_reprojection_error_px = 0;
  std::vector<std::string> unregistered;  // named
  std::map<std::string, double> seconds;  // per phase, of every solver that ran
};

// The chosen solver on the images; a global result that fails its check (GlobalResultCheck) is
// logged and replaced by the incremental solver's (its pieces joined in the world frame).
Reconstruction SolveLocally(const Database& database, const std::map<image_t, PosePrior>& priors,
                            const std::vector<image_t>& images, const LocalSolverOptions& options,
                            LocalSolverReport* report, RigExtrinsic* rig = nullptr);

}  // namespace uwsfm
