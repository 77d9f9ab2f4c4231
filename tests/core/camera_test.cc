#include "core/camera.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

namespace uwsfm {
namespace {

// Realistic calibrations of each model for a 1024 x 768 image.
Camera MakeCamera(CameraModelId model) {
  Camera camera;
  camera.model_id = model;
  camera.width = 1024;
  camera.height = 768;
  switch (model) {
    case CameraModelId::kSimplePinhole: camera.params = {800, 512.3, 383.9}; break;
    case CameraModelId::kPinhole: camera.params = {810, 790, 515.2, 380.1}; break;
    case CameraModelId::kSimpleRadial: camera.params = {800, 512.3, 383.9, -0.08}; break;
    case CameraModelId::kRadial: camera.params = {800, 512.3, 383.9, -0.12, 0.03}; break;
    case CameraModelId::kOpenCV: camera.params = {810, 790, 515.2, 380.1, -0.21, 0.05, 0.001, -0.0007}; break;
    case CameraModelId::kOpenCVFisheye: camera.params = {500, 502, 511.5, 384.5, 0.02, -0.01, 0.003, -0.001}; break;
  }
  return camera;
}

const CameraModelId kAllModels[] = {CameraModelId::kSimplePinhole, CameraModelId::kPinhole,
                                    CameraModelId::kSimpleRadial,  CameraModelId::kRadial,
                                    CameraModelId::kOpenCV,        CameraModelId::kOpenCVFisheye};

// OpenCV's projection of the same points with the same calibration.
std::vector<cv::Point2d> OpenCVProject(const Camera& camera, const std::vector<cv::Point3d>& points) {
  const double fx = camera.params[0];
  const bool one_focal = camera.model_id == CameraModelId::kSimplePinhole ||
                         camera.model_id == CameraModelId::kSimpleRadial || camera.model_id == CameraModelId::kRadial;
  const double fy = one_focal ? fx : camera.params[1];
  const int c = one_focal ? 1 : 2;
  const cv::Matx33d K(fx, 0, camera.params[c], 0, fy, camera.params[c + 1], 0, 0, 1);
  std::vector<double> distortion(4, 0.0);
  for (std::size_t i = c + 2; i < camera.params.size(); ++i) distortion[i - c - 2] = camera.params[i];
  std::vector<cv::Point2d> pixels;
  if (camera.model_id == CameraModelId::kOpenCVFisheye) {
    cv::fisheye::projectPoints(points, pixels, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, distortion);
  } else {
    cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, distortion, pixels);
  }
  // OpenCV puts the centre of the top-left pixel at (0, 0), COLMAP and we at (0.5, 0.5); with
  // the same principal point value both conventions give the same numbers.
  return pixels;
}

TEST(CameraModels, NamesIdsAndParameterCountsAreCOLMAPs) {
  EXPECT_EQ(CameraModelName(CameraModelId::kSimplePinhole), "SIMPLE_PINHOLE");
  EXPECT_EQ(static_cast<int>(*CameraModelIdFromName("OPENCV_FISHEYE")), 5);
  EXPECT_EQ(static_cast<int>(*CameraModelIdFromName("OPENCV")), 4);
  EXPECT_EQ(static_cast<int>(*CameraModelIdFromName("RADIAL")), 3);
  EXPECT_EQ(static_cast<int>(*CameraModelIdFromName("SIMPLE_RADIAL")), 2);
  EXPECT_EQ(static_cast<int>(*CameraModelIdFromName("PINHOLE")), 1);
  EXPECT_EQ(CameraModelNumParams(CameraModelId::kSimplePinhole), 3);
  EXPECT_EQ(CameraModelNumParams(CameraModelId::kRadial), 5);
  EXPECT_EQ(CameraModelNumParams(CameraModelId::kOpenCVFisheye), 8);
  EXPECT_FALSE(CameraModelIdFromName("FOV").has_value());
  EXPECT_FALSE(CameraModelIdFromInt(11).has_value());
}

TEST(Camera, ProjectionAgreesWithOpenCV) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> lateral(-0.6, 0.6), depth(0.5, 10.0);
  for (const CameraModelId model : kAllModels) {
    const Camera camera = MakeCamera(model);
    std::vector<cv::Point3d> points;
    for (int i = 0; i < 500; ++i) {
      const double z = depth(random);
      points.emplace_back(lateral(random) * z, lateral(random) * z, z);
    }
    const std::vector<cv::Point2d> expected = OpenCVProject(camera, points);
    for (std::size_t i = 0; i < points.size(); ++i) {
      const auto pixel = camera.ImgFromCam(Eigen::Vector3d(points[i].x, points[i].y, points[i].z));
      ASSERT_TRUE(pixel.has_value()) << camera.ModelName();
      const Eigen::Vector2d reference(expected[i].x, expected[i].y);
      EXPECT_LT((*pixel - reference).norm(), 1e-9 * reference.norm()) << camera.ModelName() << " point " << i;
    }
  }
}

