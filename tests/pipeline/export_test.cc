#include <gtest/gtest.h>

#include <random>
#include <sstream>

#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/rigid3.h"
#include "io/calibration.h"
#include "io/camera_prior.h"
#include "io/colmap_model.h"
#include "io/geo_frame.h"
#include "io/navigation.h"
#include "pipeline/raster_products.h"
#include "tests/pipeline/pipeline_fixture.h"
#include "tests/test_utils.h"

namespace uwsfm {
namespace {

const GeodeticOrigin kOrigin{54.33, 10.18};

struct Raster {
  int cols = 0, rows = 0, bands = 0;
  double transform[6] = {};
  std::string epsg;
  std::vector<std::vector<float>> values;  // per band, row-major
  std::optional<double> nodata;
};

Raster ReadRaster(const std::filesystem::path& path) {
  GDALAllRegister();
  GDALDataset* dataset = static_cast<GDALDataset*>(GDALOpen(path.c_str(), GA_ReadOnly));
  if (dataset == nullptr) throw std::runtime_error("GDAL cannot open " + path.string());
  Raster raster;
  raster.cols = dataset->GetRasterXSize();
  raster.rows = dataset->GetRasterYSize();
  raster.bands = dataset->GetRasterCount();
  dataset->GetGeoTransform(raster.transform);
  const OGRSpatialReference* crs = dataset->GetSpatialRef();
  if (crs && crs->GetAuthorityCode(nullptr)) raster.epsg = crs->GetAuthorityCode(nullptr);
  int has_nodata = 0;
  const double nodata = dataset->GetRasterBand(1)->GetNoDataValue(&has_nodata);
  if (has_nodata) raster.nodata = nodata;
  for (int band = 1; band <= raster.bands; ++band) {
    std::vector<float> values(static_cast<std::size_t>(raster.cols) * raster.rows);
    if (dataset->GetRasterBand(band)->RasterIO(GF_Read, 0, 0, raster.cols, raster.rows, values.data(), raster.cols,
                                               raster.rows, GDT_Float32, 0, 0) != CE_None) {
      throw std::runtime_error("GDAL cannot read " + path.string());
    }
    raster.values.push_back(std::move(values));
  }
  GDALClose(dataset);
  return raster;
}

// A model of points on a tilted plane, for a DEM whose every cell is known.
TEST(Rasters, TheDemOfATiltedPlaneHoldsThePlaneAtEveryCellCentreInUtm) {
  const auto plane = [](const Eigen::Vector2d& east_north) { return -20.0 + 0.05 * east_north.x() + 0.02 * east_north.y(); };
  Reconstruction model;
  std::mt19937 random(3);
  std::uniform_real_distribution<double> east(-15, 25), north(-10, 10);
  for (int i = 0; i < 4000; ++i) {
    const Eigen::Vector2d xy(east(random), north(random));
    model.AddPoint3D(Eigen::Vector3d(xy.x(), xy.y(), plane(xy)), {});
  }
  testing::TempDir dir;
  RasterOptions options;
  options.dem_cell_m = 0.5;
  const RasterReport report = ExportRasters(model, kOrigin, std::nullopt, options, dir.path(), 1);
  EXPECT_EQ(report.dem.epsg, 32632);
  const Raster dem = ReadRaster(dir / "dem.tif");
  EXPECT_EQ(dem.epsg, "32632");
  ASSERT_TRUE(dem.nodata);
  EXPECT_NEAR(dem.transform[1], 0.5, 1e-12);
  EXPECT_NEAR(dem.transform[5], -0.5, 1e-12);
  EXPECT_FALSE(std::filesystem::exists(dir / "orthomosaic.tif"));  // no images

  const GeoFrame frame(kOrigin);
  std::size_t checked = 0;
  double worst = 0;
  for (int row = 0; row < dem.rows; ++row) {
    for (int col = 0; col < dem.cols; ++col) {
      const float value = dem.values[0][static_cast<std::size_t>(row) * dem.cols + col];
      if (value == *dem.nodata) continue;
      const double easting = dem.transform[0] + (col + 0.5) * dem.transform[1];
      const double northing = dem.transform[3] + (row + 0.5) * dem.transform[5];
      const Eigen::Vector3d world = frame.WorldFromUtm({easting, northing, value});
      worst = std::max(worst, std::abs(world.z() - plane(world.head<2>())));
      ++checked;
    }
  }
  EXPECT_GT(checked, 0.8 * (40 / 0.5) * (20 / 0.5));  // the plane's area, nearly all of it
  EXPECT_LT(worst, 2e-3);  // linear on the triangles of a plane is the plane (float storage)
}

// Two stray points 10 m off the surveyed plane's edge (a mismatch triangulated far away): their
// cells would be a patch of their own; the DEM leaves them out and keeps the plane.
TEST(Rasters, AStrayPointsPatchIsLeftOutOfTheDem) {
  Reconstruction model;
  std::mt19937 random(4);
  std::uniform_real_distribution<double> east(-10, 10), north(-10, 10);
  for (int i = 0; i < 2000; ++i) model.AddPoint3D(Eigen::Vector3d(east(random), north(random), -20), {});
  model.AddPoint3D(Eigen::Vector3d(20, 0, -12), {});
  model.AddPoint3D(Eigen::Vector3d(20.3, 0.2, -12), {});
  testing::TempDir dir;
  RasterOptions options;
  options.dem_cell_m = 0.5;
  ExportRasters(model, kOrigin, std::nullopt, options, dir.path(), 1);
  const Raster dem = ReadRaster(dir / "dem.tif");
  ASSERT_TRUE(dem.nodata);
  const GeoFrame frame(kOrigin);
  std::size_t plane_cells = 0, stray_cells = 0;
  for (int row = 0; row < dem.rows; ++row) {
    for (int col = 0; col < dem.cols; ++col) {
      if (dem.values[0][static_cast<std::size_t>(row) * dem.cols + col] == *dem.nodata) continue;
      const Eigen::Vector3d world = frame.WorldFromUtm({dem.transform[0] + (col + 0.5) * dem.transform[1],
                                                        dem.transform[3] + (row + 0.5) * dem.transform[5], -20});
      (world.x() > 15 ? stray_cells : plane_cells) += 1;
    }
  }
  EXPECT_EQ(stray_cells, 0u);
  EXPECT_GT(plane_cells, 0.8 * 40 * 40);
}

// Two downward cameras 3 m above a flat floor, 1 m apart along x (east), their images uniform
// grey 80 and 160, and the floor's points where both see it: the orthomosaic of that.
Raster OrthomosaicOfTwoGreyImages(const RasterOptions& options, const std::filesystem::path& dir) {
  Reconstruction model;
  Camera camera = MakeDefaultCamera(CameraModelId::kPinhole, 640, 480, 400);
  camera.camera_id = 1;
  model.AddCamera(camera);
  const Eigen::Quaterniond world_from_cam(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));  // looking down
  for (image_t id = 1; id <= 2; ++id) {
    Image image;
    image.image_id = id;
    image.name = "grey" + std::to_string(id) + ".png";
    image.camera_id = 1;
    const Eigen::Vector3d centre(id - 1.0, 0, -17);
    image.cam_from_world = Rigid3d(world_from_cam.inverse(), -(world_from_cam.inverse() * centre));
    model.AddImage(image);
    model.RegisterImage(id);
    cv::imwrite((dir / image.name).string(), cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(80.0 * id)));
  }
  for (double x = -1.2; x <= 2.2; x += 0.1) {
    for (double y = -1.5; y <= 1.5; y += 0.1) model.AddPoint3D(Eigen::Vector3d(x, y, -20), {});
  }
  ExportRasters(model, kOrigin, dir, options, dir / "export", 2);
  return ReadRaster(dir / "export" / "orthomosaic.tif");
}

