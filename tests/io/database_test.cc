#include "io/database.h"

#include <sqlite3.h>

#include <random>
#include <set>

#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/test_utils.h"

namespace uwsfm {
namespace {

using testing::TempDir;

// Table name -> column names, as SQLite reports them.
std::map<std::string, std::vector<std::string>> Schema(const std::string& path) {
  sqlite3* db = nullptr;
  sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  std::map<std::string, std::vector<std::string>> schema;
  sqlite3_stmt* tables = nullptr;
  sqlite3_prepare_v2(db, "SELECT name FROM sqlite_master WHERE type='table' AND name != 'sqlite_sequence'", -1, &tables, nullptr);
  while (sqlite3_step(tables) == SQLITE_ROW) {
    const std::string table = reinterpret_cast<const char*>(sqlite3_column_text(tables, 0));
    sqlite3_stmt* columns = nullptr;
    sqlite3_prepare_v2(db, ("PRAGMA table_info(" + table + ")").c_str(), -1, &columns, nullptr);
    while (sqlite3_step(columns) == SQLITE_ROW) {
      schema[table].push_back(reinterpret_cast<const char*>(sqlite3_column_text(columns, 1)) + std::string(":") +
                              reinterpret_cast<const char*>(sqlite3_column_text(columns, 2)));
    }
    sqlite3_finalize(columns);
  }
  sqlite3_finalize(tables);
  sqlite3_close(db);
  return schema;
}

TEST(Database, CamerasImagesAndPriorsRoundTrip) {
  TempDir dir;
  Database database((dir / "database.db").string());
  Camera camera = MakeDefaultCamera(CameraModelId::kOpenCVFisheye, 1024, 768, 500);
  camera.params[5] = -0.01;
  const camera_t camera_id = database.WriteCamera(camera);
  EXPECT_EQ(camera_id, 1u);
  const image_t a = database.WriteImage({0, "a.png", camera_id});
  const image_t b = database.WriteImage({0, "sub/b.png", camera_id});
  EXPECT_THROW(database.WriteImage({0, "a.png", camera_id}), std::runtime_error);  // names are unique
  EXPECT_EQ(database.NumImages(), 2u);
  EXPECT_EQ(database.ReadImageWithName("sub/b.png")->image_id, b);
  EXPECT_FALSE(database.ReadImageWithName("c.png").has_value());
  const Camera back = *database.ReadCamera(camera_id);
  EXPECT_EQ(back.params, camera.params);
  EXPECT_EQ(back.model_id, camera.model_id);

  PosePrior prior;
  prior.cam_from_world = Rigid3d(Eigen::Quaterniond(0, 1, 0, 0), Eigen::Vector3d(1, 2, 3));
  Eigen::Matrix<double, 6, 6> a6 = Eigen::Matrix<double, 6, 6>::Random();
  prior.covariance = a6 * a6.transpose();
  prior.altitude_m = 2.8;
  prior.altitude_std_m = 0.028;
  prior.time_s = 12.5;
  prior.fix = true;
  database.WritePosePrior(a, prior);
  PosePrior position_only;
  position_only.cam_from_world = Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-4, -5, 6));
  position_only.covariance.topLeftCorner<3, 3>().diagonal().setConstant(std::numeric_limits<double>::infinity());
  database.WritePosePrior(b, position_only);
  const auto priors = database.ReadAllPosePriors();
  ASSERT_EQ(priors.size(), 2u);
  EXPECT_EQ(priors.at(a).covariance, prior.covariance);
  EXPECT_EQ(priors.at(a).cam_from_world.translation, prior.cam_from_world.translation);
  EXPECT_FALSE(priors.at(b).HasRotation());
  EXPECT_EQ(priors.at(a).altitude_m, 2.8);
  EXPECT_EQ(priors.at(a).altitude_std_m, 0.028);
  EXPECT_FALSE(priors.at(b).altitude_m.has_value());  // no altimeter
  EXPECT_EQ(priors.at(a).time_s, 12.5);
  EXPECT_TRUE(priors.at(a).fix);
  EXPECT_FALSE(priors.at(b).time_s.has_value());  // navigation without times
  EXPECT_FALSE(priors.at(b).fix);
  database.DeletePosePrior(b);
  EXPECT_FALSE(database.ReadPosePrior(b).has_value());
}

