// The `uwsfm` command as a user meets it: help, version, summaries, and one-line errors with a
// non-zero exit that leave earlier output intact.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <random>
#include <regex>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/calibration.h"
#include "tests/test_utils.h"

namespace uwsfm {
namespace {

using testing::ReadText;
using testing::RunCommand;
using testing::TempDir;
using testing::WriteText;
using testing::kUwsfm;

TEST(Cli, VersionAndHelp) {
  const auto version = RunCommand(kUwsfm + " --version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_NE(version.output.find("uwsfm "), std::string::npos);
  const auto help = RunCommand(kUwsfm + " --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("priors"), std::string::npos);
  EXPECT_NE(help.output.find("--threads"), std::string::npos);
  const auto priors_help = RunCommand(kUwsfm + " priors --help");
  EXPECT_EQ(priors_help.exit_code, 0);
  EXPECT_NE(priors_help.output.find("--origin"), std::string::npos);
  EXPECT_NE(RunCommand(kUwsfm + " no-such-stage").exit_code, 0);
  EXPECT_NE(RunCommand(kUwsfm + " priors").exit_code, 0);  // --workspace is required
}

class CliPriors : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* name : {"a.jpg", "b.jpg"}) {
      std::filesystem::create_directories(dir_ / "images");
      cv::imwrite((dir_ / "images" / name).string(), cv::Mat(30, 40, CV_8UC3, cv::Scalar(1, 2, 3)));
    }
    WriteText(dir_ / "camera.yaml", "%YAML:1.0\n---\nmodel: PINHOLE\nwidth: 40\nheight: 30\nparams: [30, 30, 20, 15]\n");
    WriteText(dir_ / "rig.yaml", "%YAML:1.0\n---\nbody_from_camera_rotation: [1, 0, 0, 0]\nbody_from_camera_translation: [0, 0, 0]\n");
    WriteText(dir_ / "nav.csv", "image,lat,lon,depth,yaw,pitch,roll\na.jpg,54.0,10.0,30,0,0,0\nb.jpg,54.0001,10.0,30,0,0,0\n");
  }
  std::string Run(const std::string& arguments = "") const {
    return kUwsfm + " priors --workspace " + dir_.path().string() + " " + arguments;
  }
  TempDir dir_;
};

TEST_F(CliPriors, PrintsASummary) {
  const auto result = RunCommand(Run("--origin 54.0,10.0"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("priors: 2 images, 2 with a prior (2 with attitude), 0 without"), std::string::npos)
      << result.output;
  EXPECT_NE(result.output.find("origin: lat 54.00000000, lon 10.00000000"), std::string::npos);
  EXPECT_NE(result.output.find("north 0.00..11.13 m"), std::string::npos) << result.output;
  EXPECT_TRUE(std::filesystem::exists(dir_ / "priors.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir_ / "database.db"));
}

TEST_F(CliPriors, BadInputGivesOneLineAndExitCode2AndKeepsEarlierOutput) {
  ASSERT_EQ(RunCommand(Run()).exit_code, 0);
  const std::string priors = ReadText(dir_ / "priors.csv");
  WriteText(dir_ / "nav.csv", "image,lat,lon,depth,yaw,pitch,roll\na.jpg,54.0,10.0,30,0,0,0\nb.jpg,54.0001,abc,30,0,0,0\n");
  const auto result = RunCommand(Run());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(result.output, "uwsfm: error: " + (dir_ / "nav.csv").string() +
                               ":3:3: field 'lon' is not a finite number: 'abc'\n");
  EXPECT_EQ(ReadText(dir_ / "priors.csv"), priors);

  WriteText(dir_ / "nav.csv", "image,lat,lon,depth\na.jpg,54.0,10.0,30\n");
  WriteText(dir_ / "rig.yaml", "%YAML:1.0\n---\nbody_from_camera_rotation: [1, 0, 0]\nbody_from_camera_translation: [0, 0, 0]\n");
  const auto rig = RunCommand(Run());
  EXPECT_EQ(rig.exit_code, 2);
  EXPECT_NE(rig.output.find("rig.yaml:3: field 'body_from_camera_rotation' needs 4 numbers, got 3"), std::string::npos)
      << rig.output;
  EXPECT_EQ(ReadText(dir_ / "priors.csv"), priors);
}

TEST_F(CliPriors, UnknownCameraModelIsNamed) {
  WriteText(dir_ / "camera.yaml", "%YAML:1.0\n---\nmodel: FISHEYE_9000\nwidth: 40\nheight: 30\nparams: [30, 30, 20, 15]\n");
  const auto result = RunCommand(Run());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.output.find("unknown camera model 'FISHEYE_9000'"), std::string::npos) << result.output;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "priors.csv"));
}

TEST_F(CliPriors, BadLogLevelIsRefused) {
  const auto result = RunCommand(kUwsfm + " --log-level loud priors --workspace " + dir_.path().string());
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.output.find("unknown log level 'loud'"), std::string::npos) << result.output;
}

