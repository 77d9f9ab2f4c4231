#include "io/navigation.h"

#include <GeographicLib/Geodesic.hpp>
#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/test_utils.h"

namespace uwsfm {
namespace {

using testing::TempDir;
using testing::WriteText;

const Eigen::Vector3d kForward = Eigen::Vector3d::UnitX(), kStarboard = Eigen::Vector3d::UnitY(),
                      kDown = Eigen::Vector3d::UnitZ();
const Eigen::Vector3d kEast = Eigen::Vector3d::UnitX(), kNorth = Eigen::Vector3d::UnitY(),
                      kUp = Eigen::Vector3d::UnitZ();

TEST(Attitude, HeadingZeroIsNorthAndDownIsDown) {
  const Eigen::Matrix3d world_from_body = WorldFromBodyRotation(0, 0, 0);
  EXPECT_LT((world_from_body * kForward - kNorth).norm(), 1e-15);
  EXPECT_LT((world_from_body * kStarboard - kEast).norm(), 1e-15);
  EXPECT_LT((world_from_body * kDown + kUp).norm(), 1e-15);
}

TEST(Attitude, Heading90FacesEast) {
  const Eigen::Matrix3d world_from_body = WorldFromBodyRotation(90, 0, 0);
  EXPECT_LT((world_from_body * kForward - kEast).norm(), 1e-15);
  EXPECT_LT((world_from_body * kStarboard + kNorth).norm(), 1e-15);  // starboard is south
}

TEST(Attitude, Pitch10RaisesTheNose) {
  const Eigen::Vector3d nose = WorldFromBodyRotation(0, 10, 0) * kForward;
  EXPECT_NEAR(nose.z(), std::sin(10 * M_PI / 180), 1e-15);
  EXPECT_NEAR(nose.y(), std::cos(10 * M_PI / 180), 1e-15);
}

TEST(Attitude, RollPositiveLowersStarboard) {
  const Eigen::Vector3d starboard = WorldFromBodyRotation(0, 0, 10) * kStarboard;
  EXPECT_NEAR(starboard.z(), -std::sin(10 * M_PI / 180), 1e-15);
}

TEST(Attitude, AnglesRoundTrip) {
  for (const Eigen::Vector3d& ypr : {Eigen::Vector3d(37, 4, -3), Eigen::Vector3d(-170, -20, 45),
                                    Eigen::Vector3d(90, 0, 0)}) {
    const Eigen::Vector3d back = YawPitchRollFromWorldFromBody(WorldFromBodyRotation(ypr[0], ypr[1], ypr[2]));
    EXPECT_LT((back - ypr).norm(), 1e-10);
  }
}

TEST(ReadNavigation, GeodeticOffsetsAgreeWithGeodesics) {
  TempDir dir;
  WriteText(dir / "nav.csv",
            "image,lat,lon,depth\n"
            "a.png,54.0,10.0,25\n"
            "b.png,54.001,10.0,25\n"
            "c.png,54.0,10.001,40\n");
  const Navigation navigation = ReadNavigation((dir / "nav.csv").string());
  ASSERT_EQ(navigation.records.size(), 3u);
  EXPECT_DOUBLE_EQ(*navigation.origin_lat_deg, 54.0);
  const GeographicLib::Geodesic& geodesic = GeographicLib::Geodesic::WGS84();
  double north_m, east_m;
  geodesic.Inverse(54.0, 10.0, 54.001, 10.0, north_m);
  geodesic.Inverse(54.0, 10.0, 54.0, 10.001, east_m);
  const Eigen::Vector3d& a = navigation.records[0].position_world;
  const Eigen::Vector3d& b = navigation.records[1].position_world;
  const Eigen::Vector3d& c = navigation.records[2].position_world;
  EXPECT_NEAR(a.x(), 0, 1e-9);
  EXPECT_NEAR(a.y(), 0, 1e-9);
  EXPECT_NEAR(a.z(), -25, 1e-6);  // h = -depth, at the origin
  EXPECT_NEAR(b.x(), 0, 1e-6);
  EXPECT_NEAR(b.y(), north_m, 1e-3);  // tangent plane vs ellipsoid: sub-millimetre over 111 m
  EXPECT_NEAR(c.x(), east_m, 1e-3);
  EXPECT_NEAR(c.z(), -40, 1e-3);
  EXPECT_FALSE(navigation.records[0].yaw_pitch_roll_deg.has_value());
}

TEST(ReadNavigation, OriginOptionAndLocalCoordinates) {
  TempDir dir;
  WriteText(dir / "nav.csv", "lat,lon,depth,image\n54.001,10.0,0,a.png\n");
  NavigationOptions options;
  options.origin_lat_deg = 54.0;
  options.origin_lon_deg = 10.0;
  const Navigation navigation = ReadNavigation((dir / "nav.csv").string(), options);
  EXPECT_NEAR(navigation.records[0].position_world.y(), 111.4, 0.1);

  WriteText(dir / "local.csv", "image,x,y,z,yaw,pitch,roll,altitude,std_x,std_y,std_z,extra\n"
                               "a.png,1,2,-3,90,1,2,3.5,0.1,0.2,0.3,ignored\n");
  const Navigation local = ReadNavigation((dir / "local.csv").string());
  EXPECT_EQ(local.records[0].position_world, Eigen::Vector3d(1, 2, -3));
  EXPECT_EQ(*local.records[0].yaw_pitch_roll_deg, Eigen::Vector3d(90, 1, 2));
  EXPECT_EQ(*local.records[0].altitude_m, 3.5);
  EXPECT_EQ(*local.records[0].position_std_m, Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_FALSE(local.origin_lat_deg.has_value());
}

std::string ErrorOf(const std::string& csv) {
  TempDir dir;
  WriteText(dir / "nav.csv", csv);
  try {
    ReadNavigation((dir / "nav.csv").string());
  } catch (const InputError& error) {
    const std::string message = error.what();
    return message.substr(message.find("nav.csv"));
  }
  return "no error";
}

TEST(ReadNavigation, BadInputIsNamedByFileLineColumnAndField) {
  EXPECT_EQ(ErrorOf("image,lat,lon,depth\na.png,54,10,nan\n"), "nav.csv:2:4: field 'depth' is not a finite number: 'nan'");
  EXPECT_EQ(ErrorOf("image,lat,lon,depth\na.png,54,10x,3\n"), "nav.csv:2:3: field 'lon' is not a finite number: '10x'");
  EXPECT_EQ(ErrorOf("image,lat,lon\na.png,54,10\n"), "nav.csv:1: missing column 'depth'");
  EXPECT_EQ(ErrorOf("image,east\na.png,54\n"), "nav.csv:1: missing columns 'lat,lon,depth' (or 'x,y,z')");
  EXPECT_EQ(ErrorOf("lat,lon,depth\n54,10,3\n"), "nav.csv:1: missing column 'image' (or 'time')");
  EXPECT_EQ(ErrorOf("image,x,y,z,yaw,pitch\na.png,1,2,3,4,5\n"), "nav.csv:1: missing column 'roll'");
  EXPECT_EQ(ErrorOf("image,x,y,z\na.png,1,2,3\nb.png,1,2,3\na.png,1,2,3\n"),
            "nav.csv:4:1: image 'a.png' already listed on line 2");
  EXPECT_EQ(ErrorOf("image,time,x,y,z\na.png,1.0,1,2,3\nb.png,0.5,1,2,3\n"),
            "nav.csv:3:2: field 'time' does not increase (0.5 after line 2)");
  EXPECT_EQ(ErrorOf("image,lat,lon,depth\na.png,91,10,3\n"),
            "nav.csv:2:2: field 'lat' outside [-90, 90] (latitude and longitude swapped?)");
  EXPECT_EQ(ErrorOf("image,lat,lon,depth\na.png,91,120,3\n"), "nav.csv:2:2: field 'lat' outside [-90, 90]");
  EXPECT_EQ(ErrorOf("image,lat,lon,depth\na.png,54,\xC2\xAD" "10,3\n"),
            "nav.csv:2:3: field 'lon' holds a soft hyphen (U+00AD) where a minus sign '-' belongs: '\xC2\xAD" "10'");
  EXPECT_EQ(ErrorOf("image,x,y,z\na.png,1,\xE2\x88\x92" "2,3\n"),
            "nav.csv:2:3: field 'y' holds the Unicode minus (U+2212) where a minus sign '-' belongs: '\xE2\x88\x92" "2'");
  EXPECT_EQ(ErrorOf("image,x,y,z,std_x,std_y,std_z\na.png,1,2,3,0.1,0,1\n"), "nav.csv:2:6: field 'std_y' must be positive");
  EXPECT_EQ(ErrorOf("image,x,y,z,fix\na.png,1,2,3,0.5\n"), "nav.csv:2:5: field 'fix' must be 0 or 1");
  EXPECT_EQ(ErrorOf("image,x,y,z\n"), "nav.csv: no navigation records below the header");
  EXPECT_EQ(ErrorOf(""), "nav.csv: file is empty (expected a header line)");
}

TEST(ReadNavigation, FixesAreMarkedWhereTheColumnSaysAndOnlyAtTheirOwnTimeWhenInterpolated) {
  TempDir dir;
  WriteText(dir / "nav.csv", "time,x,y,z,fix\n0,0,0,-10,1\n1,2,0,-10,0\n2,4,0,-10,1\n");
  const Navigation navigation = ReadNavigation((dir / "nav.csv").string());
  ASSERT_EQ(navigation.records.size(), 3u);
  EXPECT_TRUE(navigation.records[0].fix);
  EXPECT_FALSE(navigation.records[1].fix);
  const Navigation images = InterpolateToImages(navigation, {{"a.png", 0.0}, {"b.png", 1.5}, {"c.png", 2.0}}, nullptr);
  ASSERT_EQ(images.records.size(), 3u);
  EXPECT_TRUE(images.records[0].fix);
  EXPECT_FALSE(images.records[1].fix);  // between a record and a fix: not a fix
  EXPECT_TRUE(images.records[2].fix);
}

TEST(InterpolateToImages, LinearPositionAndSlerpedAttitude) {
  TempDir dir;
  WriteText(dir / "nav.csv",
            "time,x,y,z,yaw,pitch,roll,altitude\n"
            "0,0,0,-10,10,0,0,3\n"
            "1,2,4,-10,30,0,0,5\n"
            "2,4,8,-10,50,2,0,5\n");
  const Navigation navigation = ReadNavigation((dir / "nav.csv").string());
  EXPECT_FALSE(navigation.HasImages());
  std::vector<std::string> outside;
  const Navigation images =
      InterpolateToImages(navigation, {{"a.png", 0.25}, {"b.png", 1.0}, {"c.png", 2.5}, {"d.png", -1}}, &outside);
  ASSERT_EQ(images.records.size(), 2u);
  EXPECT_EQ(outside, (std::vector<std::string>{"c.png", "d.png"}));
  EXPECT_EQ(images.records[0].image, "a.png");
  EXPECT_LT((images.records[0].position_world - Eigen::Vector3d(0.5, 1, -10)).norm(), 1e-12);
  EXPECT_NEAR((*images.records[0].yaw_pitch_roll_deg)[0], 15, 1e-9);
  EXPECT_NEAR(*images.records[0].altitude_m, 3.5, 1e-12);
  EXPECT_LT((images.records[1].position_world - Eigen::Vector3d(2, 4, -10)).norm(), 1e-12);
  EXPECT_NEAR((*images.records[1].yaw_pitch_roll_deg)[0], 30, 1e-9);
}

TEST(ReadImageTimes, RejectsDuplicates) {
  TempDir dir;
  WriteText(dir / "times.csv", "image,time\na.png,1\na.png,2\n");
  EXPECT_THROW(ReadImageTimes((dir / "times.csv").string()), InputError);
}

}  // namespace
}  // namespace uwsfm
