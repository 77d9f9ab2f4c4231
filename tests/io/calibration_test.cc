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

TEST(CameraYaml, CarriesAFlatOrADomePortBesideTheInnerCamera) {
  TempDir dir;
  const std::string path = (dir / "camera.yaml").string();
  WriteText(path,
            "%YAML:1.0\n---\nmodel: PINHOLE\nwidth: 1600\nheight: 1200\nparams: [1250, 1250, 800, 600]\n"
            "housing: FLAT_PORT\ninterface_normal: [0, 0, 1]\ninterface_distance: 0.02\nglass_thickness: 0.012\n"
            "n_water: 1.34\n");
  const Camera flat = ReadCameraYaml(path);
  EXPECT_EQ(flat.housing.type, PortType::kFlat);
  EXPECT_EQ(flat.housing.interface_distance, 0.02);
  EXPECT_EQ(flat.housing.glass_thickness, 0.012);
  EXPECT_EQ(flat.housing.indices.water, 1.34);
  EXPECT_EQ(flat.housing.indices.glass, 1.49);  // the default

  Camera dome = flat;
  dome.housing = PortHousing{};
  dome.housing.type = PortType::kDome;
  dome.housing.dome_centre = Eigen::Vector3d(0.001, -1.0 / 3.0 * 1e-3, 0.005);
  dome.housing.dome_radius = 0.05;
  dome.housing.glass_thickness = 0.008;
  WriteCameraYaml(path, dome);
  const Camera back = ReadCameraYaml(path);
  EXPECT_EQ(back.housing.type, PortType::kDome);
  EXPECT_EQ(back.housing.dome_centre, dome.housing.dome_centre);  // exact: 17 digits
  EXPECT_EQ(back.housing.dome_radius, 0.05);
  EXPECT_EQ(back.params, dome.params);

  // Without a housing the file is as before, and reads as a central camera.
  WriteCameraYaml(path, MakeDefaultCamera(CameraModelId::kPinhole, 640, 480, 500));
  EXPECT_EQ(testing::ReadText(path).find("housing"), std::string::npos);
  EXPECT_FALSE(ReadCameraYaml(path).housing.IsRefractive());
}

TEST(CameraYaml, APortsMistakeIsNamedByFieldAndLine) {
  TempDir dir;
  const std::string path = (dir / "camera.yaml").string();
  const std::string inner = "%YAML:1.0\n---\nmodel: PINHOLE\nwidth: 640\nheight: 480\nparams: [500, 500, 320, 240]\n";
  const auto error_of = [&](const std::string& housing) {
    WriteText(path, inner + housing);
    return testing::InputErrorOf([&] { ReadCameraYaml(path); });
  };
  EXPECT_EQ(error_of("housing: FLAT\n"),
            path + ":7: field 'housing': unknown port 'FLAT' (known: NONE, FLAT_PORT, DOME_PORT)");
  EXPECT_EQ(error_of("housing: FLAT_PORT\ninterface_normal: [0, 0, 1]\nglass_thickness: 0.01\n"),
            path + ": missing field 'interface_distance'");
  EXPECT_EQ(error_of("housing: FLAT_PORT\ninterface_normal: [0, 0, 1]\ninterface_distance: 0.02\n"
                     "glass_thickness: 0.01\ndome_radius: 0.05\n"),
            path + ":11: field 'dome_radius' belongs to DOME_PORT, not FLAT_PORT");
  EXPECT_EQ(error_of("dome_radius: 0.05\n"), path + ":7: field 'dome_radius' without 'housing: DOME_PORT'");
  EXPECT_EQ(error_of("housing: DOME_PORT\ndome_centre: [0, 0, 0.06]\ndome_radius: 0.05\nglass_thickness: 0.01\n"),
            path + ":7: housing DOME_PORT: dome_centre must lie within dome_radius of the camera centre");
  EXPECT_EQ(error_of("housing: FLAT_PORT\ninterface_normal: [0, 0, 1]\ninterface_distance: 0.02\n"
                     "glass_thickness: 0.01\nn_glass: .nan\n"),
            path + ":11: field 'n_glass' must be a number");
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
