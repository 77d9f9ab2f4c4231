#pragma once

#include <memory>
#include <optional>

#include <Eigen/Core>

#include "io/database.h"
#include "io/workspace.h"

namespace GeographicLib {
class LocalCartesian;
}

namespace uwsfm {

// The database's world origin (opened read only); nullopt without a database or an origin in it.
std::optional<GeodeticOrigin> ReadWorkspaceOrigin(const Workspace& workspace);

// The world frame on the Earth (DESIGN.md "Conventions"): local East-North-Up metres at a
// geodetic origin on the sea surface, and the UTM zone that holds the origin, for
// geo-referenced products (GeoTIFF) that GIS tools open. Through GeographicLib.
class GeoFrame {
 public:
  explicit GeoFrame(const GeodeticOrigin& origin);

  // lat (deg), lon (deg), height above the ellipsoid (m; -depth) of a world point, and back.
  Eigen::Vector3d LatLonHeightFromWorld(const Eigen::Vector3d& enu) const;
  Eigen::Vector3d WorldFromLatLonHeight(const Eigen::Vector3d& lat_lon_height) const;

  int UtmZone() const { return zone_; }
  bool UtmNorth() const { return north_; }
  int UtmEpsg() const { return (north_ ? 32600 : 32700) + zone_; }  // WGS 84 / UTM zone
  // Easting, northing (m) in the origin's zone (also beyond its edge) and the height; and back.
  Eigen::Vector3d UtmFromWorld(const Eigen::Vector3d& enu) const;
  Eigen::Vector3d WorldFromUtm(const Eigen::Vector3d& utm) const;

 private:
  GeodeticOrigin origin_;
  std::shared_ptr<const GeographicLib::LocalCartesian> local_;  // immutable: shared by copies and threads
  int zone_ = 0;
  bool north_ = true;
};

}  // namespace uwsfm
