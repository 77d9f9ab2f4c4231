#include "io/priors_stage.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "io/calibration.h"
#include "io/csv_table.h"
#include "io/database.h"
#include "tests/test_utils.h"

namespace uwsfm {
namespace {

using testing::ReadText;
using testing::TempDir;
using testing::WriteText;

void WriteImages(const std::filesystem::path& folder, const std::vector<std::string>& names) {
  for (const std::string& name : names) {
    std::filesystem::create_directories((folder / name).parent_path());
    cv::imwrite((folder / name).string(), cv::Mat(48, 64, CV_8UC3, cv::Scalar(40, 90, 60)));
  }
}

// A survey heading east with the paper's rig: camera turned 90 degrees about body z.
Workspace MakeWorkspace(const TempDir& dir) {
  Workspace workspace{dir.path()};
  WriteImages(workspace.Images(), {"a.png", "b.png", "c.png"});
  WriteText(workspace.Navigation(),
            "image,x,y,z,yaw,pitch,roll,std_x,std_y,std_z,std_yaw,std_pitch,std_roll\n"
            "a.png,10,20,-5,90,0,0,1,2,0.5,1,1,1\n"
            "b.png,12,20,-5,90,0,0,1,2,0.5,1,1,1\n"
            "orphan.png,14,20,-5,90,0,0,1,2,0.5,1,1,1\n");
  WriteRigYaml(workspace.RigYaml().string(),
               Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(0.5, 0, 0.2)));
  WriteCameraYaml(workspace.CameraYaml().string(), MakeDefaultCamera(CameraModelId::kPinhole, 64, 48, 60));
  return workspace;
}

TEST(RunPriors, WritesPriorsCsvAndDatabaseForAKnownNavigation) {
  TempDir dir;
  PriorsOptions options;
  options.workspace = MakeWorkspace(dir);
  const PriorsSummary summary = RunPriors(options);
  EXPECT_EQ(summary.num_images, 3u);
  EXPECT_EQ(summary.with_prior, 2u);
  EXPECT_EQ(summary.with_attitude, 2u);
  EXPECT_EQ(summary.images_without_prior, std::vector<std::string>{"c.png"});
  EXPECT_EQ(summary.navigation_without_image, 1u);
  EXPECT_TRUE(summary.created_images);
  EXPECT_LT((summary.extent_min - Eigen::Vector3d(10.5, 20, -5.2)).norm(), 1e-12);
  EXPECT_LT((summary.extent_max - Eigen::Vector3d(12.5, 20, -5.2)).norm(), 1e-12);

  // Hand-computed: world_from_cam has columns south, west, down, so cam_from_world is the
  // half-turn about (1, -1, 0)/sqrt(2), and t = -R c with c = (10.5, 20, -5.2).
  const CsvTable csv = CsvTable::Read(options.workspace.PriorsCsv().string());
  EXPECT_EQ(csv.Header(), (std::vector<std::string>{"image", "qw", "qx", "qy", "qz", "tx", "ty", "tz", "std_x", "std_y",
                                                    "std_z", "std_rx", "std_ry", "std_rz", "altitude"}));
  ASSERT_EQ(csv.Rows().size(), 2u);
  const CsvTable::Row& a = csv.Rows()[0];
  EXPECT_EQ(csv.Text(a, 0), "a.png");
  const Eigen::Quaterniond q(csv.Number(a, 1), csv.Number(a, 2), csv.Number(a, 3), csv.Number(a, 4));
  const Eigen::Quaterniond expected_q(0, M_SQRT1_2, -M_SQRT1_2, 0);
  EXPECT_LT(q.angularDistance(expected_q), 1e-12);
  EXPECT_NEAR(csv.Number(a, 5), 20, 1e-12);
  EXPECT_NEAR(csv.Number(a, 6), 10.5, 1e-12);
  EXPECT_NEAR(csv.Number(a, 7), -5.2, 1e-12);
  const double s2 = std::pow(M_PI / 180, 2);
  EXPECT_NEAR(csv.Number(a, 8), std::sqrt(1 + 0.04 * s2), 1e-12);
  EXPECT_NEAR(csv.Number(a, 9), std::sqrt(4 + 0.29 * s2), 1e-12);
  EXPECT_NEAR(csv.Number(a, 10), std::sqrt(0.25 + 0.25 * s2), 1e-12);
  for (int c = 11; c <= 13; ++c) EXPECT_NEAR(csv.Number(a, c), 1.0, 1e-12);

  Database database(options.workspace.Database().string());
  EXPECT_EQ(database.NumImages(), 3u);
  const auto priors = database.ReadAllPosePriors();
  ASSERT_EQ(priors.size(), 2u);
  const image_t a_id = database.ReadImageWithName("a.png")->image_id;
  EXPECT_LT((priors.at(a_id).CentreInWorld() - Eigen::Vector3d(10.5, 20, -5.2)).norm(), 1e-12);
  EXPECT_EQ(database.ReadAllCameras().size(), 1u);
}

TEST(RunPriors, RerunUsesTheDatabaseImagesAndReplacesPriors) {
  TempDir dir;
  PriorsOptions options;
  options.workspace = MakeWorkspace(dir);
  RunPriors(options);
  WriteText(options.workspace.Navigation(), "image,x,y,z\na.png,1,2,3\nc.png,4,5,6\n");
  const PriorsSummary summary = RunPriors(options);
  EXPECT_FALSE(summary.created_images);
  EXPECT_EQ(summary.with_prior, 2u);
  EXPECT_EQ(summary.with_attitude, 0u);
  Database database(options.workspace.Database().string());
  EXPECT_EQ(database.NumImages(), 3u);
  EXPECT_FALSE(database.ReadPosePrior(database.ReadImageWithName("b.png")->image_id).has_value());
  EXPECT_NE(ReadText(options.workspace.PriorsCsv()).find("c.png,"), std::string::npos);
}

TEST(RunPriors, BadNavigationChangesNothing) {
  TempDir dir;
  PriorsOptions options;
  options.workspace = MakeWorkspace(dir);
  RunPriors(options);
  const std::string priors_before = ReadText(options.workspace.PriorsCsv());
  WriteText(options.workspace.Navigation(), "image,x,y,z\na.png,1,nan,3\n");
  EXPECT_THROW(RunPriors(options), InputError);
  EXPECT_EQ(ReadText(options.workspace.PriorsCsv()), priors_before);
  Database database(options.workspace.Database().string());
  EXPECT_EQ(database.ReadAllPosePriors().size(), 2u);
}

TEST(RunPriors, NavigationAtItsOwnRateIsInterpolatedToImageTimes) {
  TempDir dir;
  Workspace workspace{dir.path()};
  WriteImages(workspace.Images(), {"a.png", "b.png"});
  WriteText(workspace.Navigation(), "time,lat,lon,depth,yaw,pitch,roll\n0,54,10,20,0,0,0\n10,54.0001,10,20,0,0,0\n");
  WriteText(workspace.ImageTimes(), "image,time\na.png,5\nb.png,20\n");
  PriorsOptions options;
  options.workspace = workspace;
  const PriorsSummary summary = RunPriors(options);  // no camera.yaml, no rig.yaml
  EXPECT_TRUE(summary.guessed_camera);
  EXPECT_TRUE(summary.default_rig);
  EXPECT_EQ(summary.with_prior, 1u);
  EXPECT_EQ(summary.images_without_prior, std::vector<std::string>{"b.png"});
  EXPECT_NEAR(summary.extent_min.y(), 0.5 * 11.14, 0.01);  // halfway along 0.0001 degrees of latitude
  Database database(workspace.Database().string());
  const Camera camera = database.ReadAllCameras().front();
  EXPECT_EQ(camera.model_id, CameraModelId::kSimpleRadial);
  EXPECT_DOUBLE_EQ(camera.params[0], 1.2 * 64);
  EXPECT_FALSE(camera.has_prior_focal_length);
}

TEST(RunPriors, MissingImagesFolderIsNamed) {
  TempDir dir;
  Workspace workspace{dir.path()};
  WriteText(workspace.Navigation(), "image,x,y,z\na.png,1,2,3\n");
  PriorsOptions options;
  options.workspace = workspace;
  try {
    RunPriors(options);
    FAIL();
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("images: images folder not found"), std::string::npos);
  }
}

}  // namespace
}  // namespace uwsfm
