#pragma once

// Camera models with COLMAP's names, ids and parameter order, so that cameras.txt, cameras.bin
// and database.db mean the same thing to uwsfm and to COLMAP. The projection is templated on
// the scalar so Ceres can differentiate it automatically (ceres::Jet finds sqrt/atan2 by ADL).

#include <array>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace uwsfm {

enum class CameraModelId : int {
  kSimplePinhole = 0,
  kPinhole = 1,
  kSimpleRadial = 2,
  kRadial = 3,
  kOpenCV = 4,
  kOpenCVFisheye = 5,
};

// Parameter layout: focal length(s), principal point, then the distortion coefficients.
// kFxIdx == kFyIdx for models with a single focal length.
struct SimplePinholeModel {
  static constexpr CameraModelId kId = CameraModelId::kSimplePinhole;
  static constexpr std::string_view kName = "SIMPLE_PINHOLE";
  static constexpr int kNumParams = 3, kFxIdx = 0, kFyIdx = 0, kCxIdx = 1, kCyIdx = 2;
  static constexpr bool kFisheye = false;
  static constexpr std::string_view kParamsInfo = "f, cx, cy";
  template <typename T>
  static void Distortion(const T*, const T&, const T&, T* du, T* dv) {
    *du = T(0);
    *dv = T(0);
  }
};

struct PinholeModel {
  static constexpr CameraModelId kId = CameraModelId::kPinhole;
  static constexpr std::string_view kName = "PINHOLE";
  static constexpr int kNumParams = 4, kFxIdx = 0, kFyIdx = 1, kCxIdx = 2, kCyIdx = 3;
  static constexpr bool kFisheye = false;
  static constexpr std::string_view kParamsInfo = "fx, fy, cx, cy";
  template <typename T>
  static void Distortion(const T*, const T&, const T&, T* du, T* dv) {
    *du = T(0);
    *dv = T(0);
  }
};

struct SimpleRadialModel {
  static constexpr CameraModelId kId = CameraModelId::kSimpleRadial;
  static constexpr std::string_view kName = "SIMPLE_RADIAL";
  static constexpr int kNumParams = 4, kFxIdx = 0, kFyIdx = 0, kCxIdx = 1, kCyIdx = 2;
  static constexpr bool kFisheye = false;
  static constexpr std::string_view kParamsInfo = "f, cx, cy, k";
  // extra = &params[3]: k.
  template <typename T>
  static void Distortion(const T* extra, const T& u, const T& v, T* du, T* dv) {
    const T radial = extra[0] * (u * u + v * v);
    *du = u * radial;
    *dv = v * radial;
  }
};

struct RadialModel {
  static constexpr CameraModelId kId = CameraModelId::kRadial;
  static constexpr std::string_view kName = "RADIAL";
  static constexpr int kNumParams = 5, kFxIdx = 0, kFyIdx = 0, kCxIdx = 1, kCyIdx = 2;
  static constexpr bool kFisheye = false;
  static constexpr std::string_view kParamsInfo = "f, cx, cy, k1, k2";
  template <typename T>
  static void Distortion(const T* extra, const T& u, const T& v, T* du, T* dv) {
    const T r2 = u * u + v * v;
    const T radial = extra[0] * r2 + extra[1] * r2 * r2;
    *du = u * radial;
    *dv = v * radial;
  }
};

struct OpenCVModel {
  static constexpr CameraModelId kId = CameraModelId::kOpenCV;
  static constexpr std::string_view kName = "OPENCV";
  static constexpr int kNumParams = 8, kFxIdx = 0, kFyIdx = 1, kCxIdx = 2, kCyIdx = 3;
  static constexpr bool kFisheye = false;
  static constexpr std::string_view kParamsInfo = "fx, fy, cx, cy, k1, k2, p1, p2";
  template <typename T>
  static void Distortion(const T* extra, const T& u, const T& v, T* du, T* dv) {
    const T &k1 = extra[0], &k2 = extra[1], &p1 = extra[2], &p2 = extra[3];
    const T uv = u * v, u2 = u * u, v2 = v * v, r2 = u2 + v2;
    const T radial = k1 * r2 + k2 * r2 * r2;
    *du = u * radial + T(2) * p1 * uv + p2 * (r2 + T(2) * u2);
    *dv = v * radial + T(2) * p2 * uv + p1 * (r2 + T(2) * v2);
  }
};

