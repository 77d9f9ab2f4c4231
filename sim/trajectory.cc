#include "sim/trajectory.h"

#include <cmath>
#include <numbers>

#include "core/angles.h"
#include "io/navigation.h"
#include "sim/noise.h"

namespace uwsfm::sim {
namespace {

// A path in the horizontal plane: position and heading (rad, clockwise from north) by arc length.
struct PathPoint {
  Eigen::Vector2d xy;
  double heading;
  int track;
};

Eigen::Vector2d HeadingVector(double heading) { return {std::sin(heading), std::cos(heading)}; }

// Cross-track offset of each line: `spacing` apart, the gap before the weak line wider.
std::vector<double> LineOffsets(const TrajectoryOptions& options, double spacing, double footprint_across) {
  std::vector<double> offsets(options.tracks, 0.0);
  for (int track = 1; track < options.tracks; ++track) {
    const bool weak = track == options.weak_line;
    offsets[track] = offsets[track - 1] + (weak ? footprint_across * (1.0 - options.weak_line_side_overlap) : spacing);
  }
  return offsets;
}

std::vector<PathPoint> SamplePath(const TrajectoryOptions& options, double spacing, double footprint_across,
                                  double step) {
  const std::vector<double> offsets = LineOffsets(options, spacing, footprint_across);
  std::vector<PathPoint> samples;
  const double heading0 = options.heading_deg * kDegToRad;
  const Eigen::Vector2d along = HeadingVector(heading0);
  const Eigen::Vector2d across = HeadingVector(heading0 + std::numbers::pi / 2);  // to starboard
  double carry = 0;  // arc length left over from the previous segment, so triggers stay evenly spaced
  const auto line = [&](const Eigen::Vector2d& start, double heading, double length, int track) {
    const Eigen::Vector2d direction = HeadingVector(heading);
    double s = carry;
    for (; s <= length; s += step) samples.push_back({start + s * direction, heading, track});
    carry = s - length;
  };
  for (int track = 0; track < options.tracks; ++track) {
    const bool forward = track % 2 == 0;
    const Eigen::Vector2d start = offsets[track] * across + (forward ? Eigen::Vector2d::Zero() : Eigen::Vector2d(options.track_length_m * along));
    const double heading = forward ? heading0 : heading0 + std::numbers::pi;
    line(start, heading, options.track_length_m, track);
    if (track + 1 == options.tracks) break;
    // A half circle to the next line, turning towards it.
    const Eigen::Vector2d end = start + options.track_length_m * HeadingVector(heading);
    const double radius = 0.5 * (offsets[track + 1] - offsets[track]), arc = std::numbers::pi * radius;
    const Eigen::Vector2d centre = end + radius * across;
    double s = carry;
    for (; s <= arc; s += step) {
      const double angle = s / radius;  // swept angle
      const Eigen::Vector2d offset = -std::cos(angle) * radius * across + std::sin(angle) * radius * HeadingVector(heading);
      const double turn_heading = heading + (forward ? angle : -angle);
      if (options.turns) samples.push_back({centre + offset, turn_heading, -1});
    }
    carry = s - arc;
  }
  if (options.cross_track) {
    // Across all lines through their middle, starting beside the first.
    const Eigen::Vector2d start = 0.5 * options.track_length_m * along - 0.5 * spacing * across;
    carry = 0;
    line(start, heading0 + std::numbers::pi / 2, offsets.back() + spacing, options.tracks);
  }
  return samples;
}

}  // namespace

Eigen::Vector2d GroundFootprint(const Camera& camera, double altitude_m) {
  const Eigen::Vector2d centre = camera.PrincipalPoint();
  const auto angle = [&](const Eigen::Vector2d& pixel) {
    const Eigen::Vector3d bearing = camera.RayFromImg(pixel).value_or(Ray3d{{}, Eigen::Vector3d::UnitZ()}).direction;
    return std::atan2(bearing.head<2>().norm(), bearing.z());
  };
  const double half_x = 0.5 * (angle({0, centre.y()}) + angle({double(camera.width), centre.y()}));
  const double half_y = 0.5 * (angle({centre.x(), 0}) + angle({centre.x(), double(camera.height)}));
  return {2 * altitude_m * std::tan(half_x), 2 * altitude_m * std::tan(half_y)};
}

double LineSpacing(const TrajectoryOptions& options, const Camera& camera) {
  return GroundFootprint(camera, options.altitude_m).x() * (1.0 - options.side_overlap);
}

double TriggerDistance(const TrajectoryOptions& options, const Camera& camera) {
  return GroundFootprint(camera, options.altitude_m).y() * (1.0 - options.forward_overlap);
}

std::pair<Eigen::Vector2d, Eigen::Vector2d> LawnmowerExtent(const TrajectoryOptions& options, const Camera& camera) {
  const double spacing = LineSpacing(options, camera);
  const std::vector<PathPoint> path =
      SamplePath(options, spacing, GroundFootprint(camera, options.altitude_m).x(), 0.5);
  const Eigen::Vector2d footprint = GroundFootprint(camera, options.altitude_m * 1.3);
  const double margin = footprint.norm() + 1.0;
  Eigen::Vector2d min_xy = path.front().xy, max_xy = path.front().xy;
  for (const PathPoint& point : path) {
    min_xy = min_xy.cwiseMin(point.xy);
    max_xy = max_xy.cwiseMax(point.xy);
  }
  return {min_xy.array() - margin, max_xy.array() + margin};
}

std::vector<TrajectoryPoint> PlanLawnmower(const TrajectoryOptions& options, const Camera& camera,
                                           const Terrain& terrain, std::uint64_t seed) {
  const double spacing = LineSpacing(options, camera), step = TriggerDistance(options, camera);
  const std::vector<PathPoint> path =
      SamplePath(options, spacing, GroundFootprint(camera, options.altitude_m).x(), step);
  // Sway: a few sinusoids with hashed periods and phases per axis.
  const auto sway = [&](int axis, double t) {
    double value = 0;
    for (int k = 0; k < 3; ++k) {
      const std::uint64_t h = Hash(seed, axis, k);
      const double period = 6.0 + 20.0 * HashToUnit(h), phase = 6.283185307 * HashToUnit(Hash(h));
      value += std::sin(6.283185307 * t / period + phase) / 3.0;
    }
    return value;
  };
  std::vector<TrajectoryPoint> points;
  points.reserve(path.size());
  for (std::size_t i = 0; i < path.size(); ++i) {
    const PathPoint& p = path[i];
    TrajectoryPoint point;
    point.time_s = i * step / options.speed_mps;
    point.track = p.track;
    const double yaw = p.heading / kDegToRad + options.yaw_oscillation_deg * sway(0, point.time_s);
    const double pitch = options.attitude_oscillation_deg * sway(1, point.time_s);
    const double roll = options.attitude_oscillation_deg * sway(2, point.time_s);
    const double floor = terrain.Height(p.xy.x(), p.xy.y());
    point.world_from_body = Rigid3d(Eigen::Quaterniond(WorldFromBodyRotation(yaw, pitch, roll)),
                                    Eigen::Vector3d(p.xy.x(), p.xy.y(), floor + options.altitude_m));
    point.altitude_m = options.altitude_m;
    points.push_back(point);
  }
  return points;
}

}  // namespace uwsfm::sim
