#include "io/ground_truth.h"

#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/csv_table.h"

namespace uwsfm {

std::map<std::string, Rigid3d> ReadGroundTruthPoses(const std::string& path) {
  const CsvTable table = CsvTable::Read(path);
  int columns[8];
  const char* names[8] = {"image", "qw", "qx", "qy", "qz", "tx", "ty", "tz"};
  for (int k = 0; k < 8; ++k) columns[k] = table.RequireColumn(names[k]);
  std::map<std::string, Rigid3d> poses;
  for (const CsvTable::Row& row : table.Rows()) {
    const std::string& image = table.Text(row, columns[0]);
    const Eigen::Quaterniond rotation(table.Number(row, columns[1]), table.Number(row, columns[2]),
                                      table.Number(row, columns[3]), table.Number(row, columns[4]));
    if (rotation.norm() < 1e-6) throw InputError(path, row.line, columns[1] + 1, "quaternion of zero length");
    const Eigen::Vector3d translation(table.Number(row, columns[5]), table.Number(row, columns[6]),
                                      table.Number(row, columns[7]));
    if (!poses.emplace(image, Rigid3d(rotation, translation)).second) {
      throw InputError(path, row.line, columns[0] + 1, "image '" + image + "' listed twice");
    }
  }
  return poses;
}

void WriteGroundTruthPoses(const std::string& path, const std::vector<std::string>& names,
                           const std::vector<Rigid3d>& cams_from_world) {
  if (names.size() != cams_from_world.size()) throw std::invalid_argument("one pose per image name needed");
  std::ostringstream csv;
  csv << "image,qw,qx,qy,qz,tx,ty,tz\n";
  char line[512];
  for (std::size_t i = 0; i < names.size(); ++i) {
    const Eigen::Quaterniond& q = cams_from_world[i].rotation;
    const Eigen::Vector3d& t = cams_from_world[i].translation;
    std::snprintf(line, sizeof(line), "%s,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", names[i].c_str(), q.w(), q.x(),
                  q.y(), q.z(), t.x(), t.y(), t.z());
    csv << line;
  }
  WriteFileAtomically(path, csv.str());
}

}  // namespace uwsfm