// Across the seam between the two images the orthomosaic fades from one to the other (a cut
// would jump by 80 grey levels from one cell to the next); far from it each image alone shows.
TEST(Rasters, TheOrthomosaicBlendsAcrossTheSeamBetweenTwoImages) {
  testing::TempDir dir;
  RasterOptions options;
  options.orthomosaic_cell_m = 0.02;
  const Raster ortho = OrthomosaicOfTwoGreyImages(options, dir.path());
  const int row = ortho.rows / 2;
  std::vector<float> grey;
  for (int col = 0; col < ortho.cols; ++col) {
    const std::size_t cell = static_cast<std::size_t>(row) * ortho.cols + col;
    if (ortho.values[3][cell] > 0) grey.push_back(ortho.values[1][cell]);
  }
  ASSERT_GT(grey.size(), 100u);  // 3.4 m of floor at 2 cm
  EXPECT_NEAR(grey.front(), 80, 1);
  EXPECT_NEAR(grey.back(), 160, 1);
  float largest_step = 0;
  for (std::size_t k = 1; k < grey.size(); ++k) {
    EXPECT_GE(grey[k], grey[k - 1]) << "cell " << k;  // from the one image to the other, monotonically
    largest_step = std::max(largest_step, grey[k] - grey[k - 1]);
  }
  std::printf("largest step between neighbouring cells: %.1f grey levels\n", largest_step);
  // The views blend over 0.1 of tan(off-nadir): 0.3 m, 15 cells, at 3 m; achieved 8 levels.
  EXPECT_LT(largest_step, 16);
  EXPECT_GT(std::count_if(grey.begin(), grey.end(), [](float g) { return g > 85 && g < 155; }), 8);
}

