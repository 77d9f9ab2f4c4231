#include "io/navigation.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include <GeographicLib/LocalCartesian.hpp>

#include "core/angles.h"
#include "core/error.h"
#include "io/csv_table.h"

namespace uwsfm {
namespace {

// Indices of a group of columns that must appear all together or not at all.
std::optional<std::vector<int>> ColumnGroup(const CsvTable& table, const std::vector<std::string>& names) {
  std::vector<int> columns;
  for (const std::string& name : names) {
    if (const auto column = table.FindColumn(name)) columns.push_back(*column);
  }
  if (columns.empty()) return std::nullopt;
  if (columns.size() != names.size()) {
    for (const std::string& name : names) table.RequireColumn(name);  // names the missing one
  }
  return columns;
}

Eigen::Vector3d ReadVector(const CsvTable& table, const CsvTable::Row& row, const std::vector<int>& columns) {
  return Eigen::Vector3d(table.Number(row, columns[0]), table.Number(row, columns[1]),
                         table.Number(row, columns[2]));
}

void RequirePositive(const CsvTable& table, const CsvTable::Row& row, const std::vector<int>& columns,
                     const Eigen::Vector3d& values) {
  for (int k = 0; k < 3; ++k) {
    if (!(values[k] > 0)) {
      throw InputError(table.Path(), row.line, columns[k] + 1,
                       "field '" + table.Header()[columns[k]] + "' must be positive");
    }
  }
}

}  // namespace

Eigen::Matrix3d WorldFromBodyRotation(double yaw_deg, double pitch_deg, double roll_deg) {
  const Eigen::Matrix3d ned_from_body =
      (Eigen::AngleAxisd(yaw_deg * kDegToRad, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(pitch_deg * kDegToRad, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(roll_deg * kDegToRad, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  Eigen::Matrix3d enu_from_ned;
  enu_from_ned << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  return enu_from_ned * ned_from_body;
}

Eigen::Vector3d YawPitchRollFromWorldFromBody(const Eigen::Matrix3d& world_from_body) {
  Eigen::Matrix3d enu_from_ned;
  enu_from_ned << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  const Eigen::Matrix3d r = enu_from_ned.transpose() * world_from_body;  // ned_from_body
  // r = Rz(y) Ry(p) Rx(r): r(2,0) = -sin p, r(1,0)/r(0,0) = tan y, r(2,1)/r(2,2) = tan roll.
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  const double yaw = std::atan2(r(1, 0), r(0, 0));
  const double roll = std::atan2(r(2, 1), r(2, 2));
  return Eigen::Vector3d(yaw, pitch, roll) / kDegToRad;
}

Rigid3d WorldFromBody(const NavRecord& record) {
  const Eigen::Vector3d& ypr = record.yaw_pitch_roll_deg.value();
  return Rigid3d(Eigen::Quaterniond(WorldFromBodyRotation(ypr[0], ypr[1], ypr[2])),
                 record.position_world);
}

namespace {

// Characters that look like a minus sign but are none, as word processors and spreadsheets
// put them into numbers: named, since the field otherwise reads as "not a number" for no
// visible reason.
void RejectLookAlikeMinusSigns(const CsvTable& table) {
  static const std::pair<const char*, const char*> kLookAlikes[] = {{"\xC2\xAD", "a soft hyphen (U+00AD)"},
                                                                    {"\xE2\x88\x92", "the Unicode minus (U+2212)"},
                                                                    {"\xE2\x80\x93", "an en dash (U+2013)"},
                                                                    {"\xE2\x80\x90", "a Unicode hyphen (U+2010)"}};
  for (const CsvTable::Row& row : table.Rows()) {
    for (std::size_t column = 0; column < row.fields.size(); ++column) {
      for (const auto& [bytes, name] : kLookAlikes) {
        if (row.fields[column].find(bytes) == std::string::npos) continue;
        throw InputError(table.Path(), row.line, static_cast<int>(column) + 1,
                         "field '" + table.Header()[column] + "' holds " + name +
                             " where a minus sign '-' belongs: '" + row.fields[column] + "'");
      }
    }
  }
}

}  // namespace

Navigation ReadNavigation(const std::string& path, const NavigationOptions& options) {
  const CsvTable table = CsvTable::Read(path);
  RejectLookAlikeMinusSigns(table);
  const std::optional<int> image_column = table.FindColumn("image");
  const std::optional<int> time_column = table.FindColumn("time");
  if (!image_column && !time_column) throw InputError(path, 1, 0, "missing column 'image' (or 'time')");
  const auto geodetic = ColumnGroup(table, {"lat", "lon", "depth"});
  const auto local = ColumnGroup(table, {"x", "y", "z"});
  if (!geodetic && !local) throw InputError(path, 1, 0, "missing columns 'lat,lon,depth' (or 'x,y,z')");
  const auto attitude = ColumnGroup(table, {"yaw", "pitch", "roll"});
  const auto position_std = ColumnGroup(table, {"std_x", "std_y", "std_z"});
  const auto attitude_std = ColumnGroup(table, {"std_yaw", "std_pitch", "std_roll"});
  const std::optional<int> altitude_column = table.FindColumn("altitude");
  const std::optional<int> fix_column = table.FindColumn("fix");

  Navigation navigation;
  std::optional<GeographicLib::LocalCartesian> enu;
  if (geodetic) {
    if (options.origin_lat_deg.has_value() != options.origin_lon_deg.has_value()) {
      throw InputError("--origin needs both latitude and longitude");
    }
    if (options.origin_lat_deg) {
      navigation.origin_lat_deg = options.origin_lat_deg;
      navigation.origin_lon_deg = options.origin_lon_deg;
    }
  }

  std::unordered_map<std::string, int> line_of_image;
  for (const CsvTable::Row& row : table.Rows()) {
    NavRecord record;
    record.line = row.line;
    if (image_column) {
      record.image = table.Text(row, *image_column);
      if (record.image.empty()) throw InputError(path, row.line, *image_column + 1, "field 'image' is empty");
      const auto [it, inserted] = line_of_image.emplace(record.image, row.line);
      if (!inserted) {
        throw InputError(path, row.line, *image_column + 1,
                         "image '" + record.image + "' already listed on line " + std::to_string(it->second));
      }
    }
    if (time_column) {
      record.time_s = table.Number(row, *time_column);
      if (!navigation.records.empty() && !(*record.time_s > *navigation.records.back().time_s)) {
        throw InputError(path, row.line, *time_column + 1,
                         "field 'time' does not increase (" + table.Text(row, *time_column) +
                             " after line " + std::to_string(navigation.records.back().line) + ")");
      }
    }
    if (geodetic) {
      const Eigen::Vector3d lat_lon_depth = ReadVector(table, row, *geodetic);
      if (std::abs(lat_lon_depth[0]) > 90) {
        throw InputError(path, row.line, (*geodetic)[0] + 1,
                         "field 'lat' outside [-90, 90]" +
                             std::string(std::abs(lat_lon_depth[1]) <= 90 ? " (latitude and longitude swapped?)" : ""));
      }
      if (std::abs(lat_lon_depth[1]) > 360) {
        throw InputError(path, row.line, (*geodetic)[1] + 1, "field 'lon' outside [-360, 360]");
      }
      if (!enu) {
        if (!navigation.origin_lat_deg) {
          navigation.origin_lat_deg = lat_lon_depth[0];
          navigation.origin_lon_deg = lat_lon_depth[1];
        }
        enu.emplace(*navigation.origin_lat_deg, *navigation.origin_lon_deg, 0.0);
      }
      enu->Forward(lat_lon_depth[0], lat_lon_depth[1], -lat_lon_depth[2], record.position_world.x(),
                   record.position_world.y(), record.position_world.z());
    } else {
      record.position_world = ReadVector(table, row, *local);
    }
    if (attitude) {
      const Eigen::Vector3d ypr = ReadVector(table, row, *attitude);
      record.yaw_pitch_roll_deg = ypr;
    }
    if (altitude_column) record.altitude_m = table.Number(row, *altitude_column);
    if (fix_column) {
      const double fix = table.Number(row, *fix_column);
      if (fix != 0 && fix != 1) throw InputError(path, row.line, *fix_column + 1, "field 'fix' must be 0 or 1");
      record.fix = fix == 1;
    }
    if (position_std) {
      record.position_std_m = ReadVector(table, row, *position_std);
      RequirePositive(table, row, *position_std, *record.position_std_m);
    }
    if (attitude_std) {
      record.attitude_std_deg = ReadVector(table, row, *attitude_std);
      RequirePositive(table, row, *attitude_std, *record.attitude_std_deg);
    }
    navigation.records.push_back(std::move(record));
  }
  if (navigation.records.empty()) throw InputError(path, 0, 0, "no navigation records below the header");
  return navigation;
}

std::vector<ImageTime> ReadImageTimes(const std::string& path) {
  const CsvTable table = CsvTable::Read(path);
  const int image_column = table.RequireColumn("image");
  const int time_column = table.RequireColumn("time");
  std::vector<ImageTime> images;
  std::unordered_map<std::string, int> line_of_image;
  for (const CsvTable::Row& row : table.Rows()) {
    ImageTime image{table.Text(row, image_column), table.Number(row, time_column)};
    if (image.image.empty()) throw InputError(path, row.line, image_column + 1, "field 'image' is empty");
    const auto [it, inserted] = line_of_image.emplace(image.image, row.line);
    if (!inserted) {
      throw InputError(path, row.line, image_column + 1,
                       "image '" + image.image + "' already listed on line " + std::to_string(it->second));
    }
    images.push_back(std::move(image));
  }
  return images;
}

Navigation InterpolateToImages(const Navigation& navigation, const std::vector<ImageTime>& images,
                               std::vector<std::string>* outside_span) {
  const std::vector<NavRecord>& records = navigation.records;
  if (records.empty() || !records.front().time_s) {
    throw InputError("navigation to interpolate needs a 'time' column");
  }
  Navigation interpolated;
  interpolated.origin_lat_deg = navigation.origin_lat_deg;
  interpolated.origin_lon_deg = navigation.origin_lon_deg;
  const auto lerp = [](const auto& a, const auto& b, double t) { return (1 - t) * a + t * b; };
  for (const ImageTime& image : images) {
    const auto after = std::lower_bound(records.begin(), records.end(), image.time_s,
                                        [](const NavRecord& r, double t) { return *r.time_s < t; });
    if (after == records.end() || (*after->time_s > image.time_s && after == records.begin())) {
      if (outside_span) outside_span->push_back(image.image);
      continue;
    }
    const NavRecord& b = *after;
    const NavRecord& a = (*b.time_s == image.time_s) ? b : *(after - 1);
    const double t = (&a == &b) ? 0.0 : (image.time_s - *a.time_s) / (*b.time_s - *a.time_s);
    NavRecord record;
    record.line = a.line;
    record.image = image.image;
    record.time_s = image.time_s;
    record.position_world = lerp(a.position_world, b.position_world, t);
    if (a.yaw_pitch_roll_deg) {
      const Eigen::Quaterniond qa(WorldFromBody(a).rotation), qb(WorldFromBody(b).rotation);
      record.yaw_pitch_roll_deg = YawPitchRollFromWorldFromBody(qa.slerp(t, qb).toRotationMatrix());
    }
    if (a.altitude_m) record.altitude_m = lerp(*a.altitude_m, *b.altitude_m, t);
    if (a.position_std_m) record.position_std_m = lerp(*a.position_std_m, *b.position_std_m, t);
    if (a.attitude_std_deg) record.attitude_std_deg = lerp(*a.attitude_std_deg, *b.attitude_std_deg, t);
    record.fix = &a == &b && a.fix;  // a fix is where it was taken, not spread to its neighbours
    interpolated.records.push_back(std::move(record));
  }
  return interpolated;
}

}  // namespace uwsfm
