#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "pipeline/run_config.h"
#include "tests/test_utils.h"

namespace uwsfm {
namespace {

TEST(RunConfig, DefaultsRoundTripAndEveryStageHasASection) {
  const RunConfig defaults;
  const nlohmann::json json = RunConfigToJson(defaults);
  for (const std::string_view stage : kRunStages) EXPECT_TRUE(StageConfig(json, stage).is_object()) << stage;
  EXPECT_EQ(RunConfigToJson(RunConfigFromJson(json, "test")), json);
  EXPECT_TRUE(defaults.extract.use_normalized);  // run reads what its normalize stage wrote
  EXPECT_EQ(json["map"]["hierarchical"]["pose_graph"]["rho_abs"], 0.001);
  EXPECT_EQ(json["match"]["pairing"]["mode"], "spatial");
}

TEST(RunConfig, APartialConfigChangesOnlyWhatItNames) {
  const RunConfig config = RunConfigFromJson(
      nlohmann::json::parse(R"({"extract": {"sift": {"max_features": 1234}}, "map": {"mode": "incremental",
        "hierarchical": {"clustering": {"max_cluster_images": 40}}}, "priors": {"navigation": {"origin_lat_deg": 54.1,
        "origin_lon_deg": 10.2}, "default_camera_model": "OPENCV_FISHEYE"}, "export": {"formats": ["ply"]}})"),
      "config.json");
  EXPECT_EQ(config.extract.sift.max_features, 1234);
  EXPECT_EQ(config.extract.sift.octave_layers, SiftOptions().octave_layers);
  EXPECT_EQ(config.map.mode, "incremental");
  EXPECT_EQ(config.map.hierarchical.clustering.max_cluster_images, 40);
  EXPECT_DOUBLE_EQ(*config.priors.navigation.origin_lat_deg, 54.1);
  EXPECT_EQ(config.priors.default_camera_model, CameraModelId::kOpenCVFisheye);
  EXPECT_EQ(config.exports.formats, std::vector<std::string>{"ply"});
  EXPECT_TRUE(config.extract.use_normalized);
}

TEST(RunConfig, MistakesAreNamedWithTheFileAndKey) {
  const auto error_of = [](const char* text) {
    return testing::InputErrorOf([&] { RunConfigFromJson(nlohmann::json::parse(text), "survey.json"); });
  };
  EXPECT_EQ(error_of(R"({"extract": {"sift": {"max_featurs": 10}}})"),
            "survey.json: extract.sift: unknown option 'max_featurs'");
  EXPECT_EQ(error_of(R"({"mapper": {}})"), "survey.json: : unknown option 'mapper'");
  EXPECT_EQ(error_of(R"({"match": {"cache_images": "many"}})"), "survey.json: match.cache_images: expected a number");
  EXPECT_EQ(error_of(R"({"map": {"use_priors": 1}})"), "survey.json: map.use_priors: expected true or false");
  EXPECT_EQ(error_of(R"({"extract": {"sift": {"max_features": 2.5}}})"),
            "survey.json: extract.sift.max_features: expected a whole number");
  EXPECT_NE(error_of(R"({"match": {"pairing": {"mode": "nearby"}}})").find("unknown pairing mode 'nearby'"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"priors": {"default_camera_model": "FOV"}})").find("unknown camera model 'FOV'"),
            std::string::npos);
  EXPECT_EQ(error_of(R"({"map": {"mode": "glomap"}})"),
            "survey.json: map.mode: unknown mode 'glomap' (hierarchical, incremental, global)");
  EXPECT_EQ(error_of(R"({"map": {"hierarchical": {"local_solver": "glomap"}}})"),
            "survey.json: local solver 'glomap': unknown (global or incremental)");
}

TEST(RunConfig, ReadingAFileNamesItWhenMissingOrMalformed) {
  testing::TempDir dir;
  EXPECT_NE(testing::InputErrorOf([&] { ReadRunConfig(dir / "none.json"); }).find("none.json: cannot read"),
            std::string::npos);
  testing::WriteText(dir / "bad.json", "{\"map\": ");
  EXPECT_NE(testing::InputErrorOf([&] { ReadRunConfig(dir / "bad.json"); }).find("bad.json: not valid JSON"),
            std::string::npos);
  testing::WriteText(dir / "good.json", R"({"report": {"png_width": 800}})");
  EXPECT_EQ(ReadRunConfig(dir / "good.json").report.png_width, 800);
}

}  // namespace
}  // namespace uwsfm
