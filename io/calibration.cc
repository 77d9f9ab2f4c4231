#include "io/calibration.h"

#include <cmath>
#include <filesystem>
#include <sstream>
#include <vector>

#include <opencv2/core.hpp>

#include "core/error.h"
#include "io/atomic_file.h"

namespace uwsfm {
namespace {

cv::FileStorage OpenYaml(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, 0, 0, "file not found");
  if (std::filesystem::file_size(path) == 0) throw InputError(path, 0, 0, "file is empty");
  try {
    cv::FileStorage storage(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML);
    if (!storage.isOpened()) throw InputError(path, 0, 0, "cannot open as OpenCV YAML");
    // Fields are looked up by name, which OpenCV asserts on anything but a map.
    if (!storage.root().isMap()) throw InputError(path, 0, 0, "expected 'field: value' lines");
    return storage;
  } catch (const cv::Exception& error) {
    throw InputError(path, 0, 0, "not valid OpenCV YAML (" + error.err + ")");
  }
}

cv::FileNode RequireNode(const cv::FileStorage& storage, const std::string& path, const std::string& field) {
  const cv::FileNode node = storage[field];
  if (node.empty() || node.isNone()) throw InputError(path, 0, 0, "missing field '" + field + "'");
  return node;
}

int ReadPositiveInt(const cv::FileStorage& storage, const std::string& path, const std::string& field) {
  const cv::FileNode node = RequireNode(storage, path, field);
  if (!node.isInt() || static_cast<int>(node) <= 0) {
    throw InputError(path, 0, 0, "field '" + field + "' must be a positive integer");
  }
  return static_cast<int>(node);
}

std::vector<double> ReadNumberList(const cv::FileStorage& storage, const std::string& path,
                                   const std::string& field, std::size_t expected_size) {
  const cv::FileNode node = RequireNode(storage, path, field);
  if (!node.isSeq()) throw InputError(path, 0, 0, "field '" + field + "' must be a list of numbers");
  std::vector<double> values;
  for (const cv::FileNode& item : node) {
    if (!item.isReal() && !item.isInt()) throw InputError(path, 0, 0, "field '" + field + "' holds a non-number");
    values.push_back(static_cast<double>(item));
    if (!std::isfinite(values.back())) throw InputError(path, 0, 0, "field '" + field + "' holds a non-finite number");
  }
  if (expected_size > 0 && values.size() != expected_size) {
    throw InputError(path, 0, 0,
                     "field '" + field + "' needs " + std::to_string(expected_size) + " numbers, got " +
                         std::to_string(values.size()));
  }
  return values;
}

std::string FormatList(const double* values, std::size_t count) {
  std::ostringstream text;
  text.precision(17);
  text << "[ ";
  for (std::size_t i = 0; i < count; ++i) text << (i ? ", " : "") << values[i];
  text << " ]";
  return text.str();
}

// OpenCV reports a malformed node by throwing its own exception (an assertion) on access.
template <typename Read>
auto NamingOpenCvErrors(const std::string& path, Read&& read) {
  try {
    return read();
  } catch (const cv::Exception& error) {
    throw InputError(path, 0, 0, "not valid OpenCV YAML (" + error.err + ")");
  }
}

Camera ReadCamera(const std::string& path) {
  const cv::FileStorage storage = OpenYaml(path);
  const cv::FileNode model_node = RequireNode(storage, path, "model");
  if (!model_node.isString()) throw InputError(path, 0, 0, "field 'model' must be a model name");
  const std::string model_name = static_cast<std::string>(model_node);
  const std::optional<CameraModelId> model_id = CameraModelIdFromName(model_name);
  if (!model_id) {
    throw InputError(path, 0, 0,
                     "field 'model': unknown camera model '" + model_name + "' (known: " +
                         SupportedCameraModelNames() + ")");
  }
  Camera camera;
  camera.model_id = *model_id;
  camera.width = ReadPositiveInt(storage, path, "width");
  camera.height = ReadPositiveInt(storage, path, "height");
  camera.params = ReadNumberList(storage, path, "params", 0);
  if (const std::string error = camera.ParamsError(); !error.empty()) {
    throw InputError(path, 0, 0, "field 'params': " + error);
  }
  return camera;
}

Rigid3d ReadRig(const std::string& path) {
  const cv::FileStorage storage = OpenYaml(path);
  const std::vector<double> q = ReadNumberList(storage, path, "body_from_camera_rotation", 4);
  const std::vector<double> t = ReadNumberList(storage, path, "body_from_camera_translation", 3);
  const Eigen::Quaterniond rotation(q[0], q[1], q[2], q[3]);
  if (std::abs(rotation.norm() - 1.0) > 1e-3) {
    throw InputError(path, 0, 0, "field 'body_from_camera_rotation' is not a unit quaternion [qw, qx, qy, qz]");
  }
  return Rigid3d(rotation, Eigen::Vector3d(t[0], t[1], t[2]));
}

}  // namespace

Camera ReadCameraYaml(const std::string& path) {
  return NamingOpenCvErrors(path, [&] { return ReadCamera(path); });
}

void WriteCameraYaml(const std::string& path, const Camera& camera) {
  std::ostringstream text;
  text << "%YAML:1.0\n---\n"
       << "model: " << camera.ModelName() << "\n"
       << "width: " << camera.width << "\n"
       << "height: " << camera.height << "\n"
       << "params: " << FormatList(camera.params.data(), camera.params.size()) << "\n";
  WriteFileAtomically(path, text.str());
}

Rigid3d ReadRigYaml(const std::string& path) {
  return NamingOpenCvErrors(path, [&] { return ReadRig(path); });
}

void WriteRigYaml(const std::string& path, const Rigid3d& body_from_camera) {
  const Eigen::Quaterniond& q = body_from_camera.rotation;
  const double rotation[4] = {q.w(), q.x(), q.y(), q.z()};
  std::ostringstream text;
  text << "%YAML:1.0\n---\n"
       << "body_from_camera_rotation: " << FormatList(rotation, 4) << "\n"
       << "body_from_camera_translation: " << FormatList(body_from_camera.translation.data(), 3) << "\n";
  WriteFileAtomically(path, text.str());
}

}  // namespace uwsfm