// --threads and --log-level before the sub-command or after it: the same options.
TEST_F(CliPriors, SharedOptionsMayFollowTheSubCommand) {
  const auto after = RunCommand(Run("--threads 1"));
  EXPECT_EQ(after.exit_code, 0) << after.output;
  EXPECT_NE(after.output.find("priors: 2 images"), std::string::npos) << after.output;
  const auto log_level = RunCommand(Run("--log-level loud"));
  EXPECT_NE(log_level.exit_code, 0);
  EXPECT_NE(log_level.output.find("unknown log level 'loud'"), std::string::npos) << log_level.output;
  const auto threads = RunCommand(Run("--threads many"));
  EXPECT_NE(threads.exit_code, 0);
  EXPECT_NE(threads.output.find("--threads"), std::string::npos) << threads.output;
}

}  // namespace
}  // namespace uwsfm

namespace uwsfm {
namespace {

TEST(CliSimulate, HelpListsPresetsAndARunWritesAWorkspace) {
  const auto help = testing::RunCommand(kUwsfm + " simulate --help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* preset : {"easy", "medium", "featureless", "turbid", "nodules"}) {
    EXPECT_NE(help.output.find(std::string("  ") + preset + ": "), std::string::npos) << preset;
  }
  // Each preset lists the parameters it sets.
  EXPECT_NE(help.output.find("trajectory.side_overlap=0.6"), std::string::npos) << help.output;
  EXPECT_NE(help.output.find("seafloor_depth_m=4100.0"), std::string::npos);
  testing::TempDir dir;
  const auto run = testing::RunCommand(kUwsfm + " --threads 2 simulate --preset featureless --tracks 2 --track-length 4 "
                                       "--width 320 --height 240 --set navigation.usbl_noise_m=2 --out " +
                                       dir.path().string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("simulate: preset featureless"), std::string::npos);
  EXPECT_NE(run.output.find("[simulate] "), std::string::npos);  // progress on stderr
  for (const char* file : {"nav.csv", "gt_poses.csv", "camera.yaml", "rig.yaml", "sim.json", "images/img_00001.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / file)) << file;
  }
  EXPECT_NE(testing::ReadText(dir / "sim.json").find("\"usbl_noise_m\": 2"), std::string::npos);
  const auto priors = testing::RunCommand(kUwsfm + " priors --workspace " + dir.path().string());
  EXPECT_EQ(priors.exit_code, 0) << priors.output;
}

TEST(CliSimulate, BadOptionsGiveOneLineAndExitCode2) {
  testing::TempDir dir;
  const auto preset = testing::RunCommand(kUwsfm + " simulate --preset murky --out " + dir.path().string());
  EXPECT_EQ(preset.exit_code, 2);
  EXPECT_EQ(preset.output, "uwsfm: error: unknown preset 'murky' (known: easy, featureless, medium, nodules, turbid)\n");
  const auto set = testing::RunCommand(kUwsfm + " simulate --set terrain.colour=3 --out " + dir.path().string());
  EXPECT_EQ(set.exit_code, 2);
  EXPECT_NE(set.output.find("--set terrain.colour: unknown parameter"), std::string::npos) << set.output;
}

}  // namespace
}  // namespace uwsfm

namespace uwsfm {
namespace {

TEST(CliFeatures, NormalizeExtractMatchOnASimulatedSurvey) {
  testing::TempDir dir;
  const std::string ws = dir.path().string();
  ASSERT_EQ(testing::RunCommand(kUwsfm + " simulate --tracks 2 --track-length 5 --width 320 --height 240 --out " + ws).exit_code, 0);
  ASSERT_EQ(testing::RunCommand(kUwsfm + " priors --workspace " + ws).exit_code, 0);
  const auto normalize = testing::RunCommand(kUwsfm + " normalize --workspace " + ws);
  ASSERT_EQ(normalize.exit_code, 0) << normalize.output;
  EXPECT_NE(normalize.output.find("illumination non-uniformity"), std::string::npos);
  const auto extract = testing::RunCommand(kUwsfm + " extract --workspace " + ws + " --use-normalized --max-features 800");
  ASSERT_EQ(extract.exit_code, 0) << extract.output;
  std::smatch features;
  ASSERT_TRUE(std::regex_search(extract.output, features, std::regex("extracted \\(([0-9]+) features each\\)"))) << extract.output;
  EXPECT_LE(std::stoi(features[1]), 800);  // --max-features
  EXPECT_GT(std::stoi(features[1]), 300);
  const auto match = testing::RunCommand(kUwsfm + " match --workspace " + ws);
  ASSERT_EQ(match.exit_code, 0) << match.output;
  EXPECT_NE(match.output.find(" verified ("), std::string::npos) << match.output;
  EXPECT_NE(match.output.find("[match] "), std::string::npos);
  // A second run keeps the finished work.
  const auto again = testing::RunCommand(kUwsfm + " match --workspace " + ws);
  EXPECT_NE(again.output.find("0 matched now"), std::string::npos) << again.output;
  const auto bad = testing::RunCommand(kUwsfm + " match --workspace " + ws + " --pairs nearby");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(bad.output, "uwsfm: error: unknown pairing mode 'nearby' (spatial, sequential, exhaustive, file)\n");
}

TEST(CliMap, HierarchicalIncrementalAndGlobalThenEvalOfAll) {
  testing::TempDir dir;
  const std::string ws = dir.path().string();
  ASSERT_EQ(testing::RunCommand(kUwsfm + " simulate --geometry-only --images 80 --out " + ws).exit_code, 0);
  ASSERT_EQ(testing::RunCommand(kUwsfm + " priors --workspace " + ws).exit_code, 0);
  const auto hierarchical = testing::RunCommand(kUwsfm + " map --workspace " + ws + " --cluster-size 30 --ablation");
  ASSERT_EQ(hierarchical.exit_code, 0) << hierarchical.output;
  EXPECT_NE(hierarchical.output.find("map (hierarchical): "), std::string::npos) << hierarchical.output;
  for (const char* file : {"cameras.txt", "images.bin", "points3D.txt", "interpolated.csv"}) {
    EXPECT_TRUE(std::filesystem::exists(dir.path() / "sparse" / file)) << file;
  }
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "clusters" / "0000" / "report.json"));
  const auto map_json = nlohmann::json::parse(ReadText(dir.path() / "reports" / "map.json"));
  EXPECT_TRUE(map_json["hierarchical"].contains("constraints_histogram"));
  // The clusters' sub-models by the default local solver, none of them fallen back.
  EXPECT_GE(map_json["hierarchical"]["local_solvers"].value("global", 0), 3) << map_json["hierarchical"].dump();
  EXPECT_EQ(map_json["hierarchical"]["global_fallbacks"], 0);

