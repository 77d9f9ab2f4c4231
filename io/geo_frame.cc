#include "io/geo_frame.h"

#include <GeographicLib/LocalCartesian.hpp>
#include <GeographicLib/UTMUPS.hpp>

#include <filesystem>

namespace uwsfm {

std::optional<GeodeticOrigin> ReadWorkspaceOrigin(const Workspace& workspace) {
  if (!std::filesystem::exists(workspace.Database())) return std::nullopt;
  return Database(workspace.Database().string(), Database::Access::kReadOnly).ReadWorldOrigin();
}

GeoFrame::GeoFrame(const GeodeticOrigin& origin)
    : origin_(origin), local_(std::make_shared<GeographicLib::LocalCartesian>(origin.lat_deg, origin.lon_deg, 0.0)) {
  zone_ = GeographicLib::UTMUPS::StandardZone(origin.lat_deg, origin.lon_deg);
  north_ = origin.lat_deg >= 0;
}

Eigen::Vector3d GeoFrame::LatLonHeightFromWorld(const Eigen::Vector3d& enu) const {
  Eigen::Vector3d lat_lon_height;
  local_->Reverse(enu.x(), enu.y(), enu.z(), lat_lon_height.x(), lat_lon_height.y(), lat_lon_height.z());
  return lat_lon_height;
}

Eigen::Vector3d GeoFrame::WorldFromLatLonHeight(const Eigen::Vector3d& lat_lon_height) const {
  Eigen::Vector3d enu;
  local_->Forward(lat_lon_height.x(), lat_lon_height.y(), lat_lon_height.z(), enu.x(), enu.y(), enu.z());
  return enu;
}

Eigen::Vector3d GeoFrame::UtmFromWorld(const Eigen::Vector3d& enu) const {
  const Eigen::Vector3d geodetic = LatLonHeightFromWorld(enu);
  int zone = 0;
  bool north = true;
  Eigen::Vector3d utm(0, 0, geodetic.z());
  GeographicLib::UTMUPS::Forward(geodetic.x(), geodetic.y(), zone, north, utm.x(), utm.y(), zone_);
  if (north != north_) utm.y() += north_ ? -10000000.0 : 10000000.0;  // the survey straddles the equator
  return utm;
}

Eigen::Vector3d GeoFrame::WorldFromUtm(const Eigen::Vector3d& utm) const {
  double lat = 0, lon = 0;
  GeographicLib::UTMUPS::Reverse(zone_, north_, utm.x(), utm.y(), lat, lon);
  return WorldFromLatLonHeight(Eigen::Vector3d(lat, lon, utm.z()));
}

}  // namespace uwsfm