// Cells that each camera sees only more than 20 degrees off its axis (the floor is flat: off
// the DEM's normal as much) stay empty; those nearer the cameras are there.
TEST(Rasters, TheOrthomosaicLeavesOutCellsSeenOnlyAtGrazingAngles) {
  testing::TempDir dir;
  RasterOptions options;
  options.orthomosaic_cell_m = 0.05;
  options.orthomosaic.max_incidence_deg = 20;
  const Raster ortho = OrthomosaicOfTwoGreyImages(options, dir.path());
  const GeoFrame frame(kOrigin);
  std::size_t near = 0, near_covered = 0, far_covered = 0;
  for (int row = 0; row < ortho.rows; ++row) {
    for (int col = 0; col < ortho.cols; ++col) {
      const Eigen::Vector3d world = frame.WorldFromUtm({ortho.transform[0] + (col + 0.5) * ortho.transform[1],
                                                        ortho.transform[3] + (row + 0.5) * ortho.transform[5], -20});
      const double off_axis = std::min(std::hypot(world.x(), world.y()), std::hypot(world.x() - 1, world.y()));
      const bool covered = ortho.values[3][static_cast<std::size_t>(row) * ortho.cols + col] > 0;
      if (off_axis < 3 * std::tan(18 * M_PI / 180)) near += 1, near_covered += covered;
      if (off_axis > 3 * std::tan(22 * M_PI / 180)) far_covered += covered;
    }
  }
  EXPECT_EQ(far_covered, 0u);
  EXPECT_GT(near, 500u);
  EXPECT_GT(near_covered, 0.95 * near);  // all but the DEM's edge
}

TEST(Export, GeoTiffsHaveTheSurveysUtmZoneAndExtentForGdalinfo) {
  const Workspace& workspace = testing::RunSurvey();
  const std::filesystem::path dem_path = workspace.root / "export" / "dem.tif";
  const Raster dem = ReadRaster(dem_path);
  const Raster ortho = ReadRaster(workspace.root / "export" / "orthomosaic.tif");
  EXPECT_EQ(dem.epsg, "32632");  // the simulator's origin, 54.33 N 10.18 E
  EXPECT_EQ(ortho.epsg, "32632");
  EXPECT_EQ(ortho.bands, 4);

  // Every point of the model lies in the DEM, and the DEM holds its height.
  const Reconstruction model = ReadModel(workspace.Sparse());
  const GeoFrame frame(kOrigin);
  std::vector<double> differences;
  for (const auto& [point3D_id, point] : model.Points3D()) {
    const Eigen::Vector3d utm = frame.UtmFromWorld(point.xyz);
    const int col = static_cast<int>((utm.x() - dem.transform[0]) / dem.transform[1]);
    const int row = static_cast<int>((utm.y() - dem.transform[3]) / dem.transform[5]);
    ASSERT_TRUE(col >= 0 && col < dem.cols && row >= 0 && row < dem.rows);
    const float value = dem.values[0][static_cast<std::size_t>(row) * dem.cols + col];
    if (value != *dem.nodata) differences.push_back(std::abs(value - utm.z()));
  }
  ASSERT_GT(differences.size(), 0.95 * model.Points3D().size());
  std::nth_element(differences.begin(), differences.begin() + differences.size() / 2, differences.end());
  EXPECT_LT(differences[differences.size() / 2], 0.05);  // m, on a gently rolling simulated seafloor

  // The orthomosaic covers the surveyed seafloor, with texture.
  std::size_t covered = 0;
  double sum = 0, sum2 = 0;
  for (std::size_t i = 0; i < ortho.values[3].size(); ++i) {
    if (ortho.values[3][i] == 0) continue;
    ++covered;
    sum += ortho.values[1][i];
    sum2 += ortho.values[1][i] * ortho.values[1][i];
  }
  EXPECT_GT(covered, 0.5 * ortho.values[3].size());
  EXPECT_GT(std::sqrt(sum2 / covered - (sum / covered) * (sum / covered)), 5.0);

  // gdalinfo, as a GIS user would check it.
  if (testing::RunCommand("command -v gdalinfo").exit_code != 0) UWSFM_END_WITHOUT("gdalinfo not installed");
  const testing::CommandResult info = testing::RunCommand("gdalinfo -json " + dem_path.string() + " 2>/dev/null");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  const nlohmann::json json = nlohmann::json::parse(info.output);
  EXPECT_NE(json["coordinateSystem"]["wkt"].get<std::string>().find("UTM zone 32N"), std::string::npos);
  EXPECT_NE(json["coordinateSystem"]["wkt"].get<std::string>().find("\"EPSG\",32632"), std::string::npos);
  const auto& corners = json["cornerCoordinates"];
  EXPECT_NEAR(corners["upperLeft"][0].get<double>(), dem.transform[0], 1e-3);  // gdalinfo prints mm
  EXPECT_NEAR(corners["lowerRight"][1].get<double>(), dem.transform[3] + dem.rows * dem.transform[5], 1e-3);
  // The WGS84 extent (gdalinfo's own reprojection) holds the survey's origin region.
  const auto& wgs84 = json["wgs84Extent"]["coordinates"][0];
  EXPECT_NEAR(wgs84[0][1].get<double>(), 54.33, 0.001);
  EXPECT_NEAR(wgs84[0][0].get<double>(), 10.18, 0.001);
}

