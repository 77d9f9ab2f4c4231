#pragma once

// The hierarchical mapper's cluster jobs across the ranks of an MPI run
// (`mpirun -n K uwsfm map --workspace WS --mpi`): rank 0 maps (clusters, weak areas, pose graph,
// merge, global BA) and hands each job to the next free rank; the others run the jobs they are
// given until told to stop. Every rank reads the database and writes the job folders on the
// shared workspace path, as on an HPC cluster's shared file system; a sub-model comes back as
// the job folder's files.

#include <string>

#include "mapper/cluster_jobs.h"

namespace uwsfm {

// MPI_Init on construction, MPI_Finalize on destruction; one per process.
class MpiSession {
 public:
  MpiSession(int* argc, char*** argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }

 private:
  int rank_ = 0, size_ = 1;
};

struct MpiJobOptions {
  // Runs of a job, each on another rank where one is free, before it is handed to the weak-area step.
  int max_attempts = 3;
};

// Rank 0's runner: each job to the next free worker rank; a job that fails or whose worker
// process dies (crash, out-of-memory kill) is run again on another, up to max_attempts.
class MpiClusterJobRunner : public ClusterJobRunner {
 public:
  MpiClusterJobRunner(const MpiSession& session, const MpiJobOptions& options);
  std::vector<ClusterJobOutcome> Run(const ClusterJobInputs& inputs, ClusterJobKind kind,
                                     const std::vector<std::vector<image_t>>& images,
                                     const std::vector<std::filesystem::path>& folders) override;
  // Tells every worker to stop (once the map needs no more jobs).
  void StopWorkers();

 private:
  const MpiSession& session_;
  MpiJobOptions options_;
};

// A worker rank: runs the jobs rank 0 sends until it says stop. Each job runs in a child
// process, so that a crash or an out-of-memory kill loses that job, not the rank.
void ServeClusterJobs(const MpiSession& session, const ClusterJobInputs& inputs);

}  // namespace uwsfm
