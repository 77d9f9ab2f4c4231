#include "core/camera_models.h"

#include <tuple>

namespace uwsfm {
namespace {

using AllModels = std::tuple<SimplePinholeModel, PinholeModel, SimpleRadialModel, RadialModel,
                             OpenCVModel, OpenCVFisheyeModel>;

template <typename F>
void ForEachModel(F&& f) {
  std::apply([&](auto... model) { (f(model), ...); }, AllModels{});
}

}  // namespace

std::string_view CameraModelName(CameraModelId id) {
  return VisitCameraModel(id, [](auto model) { return decltype(model)::kName; });
}

std::optional<CameraModelId> CameraModelIdFromName(std::string_view name) {
  std::optional<CameraModelId> found;
  ForEachModel([&](auto model) {
    if (decltype(model)::kName == name) found = decltype(model)::kId;
  });
  return found;
}

std::optional<CameraModelId> CameraModelIdFromInt(int id) {
  std::optional<CameraModelId> found;
  ForEachModel([&](auto model) {
    if (static_cast<int>(decltype(model)::kId) == id) found = decltype(model)::kId;
  });
  return found;
}

int CameraModelNumParams(CameraModelId id) {
  return VisitCameraModel(id, [](auto model) { return decltype(model)::kNumParams; });
}

std::string_view CameraModelParamsInfo(CameraModelId id) {
  return VisitCameraModel(id, [](auto model) { return decltype(model)::kParamsInfo; });
}

std::string SupportedCameraModelNames() {
  std::string names;
  ForEachModel([&](auto model) {
    if (!names.empty()) names += ", ";
    names += decltype(model)::kName;
  });
  return names;
}

}  // namespace uwsfm