TEST(Export, TheTrajectoryReadsBackAsNavigationGivingTheModelsCameras) {
  const Workspace& workspace = testing::RunSurvey();
  const Reconstruction model = ReadModel(workspace.Sparse());
  const Rigid3d body_from_camera = ReadRigYaml(workspace.RigYaml().string());
  NavigationOptions options;
  options.origin_lat_deg = kOrigin.lat_deg;
  options.origin_lon_deg = kOrigin.lon_deg;
  const Navigation navigation = ReadNavigation((workspace.root / "export" / "trajectory.csv").string(), options);
  std::size_t compared = 0;
  for (const NavRecord& record : navigation.records) {
    const Image* image = nullptr;
    for (const auto& [image_id, candidate] : model.Images()) {
      if (candidate.name == record.image) image = &candidate;
    }
    if (image == nullptr || !image->registered) continue;
    const PosePrior prior = CameraPriorFromNav(record, body_from_camera, {});
    EXPECT_LT((prior.CentreInWorld() - image->CentreInWorld()).norm(), 1e-3) << record.image;
    EXPECT_LT(prior.cam_from_world.rotation.angularDistance(image->cam_from_world.rotation), 1e-5) << record.image;
    ++compared;
  }
  EXPECT_EQ(compared, model.NumRegisteredImages());
  // The camera columns: the camera centres themselves.
  const GeoFrame frame(kOrigin);
  const std::string csv = testing::ReadText(workspace.root / "export" / "trajectory.csv");
  const std::size_t second_line = csv.find('\n') + 1;
  std::vector<std::string> fields;
  std::istringstream row(csv.substr(second_line, csv.find('\n', second_line) - second_line));
  for (std::string field; std::getline(row, field, ',');) fields.push_back(field);
  ASSERT_EQ(fields.size(), 11u);
  for (const auto& [image_id, image] : model.Images()) {
    if (image.name != fields[0]) continue;
    const Eigen::Vector3d centre =
        frame.WorldFromLatLonHeight({std::stod(fields[7]), std::stod(fields[8]), -std::stod(fields[9])});
    EXPECT_LT((centre - image.CentreInWorld()).norm(), 1e-3);
  }
  const nlohmann::json geojson = nlohmann::json::parse(testing::ReadText(workspace.root / "export" / "trajectory.geojson"));
  EXPECT_EQ(geojson["type"], "FeatureCollection");
  EXPECT_EQ(geojson["features"].size(), navigation.records.size());
}

