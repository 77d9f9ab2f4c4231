// The hierarchical mapper's cluster jobs beyond one process: on the ranks of `mpirun` (a worker
// killed mid-job included) and split for a batch scheduler (map --emit-jobs, local-sfm,
// map --collect). Each must give the model of the threaded run on the same survey.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io/colmap_model.h"
#include "tests/test_utils.h"

namespace uwsfm {
namespace {

namespace fs = std::filesystem;
using testing::ReadText;
using testing::RunCommand;
using testing::TempDir;
using testing::kUwsfm;

// Every run on one thread a process: the global steps then sum in one order.
const std::string kMapOptions = " --threads 1 map --cluster-size 30 --workspace ";
// Open MPI refuses root without these (the suite runs as root in CI).
const std::string kMpirun = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --oversubscribe -n 3 ";

// A 120-image geometry-only survey with priors, and its threaded model in sparse/.
const fs::path& Survey() {
  static const fs::path survey = testing::BuildOnce("distributed-survey", [](const fs::path& dir) {
    for (const std::string& command : {kUwsfm + " simulate --preset medium --images 120 --geometry-only --out " + dir.string(),
                                       kUwsfm + " priors --workspace " + dir.string(),
                                       kUwsfm + kMapOptions + dir.string()}) {
      const auto result = RunCommand(command);
      if (result.exit_code != 0) throw std::runtime_error(command + ": " + result.output);
    }
  });
  return survey;
}

// A copy of the survey without the threaded run's results.
fs::path FreshCopy(const TempDir& dir) {
  const fs::path copy = dir / "survey";
  fs::copy(Survey(), copy, fs::copy_options::recursive);
  fs::remove_all(copy / "sparse");
  fs::remove_all(copy / "clusters");
  fs::remove_all(copy / "reports");
  return copy;
}

// The same registered images, each camera centre within 1e-6 m of the threaded run's.
void ExpectThreadedModel(const fs::path& model) {
  const Reconstruction threaded = ReadModelText(Survey() / "sparse");
  const Reconstruction other = ReadModelText(model);
  ASSERT_EQ(other.RegisteredImageIds(), threaded.RegisteredImageIds());
  EXPECT_GT(threaded.NumRegisteredImages(), 100u);
  double largest = 0;
  for (const image_t id : threaded.RegisteredImageIds()) {
    largest = std::max(largest, (other.GetImage(id).CentreInWorld() - threaded.GetImage(id).CentreInWorld()).norm());
  }
  EXPECT_LT(largest, 1e-6);
  EXPECT_EQ(other.Points3D().size(), threaded.Points3D().size());
}

bool HaveMpi() {
#ifdef UWSFM_HAVE_MPI
  return RunCommand("command -v mpirun").exit_code == 0;
#else
  return false;
#endif
}

TEST(Distributed, ThreeMpiRanksGiveTheThreadedModel) {
  if (!HaveMpi()) UWSFM_SKIP_OR_FAIL("uwsfm built without MPI, or no mpirun (openmpi-bin)");
  TempDir dir;
  const fs::path survey = FreshCopy(dir);
  const auto run = RunCommand(kMpirun + kUwsfm + kMapOptions + survey.string() + " --mpi");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  ExpectThreadedModel(survey / "sparse");
  const auto map = nlohmann::json::parse(ReadText(survey / "reports" / "map.json"));
  EXPECT_EQ(map["hierarchical"]["retried_jobs"], 0);
  EXPECT_GT(map["hierarchical"]["clusters"].get<int>(), 3);
}

TEST(Distributed, AWorkerKilledMidJobIsRunAgainAndTheMapCompletes) {
  if (!HaveMpi()) UWSFM_SKIP_OR_FAIL("uwsfm built without MPI, or no mpirun (openmpi-bin)");
  TempDir dir;
  const fs::path survey = FreshCopy(dir);
  // The first job's worker process, killed as soon as it has started (its pid file).
  const std::string killer = "( for i in $(seq 600); do f=$(ls " + survey.string() +
                             "/clusters/*/worker.pid 2>/dev/null | head -1); "
                             "if [ -n \"$f\" ]; then kill -9 $(cat $f); echo killed > " + (dir / "killed").string() +
                             "; break; fi; sleep 0.05; done ) & ";
  const auto run =
      RunCommand("(" + killer + kMpirun + kUwsfm + kMapOptions + survey.string() + " --mpi; status=$?; wait; exit $status)");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  ASSERT_TRUE(fs::exists(dir / "killed")) << "no worker was killed";
  EXPECT_NE(run.output.find("running it again"), std::string::npos) << run.output;
  const auto map = nlohmann::json::parse(ReadText(survey / "reports" / "map.json"));
  EXPECT_GE(map["hierarchical"]["retried_jobs"].get<int>(), 1);
  EXPECT_TRUE(map["hierarchical"]["failed_clusters"].empty());
  ExpectThreadedModel(survey / "sparse");  // the job run again is the same job
}

TEST(Distributed, EmittedJobsRunOneByOneThenCollectedGiveTheThreadedModel) {
  TempDir dir;
  const fs::path survey = FreshCopy(dir);
  const auto emitted = RunCommand(kUwsfm + kMapOptions + survey.string() + " --emit-jobs");
  ASSERT_EQ(emitted.exit_code, 0) << emitted.output;
  EXPECT_NE(emitted.output.find("--collect"), std::string::npos) << emitted.output;
  ASSERT_TRUE(fs::exists(survey / "clusters" / "config.json"));
  // The jobs may run on hosts that share the disk, where SQLite's WAL does not work: the
  // database is left in rollback-journal mode, and the jobs open it read-only.
  const auto journal_mode = [&] {
    return RunCommand("sqlite3 " + (survey / "database.db").string() + " 'PRAGMA journal_mode'").output;
  };
  EXPECT_EQ(journal_mode(), "delete\n");
  EXPECT_FALSE(fs::exists(survey / "database.db-wal"));
  std::vector<fs::path> jobs;
  for (const auto& entry : fs::directory_iterator(survey / "clusters")) {
    if (entry.is_directory()) jobs.push_back(entry.path());
  }
  std::sort(jobs.begin(), jobs.end());
  ASSERT_GT(jobs.size(), 3u);
  // All but the last job as a batch scheduler's tasks would run them; --collect runs that one.
  for (std::size_t k = 0; k + 1 < jobs.size(); ++k) {
    const auto job = RunCommand(kUwsfm + " --threads 1 local-sfm --job " + jobs[k].string());
    ASSERT_EQ(job.exit_code, 0) << job.output;
    EXPECT_TRUE(fs::exists(jobs[k] / "report.json"));
  }
  EXPECT_EQ(journal_mode(), "delete\n");
  EXPECT_FALSE(fs::exists(survey / "database.db-wal"));
  const auto collected = RunCommand(kUwsfm + " --threads 1 map --workspace " + survey.string() + " --collect");
  ASSERT_EQ(collected.exit_code, 0) << collected.output;
  const std::string expected =
      "collected " + std::to_string(jobs.size() - 1) + " of " + std::to_string(jobs.size()) + " cluster jobs";
  EXPECT_NE(collected.output.find(expected), std::string::npos)
      << collected.output;
  ExpectThreadedModel(survey / "sparse");
  // Collected again: the first collect's revisit jobs are not taken for emitted ones.
  const auto again = RunCommand(kUwsfm + " --threads 1 map --workspace " + survey.string() + " --collect");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("collected " + std::to_string(jobs.size()) + " of " + std::to_string(jobs.size())),
            std::string::npos)
      << again.output;
  ExpectThreadedModel(survey / "sparse");
}

TEST(Distributed, ALocalSfmJobWithoutEmittedOptionsIsAClearError) {
  TempDir dir;
  const fs::path job = dir / "survey" / "clusters" / "0000";
  fs::create_directories(job);
  const auto result = RunCommand(kUwsfm + " local-sfm --job " + job.string());
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find("config.json: missing (run `uwsfm map --emit-jobs` first)"), std::string::npos)
      << result.output;
}

}  // namespace
}  // namespace uwsfm