  // INC-NAV and the global solve of the whole survey into workspaces of their own on the same
  // database, then one table for the three models.
  testing::TempDir other, global;
  for (const char* file : {"database.db", "camera.yaml", "rig.yaml"}) {
    std::filesystem::copy(dir.path() / file, other.path() / file);  // with its calibration: not refined
    std::filesystem::copy(dir.path() / file, global.path() / file);
  }
  const auto incremental = testing::RunCommand(kUwsfm + " map --mode incremental --workspace " + other.path().string());
  ASSERT_EQ(incremental.exit_code, 0) << incremental.output;
  const auto global_solve = testing::RunCommand(kUwsfm + " map --mode global --workspace " + global.path().string());
  ASSERT_EQ(global_solve.exit_code, 0) << global_solve.output;
  EXPECT_NE(global_solve.output.find("map (global): "), std::string::npos) << global_solve.output;
  EXPECT_TRUE(nlohmann::json::parse(ReadText(global.path() / "reports" / "map.json"))["global"]["passed"].get<bool>());
  const auto eval = testing::RunCommand(kUwsfm + " eval --workspace " + ws + " --model " + ws + "/sparse --model " +
                                        other.path().string() + "/sparse --model " + global.path().string() + "/sparse");
  ASSERT_EQ(eval.exit_code, 0) << eval.output;
  EXPECT_NE(eval.output.find("| model | N | N_c |"), std::string::npos) << eval.output;
  EXPECT_NE(eval.output.find("| PGO-inlier |"), std::string::npos) << eval.output;
  // What the three models are worth against the truth (geometry-only: two-view geometries
  // estimated from noisy keypoints). Achieved: all 75 images registered by each; hierarchical
  // ATE 0.011 m, 0.84 m with no alignment (the navigation's offset: the model takes its frame
  // from it), scale 1.002; incremental and global the same to the millimetre.
  const auto evaluated = nlohmann::json::parse(ReadText(dir.path() / "reports" / "eval.json"))["models"];
  ASSERT_EQ(evaluated.size(), 3u);
  for (const auto& model : evaluated) {
    const auto& truth = model["vs_ground_truth"];
    std::printf("%s: N_c %d of %d, ATE %.4f m, no alignment %.4f m, after a similarity %.4f m, scale %.4f, RE %.3f px\n",
                model["model"].get<std::string>().c_str(), model["N_c"].get<int>(), model["N"].get<int>(),
                truth["ate_m"].get<double>(), truth["unaligned_ate_m"].get<double>(),
                truth["similarity_ate_m"].get<double>(), truth["scale"].get<double>(), model["RE_px"].get<double>());
    std::fflush(stdout);
    EXPECT_EQ(model["N_c"], model["N"]);
    EXPECT_TRUE(model["metric"].get<bool>());
    EXPECT_NEAR(truth["scale"].get<double>(), 1.0, 0.006);
    EXPECT_LT(truth["unaligned_ate_m"].get<double>(), 1.7);
    EXPECT_LT(model["RE_px"].get<double>(), 1.0);  // achieved 0.49 px
  }
  EXPECT_LT(evaluated[0]["vs_ground_truth"]["ate_m"].get<double>(), 0.022);
  EXPECT_LT(evaluated[1]["vs_ground_truth"]["ate_m"].get<double>(), 0.022);
  EXPECT_LT(evaluated[2]["vs_ground_truth"]["ate_m"].get<double>(), 0.022);

