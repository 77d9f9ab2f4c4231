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

double ReadNumber(const YAML::Node& root, const std::string& path, const std::string& field) {
  const YAML::Node node = RequireNode(root, path, field);
  const std::optional<double> value = Scalar<double>(node);
  if (!value || !std::isfinite(*value)) throw InputError(path, LineOf(node), 0, "field '" + field + "' must be a number");
  return *value;
}

double ReadOptionalNumber(const YAML::Node& root, const std::string& path, const std::string& field, double fallback) {
  return root[field] && !root[field].IsNull() ? ReadNumber(root, path, field) : fallback;
}

Eigen::Vector3d ReadVector3(const YAML::Node& root, const std::string& path, const std::string& field) {
  const std::vector<double> values = ReadNumberList(root, path, field, 3);
  return Eigen::Vector3d(values[0], values[1], values[2]);
}

// The keys of each port type (DESIGN.md "Conventions"); a key of the other type is a mistake.
const std::vector<std::string>& PortKeys(PortType type) {
  static const std::vector<std::string> kFlat = {"interface_normal", "interface_distance"};
  static const std::vector<std::string> kDome = {"dome_centre", "dome_radius"};
  static const std::vector<std::string> kNone;
  return type == PortType::kFlat ? kFlat : type == PortType::kDome ? kDome : kNone;
}

PortHousing ReadPortHousing(const YAML::Node& root, const std::string& path) {
  PortHousing housing;
  const YAML::Node type_node = root["housing"];
  if (!type_node || type_node.IsNull()) {
    for (const PortType type : {PortType::kFlat, PortType::kDome}) {
      for (const std::string& key : PortKeys(type)) {
        if (root[key]) {
          throw InputError(path, LineOf(root[key]), 0,
                           "field '" + key + "' without 'housing: " + std::string(PortTypeName(type)) + "'");
        }
      }
    }
    return housing;
  }
  const std::optional<std::string> name = Scalar<std::string>(type_node);
  const std::optional<PortType> type = name ? PortTypeFromName(*name) : std::nullopt;
  if (!type) {
    throw InputError(path, LineOf(type_node), 0,
                     "field 'housing': unknown port '" + name.value_or("") + "' (known: NONE, FLAT_PORT, DOME_PORT)");
  }
  housing.type = *type;
  if (housing.type == PortType::kNone) return housing;
  const PortType other = housing.type == PortType::kFlat ? PortType::kDome : PortType::kFlat;
  for (const std::string& key : PortKeys(other)) {
    if (root[key]) {
      throw InputError(path, LineOf(root[key]), 0,
                       "field '" + key + "' belongs to " + std::string(PortTypeName(other)) + ", not " +
                           std::string(PortTypeName(housing.type)));
    }
  }
  if (housing.type == PortType::kFlat) {
    housing.interface_normal = ReadVector3(root, path, "interface_normal");
    housing.interface_distance = ReadNumber(root, path, "interface_distance");
  } else {
    housing.dome_centre = ReadVector3(root, path, "dome_centre");
    housing.dome_radius = ReadNumber(root, path, "dome_radius");
  }
  housing.glass_thickness = ReadNumber(root, path, "glass_thickness");
  const RefractiveIndices defaults;
  housing.indices.air = ReadOptionalNumber(root, path, "n_air", defaults.air);
  housing.indices.glass = ReadOptionalNumber(root, path, "n_glass", defaults.glass);
  housing.indices.water = ReadOptionalNumber(root, path, "n_water", defaults.water);
  if (const std::string error = housing.ParamsError(); !error.empty()) {
    throw InputError(path, LineOf(type_node), 0, "housing " + std::string(PortTypeName(housing.type)) + ": " + error);
  }
  return housing;
}

std::string FormatNumber(double value) {
  std::ostringstream text;
  text.precision(17);
  text << value;
  return text.str();
}

std::string PortHousingYaml(const PortHousing& housing) {
  if (!housing.IsRefractive()) return "";
  std::string text = "housing: " + std::string(PortTypeName(housing.type)) + "\n";
  if (housing.type == PortType::kFlat) {
    text += "interface_normal: " + FormatList(housing.interface_normal.data(), 3) + "\n" +
            "interface_distance: " + FormatNumber(housing.interface_distance) + "\n";
  } else {
    text += "dome_centre: " + FormatList(housing.dome_centre.data(), 3) + "\n" +
            "dome_radius: " + FormatNumber(housing.dome_radius) + "\n";
  }
  return text + "glass_thickness: " + FormatNumber(housing.glass_thickness) + "\n" +
         "n_air: " + FormatNumber(housing.indices.air) + "\n" + "n_glass: " + FormatNumber(housing.indices.glass) +
         "\n" + "n_water: " + FormatNumber(housing.indices.water) + "\n";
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
  camera.housing = ReadPortHousing(storage, path);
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
       << "params: " << FormatList(camera.params.data(), camera.params.size()) << "\n"
       << PortHousingYaml(camera.housing);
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
