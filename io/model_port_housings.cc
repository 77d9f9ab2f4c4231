#include "io/model_port_housings.h"

#include <fstream>
#include <sstream>
#include <string>

#include "core/error.h"
#include "io/atomic_file.h"

namespace uwsfm {
namespace {

constexpr const char* kFileName = "port_housings.txt";

}  // namespace

void WriteModelPortHousings(const std::filesystem::path& directory, const Reconstruction& reconstruction) {
  const std::filesystem::path path = directory / kFileName;
  bool any = false;
  for (const auto& [id, camera] : reconstruction.Cameras()) any = any || camera.housing.IsRefractive();
  if (!any) {
    std::filesystem::remove(path);
    return;
  }
  WriteFileAtomically(path, [&](std::ostream& file) {
    file.precision(17);
    file << "# Port housings of refractive cameras (uwsfm; cameras.txt holds the camera inside each):\n"
         << "#   CAMERA_ID, TYPE, P1..P5 (FLAT_PORT: normal x y z, interface distance, glass thickness;\n"
         << "#   DOME_PORT: centre x y z, inner radius, glass thickness; metres), N_AIR, N_GLASS, N_WATER\n";
    for (const auto& [id, camera] : reconstruction.Cameras()) {
      if (!camera.housing.IsRefractive()) continue;
      file << id << " " << PortTypeName(camera.housing.type);
      for (const double param : camera.housing.Params()) file << " " << param;
      const RefractiveIndices& n = camera.housing.indices;
      file << " " << n.air << " " << n.glass << " " << n.water << "\n";
    }
  });
}

void ReadModelPortHousings(const std::filesystem::path& directory, Reconstruction* reconstruction) {
  const std::filesystem::path path = directory / kFileName;
  if (!std::filesystem::exists(path)) return;
  std::ifstream file(path);
  std::string text;
  for (int number = 1; std::getline(file, text); ++number) {
    if (text.empty() || text[0] == '#') continue;
    const std::string where = path.string() + ":" + std::to_string(number);
    std::istringstream line(text);
    camera_t camera_id = 0;
    std::string type_name;
    double params[kPortNumParams];
    RefractiveIndices indices;
    line >> camera_id >> type_name;
    for (double& param : params) line >> param;
    line >> indices.air >> indices.glass >> indices.water;
    if (!line) throw InputError(where + ": expected CAMERA_ID TYPE P1..P5 N_AIR N_GLASS N_WATER");
    std::string error;
    const std::optional<PortHousing> housing = PortHousingFromStored(type_name, params, indices, &error);
    if (!housing) throw InputError(where + ": " + error);
    if (!reconstruction->HasCamera(camera_id)) {
      throw InputError(where + ": camera " + std::to_string(camera_id) + " is not in the model's cameras");
    }
    reconstruction->GetCamera(camera_id).housing = *housing;
  }
}

}  // namespace uwsfm
