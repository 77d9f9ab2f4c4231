// Cameras behind a flat port: the survey mapped with the true housing, and with the best-fit
// central calibration a user without a refractive model would have had.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>

#include "features/color_normalization.h"
#include "features/extract_stage.h"
#include "features/match_stage.h"
#include "io/calibration.h"
#include "io/colmap_model.h"
#include "io/database.h"
#include "io/ground_truth.h"
#include "mapper/evaluation.h"
#include "mapper/incremental_mapper.h"
#include "mapper/map_stage.h"
#include "sim/simulation.h"
#include "tests/mapper/survey_fixture.h"
#include "tests/test_utils.h"

namespace uwsfm {
namespace {

// An easy survey at 1280x960 flown 3 m over relief of +-1.5 m (the floor 1.5-4.5 m from the
// camera), keypoints with 0.2 px noise, through a deep-rated flat port (the lens 5 cm behind
// 3 cm of acrylic) or a dome decentred by 5 mm across the optical axis.
std::filesystem::path PortSurvey(PortType type) {
  const std::string name = type == PortType::kFlat ? "flat-port-survey" : "dome-port-survey";
  return testing::BuildOnce(name, [type](const auto& dir) {
    sim::SimulationOptions options = sim::PresetOptions("easy");
    options.approximate_images = type == PortType::kFlat ? 80 : 50;  // a dome's bend shows sooner
    options.width = 1280;
    options.height = 960;
    options.terrain.relief_amplitude_m = 1.5;
    options.geometry.pixel_noise = 0.2;
    options.housing = sim::SimulatedPort(type);
    if (type == PortType::kFlat) {
      options.housing.interface_distance = 0.05;
      options.housing.glass_thickness = 0.03;
    } else {
      options.housing.dome_centre = Eigen::Vector3d(0.005, 0, 0);
    }
    testing::SimulateSurveyWithPriors(options, dir);
  });
}

struct MapOutcome {
  std::size_t registered = 0;
  TrajectoryError error;
  double reprojection_px = 0;
  double seconds = 0;
};

MapOutcome Map(const std::filesystem::path& database_path, const std::filesystem::path& survey) {
  const auto start = std::chrono::steady_clock::now();
  const Database database(database_path.string());
  IncrementalMapperReport report;
  Reconstruction model = RunIncrementalMapper(database, database.ReadAllPosePriors(), {}, {}, &report);
  MapOutcome mapped;
  mapped.registered = model.NumRegisteredImages();
  mapped.error = EvaluateTrajectory(model, ReadGroundTruthPoses((survey / "gt_poses.csv").string()), true, true).value();
  mapped.reprojection_px = model.MeanReprojectionError();
  mapped.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return mapped;
}

class MapperBehindAPortOnSurvey : public ::testing::TestWithParam<PortType> {};

// MapOutcome with the true housing, and with the camera.inwater.yaml a user without a refractive
// model would have had (the same keypoints and matches). Achieved, after a similarity: flat port
// 0.26 mm against 1.22 mm (0.21x), RE 0.21 px either way; the dome 0.3 mm against 5 cm, whose
// central model is bent (RE 0.53 px). Behind a port the scale matters to the shape (the rays'
// origins are where they are), so the metric ATE is checked too: 5.8 mm flat, 10.4 mm dome
// (bound 12 and 20 mm); a final adjustment that stopped 2% off in scale gave 60-73 mm and
// 0.5-0.6 mm of shape (one run in twelve, before it started at the altimeter's scale). The
// refractive maps take 2.2x (flat) and 1.4x (dome) the central ones' time.
TEST_P(MapperBehindAPortOnSurvey, TheTrueHousingMapsAtLeastThreeTimesMoreAccuratelyThanTheBestFitCentralCalibration) {
  const std::filesystem::path survey = PortSurvey(GetParam());
  const MapOutcome refractive = Map(survey / "database.db", survey);

  testing::TempDir dir;
  std::filesystem::copy_file(survey / "database.db", dir / "database.db");
  Camera central = ReadCameraYaml((survey / "camera.inwater.yaml").string());
  {
    Database database((dir / "database.db").string());
    central.camera_id = database.ReadAllCameras().at(0).camera_id;
    database.UpdateCamera(central);
  }
  const MapOutcome pinhole = Map(dir / "database.db", survey);

  std::printf("%s: refractive %zu registered, ATE %.4f m (similarity %.5f), RE %.3f px, %.1f s; "
              "best-fit central %zu registered, ATE %.4f m (similarity %.5f), RE %.3f px, %.1f s\n",
              std::string(PortTypeName(GetParam())).c_str(), refractive.registered, refractive.error.ate_m,
              refractive.error.similarity_ate_m, refractive.reprojection_px, refractive.seconds, pinhole.registered,
              pinhole.error.ate_m, pinhole.error.similarity_ate_m, pinhole.reprojection_px, pinhole.seconds);
  EXPECT_GE(refractive.registered, pinhole.registered);
  EXPECT_LT(refractive.error.similarity_ate_m, pinhole.error.similarity_ate_m / 3);  // the target
  EXPECT_LT(refractive.reprojection_px, 0.3);
  EXPECT_LT(refractive.error.ate_m, GetParam() == PortType::kFlat ? 0.012 : 0.020);
}

INSTANTIATE_TEST_SUITE_P(Ports, MapperBehindAPortOnSurvey, ::testing::Values(PortType::kFlat, PortType::kDome),
                         [](const auto& info) { return info.param == PortType::kFlat ? "FlatPort" : "DomePort"; });

// A camera inside a pressure hull, looking out through a viewport: the lens 25 cm behind 3 cm of
// acrylic, where the best-fit central calibration is off by 1.6 px RMS (5.4 px at most) over
// the survey's distances. Rendered (`easy`, 55 images at 640x480, the floor 1.5-4.5 m from the
// camera), prepared as `uwsfm run` prepares a survey, 2,048 features an image.
std::filesystem::path RenderedViewportSurvey() {
  return testing::BuildOnce("rendered-viewport-survey", [](const std::filesystem::path& dir) {
    sim::SimulationOptions options = sim::PresetOptions("easy");
    options.approximate_images = 60;
    options.terrain.relief_amplitude_m = 1.5;
    options.housing = sim::SimulatedPort(PortType::kFlat);
    options.housing.interface_distance = 0.25;
    options.housing.glass_thickness = 0.03;
    sim::RunSimulation(options, dir);
    PriorsOptions priors;
    priors.workspace.root = dir;
    RunPriors(priors);
    NormalizeOptions normalization;
    normalization.workspace.root = dir;
    RunNormalize(normalization);
    ExtractOptions extraction;
    extraction.workspace.root = dir;
    extraction.use_normalized = true;
    extraction.sift.max_features = 2048;
    RunExtract(extraction);
    MatchOptions matching;
    matching.workspace.root = dir;
    RunMatch(matching);
  });
}

// `uwsfm map` (the default mapper) on a workspace, and its model against the truth.
MapOutcome MapWorkspace(const std::filesystem::path& root) {
  const auto start = std::chrono::steady_clock::now();
  MapOptions options;
  options.workspace.root = root;
  const MapSummary summary = RunMap(options);
  const Reconstruction model = ReadModel(root / "sparse");
  MapOutcome mapped;
  mapped.registered = summary.registered;
  mapped.error = EvaluateTrajectory(model, ReadGroundTruthPoses((root / "gt_poses.csv").string()), true, true).value();
  mapped.reprojection_px = summary.mean_reprojection_error_px;
  mapped.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return mapped;
}

// From rendered images to model (issue #26's end-to-end test), on the same keypoints and
// matches: the true housing against the best-fit central calibration. Achieved on one run: 1.07
// against 5.22 mm after a similarity (0.20x), RE 0.10 px, all 55 registered either way; the
// metric ATE is the navigation's (0.59 m: its 0.9 m error, one fix). Behind a 5 cm port a
// rendered 640x480 survey gives no factor 3 (1.14 against 1.38 mm, benchmarks/RESULTS.md: SIFT's
// errors on rendered texture outweigh the central model's), so this one is a viewport.
TEST(MapperBehindAViewportOnSurvey, TheTrueHousingMapsAtLeastThreeTimesMoreAccuratelyThanTheBestFitCentralCalibration) {
  const std::filesystem::path survey = RenderedViewportSurvey();
  testing::TempDir refractive_dir, central_dir;
  for (const std::filesystem::path& dir : {refractive_dir.path(), central_dir.path()}) {
    std::filesystem::copy(survey, dir, std::filesystem::copy_options::recursive);
  }
  Camera central = ReadCameraYaml((survey / "camera.inwater.yaml").string());
  {
    Database database((central_dir / "database.db").string());
    central.camera_id = database.ReadAllCameras().at(0).camera_id;
    database.UpdateCamera(central);
  }
  std::filesystem::copy_file(survey / "camera.inwater.yaml", central_dir / "camera.yaml",
                             std::filesystem::copy_options::overwrite_existing);
  const MapOutcome refractive = MapWorkspace(refractive_dir.path());
  const MapOutcome pinhole = MapWorkspace(central_dir.path());
  std::printf("viewport, rendered: refractive %zu registered, similarity ATE %.5f m, RE %.3f px, %.1f s; best-fit "
              "central %zu registered, similarity ATE %.5f m, RE %.3f px, %.1f s\n",
              refractive.registered, refractive.error.similarity_ate_m, refractive.reprojection_px, refractive.seconds,
              pinhole.registered, pinhole.error.similarity_ate_m, pinhole.reprojection_px, pinhole.seconds);
  EXPECT_GE(refractive.registered, 53u);  // of 55
  EXPECT_GE(refractive.registered, pinhole.registered);
  EXPECT_LT(refractive.error.similarity_ate_m, pinhole.error.similarity_ate_m / 3);  // the target
  EXPECT_LT(refractive.error.similarity_ate_m, 0.002);
  EXPECT_LT(refractive.reprojection_px, 0.3);
}

}  // namespace
}  // namespace uwsfm