// Equidistant fisheye (OpenCV's cv::fisheye): theta_d = theta (1 + k1 theta^2 + ... + k4 theta^8)
// with theta the angle from the optical axis, so it covers the whole field of view, beyond 90
// degrees from the axis too.
struct OpenCVFisheyeModel {
  static constexpr CameraModelId kId = CameraModelId::kOpenCVFisheye;
  static constexpr std::string_view kName = "OPENCV_FISHEYE";
  static constexpr int kNumParams = 8, kFxIdx = 0, kFyIdx = 1, kCxIdx = 2, kCyIdx = 3;
  static constexpr bool kFisheye = true;
  static constexpr std::string_view kParamsInfo = "fx, fy, cx, cy, k1, k2, k3, k4";
  template <typename T>
  static T DistortedAngle(const T* extra, const T& theta) {
    const T t2 = theta * theta;
    return theta * (T(1) + t2 * (extra[0] + t2 * (extra[1] + t2 * (extra[2] + t2 * extra[3]))));
  }
};

// Projects a point in camera coordinates to a pixel (COLMAP's convention: the centre of the
// top-left pixel is at (0.5, 0.5)). Returns false for a perspective model and a point on or
// behind the image plane.
template <typename Model, typename T>
bool ImgFromCam(const T* params, const T* point_in_cam, T* pixel) {
  using std::atan2;
  using std::sqrt;
  const T& x = point_in_cam[0];
  const T& y = point_in_cam[1];
  const T& z = point_in_cam[2];
  T u_distorted, v_distorted;
  if constexpr (Model::kFisheye) {
    const T r2 = x * x + y * y;
    if (r2 > T(1e-24) * z * z) {
      const T r = sqrt(r2);
      const T theta_over_r = Model::DistortedAngle(params + 4, atan2(r, z)) / r;
      u_distorted = x * theta_over_r;
      v_distorted = y * theta_over_r;
    } else {  // On the axis the distorted angle tends to the perspective projection.
      if (!(z > T(0))) return false;
      u_distorted = x / z;
      v_distorted = y / z;
    }
  } else {
    if (!(z > T(0))) return false;
    const T u = x / z, v = y / z;
    T du, dv;
    Model::Distortion(params + Model::kCyIdx + 1, u, v, &du, &dv);
    u_distorted = u + du;
    v_distorted = v + dv;
  }
  pixel[0] = params[Model::kFxIdx] * u_distorted + params[Model::kCxIdx];
  pixel[1] = params[Model::kFyIdx] * v_distorted + params[Model::kCyIdx];
  return true;
}

std::string_view CameraModelName(CameraModelId id);
std::optional<CameraModelId> CameraModelIdFromName(std::string_view name);
std::optional<CameraModelId> CameraModelIdFromInt(int id);
int CameraModelNumParams(CameraModelId id);
std::string_view CameraModelParamsInfo(CameraModelId id);
// "SIMPLE_PINHOLE, PINHOLE, ...": for error messages.
std::string SupportedCameraModelNames();

// Calls f(Model{}) with the model type for a runtime id.
template <typename F>
decltype(auto) VisitCameraModel(CameraModelId id, F&& f) {
  switch (id) {
    case CameraModelId::kSimplePinhole: return f(SimplePinholeModel{});
    case CameraModelId::kPinhole: return f(PinholeModel{});
    case CameraModelId::kSimpleRadial: return f(SimpleRadialModel{});
    case CameraModelId::kRadial: return f(RadialModel{});
    case CameraModelId::kOpenCV: return f(OpenCVModel{});
    case CameraModelId::kOpenCVFisheye: return f(OpenCVFisheyeModel{});
  }
  throw std::invalid_argument("unknown camera model id " + std::to_string(static_cast<int>(id)));
}

}  // namespace uwsfm