TEST(Database, FeaturesMatchesAndGeometriesInEitherOrder) {
  TempDir dir;
  Database database((dir / "database.db").string());
  const camera_t camera_id = database.WriteCamera(MakeDefaultCamera(CameraModelId::kPinhole, 64, 48, 50));
  const image_t a = database.WriteImage({0, "a.png", camera_id});
  const image_t b = database.WriteImage({0, "b.png", camera_id});
  const FeatureKeypoints keypoints = {{1.5f, 2.5f, 3, 0, 0, 3}, {10, 20, 1, 0.5f, -0.5f, 1}};
  database.WriteKeypoints(a, keypoints);
  const FeatureKeypoints keypoints_back = database.ReadKeypoints(a);
  ASSERT_EQ(keypoints_back.size(), 2u);
  EXPECT_EQ(keypoints_back[1].a12, 0.5f);
  FeatureDescriptors descriptors(2, 128);
  descriptors.setConstant(7);
  descriptors(1, 127) = 200;
  database.WriteDescriptors(a, descriptors);
  EXPECT_EQ(database.ReadDescriptors(a), descriptors);
  EXPECT_TRUE(database.ExistsDescriptors(a));
  EXPECT_FALSE(database.ExistsKeypoints(b));

  database.WriteMatches(b, a, {{0, 1}, {5, 0}});  // b's index first
  EXPECT_EQ(database.ReadMatches(a, b), (FeatureMatches{{1, 0}, {0, 5}}));
  EXPECT_EQ(database.ReadMatches(b, a), (FeatureMatches{{0, 1}, {5, 0}}));

  TwoViewGeometry geometry;
  geometry.config = TwoViewGeometry::kCalibrated;
  geometry.cam2_from_cam1 = Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY())),
                                    Eigen::Vector3d(1, 0, 0));
  geometry.E << 0, 0, 0, 0, 0, -1, 0, 1, 0;
  geometry.H = Eigen::Matrix3d::Identity() * 2;
  geometry.inlier_matches = {{1, 0}};
  database.WriteTwoViewGeometry(a, b, geometry);
  const TwoViewGeometry forward = *database.ReadTwoViewGeometry(a, b);
  EXPECT_EQ(forward.E, geometry.E);
  EXPECT_EQ(forward.inlier_matches, geometry.inlier_matches);
  const TwoViewGeometry reverse = *database.ReadTwoViewGeometry(b, a);
  EXPECT_EQ(reverse.E, geometry.E.transpose());
  EXPECT_EQ(reverse.inlier_matches, (FeatureMatches{{0, 1}}));
  EXPECT_LT((reverse.cam2_from_cam1 * geometry.cam2_from_cam1).translation.norm(), 1e-12);

  const ViewGraph graph = database.ReadViewGraph();
  ASSERT_EQ(graph.NumPairs(), 1u);
  EXPECT_EQ(graph.FindPair(a, b)->num_matches, 2);
  EXPECT_EQ(graph.FindPair(a, b)->num_inliers, 1);

  database.DeleteAllMatches();  // matching again from scratch
  EXPECT_FALSE(database.ExistsMatches(a, b));
  EXPECT_FALSE(database.ExistsTwoViewGeometry(a, b));
  EXPECT_EQ(database.ReadViewGraph().NumPairs(), 0u);
  EXPECT_EQ(database.ReadKeypoints(a).size(), 2u);  // features stay
}

// ReadViewGraph keeps what it read: every write of a pair through this connection, committed or
// rolled back, must show in the next read.
TEST(Database, ViewGraphFollowsThisConnectionsWrites) {
  TempDir dir;
  Database database((dir / "database.db").string());
  const camera_t camera_id = database.WriteCamera(MakeDefaultCamera(CameraModelId::kPinhole, 64, 48, 50));
  const image_t a = database.WriteImage({0, "a.png", camera_id});
  const image_t b = database.WriteImage({0, "b.png", camera_id});
  const image_t c = database.WriteImage({0, "c.png", camera_id});
  database.WriteMatches(a, b, {{0, 0}, {1, 1}, {2, 2}});
  EXPECT_EQ(database.ReadViewGraph().FindPair(a, b)->num_inliers, 0);  // matched, not verified

  TwoViewGeometry geometry;
  geometry.config = TwoViewGeometry::kCalibrated;
  geometry.inlier_matches = {{0, 0}, {1, 1}};
  database.WriteTwoViewGeometry(a, b, geometry);
  EXPECT_EQ(database.ReadViewGraph().FindPair(a, b)->num_inliers, 2);

  database.WriteMatches(b, c, {{0, 0}});
  EXPECT_EQ(database.ReadViewGraph().NumPairs(), 2u);
  {
    Database::Transaction transaction(&database);
    database.WriteMatches(a, c, {{0, 0}});
    EXPECT_EQ(database.ReadViewGraph().NumPairs(), 3u);  // the transaction's own writes are seen
  }  // rolled back
  EXPECT_EQ(database.ReadViewGraph().NumPairs(), 2u);
}

