#include "io/colmap_model.h"

#include <algorithm>
#include <cstdlib>
#include <map>
#include <regex>
#include <sstream>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/io/model_fixtures.h"
#include "tests/test_utils.h"

namespace uwsfm {
namespace {

using testing::ReadText;
using testing::TempDir;
using testing::WriteText;

// Models are equal when every registered image, camera and point agrees exactly.
void ExpectSameModel(const Reconstruction& a, const Reconstruction& b) {
  ASSERT_EQ(a.Cameras().size(), b.Cameras().size());
  for (const auto& [id, camera] : a.Cameras()) {
    const Camera& other = b.GetCamera(id);
    EXPECT_EQ(camera.model_id, other.model_id);
    EXPECT_EQ(camera.width, other.width);
    EXPECT_EQ(camera.params, other.params);
  }
  ASSERT_EQ(a.NumRegisteredImages(), b.NumRegisteredImages());
  for (const image_t id : a.RegisteredImageIds()) {
    const Image& image = a.GetImage(id);
    const Image& other = b.GetImage(id);
    EXPECT_EQ(image.name, other.name);
    EXPECT_EQ(image.camera_id, other.camera_id);
    EXPECT_EQ(image.cam_from_world.rotation.coeffs(), other.cam_from_world.rotation.coeffs());
    EXPECT_EQ(image.cam_from_world.translation, other.cam_from_world.translation);
    ASSERT_EQ(image.points2D.size(), other.points2D.size());
    for (std::size_t k = 0; k < image.points2D.size(); ++k) {
      EXPECT_EQ(image.points2D[k].xy, other.points2D[k].xy);
      EXPECT_EQ(image.points2D[k].point3D_id, other.points2D[k].point3D_id);
    }
  }
  ASSERT_EQ(a.Points3D().size(), b.Points3D().size());
  for (const auto& [id, point] : a.Points3D()) {
    const Point3D& other = b.GetPoint3D(id);
    EXPECT_EQ(point.xyz, other.xyz);
    EXPECT_EQ(point.color, other.color);
    EXPECT_EQ(point.error, other.error);
    EXPECT_EQ(point.track, other.track);
  }
}

TEST(ColmapModel, TextRoundTripIsExact) {
  TempDir dir;
  const Reconstruction model = testing::RandomReconstruction();
  WriteModelText(dir.path(), model);
  ExpectSameModel(model, ReadModelText(dir.path()));
  const std::string images = ReadText(dir / "images.txt");
  EXPECT_EQ(images.substr(0, images.find("\n# Number")),
            "# Image list with two lines of data per image:\n#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
            "#   POINTS2D[] as (X, Y, POINT3D_ID)");
  EXPECT_NE(images.find(" dive_1/img_0.png\n"), std::string::npos);
  EXPECT_EQ(images.find("img_4.png"), std::string::npos);  // unregistered images are not written
}

TEST(ColmapModel, BinaryRoundTripIsExact) {
  TempDir dir;
  const Reconstruction model = testing::RandomReconstruction();
  WriteModelBinary(dir.path(), model);
  ExpectSameModel(model, ReadModelBinary(dir.path()));
  ExpectSameModel(model, ReadModel(dir.path()));
}

TEST(ColmapModel, PortHousingsTravelBesideColmapsCamerasInBothFormats) {
  Reconstruction model = testing::RandomReconstruction();
  PortHousing& housing = model.GetCamera(model.Cameras().begin()->first).housing;
  housing.type = PortType::kDome;
  housing.dome_centre = Eigen::Vector3d(0.001, -0.002, 1.0 / 3.0 * 0.01);
  housing.dome_radius = 0.05;
  housing.glass_thickness = 0.008;
  for (const bool binary : {false, true}) {
    TempDir dir;
    binary ? WriteModelBinary(dir.path(), model) : WriteModelText(dir.path(), model);
    const Reconstruction back = ReadModel(dir.path());
    ExpectSameModel(model, back);
    const PortHousing& read = back.GetCamera(model.Cameras().begin()->first).housing;
    EXPECT_EQ(read.type, PortType::kDome);
    EXPECT_EQ(read.dome_centre, housing.dome_centre);
    EXPECT_EQ(read.Params(), housing.Params());
    // A central model written over it takes the stale file away.
    binary ? WriteModelBinary(dir.path(), testing::RandomReconstruction())
           : WriteModelText(dir.path(), testing::RandomReconstruction());
    EXPECT_FALSE(std::filesystem::exists(dir / "port_housings.txt"));
  }
  TempDir dir;
  WriteModelText(dir.path(), model);
  WriteText(dir / "port_housings.txt", "# c\n1 DOME_PORT 0 0 0.07 0.05 0.008 1 1.49 1.334\n");
  EXPECT_EQ(testing::InputErrorOf([&] { ReadModel(dir.path()); }),
            (dir / "port_housings.txt").string() + ":2: dome_centre must lie within dome_radius of the camera centre");
  WriteText(dir / "port_housings.txt", "999 FLAT_PORT 0 0 1 0.02 0.01 1 1.49 1.334\n");
  EXPECT_EQ(testing::InputErrorOf([&] { ReadModel(dir.path()); }),
            (dir / "port_housings.txt").string() + ":1: camera 999 is not in the model's cameras");
}

TEST(ColmapModel, TextKeepsImageNamesWithSpaces) {
  // COLMAP's own text reader stops a name at the first space; ours reads to the line's end.
  TempDir dir;
  Reconstruction model = testing::RandomReconstruction();
  model.GetImage(10).name = "dive 1/left camera.png";
  WriteModelText(dir.path(), model);
  EXPECT_EQ(ReadModelText(dir.path()).GetImage(10).name, "dive 1/left camera.png");
}

TEST(ColmapModel, ImagesWithoutPointsKeepTheirEmptyLine) {
  TempDir dir;
  Reconstruction model;
  model.AddCamera(MakeDefaultCamera(CameraModelId::kSimplePinhole, 100, 100, 80));
  for (const auto& [id, name] : std::map<image_t, std::string>{{1, "i1.jpg"}, {2, "i2.jpg"}}) {
    Image image;
    image.image_id = id;
    image.name = name;
    model.AddImage(image);
    model.RegisterImage(id);
  }
  WriteModelText(dir.path(), model);
  const Reconstruction back = ReadModelText(dir.path());
  EXPECT_EQ(back.NumRegisteredImages(), 2u);
  EXPECT_EQ(back.GetImage(2).name, "i2.jpg");
}


TEST(ColmapModel, TextReaderNamesFileLineAndProblem) {
  TempDir dir;
  WriteModelText(dir.path(), testing::RandomReconstruction());
  const std::string cameras = ReadText(dir / "cameras.txt");
  WriteText(dir / "cameras.txt", std::regex_replace(cameras, std::regex("\n1 PINHOLE"), "\n1 WEIRD"));
  EXPECT_NE(testing::InputErrorOf([&] { ReadModelText(dir.path()); }).find("cameras.txt:4: unknown camera model 'WEIRD'"),
            std::string::npos);
  WriteText(dir / "cameras.txt", std::regex_replace(cameras, std::regex("\n2 OPENCV_FISHEYE 1024 768 [^ ]+"),
                                                    "\n2 OPENCV_FISHEYE 1024 768"));
  EXPECT_NE(testing::InputErrorOf([&] { ReadModelText(dir.path()); }).find("OPENCV_FISHEYE takes 8 parameters"), std::string::npos);
  WriteText(dir / "cameras.txt", cameras);

  // A point whose track names an image that is not in the model.
  std::string points = ReadText(dir / "points3D.txt");
  points += "999 1 2 3 0 0 0 0.5 77 0 10 40\n";
  WriteText(dir / "points3D.txt", points);
  EXPECT_NE(testing::InputErrorOf([&] { ReadModelText(dir.path()); }).find("points3D.txt:44: point 999: track references missing image 77"),
            std::string::npos);
  points = ReadText(dir / "points3D.txt");
  WriteText(dir / "points3D.txt", points.substr(0, points.rfind("999")) + "999 1 2 3 0 0 0 0.5 10 5000\n");
  EXPECT_NE(testing::InputErrorOf([&] { ReadModelText(dir.path()); }).find("track references 2D point 5000 of image 10"),
            std::string::npos);
  WriteText(dir / "points3D.txt", points.substr(0, points.rfind("999")) + "999 1 nan 3 0 0 0 0.5 10 1\n");
  EXPECT_NE(testing::InputErrorOf([&] { ReadModelText(dir.path()); }).find("points3D.txt:44"), std::string::npos);
}

TEST(ColmapModel, BinaryReaderRefusesTruncatedAndCorruptFiles) {
  TempDir dir;
  WriteModelBinary(dir.path(), testing::RandomReconstruction());
  const std::string points = ReadText(dir / "points3D.bin");
  WriteText(dir / "points3D.bin", points.substr(0, points.size() - 5));
  EXPECT_NE(testing::InputErrorOf([&] { ReadModelBinary(dir.path()); }).find("points3D.bin: point record 40: "), std::string::npos);
  // Every cut, whether it falls in a fixed-size field or after a count, says the file is truncated.
  for (std::size_t size = 8; size < points.size(); size += 7) {
    WriteText(dir / "points3D.bin", points.substr(0, size));
    EXPECT_NE(testing::InputErrorOf([&] { ReadModelBinary(dir.path()); }).find("truncated"), std::string::npos) << size;
  }
  WriteText(dir / "points3D.bin", points.substr(0, 4));
  EXPECT_NE(testing::InputErrorOf([&] { ReadModelBinary(dir.path()); }).find("points3D.bin: header: file is truncated"),
            std::string::npos);
  std::string corrupt = points;
  corrupt[7] = '\x7f';  // an absurd point count
  WriteText(dir / "points3D.bin", corrupt);
  EXPECT_NE(testing::InputErrorOf([&] { ReadModelBinary(dir.path()); }).find("exceeds the file size"), std::string::npos);
  std::string cameras = ReadText(dir / "cameras.bin");
  cameras[12] = 42;  // model id of the first camera
  WriteText(dir / "cameras.bin", cameras);
  EXPECT_NE(testing::InputErrorOf([&] { ReadModelBinary(dir.path()); }).find("unknown camera model id 42"), std::string::npos);
  EXPECT_NE(testing::InputErrorOf([&] { ReadModel(dir / "nothing"); }).find("no COLMAP model"), std::string::npos);
}

// Lines of a file, sorted (COLMAP writes records in hash-map order, we in id order), each number
// as the shortest text of the double it reads as (COLMAP writes 17 digits, we the shortest that
// reads back the same).
std::vector<std::string> SortedLinesOfValues(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream stream(text);
  for (std::string line; std::getline(stream, line);) {
    std::istringstream tokens(line);
    std::string values;
    for (std::string token; tokens >> token;) {
      char* end = nullptr;
      const double value = std::strtod(token.c_str(), &end);
      values += (end == token.c_str() + token.size() ? fmt::format("{}", value) : token) + " ";
    }
    lines.push_back(values);
  }
  std::sort(lines.begin(), lines.end());
  return lines;
}

TEST(ColmapInterop, ColmapConvertsOurBinaryToTextOfTheValuesWeWrite) {
  const std::string colmap = testing::FindColmap();
  if (colmap.empty()) UWSFM_SKIP_OR_FAIL("Debian's colmap is not installed: interoperability not checked");
  TempDir dir;
  const Reconstruction model = testing::RandomReconstruction(6, 60, 9);
  WriteModelBinary(dir / "ours_bin", model);
  WriteModelText(dir / "ours_txt", model);
  std::filesystem::create_directories(dir / "colmap_txt");
  const auto converted = testing::RunCommand(colmap + " model_converter --input_path " + (dir / "ours_bin").string() +
                                             " --output_path " + (dir / "colmap_txt").string() + " --output_type TXT");
  ASSERT_EQ(converted.exit_code, 0) << converted.output;
  for (const char* file : {"cameras.txt", "images.txt", "points3D.txt"}) {
    EXPECT_EQ(SortedLinesOfValues(ReadText(dir / "colmap_txt" / file)),
              SortedLinesOfValues(ReadText(dir / "ours_txt" / file)))
        << file;
  }
  // And back: COLMAP's binary from our text reads as the same model.
  std::filesystem::create_directories(dir / "colmap_bin");
  const auto back = testing::RunCommand(colmap + " model_converter --input_path " + (dir / "ours_txt").string() +
                                        " --output_path " + (dir / "colmap_bin").string() + " --output_type BIN");
  ASSERT_EQ(back.exit_code, 0) << back.output;
  ExpectSameModel(model, ReadModelBinary(dir / "colmap_bin"));
}

TEST(ColmapInterop, ModelAnalyzerReportsOurNumbers) {
  const std::string colmap = testing::FindColmap();
  if (colmap.empty()) UWSFM_SKIP_OR_FAIL("Debian's colmap is not installed: interoperability not checked");
  TempDir dir;
  const Reconstruction model = testing::RandomReconstruction(6, 60, 5);
  WriteModelBinary(dir.path(), model);
  const auto analyzed = testing::RunCommand(colmap + " model_analyzer --path " + dir.path().string());
  ASSERT_EQ(analyzed.exit_code, 0) << analyzed.output;
  const auto number = [&](const std::string& label) {
    std::smatch match;
    const std::regex pattern(label + ": ([0-9.]+)");
    if (!std::regex_search(analyzed.output, match, pattern)) ADD_FAILURE() << label << " missing in " << analyzed.output;
    return match.size() > 1 ? std::stod(match[1]) : -1.0;
  };
  EXPECT_EQ(number("Cameras"), 2);
  EXPECT_EQ(number("Registered images"), model.NumRegisteredImages());
  EXPECT_EQ(number("Points"), model.Points3D().size());
  EXPECT_EQ(number("Observations"), model.NumObservations());
  EXPECT_NEAR(number("Mean track length"), model.MeanTrackLength(), 1e-6);
  EXPECT_NEAR(number("Mean observations per image"), model.MeanObservationsPerRegisteredImage(), 1e-6);
  EXPECT_NEAR(number("Mean reprojection error"), model.MeanReprojectionError(), 1e-3);
}

}  // namespace
}  // namespace uwsfm
