#include "io/calibration.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/test_utils.h"

namespace uwsfm {
namespace {

using testing::TempDir;
using testing::WriteText;


TEST(CameraYaml, ReadsTheDocumentedFormat) {
  TempDir dir;
  WriteText(dir / "camera.yaml",
            "%YAML:1.0\n---\nmodel: OPENCV_FISHEYE\nwidth: 1024\nheight: 750\n"
            "params: [ 480.5, 481, 512, 375, 0.01, -0.002, 0.0003, 0 ]\n");
  const Camera camera = ReadCameraYaml((dir / "camera.yaml").string());
  EXPECT_EQ(camera.model_id, CameraModelId::kOpenCVFisheye);
  EXPECT_EQ(camera.width, 1024);
  EXPECT_EQ(camera.height, 750);
  EXPECT_EQ(camera.params, (std::vector<double>{480.5, 481, 512, 375, 0.01, -0.002, 0.0003, 0}));
}

TEST(CameraYaml, WriteReadRoundTripIsExact) {
  TempDir dir;
  Camera camera = MakeDefaultCamera(CameraModelId::kOpenCV, 640, 480, 1.0 / 3.0 * 1000);
  camera.params[4] = -0.123456789012345678;
  WriteCameraYaml((dir / "c.yaml").string(), camera);
  const Camera back = ReadCameraYaml((dir / "c.yaml").string());
  EXPECT_EQ(back.params, camera.params);
  EXPECT_EQ(back.model_id, camera.model_id);
}

TEST(CameraYaml, BadInputNamesFileAndField) {
  TempDir dir;
  const std::string path = (dir / "camera.yaml").string();
  WriteText(path, "%YAML:1.0\n---\nmodel: FOV\nwidth: 10\nheight: 10\nparams: [1, 2, 3, 4, 5]\n");
  EXPECT_NE(testing::InputErrorOf([&] { ReadCameraYaml(path); }).find("camera.yaml: field 'model': unknown camera model 'FOV' (known: SIMPLE_PINHOLE"),
            std::string::npos);
  WriteText(path, "%YAML:1.0\n---\nmodel: PINHOLE\nwidth: 10\nheight: 10\nparams: [1, 2, 3]\n");
  EXPECT_NE(testing::InputErrorOf([&] { ReadCameraYaml(path); }).find("field 'params': PINHOLE takes 4 parameters"), std::string::npos);
  WriteText(path, "%YAML:1.0\n---\nmodel: PINHOLE\nheight: 10\nparams: [1, 2, 3, 4]\n");
  EXPECT_NE(testing::InputErrorOf([&] { ReadCameraYaml(path); }).find("missing field 'width'"), std::string::npos);
  WriteText(path, "%YAML:1.0\n---\nmodel: PINHOLE\nwidth: -3\nheight: 10\nparams: [1, 2, 3, 4]\n");
  EXPECT_NE(testing::InputErrorOf([&] { ReadCameraYaml(path); }).find("'width' must be a positive integer"), std::string::npos);
  WriteText(path, "%YAML:1.0\n---\nmodel: [unclosed\n");
  EXPECT_NE(testing::InputErrorOf([&] { ReadCameraYaml(path); }).find("camera.yaml"), std::string::npos);
  EXPECT_NE(testing::InputErrorOf([&] { ReadCameraYaml((dir / "missing.yaml").string()); }).find("file not found"), std::string::npos);
}

TEST(RigYaml, RoundTripAndValidation) {
  TempDir dir;
  const std::string path = (dir / "rig.yaml").string();
  const Rigid3d rig(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(0.5, 0, 0.2));
  WriteRigYaml(path, rig);
  EXPECT_NE(testing::ReadText(path).find("body_from_camera_rotation: [ 0.70710678118654"), std::string::npos);
  const Rigid3d back = ReadRigYaml(path);
  EXPECT_LT(back.rotation.angularDistance(rig.rotation), 1e-15);
  EXPECT_EQ(back.translation, rig.translation);
  WriteText(path, "%YAML:1.0\n---\nbody_from_camera_rotation: [2, 0, 0, 0]\nbody_from_camera_translation: [0, 0, 0]\n");
  EXPECT_NE(testing::InputErrorOf([&] { ReadRigYaml(path); }).find("not a unit quaternion"), std::string::npos);
  WriteText(path, "%YAML:1.0\n---\nbody_from_camera_rotation: [1, 0, 0, 0]\nbody_from_camera_translation: [0, 0]\n");
  EXPECT_NE(testing::InputErrorOf([&] { ReadRigYaml(path); }).find("'body_from_camera_translation' needs 3 numbers, got 2"),
            std::string::npos);
}

}  // namespace
}  // namespace uwsfm