TEST(Database, TransactionsAreAllOrNothing) {
  TempDir dir;
  Database database((dir / "database.db").string());
  const camera_t camera_id = database.WriteCamera(MakeDefaultCamera(CameraModelId::kPinhole, 64, 48, 50));
  {
    Database::Transaction transaction(&database);
    database.WriteImage({0, "a.png", camera_id});
  }  // not committed
  EXPECT_EQ(database.NumImages(), 0u);
  {
    Database::Transaction transaction(&database);
    database.WriteImage({0, "a.png", camera_id});
    transaction.Commit();
  }
  EXPECT_EQ(database.NumImages(), 1u);
  // A second connection (another process or a reader thread) sees the committed state.
  Database reader((dir / "database.db").string());
  EXPECT_EQ(reader.NumImages(), 1u);
}

TEST(Database, RefusesAFileThatIsNotADatabase) {
  TempDir dir;
  testing::WriteText(dir / "database.db", "this is not sqlite, just text that is long enough to be a header.....");
  EXPECT_THROW(Database((dir / "database.db").string()), InputError);
}

// COLMAP's camera row holds the camera inside the housing; the port is in our table beside it.
TEST(Database, APortHousingRoundTripsBesideColmapsCameraRow) {
  TempDir dir;
  const std::string path = (dir / "database.db").string();
  Camera camera = MakeDefaultCamera(CameraModelId::kPinhole, 1600, 1200, 1250);
  camera.housing.type = PortType::kFlat;
  camera.housing.interface_normal = Eigen::Vector3d(0.01, 0, 1).normalized();
  camera.housing.interface_distance = 0.021;
  camera.housing.glass_thickness = 0.012;
  camera.housing.indices.water = 1.339;
  const camera_t flat_id = Database(path).WriteCamera(camera);
  const camera_t central_id = Database(path).WriteCamera(MakeDefaultCamera(CameraModelId::kPinhole, 640, 480, 500));
  {
    const Database database(path, Database::Access::kReadOnly);
    const Camera back = *database.ReadCamera(flat_id);
    EXPECT_EQ(back.model_id, CameraModelId::kPinhole);
    EXPECT_EQ(back.params, camera.params);
    EXPECT_EQ(back.housing.type, PortType::kFlat);
    EXPECT_EQ(back.housing.interface_normal, camera.housing.interface_normal);
    EXPECT_EQ(back.housing.interface_distance, 0.021);
    EXPECT_EQ(back.housing.glass_thickness, 0.012);
    EXPECT_EQ(back.housing.indices.water, 1.339);
    EXPECT_FALSE(database.ReadCamera(central_id)->housing.IsRefractive());
    EXPECT_EQ(database.ReadAllCameras().at(0).housing.type, PortType::kFlat);
  }
  // A camera updated without its housing (a recalibration in air) loses it.
  camera.camera_id = flat_id;
  camera.housing = PortHousing{};
  Database(path).UpdateCamera(camera);
  EXPECT_FALSE(Database(path).ReadCamera(flat_id)->housing.IsRefractive());
}

TEST(ColmapInterop, SchemaIsCOLMAPsPlusOurPriorOriginAndPortTables) {
  const std::string colmap = testing::FindColmap();
  if (colmap.empty()) UWSFM_SKIP_OR_FAIL("Debian's colmap is not installed: schema not compared");
  TempDir dir;
  const auto created = testing::RunCommand(colmap + " database_creator --database_path " + (dir / "colmap.db").string());
  ASSERT_EQ(created.exit_code, 0) << created.output;
  { Database ours((dir / "ours.db").string()); }
  auto ours = Schema((dir / "ours.db").string());
  ASSERT_EQ(ours.count("pose_priors"), 1u);
  ASSERT_EQ(ours.count("world_origin"), 1u);
  ASSERT_EQ(ours.count("port_housings"), 1u);
  ours.erase("pose_priors");
  ours.erase("world_origin");
  ours.erase("port_housings");
  EXPECT_EQ(ours, Schema((dir / "colmap.db").string()));
}

