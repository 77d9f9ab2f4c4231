// The `uwsfm` command as a user meets it: help, version, summaries, and one-line errors with a
// non-zero exit that leave earlier output intact.

#include <regex>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "tests/test_utils.h"

namespace uwsfm {
namespace {

using testing::ReadText;
using testing::RunCommand;
using testing::TempDir;
using testing::WriteText;

const std::string kUwsfm = UWSFM_BINARY;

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
  EXPECT_NE(rig.output.find("rig.yaml: field 'body_from_camera_rotation' needs 4 numbers, got 3"), std::string::npos)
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

TEST(CliMap, HierarchicalThenIncrementalThenEvalOfBoth) {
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
  const std::string map_json = ReadText(dir.path() / "reports" / "map.json");
  EXPECT_NE(map_json.find("\"constraints_histogram\""), std::string::npos);

  // INC-NAV into a second workspace on the same database, then one table for both models.
  testing::TempDir other;
  std::filesystem::copy(dir.path() / "database.db", other.path() / "database.db");
  const auto incremental = testing::RunCommand(kUwsfm + " map --mode incremental --workspace " + other.path().string());
  ASSERT_EQ(incremental.exit_code, 0) << incremental.output;
  const auto eval = testing::RunCommand(kUwsfm + " eval --workspace " + ws + " --model " + ws + "/sparse --model " +
                                        other.path().string() + "/sparse");
  ASSERT_EQ(eval.exit_code, 0) << eval.output;
  EXPECT_NE(eval.output.find("| model | N | N_c |"), std::string::npos) << eval.output;
  EXPECT_NE(eval.output.find("| PGO-inlier |"), std::string::npos) << eval.output;
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "reports" / "eval.json"));

  const auto unknown = testing::RunCommand(kUwsfm + " map --workspace " + ws + " --mode global");
  EXPECT_NE(unknown.exit_code, 0);
  const auto missing = testing::RunCommand(kUwsfm + " eval --workspace " + ws + " --model " + ws + "/nothing");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(missing.output, "uwsfm: error: " + ws + "/nothing: no such model folder\n");
}

}  // namespace
}  // namespace uwsfm