  // The clusters alone, as job folders for another machine.
  const auto clustered = testing::RunCommand(kUwsfm + " cluster --workspace " + ws + " --cluster-size 30");
  ASSERT_EQ(clustered.exit_code, 0) << clustered.output;
  EXPECT_NE(clustered.output.find("cluster: "), std::string::npos) << clustered.output;
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "clusters" / "0000" / "images.txt"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "clusters" / "0000" / "sparse"));  // jobs in, not yet run
  EXPECT_NE(ReadText(dir.path() / "reports" / "clusters.json").find("\"jobs\""), std::string::npos);

  for (const char* unknown : {" --mode glomap", " --local-solver glomap"}) {
    const auto refused = testing::RunCommand(kUwsfm + " map --workspace " + ws + unknown);
    EXPECT_NE(refused.exit_code, 0) << unknown;
    EXPECT_NE(refused.output.find("glomap"), std::string::npos) << refused.output;
  }
  const auto missing = testing::RunCommand(kUwsfm + " eval --workspace " + ws + " --model " + ws + "/nothing");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(missing.output, "uwsfm: error: " + ws + "/nothing: no such model folder\n");
}

// Starts `uwsfm run` on `workspace` and kills it (SIGKILL) `delay` after reports/run_state.json
// records `previous` (at once where it is empty or already recorded): a kill in the middle of the
// stage after it. Returns false where the run had ended before the kill.
bool RunAndKillAfter(const std::filesystem::path& workspace, const std::string& previous, std::chrono::milliseconds delay) {
  const pid_t child = fork();
  if (child == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    const std::string config = (workspace / "run.json").string();
    execl(kUwsfm.c_str(), kUwsfm.c_str(), "--threads", "1", "run", "--workspace", workspace.c_str(), "--config",
          config.c_str(), nullptr);
    _exit(127);
  }
  if (child < 0) throw std::runtime_error("cannot fork");
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  while (!previous.empty() && std::chrono::steady_clock::now() < give_up) {
    const std::filesystem::path state = workspace / "reports" / "run_state.json";
    if (std::filesystem::exists(state) && ReadText(state).find("\"" + previous + "\": {") != std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::this_thread::sleep_for(delay);
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  return WIFSIGNALED(status);
}

// Each stage's time in an uninterrupted run, from its run_state.json, in the order they run.
std::vector<std::pair<std::string, double>> StageSeconds(const std::filesystem::path& workspace) {
  const auto state = nlohmann::json::parse(ReadText(workspace / "reports" / "run_state.json"));
  std::vector<std::pair<std::string, double>> stages;
  for (const char* stage : {"priors", "normalize", "extract", "match", "cluster", "map", "dense", "eval", "report", "export"}) {
    stages.emplace_back(stage, state.at("stages").at(stage).at("seconds").get<double>());
  }
  return stages;
}

TEST(CliRun, KilledAtRandomMomentsOfEveryStageThenResumedGivesTheUninterruptedModel) {
  TempDir dir;
  const std::filesystem::path whole = dir / "whole", killed = dir / "killed";
  ASSERT_EQ(RunCommand(kUwsfm + " simulate --images 40 --width 320 --height 240 --out " + whole.string()).exit_code, 0);
  // Depth maps of 160x120: the dense stage is killed and resumed like the others, in a quarter
  // of the time.
  WriteText(whole / "run.json", R"({"dense": {"max_image_size": 160}})");
  std::filesystem::copy(whole, killed, std::filesystem::copy_options::recursive);
  const auto run_in = [](const std::filesystem::path& workspace) {
    return kUwsfm + " --threads 1 run --workspace " + workspace.string() + " --config " + (workspace / "run.json").string();
  };

  const auto run = RunCommand(run_in(whole));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  for (const char* line : {"priors    done", "normalize done", "extract   done", "match     done", "cluster   done", "map       done",
                           "dense     done", "eval      done", "report    done", "export    done"}) {
    EXPECT_NE(run.output.find(line), std::string::npos) << line << "\n" << run.output;
  }
  const auto again = RunCommand(run_in(whole));
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("run: nothing to do"), std::string::npos) << again.output;
  // The model the run made of 40 rendered images, against the truth. Achieved: all 36
  // registered, ATE 0.016 m (0.94 m with no alignment, 0.0086 m after a similarity), scale
  // 1.0045, RE 0.16 px.
  const auto model = nlohmann::json::parse(ReadText(whole / "reports" / "eval.json"))["models"][0];
  std::printf("run: N_c %d of %d, ATE %.4f m, no alignment %.4f m, after a similarity %.4f m, scale %.4f, RE %.3f px\n",
              model["N_c"].get<int>(), model["N"].get<int>(), model["vs_ground_truth"]["ate_m"].get<double>(),
              model["vs_ground_truth"]["unaligned_ate_m"].get<double>(), model["vs_ground_truth"]["similarity_ate_m"].get<double>(),
              model["vs_ground_truth"]["scale"].get<double>(), model["RE_px"].get<double>());
  std::fflush(stdout);  // before the forks below
  EXPECT_EQ(model["N_c"], model["N"]);
  EXPECT_LT(model["vs_ground_truth"]["ate_m"].get<double>(), 0.033);
  EXPECT_LT(model["vs_ground_truth"]["similarity_ate_m"].get<double>(), 0.017);
  EXPECT_LT(model["vs_ground_truth"]["unaligned_ate_m"].get<double>(), 1.9);
  EXPECT_NEAR(model["vs_ground_truth"]["scale"].get<double>(), 1.0, 0.009);
  EXPECT_LT(model["RE_px"].get<double>(), 0.33);

  // Two kills at random moments of every stage (a fixed seed: a failure reruns the same kills),
  // each run resuming what the one before left.
  std::mt19937 random(20261213);
  std::string previous;
  int kills = 0;
  for (const auto& [stage, seconds] : StageSeconds(whole)) {
    for (int kill = 0; kill < 2; ++kill) {
      const auto delay = std::chrono::milliseconds(random() % std::max<long>(1, std::lround(seconds * 1000)));
      SCOPED_TRACE(stage + " after " + std::to_string(delay.count()) + " ms");
      kills += RunAndKillAfter(killed, previous, delay);
    }
    previous = stage;
  }
  EXPECT_GE(kills, 14) << "most of the 20 kills should have hit a running stage";
  const auto resumed = RunCommand(run_in(killed));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  for (const char* file : {"sparse/cameras.txt", "sparse/images.txt", "sparse/points3D.txt", "sparse/images.bin",
                           "sparse/points3D.bin", "sparse/interpolated.csv", "export/trajectory.csv", "priors.csv",
                           "dense/points.ply"}) {
    EXPECT_EQ(ReadText(killed / file), ReadText(whole / file)) << file;
  }
  EXPECT_EQ(std::filesystem::file_size(killed / "export/dem.tif"), std::filesystem::file_size(whole / "export/dem.tif"));
  for (const auto& entry : std::filesystem::recursive_directory_iterator(killed)) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path() << " left behind";
  }
}

