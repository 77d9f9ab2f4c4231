#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/rigid3.h"

namespace uwsfm {

// One row of nav.csv: the vehicle ("body", x forward, y starboard, z down) at one image or time.
struct NavRecord {
  int line = 0;       // line in the file it came from, for messages
  std::string image;  // empty for navigation logged at its own rate
  std::optional<double> time_s;
  Eigen::Vector3d position_world = Eigen::Vector3d::Zero();  // local ENU, m
  std::optional<Eigen::Vector3d> yaw_pitch_roll_deg;         // see WorldFromBodyRotation
  std::optional<double> altitude_m;                          // above the seafloor
  std::optional<Eigen::Vector3d> position_std_m;             // along east, north, up
  std::optional<Eigen::Vector3d> attitude_std_deg;           // yaw, pitch, roll
  // An absolute position fix (USBL, GPS at the surface): its error is independent of the
  // navigation's drift, which it resets. nav.csv's optional `fix` column (0 or 1).
  bool fix = false;
};

struct Navigation {
  std::vector<NavRecord> records;
  // Origin of the world frame (ENU tangent plane at the sea surface), when the file was geodetic.
  std::optional<double> origin_lat_deg, origin_lon_deg;
  bool HasImages() const { return !records.empty() && !records.front().image.empty(); }
};

struct NavigationOptions {
  // World origin; default (unset): the first record's latitude and longitude, at h = 0.
  std::optional<double> origin_lat_deg, origin_lon_deg;
};

// Reads nav.csv as DESIGN.md "Inputs" defines it: header-named columns in any order; `image`
// or `time`; `lat,lon,depth` (degrees, metres positive down) or `x,y,z` (local ENU metres);
// optional `yaw,pitch,roll` (deg), `altitude`, `std_x,std_y,std_z` (m), `std_yaw,std_pitch,
// std_roll` (deg). Throws InputError with file:line:column for NaN or unparsable numbers,
// missing columns, out-of-range latitudes, non-positive std, duplicate images and time that
// does not increase.
Navigation ReadNavigation(const std::string& path, const NavigationOptions& options = {});

struct ImageTime {
  std::string image;
  double time_s = 0;
};
// Reads an `image,time` list (the trigger log for navigation logged at its own rate).
std::vector<ImageTime> ReadImageTimes(const std::string& path);

// Navigation at its own rate interpolated to image times: linear position, altitude and std,
// slerp attitude. Images outside the navigation's time span get no record; their names are
// returned in outside_span.
Navigation InterpolateToImages(const Navigation& navigation, const std::vector<ImageTime>& images,
                               std::vector<std::string>* outside_span);

// DESIGN.md's attitude convention: yaw = heading clockwise from north, pitch nose-up positive,
// roll starboard-down positive; R_ned_from_body = Rz(yaw) Ry(pitch) Rx(roll), then to ENU.
Eigen::Matrix3d WorldFromBodyRotation(double yaw_deg, double pitch_deg, double roll_deg);
// Inverse of WorldFromBodyRotation: yaw in (-180, 180], pitch in [-90, 90], roll in (-180, 180].
Eigen::Vector3d YawPitchRollFromWorldFromBody(const Eigen::Matrix3d& world_from_body);

// The vehicle pose of a record that has attitude.
Rigid3d WorldFromBody(const NavRecord& record);

}  // namespace uwsfm
