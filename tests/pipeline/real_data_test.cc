// Real surveys as people bring them, from ../shared/data (each test skips, saying so, where the
// data is absent): phone images with EXIF GPS, near-nadir seafloor frames with a broken
// navigation file. The data is only read: the workspaces link to it.

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <numeric>
#include <sstream>

#include <nlohmann/json.hpp>

#include "io/csv_table.h"
#include "io/database.h"
#include "io/exif.h"
#include "io/geo_frame.h"
#include "io/geotiff.h"
#include "io/ply.h"
#include "io/priors_stage.h"
#include "pipeline/run_pipeline.h"
#include "tests/test_utils.h"

namespace uwsfm {
namespace {

std::filesystem::path DataSet(const std::string& relative) {
  const std::filesystem::path data = testing::SharedDataDir();
  return data.empty() || !std::filesystem::exists(data / relative) ? std::filesystem::path() : data / relative;
}

// `uwsfm run` on a workspace whose images/ is a link to `images` (read only), then its
// reports/map.json.
nlohmann::json RunOnRealImages(const std::filesystem::path& images, const std::filesystem::path& workspace,
                               RunConfig config) {
  std::filesystem::create_directory_symlink(images, workspace / "images");
  config.exports.formats = {"colmap", "trajectory"};  // the products are tested on simulated surveys
  RunOptions run;
  run.workspace.root = workspace;
  run.config = config;
  run.threads = 2;
  RunPipeline(run);
  const nlohmann::json map = nlohmann::json::parse(testing::ReadText(workspace / "reports" / "map.json"));
  std::cout << images << ": " << map.at("registered") << " of " << map.at("images") << " registered"
            << (map.contains("models") ? ", models " + map.at("models").dump() : "") << "\n";
  return map;
}

std::size_t SumOf(const nlohmann::json& counts) {
  std::size_t sum = 0;
  for (const auto& count : counts) sum += count.get<std::size_t>();
  return sum;
}

// Our EXIF reader against exiftool's dump of the same tags (DERIVED_exif_gps.csv), and the
// priors --from-exif makes of them: position-only, with the stated accuracy.
TEST(RealData, LundPhoneImagesGivePriorsFromTheirExifGps) {
  const std::filesystem::path lund = DataSet("lund-gps/lund");
  if (lund.empty()) UWSFM_SKIP_OR_FAIL("../shared/data/lund-gps is absent");
  const CsvTable dump = CsvTable::Read((lund / "DERIVED_exif_gps.csv").string());
  for (const CsvTable::Row& row : dump.Rows()) {
    const std::string name = dump.Text(row, dump.RequireColumn("file"));
    const ImageExif exif = ReadImageExif(lund / "images" / name);
    ASSERT_TRUE(exif.latitude_deg && exif.longitude_deg && exif.altitude_m) << name;
    EXPECT_NEAR(*exif.latitude_deg, dump.Number(row, dump.RequireColumn("lat")), 1e-6) << name;
    EXPECT_NEAR(*exif.longitude_deg, dump.Number(row, dump.RequireColumn("lon")), 1e-6) << name;
    EXPECT_NEAR(*exif.altitude_m, dump.Number(row, dump.RequireColumn("alt_m")), 1e-6) << name;
    EXPECT_NEAR(*exif.heading_deg, dump.Number(row, dump.RequireColumn("true_heading_deg")), 1e-3) << name;
    EXPECT_NEAR(*exif.horizontal_accuracy_m, dump.Number(row, dump.RequireColumn("gps_acc_m")), 1e-6) << name;
    EXPECT_NEAR(*exif.focal_length_mm, dump.Number(row, dump.RequireColumn("focal_mm")), 1e-6) << name;
    // iPhone 4S: 35 mm equivalent 35 mm on a 1024x768 image: about 1035 px.
    EXPECT_NEAR(*exif.FocalLengthPx(1024, 768), 35.0 / std::hypot(36.0, 24.0) * 1280.0, 1e-6);
  }

  testing::TempDir dir;
  std::filesystem::create_directory_symlink(lund / "images", dir / "images");
  PriorsOptions options;
  options.workspace.root = dir.path();
  options.from_exif = true;
  const PriorsSummary summary = RunPriors(options);
  EXPECT_EQ(summary.num_images, 29u);
  EXPECT_EQ(summary.with_prior, 29u);
  EXPECT_EQ(summary.with_attitude, 0u);  // a compass heading alone is no attitude
  ASSERT_TRUE(summary.origin_lat_deg);
  EXPECT_NEAR(*summary.origin_lat_deg, 55.6981666666667, 1e-9);  // the first image's fix
  const Database database((dir / "database.db").string());
  ASSERT_TRUE(database.ReadWorldOrigin());
  const GeoFrame frame(*database.ReadWorldOrigin());
  const auto priors = database.ReadAllPosePriors();
  for (const DatabaseImage& image : database.ReadAllImages()) {
    const PosePrior& prior = priors.at(image.image_id);
    const Eigen::Vector3d geodetic = frame.LatLonHeightFromWorld(prior.CentreInWorld());
    const ImageExif exif = ReadImageExif(lund / "images" / image.name);
    EXPECT_NEAR(geodetic.x(), *exif.latitude_deg, 1e-8) << image.name;
    EXPECT_NEAR(geodetic.z(), *exif.altitude_m, 1e-4) << image.name;
    EXPECT_NEAR(std::sqrt(prior.covariance(3, 3)), *exif.horizontal_accuracy_m, 1e-6) << image.name;
    EXPECT_FALSE(prior.HasRotation()) << image.name;
  }
  // No calibration: one camera for the folder, its focal length from EXIF.
  const std::vector<Camera> cameras = database.ReadAllCameras();
  ASSERT_EQ(cameras.size(), 1u);
  EXPECT_NEAR(cameras[0].MeanFocalLength(), 35.0 / std::hypot(36.0, 24.0) * 1280.0, 1e-6);
  EXPECT_TRUE(cameras[0].has_prior_focal_length);
}

TEST(RealData, MosaicExample5BrokenNavigationIsRefusedByLineColumnAndProblem) {
  const std::filesystem::path data = DataSet("mosaic-example5");
  if (data.empty()) UWSFM_SKIP_OR_FAIL("../shared/data/mosaic-example5 is absent");
  testing::TempDir dir;
  std::filesystem::create_directory_symlink(data, dir / "images");
  std::filesystem::copy_file(data / "posAnd_dir.csv", dir / "nav.csv");
  PriorsOptions options;
  options.workspace.root = dir.path();
  const std::string error = testing::InputErrorOf([&] { RunPriors(options); });
  EXPECT_EQ(error.rfind((dir / "nav.csv").string() + ":2:2: field 'latitude' holds a soft hyphen (U+00AD)", 0), 0u)
      << error;
  EXPECT_FALSE(std::filesystem::exists(dir / "database.db"));
  EXPECT_FALSE(std::filesystem::exists(dir / "priors.csv"));

  // With the hyphens made minus signs, the next problem: latitude and longitude swapped.
  const std::string original = testing::ReadText(data / "posAnd_dir.csv");
  std::string text = "image,lat,lon,depth,yaw,pitch,roll" + original.substr(original.find('\n'));
  std::string fixed;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const bool soft_hyphen = text.compare(i, 2, "\xC2\xAD") == 0;
    fixed += soft_hyphen ? '-' : text[i];
    i += soft_hyphen ? 1 : 0;
  }
  testing::WriteText(dir / "nav.csv", fixed);
  EXPECT_EQ(testing::InputErrorOf([&] { RunPriors(options); }),
            (dir / "nav.csv").string() + ":2:2: field 'lat' outside [-90, 90] (latitude and longitude swapped?)");
  EXPECT_FALSE(std::filesystem::exists(dir / "priors.csv"));
}

// 54 ROV frames, no navigation, no calibration, as a user brings them: `uwsfm run` with its
// defaults (1360x1024 at full size, 8,192 features; 3.3 minutes on 2 threads). The ROV hovers,
// then moves on along a transect whose consecutive frames share few points with the frame after
// next: P3P alone breaks it into pieces (the largest 10 images, COLMAP 3.8's 10). Posed across
// the seafloor's plane where only two frames see a part of it, 42 are in one model, 51 in all
// (asserted: 40 and 48; the target is 30 in one).
TEST(RealData, HaltbrekkenRovFramesWithoutNavigationOrCalibrationGiveOneModelOfMost) {
  const std::filesystem::path frames = DataSet("haltbrekken/Left");
  if (frames.empty()) UWSFM_SKIP_OR_FAIL("../shared/data/haltbrekken is absent");
  testing::TempDir dir;
  RunConfig config;
  config.dense.run_max_images = 0;  // dense on real frames: mosaic-example5's test
  const nlohmann::json map = RunOnRealImages(frames, dir.path(), config);
  EXPECT_EQ(map.at("images"), 54);
  EXPECT_FALSE(map.at("metric").get<bool>());  // no navigation: up to a similarity
  EXPECT_GE(map.at("registered").get<int>(), 40);
  EXPECT_GE(SumOf(map.at("models")), 48u);
  EXPECT_TRUE(std::filesystem::exists(dir / "sparse" / "models" / "01" / "images.txt"));
  EXPECT_TRUE(std::filesystem::exists(dir / "camera.refined.yaml"));  // no calibration: refined
}

// 29 phone images with EXIF GPS (5-10 m accuracy) of a street walk: COLMAP registers 24; the
// issue's target is 27. Here 28, on one thread and on two (asserted: 27), in one model in the
// world frame through the GPS priors: its camera centres lie within the fixes' stated accuracy
// of the GPS track (4.5 m RMS) with no scale taken out, its scale within 5% of the track's. The images were taken in
// air: run leaves colour normalization out (it cost a third of the verified matches here).
TEST(RealData, LundPhoneImagesGiveAGeoreferencedMetricModel) {
  const std::filesystem::path lund = DataSet("lund-gps/lund/images");
  if (lund.empty()) UWSFM_SKIP_OR_FAIL("../shared/data/lund-gps is absent");
  testing::TempDir dir;
  RunConfig config;
  config.priors.from_exif = true;
  config.dense.run_max_images = 0;  // a street in air
  const nlohmann::json map = RunOnRealImages(lund, dir.path(), config);
  EXPECT_TRUE(map.at("metric").get<bool>());
  EXPECT_GE(map.at("registered").get<int>(), 27);
  EXPECT_FALSE(std::filesystem::exists(dir / "normalized"));
  const auto eval = nlohmann::json::parse(testing::ReadText(dir / "reports" / "eval.json"));
  const nlohmann::json& vs_gps = eval.at("models").at(0).at("vs_navigation");
  EXPECT_EQ(vs_gps.at("alignment"), "rigid");  // metric: no scale taken out
  EXPECT_LT(vs_gps.at("ate_m").get<double>(), 6.0);
  EXPECT_NEAR(vs_gps.at("scale").get<double>(), 1.0, 0.05);
  const Database database((dir / "database.db").string());
  EXPECT_TRUE(database.ReadWorldOrigin());  // geo-referenced: the trajectory has lat/lon
  EXPECT_NE(testing::ReadText(dir / "export" / "trajectory.csv").find("lat"), std::string::npos);
}

// 6 near-nadir seafloor frames, 4008x2672, no navigation, as a user brings them: `uwsfm run`
// with its defaults (detected at 1,995 px, the size the feature budget sets; sequential pairs,
// all 15 here). 3, 4, 5 and 6 share points; 1-2 and 2-3 only verified matches that no third
// frame sees, so P3P leaves 1 and 2 out. Posed across the seafloor's plane from 3, then 2, all
// 6 are in the model (the target). At 2,400 and 3,200 px the same run registers 4.
// The dense stage then fuses 345,000 points of the six 640 px depth maps (asserted: 170,000)
// into a DEM in the seafloor's own frame (no navigation), its relief in the report.
TEST(RealData, MosaicExample5SeafloorFramesGiveAModelOfAllAndADenseDem) {
  const std::filesystem::path frames = DataSet("mosaic-example5");
  if (frames.empty()) UWSFM_SKIP_OR_FAIL("../shared/data/mosaic-example5 is absent");
  testing::TempDir dir;
  const nlohmann::json map = RunOnRealImages(frames, dir.path(), RunConfig{});
  EXPECT_EQ(map.at("images"), 6);
  EXPECT_EQ(map.at("registered").get<int>(), 6);
  std::size_t points = 0;
  ForEachPlyVertex(dir / "dense" / "points.ply", [&](const Eigen::Vector3f&) { ++points; });
  EXPECT_GT(points, 170000u);
  const FloatRaster dem = ReadGeoTiffFloat(dir / "dense" / "dem.tif");
  EXPECT_EQ(dem.grid.epsg, 0);  // the seafloor's own frame
  EXPECT_GT(std::count_if(dem.values.begin(), dem.values.end(), [&](float h) { return h != dem.nodata; }), 10000);
  EXPECT_NE(testing::ReadText(dir / "reports" / "report.html").find("id=\"dense-relief\""), std::string::npos);
}

}  // namespace
}  // namespace uwsfm