TEST(Export, TheOpenMvsWorkspaceIsPinholeAndSeesThePointsWhereTheModelDoes) {
  const Workspace& workspace = testing::RunSurvey();
  const Reconstruction model = ReadModel(workspace.Sparse());
  const std::filesystem::path root = workspace.root / "export" / "openmvs";
  const Reconstruction undistorted = ReadModelText(root / "sparse");
  for (const auto& [camera_id, camera] : undistorted.Cameras()) EXPECT_EQ(camera.ModelName(), "PINHOLE");
  EXPECT_EQ(undistorted.NumRegisteredImages(), model.NumRegisteredImages());
  EXPECT_GT(undistorted.Points3D().size(), 0.95 * model.Points3D().size());
  Reconstruction reprojected = undistorted;
  reprojected.UpdatePointErrors();
  EXPECT_NEAR(reprojected.MeanReprojectionError(), model.MeanReprojectionError(), 0.05);

  // The undistorted image shows at each undistorted keypoint what the original shows at the keypoint.
  const std::filesystem::path images =
      std::filesystem::is_directory(workspace.Normalized()) ? workspace.Normalized() : workspace.Images();
  const image_t image_id = undistorted.RegisteredImageIds().front();
  const Image& image = undistorted.GetImage(image_id);
  cv::Mat original = cv::imread((images / image.name).string(), cv::IMREAD_GRAYSCALE);
  cv::Mat rendered = cv::imread((root / "images" / image.name).string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(original.empty());
  ASSERT_EQ(rendered.size(), original.size());
  cv::GaussianBlur(original, original, {5, 5}, 1.5);
  cv::GaussianBlur(rendered, rendered, {5, 5}, 1.5);
  double same = 0, shifted = 0;
  int count = 0;
  const Image& distorted = model.GetImage(image_id);
  for (std::size_t i = 0; i < image.points2D.size(); ++i) {
    const Eigen::Vector2d a = distorted.points2D[i].xy, b = image.points2D[i].xy;
    if (b.x() < 8 || b.y() < 8 || b.x() > rendered.cols - 8 || b.y() > rendered.rows - 8) continue;
    const auto at = [](const cv::Mat& mat, const Eigen::Vector2d& xy) { return double(mat.at<std::uint8_t>(int(xy.y()), int(xy.x()))); };
    same += std::abs(at(original, a) - at(rendered, b));
    shifted += std::abs(at(original, a) - at(rendered, b + Eigen::Vector2d(6, 6)));
    ++count;
  }
  ASSERT_GT(count, 100);
  EXPECT_LT(same / count, 0.5 * shifted / count);
  EXPECT_NE(testing::ReadText(root / "stereo" / "patch-match.cfg").find(image.name + "\n__auto__, 20"), std::string::npos);
  // COLMAP, whose layout OpenMVS's InterfaceCOLMAP reads, takes the sparse model as it is.
  const std::string colmap = testing::FindColmap();
  if (colmap.empty()) UWSFM_END_WITHOUT("Debian's colmap is not installed: model_analyzer not run");
  const testing::CommandResult analyzed = testing::RunCommand(colmap + " model_analyzer --path " + (root / "sparse").string() + " 2>&1");
  EXPECT_EQ(analyzed.exit_code, 0) << analyzed.output;
  EXPECT_NE(analyzed.output.find("Registered images: " + std::to_string(undistorted.NumRegisteredImages())),
            std::string::npos) << analyzed.output;
}

TEST(Export, TheColmapModelAndThePlyHoldTheModel) {
  const Workspace& workspace = testing::RunSurvey();
  const Reconstruction model = ReadModel(workspace.Sparse());
  const Reconstruction exported = ReadModel(workspace.root / "export" / "colmap");
  EXPECT_EQ(exported.NumRegisteredImages(), model.NumRegisteredImages());
  EXPECT_EQ(exported.Points3D().size(), model.Points3D().size());
  const std::string ply = testing::ReadText(workspace.root / "export" / "points.ply");
  EXPECT_NE(ply.find("element vertex " + std::to_string(model.Points3D().size()) + "\n"), std::string::npos);
  // Coloured from the images: the colours vary.
  const std::size_t body = ply.find("end_header\n") + 11;
  std::set<int> reds;
  for (std::size_t offset = body; offset + 15 <= ply.size(); offset += 15) reds.insert(static_cast<unsigned char>(ply[offset + 12]));
  EXPECT_GT(reds.size(), 20u);
}

}  // namespace
}  // namespace uwsfm
