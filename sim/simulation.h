#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/calibration_board.h"
#include "core/port_housing.h"
#include "core/rigid3.h"
#include "sim/geometry_only.h"
#include "sim/navigation_error.h"
#include "sim/renderer.h"
#include "sim/terrain.h"
#include "sim/trajectory.h"

namespace uwsfm::sim {

// Everything that defines a simulated survey; sim.json records it all.
struct SimulationOptions {
  std::string preset = "easy";
  std::uint64_t seed = 1;
  int width = 640, height = 480;         // image size, px (4:3)
  double horizontal_fov_deg = 88.0;      // OPENCV_FISHEYE, across image x
  int approximate_images = 0;            // > 0: sets the track length to give about this many
  bool square_area = true;               // ...and adds lines beyond the preset's to keep the area square
  int threads = 0;                       // 0: all hardware threads; results do not depend on it
  bool geometry_only = false;            // no images: features and matches straight into the database
  bool jpeg = false;                     // JPEG instead of PNG images
  int jpeg_quality = 92;
  double seafloor_depth_m = 50.0;        // depth of the mean seafloor
  double origin_lat_deg = 54.33, origin_lon_deg = 10.18;  // where the survey starts
  // The camera turned 90 degrees about the vehicle's z axis, ahead of and below its reference
  // point, as on the paper's AUV; the navigation knows only this nominal value.
  Rigid3d body_from_camera = Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())),
                                     Eigen::Vector3d(0.4, 0.0, 0.2));
  // The port the camera looks through (NONE: the camera model alone, as if calibrated in water);
  // `uwsfm simulate --port flat|dome` sets SimulatedPort's, --set housing.KEY=... the rest.
  PortHousing housing;
  // > 0: that many images of `calibration_board` (sim/board_images.h; by default a 9x6
  // chessboard of 4 cm squares) into WS/calibration/air/ (the camera without its port) and,
  // behind a port, WS/calibration/water/: what `uwsfm calibrate` reads.
  int calibration_boards = 0;
  CalibrationBoard calibration_board;
  TerrainOptions terrain;
  TrajectoryOptions trajectory;
  AppearanceOptions appearance;
  NavigationErrorOptions navigation;
  GeometryOnlyOptions geometry;
};

// A typical deep-rated housing: a flat port 2 cm in front of the lens' entrance pupil with
// 15 mm of acrylic, or a 100 mm acrylic dome (8 mm thick) centred on the pupil.
PortHousing SimulatedPort(PortType type);

// The named presets, modelled on the paper's datasets; each documented in Describe().
std::vector<std::string> PresetNames();
std::string DescribePreset(const std::string& name);
// Throws InputError for an unknown name.
SimulationOptions PresetOptions(const std::string& name);

struct SimulationSummary {
  std::size_t num_images = 0;
  int tracks = 0;
  Eigen::Vector2d area_m = Eigen::Vector2d::Zero();
  double line_spacing_m = 0, trigger_distance_m = 0;
  double navigation_rmse_m = 0;     // camera-centre error of the navigation against the truth
  double navigation_max_error_m = 0;
  double navigation_scale = 1;      // of the similarity that best maps the navigation onto the truth
  GeometryOnlySummary geometry;      // geometry-only surveys
  // Behind a port: how far the best-fit central calibration (camera.inwater.yaml) is from the
  // refractive camera over the survey's distances.
  double inwater_rms_px = 0, inwater_max_px = 0;
};

// Writes a complete workspace: images/ (or, geometry-only, database.db with features and
// matches), nav.csv, camera.yaml (with its port, if any; then also camera.inwater.yaml, the
// best-fit central calibration), rig.yaml, gt_poses.csv and sim.json. Deterministic: the same
// options give byte-identical files whatever the thread count.
SimulationSummary RunSimulation(const SimulationOptions& options, const std::filesystem::path& workspace);

}  // namespace uwsfm::sim