TEST(CliRun, PrintsItsConfigAndNamesAMistakeInOne) {
  const auto printed = RunCommand(kUwsfm + " run --print-config");
  ASSERT_EQ(printed.exit_code, 0) << printed.output;
  for (const char* key : {"\"priors\"", "\"normalize\"", "\"max_features\"", "\"rho_sm\"", "\"formats\""}) {
    EXPECT_NE(printed.output.find(key), std::string::npos) << key;
  }
  TempDir dir;
  WriteText(dir / "config.json", R"({"map": {"hierarchical": {"clusterng": {}}}})");
  const auto bad = RunCommand(kUwsfm + " run --workspace " + dir.path().string() + " --config " + (dir / "config.json").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(bad.output, "uwsfm: error: " + (dir / "config.json").string() +
                            ": map.hierarchical: unknown option 'clusterng'\n");
  const auto no_workspace = RunCommand(kUwsfm + " run --workspace " + (dir / "none").string());
  EXPECT_EQ(no_workspace.exit_code, 2);
  EXPECT_EQ(no_workspace.output, "uwsfm: error: " + (dir / "none").string() + ": no such workspace folder\n");
}

TEST(CliEval, OurModelAndColmapsOfTheSameSurveyInOneTable) {
  const std::string colmap = testing::FindColmap();
  if (colmap.empty()) UWSFM_SKIP_OR_FAIL("Debian's colmap is not installed (scripts/test.sh installs it)");
  TempDir dir;
  const std::string ws = dir.path().string();
  ASSERT_EQ(RunCommand(kUwsfm + " simulate --geometry-only --images 60 --out " + ws).exit_code, 0);
  ASSERT_EQ(RunCommand(kUwsfm + " priors --workspace " + ws).exit_code, 0);
  // COLMAP first, on a copy of the database as the simulator and priors left it.
  std::filesystem::create_directories(dir / "colmap");
  std::filesystem::copy(dir / "database.db", dir / "colmap" / "database.db");
  const auto mapped = RunCommand(colmap + " mapper --database_path " + ws + "/colmap/database.db --image_path " + ws +
                                 " --output_path " + ws + "/colmap --Mapper.num_threads 2 2>&1");
  ASSERT_EQ(mapped.exit_code, 0) << mapped.output;
  ASSERT_EQ(RunCommand(kUwsfm + " map --workspace " + ws).exit_code, 0);
  const auto eval = RunCommand(kUwsfm + " eval --workspace " + ws + " --model " + ws + "/sparse --model " + ws + "/colmap/0");
  ASSERT_EQ(eval.exit_code, 0) << eval.output;
  EXPECT_NE(eval.output.find("| model | N | N_c |"), std::string::npos) << eval.output;
  EXPECT_NE(eval.output.find("| " + ws + "/sparse | 55 | 55 |"), std::string::npos) << eval.output;
  EXPECT_NE(eval.output.find("| " + ws + "/colmap/0 | 55 | "), std::string::npos) << eval.output;
  // Ours is metric and aligned rigidly; COLMAP's has no scale of its own: a similarity.
  const std::string json = ReadText(dir / "reports" / "eval.json");
  EXPECT_NE(json.find("\"alignment\": \"rigid\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"alignment\": \"similarity\""), std::string::npos) << json;
}

// A calibration session as the simulator renders it: a 20-image survey of its fisheye behind a
// flat port, with 20 images of a `board` ("chessboard" or "charuco") in air and 20 in water.
void SimulateCalibrationSession(const std::string& ws, const std::string& board) {
  const auto simulated = RunCommand(kUwsfm + " simulate --geometry-only --images 20 --port flat --calibration-boards 20 " +
                                    "--calibration-board " + board + " --out " + ws);
  ASSERT_EQ(simulated.exit_code, 0) << simulated.output;
}

// The `uwsfm calibrate` command of such a session in air (OPENCV_FISHEYE, the board's 9x6 inner
// corners of 4 cm and `board_options`), written to WS/fitted/camera.yaml.
std::string CalibrateInAirCommand(const std::string& ws, const std::string& board_options) {
  return kUwsfm + " calibrate --air " + ws + "/calibration/air --board 9x6 --square 0.04 " + board_options +
         " --model OPENCV_FISHEYE --out " + ws + "/fitted/camera.yaml";
}

struct FittedPort {
  testing::CommandResult result;
  Camera truth, fitted;
};

// `calibrate` (a CalibrateInAirCommand) with the water images through the flat port, its
// interface distance started at 10 mm; the true camera and the one fitted where it succeeded.
FittedPort CalibrateFlatPort(const std::string& ws, const std::string& calibrate) {
  FittedPort port;
  port.result = RunCommand(calibrate + " --water " + ws + "/calibration/water --port flat --glass-thickness 0.015 " +
                           "--interface-distance 0.01");
  if (port.result.exit_code != 0) return port;
  port.truth = ReadCameraYaml(ws + "/camera.yaml");
  port.fitted = ReadCameraYaml(ws + "/fitted/camera.yaml");
  std::printf("calibrated: f %.2f (true %.2f), c %.2f %.2f (%.2f %.2f), interface distance %.4f m (%.4f)\n",
              port.fitted.params[0], port.truth.params[0], port.fitted.params[2], port.fitted.params[3],
              port.truth.params[2], port.truth.params[3], port.fitted.housing.interface_distance,
              port.truth.housing.interface_distance);
  return port;
}

// `uwsfm calibrate` finds the camera in air and the port in water against the survey's own
// camera.yaml, lists an image without the board, and names a missing folder of water images.
TEST(CliCalibrate, FindsTheSimulatedCameraAndItsFlatPortAndListsAnImageWithoutTheBoard) {
  TempDir dir;
  const std::string ws = dir.path().string();
  ASSERT_NO_FATAL_FAILURE(SimulateCalibrationSession(ws, "chessboard"));
  cv::imwrite((dir / "calibration" / "air" / "lens_cap.png").string(), cv::Mat(480, 640, CV_8UC1, cv::Scalar(20)));
  const std::string calibrate = CalibrateInAirCommand(ws, "");
  const FittedPort port = CalibrateFlatPort(ws, calibrate);
  ASSERT_EQ(port.result.exit_code, 0) << port.result.output;
  EXPECT_NE(port.result.output.find("1 images without the board"), std::string::npos) << port.result.output;
  ASSERT_EQ(port.fitted.model_id, CameraModelId::kOpenCVFisheye);
  ASSERT_EQ(port.fitted.housing.type, PortType::kFlat);
  // Achieved on the survey's 640x480 fisheye: f 0.25% off, the principal point 0.9 px off, the
  // port's distance 4.9 mm off from a start 10 mm off (CameraCalibration's 800x600 camera: 0.7 mm).
  EXPECT_NEAR(port.fitted.params[0], port.truth.params[0], 0.005 * port.truth.params[0]);
  EXPECT_NEAR(port.fitted.params[2], port.truth.params[2], 1.5);
  EXPECT_LT(std::abs(port.fitted.housing.interface_distance - port.truth.housing.interface_distance), 0.007);
  const nlohmann::json report = nlohmann::json::parse(ReadText(dir / "fitted" / "camera.json"));
  EXPECT_LT(report["in_air"]["rms_px"].get<double>(), 0.15);
  EXPECT_LT(report["in_water"]["rms_px"].get<double>(), 0.2);
  ASSERT_EQ(report["without_board"].size(), 1u);
  EXPECT_NE(report["without_board"][0].get<std::string>().find("lens_cap.png"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir / "fitted" / "camera_residuals_water.svg"));

  const auto no_water = RunCommand(calibrate + " --port flat --glass-thickness 0.015");
  EXPECT_EQ(no_water.exit_code, 2);
  EXPECT_NE(no_water.output.find("uwsfm: error: calibrate: a FLAT_PORT is fitted from images of the board in water"),
            std::string::npos)
      << no_water.output;
}

// The same session on a ChArUco board (simulate --calibration-board charuco), whose views run
// off the image's edges. Achieved: f 0.11% off, the principal point 0.5 px off, the port's
// distance 0.1 mm off from a start 10 mm off: the corners near the image's edges, where the
// chessboard (whole in every view) gives none, pin it (the chessboard session: 4.9 mm).
TEST(CliCalibrate, FindsTheFlatPortFromAChArUcoBoardPartlyOutOfView) {
  TempDir dir;
  const std::string ws = dir.path().string();
  ASSERT_NO_FATAL_FAILURE(SimulateCalibrationSession(ws, "charuco"));
  const std::string calibrate = CalibrateInAirCommand(ws, "--board-type charuco --marker 0.03");
  const FittedPort port = CalibrateFlatPort(ws, calibrate);
  ASSERT_EQ(port.result.exit_code, 0) << port.result.output;
  ASSERT_EQ(port.fitted.housing.type, PortType::kFlat);
  EXPECT_NEAR(port.fitted.params[0], port.truth.params[0], 0.0025 * port.truth.params[0]);
  EXPECT_NEAR(port.fitted.params[2], port.truth.params[2], 1.0);
  EXPECT_LT(std::abs(port.fitted.housing.interface_distance - port.truth.housing.interface_distance), 0.001);  // the issue's target
  const nlohmann::json report = nlohmann::json::parse(ReadText(dir / "fitted" / "camera.json"));
  EXPECT_LT(report["in_water"]["rms_px"].get<double>(), 0.2);

  const auto unknown = RunCommand(calibrate + " --dictionary DICT_9X9_1");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.output.find("uwsfm: error: calibrate: --dictionary: unknown ArUco dictionary 'DICT_9X9_1'"),
            std::string::npos)
      << unknown.output;
}

}  // namespace
}  // namespace uwsfm
