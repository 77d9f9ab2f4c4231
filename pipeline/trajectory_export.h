#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "core/reconstruction.h"
#include "core/rigid3.h"
#include "io/database.h"

namespace uwsfm {

// The vehicle's trajectory as the model has it, in the navigation's own terms: one row per
// image with a pose (registered by vision, or posed only by the pose graph: `interpolated`),
// the vehicle reference point (camera pose through body_from_camera) as lat/lon/depth where the
// world has a geodetic origin (else x,y,z), yaw/pitch/roll in nav.csv's conventions (so the CSV
// reads back as a refined nav.csv) and the camera centre (camera_lat, camera_lon, camera_depth).
// Writes trajectory.csv and trajectory.geojson (WGS84 points of the vehicle, lon/lat/height,
// with the same properties; only with a geodetic origin) into `directory`.
void ExportTrajectory(const Reconstruction& model, const std::map<std::string, Rigid3d>& interpolated,
                      const Rigid3d& body_from_camera, const std::optional<GeodeticOrigin>& origin,
                      const std::filesystem::path& directory);

}  // namespace uwsfm