TEST(Camera, UnprojectionRoundTripsOverTheWholeImage) {
  for (const CameraModelId model : kAllModels) {
    const Camera camera = MakeCamera(model);
    for (double x = 0; x <= camera.width; x += camera.width / 32.0) {
      for (double y = 0; y <= camera.height; y += camera.height / 24.0) {
        const Eigen::Vector2d pixel(x, y);
        const auto bearing = camera.CamFromImg(pixel);
        ASSERT_TRUE(bearing.has_value()) << camera.ModelName() << " at " << x << "," << y;
        EXPECT_NEAR(bearing->norm(), 1.0, 1e-12);
        const auto reprojected = camera.ImgFromCam(*bearing * 3.7);
        ASSERT_TRUE(reprojected.has_value()) << camera.ModelName();
        EXPECT_LT((*reprojected - pixel).norm(), 1e-7) << camera.ModelName() << " at " << x << "," << y;
        EXPECT_TRUE(camera.IsValidPixel(pixel));
      }
    }
  }
}

TEST(Camera, BearingsRoundTripThroughProjection) {
  std::mt19937 random(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (const CameraModelId model : kAllModels) {
    const Camera camera = MakeCamera(model);
    int tested = 0;
    while (tested < 300) {
      const Eigen::Vector3d bearing = Eigen::Vector3d(unit(random), unit(random), 1.0 + unit(random)).normalized();
      const auto pixel = camera.ImgFromCam(bearing);
      if (!pixel || !camera.IsInImage(*pixel)) continue;
      const auto back = camera.CamFromImg(*pixel);
      ASSERT_TRUE(back.has_value());
      EXPECT_LT((*back - bearing).norm(), 1e-9) << camera.ModelName();
      ++tested;
    }
  }
}

TEST(Camera, FisheyeCoversMoreThanAHemisphere) {
  // Equidistant with f = 200 px: a ray 1.9 rad (109 degrees) from the axis, which points behind
  // the image plane, lands 380 px from the centre, inside a 1024 x 768 image.
  Camera camera = MakeDefaultCamera(CameraModelId::kOpenCVFisheye, 1024, 768, 200);
  const double theta = 1.9;
  const Eigen::Vector3d behind(std::sin(theta), 0, std::cos(theta));
  ASSERT_LT(behind.z(), 0);
  const auto pixel = camera.ImgFromCam(behind);
  ASSERT_TRUE(pixel.has_value());
  EXPECT_NEAR(pixel->x(), 512 + 200 * theta, 1e-9);
  const auto bearing = camera.CamFromImg(*pixel);
  ASSERT_TRUE(bearing.has_value());
  EXPECT_LT((*bearing - behind).norm(), 1e-12);
}

TEST(Camera, RejectsPointsBehindAPerspectiveCameraAndBeyondTheDistortionFold) {
  const Camera pinhole = MakeCamera(CameraModelId::kPinhole);
  EXPECT_FALSE(pinhole.ImgFromCam(Eigen::Vector3d(0, 0, -1)).has_value());
  EXPECT_FALSE(pinhole.ImgFromCam(Eigen::Vector3d(1, 0, 0)).has_value());
  // k = -0.08: r_d = r (1 - 0.08 r^2) stops growing at r = 1/sqrt(0.24) ~ 2.04; a point at r = 3
  // would fold back into the image and must be refused.
  const Camera radial = MakeCamera(CameraModelId::kSimpleRadial);
  EXPECT_TRUE(radial.ImgFromCam(Eigen::Vector3d(1.5, 0, 1)).has_value());
  EXPECT_FALSE(radial.ImgFromCam(Eigen::Vector3d(3, 0, 1)).has_value());
  // A pixel whose distorted radius no undistorted point reaches cannot be unprojected.
  Camera strong = radial;
  strong.params[3] = -0.5;  // maximum distorted radius 0.544 (435 px)
  EXPECT_FALSE(strong.CamFromImg(Eigen::Vector2d(strong.params[1] + 500, strong.params[2])).has_value());
  EXPECT_FALSE(strong.IsValidPixel(Eigen::Vector2d(strong.params[1] + 500, strong.params[2])));
  EXPECT_TRUE(strong.IsValidPixel(Eigen::Vector2d(strong.params[1] + 100, strong.params[2])));
  EXPECT_FALSE(strong.IsValidPixel(Eigen::Vector2d(-1, 10)));
}

TEST(Camera, ParamsErrorExplainsWhatIsWrong) {
  Camera camera = MakeCamera(CameraModelId::kOpenCV);
  EXPECT_EQ(camera.ParamsError(), "");
  camera.params.pop_back();
  EXPECT_NE(camera.ParamsError().find("OPENCV takes 8 parameters"), std::string::npos);
  camera = MakeCamera(CameraModelId::kPinhole);
  camera.params[0] = -1;
  EXPECT_NE(camera.ParamsError().find("focal length"), std::string::npos);
  camera = MakeCamera(CameraModelId::kPinhole);
  camera.params[2] = std::nan("");
  EXPECT_NE(camera.ParamsError().find("finite"), std::string::npos);
}

TEST(Camera, DefaultCameraHasCentredPrincipalPoint) {
  const Camera camera = MakeDefaultCamera(CameraModelId::kSimpleRadial, 640, 480, 768);
  EXPECT_EQ(camera.params, (std::vector<double>{768, 320, 240, 0}));
  EXPECT_DOUBLE_EQ(camera.MeanFocalLength(), 768);
  EXPECT_EQ(camera.PrincipalPoint(), Eigen::Vector2d(320, 240));
}

}  // namespace
}  // namespace uwsfm
