#include "distributed/mpi_cluster_jobs.h"

#include <mpi.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstring>
#include <deque>
#include <map>
#include <fstream>
#include <set>
#include <thread>

#include <fmt/format.h>

#include "core/logging.h"
#include "io/atomic_file.h"
#include "mapper/cluster_stage.h"

namespace uwsfm {
namespace {

enum Tag : int { kJob = 1, kResult = 2, kStop = 3 };

void SendText(const std::string& text, int rank, int tag) {
  MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, rank, tag, MPI_COMM_WORLD);
}

// Waits for a message without spinning: Open MPI's blocking probe polls at full speed, which
// would take a core from the jobs (rank 0 waiting on them) and from rank 0's global steps (the
// workers waiting for jobs) wherever ranks share a node.
void WaitForMessage(int source, int tag, MPI_Status* status) {
  for (int arrived = 0;;) {
    MPI_Iprobe(source, tag, MPI_COMM_WORLD, &arrived, status);
    if (arrived) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

// The next message of `tag` from `source` (MPI_ANY_SOURCE: any), whatever its length.
std::string ReceiveText(int source, int tag, MPI_Status* status) {
  WaitForMessage(source, tag, status);
  int length = 0;
  MPI_Get_count(status, MPI_CHAR, &length);
  std::string text(static_cast<std::size_t>(length), '\0');
  MPI_Recv(text.data(), length, MPI_CHAR, status->MPI_SOURCE, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return text;
}

// A job's message to a worker: its kind on the first line (the worker holds both kinds'
// options), then its folder.
std::string JobMessage(ClusterJobKind kind, const std::filesystem::path& folder) {
  return fmt::format("{}\n{}", kind == ClusterJobKind::kRevisit ? "revisit" : "cluster", folder.string());
}

std::pair<ClusterJobKind, std::filesystem::path> ParseJobMessage(const std::string& message) {
  const std::size_t end = message.find('\n');
  if (end == std::string::npos) throw std::logic_error("a cluster job's message without its kind: " + message);
  const bool revisit = message.compare(0, end, "revisit") == 0;
  return {revisit ? ClusterJobKind::kRevisit : ClusterJobKind::kCluster, message.substr(end + 1)};
}

// One job in a child process: "" on success, else why it failed.
std::string RunJobInChild(const ClusterJobInputs& inputs, ClusterJobKind kind, const std::filesystem::path& folder) {
  const pid_t pid = fork();
  if (pid == 0) {
    int code = 0;
    try {
      WriteFileAtomically(folder / "worker.pid", std::to_string(getpid()) + "\n");
      RunClusterJob(inputs, kind, ReadClusterJobImages(folder, inputs.names), folder);
    } catch (const std::exception& error) {
      std::ofstream(folder / "error.txt") << error.what() << "\n";
      code = 1;
    }
    _exit(code);  // no MPI, no destructors of the parent's state in the child
  }
  if (pid < 0) return "cannot start the job's process";
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return "";
  if (WIFSIGNALED(status)) return fmt::format("the job's process died ({})", strsignal(WTERMSIG(status)));
  std::ifstream error(folder / "error.txt");
  std::string message;
  std::getline(error, message);
  return message.empty() ? "the job failed" : message;
}

}  // namespace

MpiSession::MpiSession(int* argc, char*** argv) {
  MPI_Init(argc, argv);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() { MPI_Finalize(); }

MpiClusterJobRunner::MpiClusterJobRunner(const MpiSession& session, const MpiJobOptions& options)
    : session_(session), options_(options) {}

std::vector<ClusterJobOutcome> MpiClusterJobRunner::Run(const ClusterJobInputs& inputs, ClusterJobKind kind,
                                                        const std::vector<std::vector<image_t>>& images,
                                                        const std::vector<std::filesystem::path>& folders) {
  std::vector<ClusterJobOutcome> outcomes(images.size());
  std::vector<std::set<int>> failed_on(images.size());  // the ranks a job failed on
  std::deque<std::size_t> queue;
  for (std::size_t k = 0; k < images.size(); ++k) {
    if (folders[k].empty()) throw std::logic_error("MPI cluster jobs need job folders");
    WriteClusterImageList(folders[k], images[k], inputs.names);
    queue.push_back(k);
  }
  std::deque<int> free_ranks;
  for (int rank = 1; rank < session_.size(); ++rank) free_ranks.push_back(rank);
  std::map<int, std::size_t> running;  // job by rank
  while (!queue.empty() || !running.empty()) {
    // Hand out what can go out: a job to a rank it has not failed on, where there is one.
    for (auto job = queue.begin(); job != queue.end() && !free_ranks.empty();) {
      auto rank = std::find_if(free_ranks.begin(), free_ranks.end(), [&](int r) { return !failed_on[*job].count(r); });
      if (rank == free_ranks.end() && failed_on[*job].size() + 1 < static_cast<std::size_t>(session_.size())) {
        ++job;  // wait for a rank it has not failed on
        continue;
      }
      if (rank == free_ranks.end()) rank = free_ranks.begin();
      ++outcomes[*job].attempts;
      SendText(JobMessage(kind, folders[*job]), *rank, kJob);
      running[*rank] = *job;
      free_ranks.erase(rank);
      job = queue.erase(job);
    }
    MPI_Status status;
    const std::string error = ReceiveText(MPI_ANY_SOURCE, kResult, &status);
    const int rank = status.MPI_SOURCE;
    const std::size_t job = running.at(rank);
    running.erase(rank);
    free_ranks.push_back(rank);
    if (error.empty()) {
      const int attempts = outcomes[job].attempts;
      outcomes[job] = ReadClusterJobResult(folders[job]);
      outcomes[job].attempts = attempts;
      if (outcomes[job].model) continue;
      outcomes[job].error = "the job left no sub-model";
    } else {
      outcomes[job].error = error;
    }
    failed_on[job].insert(rank);
    if (outcomes[job].attempts < options_.max_attempts) {
      spdlog::warn("map: cluster job {} failed on rank {} ({}); running it again", folders[job].filename().string(),
                   rank, outcomes[job].error);
      queue.push_back(job);
    }
  }
  return outcomes;
}

void MpiClusterJobRunner::StopWorkers() {
  for (int rank = 1; rank < session_.size(); ++rank) SendText("", rank, kStop);
}

void ServeClusterJobs(const MpiSession& session, const ClusterJobInputs& inputs) {
  for (;;) {
    MPI_Status status;
    WaitForMessage(0, MPI_ANY_TAG, &status);
    if (status.MPI_TAG == kStop) {
      ReceiveText(0, kStop, &status);
      return;
    }
    const auto [kind, folder] = ParseJobMessage(ReceiveText(0, kJob, &status));
    spdlog::debug("map: rank {} runs cluster job {}", session.rank(), folder.string());
    SendText(RunJobInChild(inputs, kind, folder), 0, kResult);
  }
}

}  // namespace uwsfm