// COLMAP matches and verifies features we stored, and maps them: the schema is really COLMAP's.
TEST(ColmapInterop, ColmapMatchesAndMapsOurDatabase) {
  const std::string colmap = testing::FindColmap();
  if (colmap.empty()) UWSFM_SKIP_OR_FAIL("Debian's colmap is not installed: database interoperability not checked");
  TempDir dir;
  std::mt19937 random(3);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(-1, 1);
  const Camera camera = MakeDefaultCamera(CameraModelId::kPinhole, 640, 480, 500);
  const int kPoints = 400, kImages = 5;
  std::vector<Eigen::Vector3d> points;
  FeatureDescriptors point_descriptors(kPoints, 128);
  for (int i = 0; i < kPoints; ++i) {
    points.emplace_back(uniform(random) * 2.5, uniform(random) * 2, 7 + 3 * uniform(random));
    Eigen::VectorXd d(128);
    for (int k = 0; k < 128; ++k) d[k] = std::abs(normal(random));
    d *= 512.0 / d.norm();  // SIFT descriptors as COLMAP expects them: L2 norm 512
    for (int k = 0; k < 128; ++k) point_descriptors(i, k) = static_cast<std::uint8_t>(std::min(255.0, std::round(d[k])));
  }
  std::vector<std::vector<int>> point_of_keypoint(kImages);
  {
    Database database((dir / "database.db").string());
    const camera_t camera_id = database.WriteCamera(camera);
    for (int j = 0; j < kImages; ++j) {
      const image_t image_id = database.WriteImage({0, "img" + std::to_string(j) + ".png", camera_id});
      const Rigid3d cam_from_world(Eigen::Quaterniond(Eigen::AngleAxisd(0.03 * j, Eigen::Vector3d::UnitY())),
                                   Eigen::Vector3d(-0.6 * j, 0, 0));
      FeatureKeypoints keypoints;
      FeatureDescriptors descriptors(kPoints, 128);
      std::vector<int> order(kPoints);
      std::iota(order.begin(), order.end(), 0);
      std::shuffle(order.begin(), order.end(), random);  // keypoint k is not point k
      for (int k = 0; k < kPoints; ++k) {
        const auto pixel = camera.ImgFromCam(cam_from_world * points[order[k]]);
        keypoints.push_back({static_cast<float>(pixel->x() + 0.2 * normal(random)),
                             static_cast<float>(pixel->y() + 0.2 * normal(random)), 2, 0, 0, 2});
        descriptors.row(k) = point_descriptors.row(order[k]);
      }
      point_of_keypoint[image_id - 1] = order;
      database.WriteKeypoints(image_id, keypoints);
      database.WriteDescriptors(image_id, descriptors);
    }
  }
  const auto matched = testing::RunCommand(colmap + " exhaustive_matcher --database_path " +
                                           (dir / "database.db").string() + " --SiftMatching.use_gpu 0");
  ASSERT_EQ(matched.exit_code, 0) << matched.output;

  Database database((dir / "database.db").string());
  const auto geometry = database.ReadTwoViewGeometry(2, 1);  // asked in reverse order on purpose
  ASSERT_TRUE(geometry.has_value());
  // COLMAP's RANSAC is seeded from the clock, so which verified configuration it picks may vary.
  EXPECT_GE(geometry->config, TwoViewGeometry::kCalibrated);
  EXPECT_LE(geometry->config, TwoViewGeometry::kPlanarOrPanoramic);
  ASSERT_GT(geometry->inlier_matches.size(), 300u);
  for (const FeatureMatch& match : geometry->inlier_matches) {
    EXPECT_EQ(point_of_keypoint[1][match.point2D_idx1], point_of_keypoint[0][match.point2D_idx2]);
  }
  EXPECT_EQ(database.ReadViewGraph().NumPairs(), 10u);

  std::filesystem::create_directories(dir / "sparse");
  const auto mapped = testing::RunCommand(colmap + " mapper --database_path " + (dir / "database.db").string() +
                                          " --image_path " + dir.path().string() + " --output_path " +
                                          (dir / "sparse").string());
  ASSERT_EQ(mapped.exit_code, 0) << mapped.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "sparse" / "0" / "images.bin")) << mapped.output;
}

}  // namespace
}  // namespace uwsfm
