#pragma once

#include <vector>

#include "core/camera.h"
#include "core/rigid3.h"
#include "sim/terrain.h"

namespace uwsfm::sim {

struct TrajectoryOptions {
  int tracks = 4;                 // parallel survey lines
  double track_length_m = 30.0;   // length of each line
  double altitude_m = 3.0;        // above the seafloor, held constant by the vehicle
  double speed_mps = 0.5;
  double forward_overlap = 0.8;   // between consecutive images: sets the trigger interval
  double side_overlap = 0.5;      // between neighbouring lines: sets the line spacing
  int weak_line = -1;             // >= 1: this line lies farther from the one before...
  double weak_line_side_overlap = 0.15;  // ...overlapping it only this much
  double heading_deg = 0.0;       // direction of the first line, clockwise from north
  bool turns = true;              // keep taking images in the turns between lines
  bool cross_track = false;       // one more line across all others, for loop closures
  double attitude_oscillation_deg = 1.5;  // roll and pitch amplitude of the vehicle's sway
  double yaw_oscillation_deg = 1.0;
};

// One triggered image: the true vehicle pose and what the camera saw from.
struct TrajectoryPoint {
  double time_s = 0;
  Rigid3d world_from_body;
  double altitude_m = 0;  // true altitude above the seafloor below the vehicle
  int track = 0;          // line index; -1 in turns; tracks for the cross track
};

// Footprint of the camera on flat ground at an altitude (m), along image x and image y.
Eigen::Vector2d GroundFootprint(const Camera& camera, double altitude_m);

// The line spacing and trigger distance the overlaps ask for, with the camera's image x across
// the track (the 90-degree rig of the paper's vehicle).
double LineSpacing(const TrajectoryOptions& options, const Camera& camera);
double TriggerDistance(const TrajectoryOptions& options, const Camera& camera);

// A lawnmower pattern over the terrain starting at the origin, with the vehicle at constant
// altitude and small attitude oscillations (phases from the seed).
std::vector<TrajectoryPoint> PlanLawnmower(const TrajectoryOptions& options, const Camera& camera,
                                           const Terrain& terrain, std::uint64_t seed);

// Extent (min, max corner) of the area a lawnmower covers, with a margin for the footprint.
std::pair<Eigen::Vector2d, Eigen::Vector2d> LawnmowerExtent(const TrajectoryOptions& options, const Camera& camera);

}  // namespace uwsfm::sim
