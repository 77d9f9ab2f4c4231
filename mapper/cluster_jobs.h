#pragma once

// A cluster job of the hierarchical mapper: a folder WS/clusters/NNNN with images.txt in, the
// sub-model out in sparse/ (COLMAP text) and report.json. Jobs are independent, so they run on
// this process's threads, on the ranks of an MPI run (distributed/) or as the tasks of a batch
// scheduler's array (`uwsfm local-sfm --job`), all through the same RunClusterJob.

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/pose_prior.h"
#include "core/reconstruction.h"
#include "mapper/local_solver.h"

namespace uwsfm {

class Database;

// A job of the normalized cut's clusters, or of a weak-area revisit: their global results are
// checked differently (WeakAreaOptions::min_registered_fraction).
enum class ClusterJobKind { kCluster, kRevisit };

// What every job of a run reads: the same for all, on every machine.
struct ClusterJobInputs {
  const Database& database;
  const std::map<image_t, PosePrior>& priors;
  const std::map<image_t, std::string>& names;  // image names by id
  LocalSolverOptions options;                    // a cluster's: ClusterJobOptions of the hierarchical options
  double revisit_min_registered_fraction;        // WeakAreaOptions::min_registered_fraction

  // A job's options: a revisit's are a cluster's but for its global result's check.
  LocalSolverOptions For(ClusterJobKind kind) const {
    LocalSolverOptions job = options;
    if (kind == ClusterJobKind::kRevisit) job.global.check.min_registered_fraction = revisit_min_registered_fraction;
    return job;
  }
};

// The local solver on the images, the sub-model also written to `folder` where given (with the
// solver that made it in report.json). Throws where no model of two images forms.
std::unique_ptr<Reconstruction> RunClusterJob(const ClusterJobInputs& inputs, ClusterJobKind kind,
                                              const std::vector<image_t>& images, const std::filesystem::path& folder,
                                              LocalSolverReport* report = nullptr);

// The job's images from its images.txt (by name, through `names`).
std::vector<image_t> ReadClusterJobImages(const std::filesystem::path& folder, const std::map<image_t, std::string>& names);

struct ClusterJobOutcome {
  std::unique_ptr<Reconstruction> model;  // null: the job failed
  std::string error;                      // why, where it failed
  int attempts = 0;                       // runs it took (retries on other workers)
  std::string solver, fallback;           // LocalSolverReport's, where it has a model
};

// What a finished job left in its folder: the sub-model and its solver; no model where it left
// none (not run, or failed).
ClusterJobOutcome ReadClusterJobResult(const std::filesystem::path& folder);

// Runs a batch of jobs: images[k] with its folder folders[k] (empty paths: in memory only).
class ClusterJobRunner {
 public:
  virtual ~ClusterJobRunner() = default;
  virtual std::vector<ClusterJobOutcome> Run(const ClusterJobInputs& inputs, ClusterJobKind kind,
                                             const std::vector<std::vector<image_t>>& images,
                                             const std::vector<std::filesystem::path>& folders) = 0;
};

// The jobs on this process's threads, one job a thread.
class ThreadedClusterJobRunner : public ClusterJobRunner {
 public:
  explicit ThreadedClusterJobRunner(int threads) : threads_(threads) {}
  std::vector<ClusterJobOutcome> Run(const ClusterJobInputs& inputs, ClusterJobKind kind,
                                     const std::vector<std::vector<image_t>>& images,
                                     const std::vector<std::filesystem::path>& folders) override;

 private:
  int threads_;
};

}  // namespace uwsfm
