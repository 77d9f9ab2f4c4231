#include "io/calibration.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "core/error.h"
#include "io/atomic_file.h"

namespace uwsfm {
namespace {

// camera.yaml and rig.yaml keep OpenCV FileStorage's layout, read by yaml-cpp (OpenCV 4.6's
// own YAML reader loops forever on some malformed files). OpenCV's "%YAML:1.0" first line is
// not a YAML directive, so it is blanked; line numbers stay the file's.
YAML::Node LoadYaml(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, 0, 0, "file not found");
  std::ifstream file(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (text.empty()) throw InputError(path, 0, 0, "file is empty");
  if (text.rfind("%YAML:", 0) == 0) text.erase(0, text.find('\n'));
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& error) {
    throw InputError(path, error.mark.line + 1, error.mark.column + 1, "not valid YAML: " + error.msg);
  }
  if (!root.IsMap()) throw InputError(path, 0, 0, "expected 'field: value' lines");
  return root;
}

int LineOf(const YAML::Node& node) { return node.Mark().line + 1; }

YAML::Node RequireNode(const YAML::Node& root, const std::string& path, const std::string& field) {
  const YAML::Node node = root[field];
  if (!node || node.IsNull()) throw InputError(path, 0, 0, "missing field '" + field + "'");
  return node;
}

// A scalar as T, or nullopt where it is not one.
template <typename T>
std::optional<T> Scalar(const YAML::Node& node) {
  if (!node.IsScalar()) return std::nullopt;
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    return std::nullopt;
  }
}

int ReadPositiveInt(const YAML::Node& root, const std::string& path, const std::string& field) {
  const YAML::Node node = RequireNode(root, path, field);
  const std::optional<int> value = Scalar<int>(node);
  if (!value || *value <= 0) throw InputError(path, LineOf(node), 0, "field '" + field + "' must be a positive integer");
  return *value;
}

std::vector<double> ReadNumberList(const YAML::Node& root, const std::string& path, const std::string& field,
                                   std::size_t expected_size) {
  const YAML::Node node = RequireNode(root, path, field);
  if (!node.IsSequence()) throw InputError(path, LineOf(node), 0, "field '" + field + "' must be a list of numbers");
  std::vector<double> values;
  for (const YAML::Node& item : node) {
    const std::optional<double> value = Scalar<double>(item);
    if (!value) throw InputError(path, LineOf(item), 0, "field '" + field + "' holds a non-number");
    if (!std::isfinite(*value)) throw InputError(path, LineOf(item), 0, "field '" + field + "' holds a non-finite number");
    values.push_back(*value);
  }
  if (expected_size > 0 && values.size() != expected_size) {
    throw InputError(path, LineOf(node), 0,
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

}  // namespace

Camera ReadCameraYaml(const std::string& path) {
  const YAML::Node storage = LoadYaml(path);
  const YAML::Node model_node = RequireNode(storage, path, "model");
  const std::optional<std::string> model_name = Scalar<std::string>(model_node);
  if (!model_name) throw InputError(path, LineOf(model_node), 0, "field 'model' must be a model name");
  const std::optional<CameraModelId> model_id = CameraModelIdFromName(*model_name);
  if (!model_id) {
    throw InputError(path, 0, 0,
                     "field 'model': unknown camera model '" + *model_name + "' (known: " +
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

Rigid3d ReadRigYaml(const std::string& path) {
  const YAML::Node storage = LoadYaml(path);
  const std::vector<double> q = ReadNumberList(storage, path, "body_from_camera_rotation", 4);
  const std::vector<double> t = ReadNumberList(storage, path, "body_from_camera_translation", 3);
  const Eigen::Quaterniond rotation(q[0], q[1], q[2], q[3]);
  if (std::abs(rotation.norm() - 1.0) > 1e-3) {
    throw InputError(path, 0, 0, "field 'body_from_camera_rotation' is not a unit quaternion [qw, qx, qy, qz]");
  }
  return Rigid3d(rotation, Eigen::Vector3d(t[0], t[1], t[2]));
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
