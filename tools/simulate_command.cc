#include <cstdio>
#include <memory>

#include "sim/options_json.h"
#include "sim/simulation.h"
#include "tools/commands.h"

namespace uwsfm::tools {

std::string SimulateHelp() {
  std::string help =
      "Writes a synthetic lawnmower survey with ground truth: images/ (or, with --geometry-only, the features and\n"
      "matches in database.db), nav.csv, camera.yaml, rig.yaml, gt_poses.csv and sim.json.\n"
      "Any parameter listed in sim.json can be changed with --set section.key=value.\nPresets:\n";
  for (const std::string& name : sim::PresetNames()) {
    help += "  " + name + ": " + sim::DescribePreset(name) + "\n   ";
    for (const std::string& parameter : sim::PresetParameters(name)) help += " " + parameter;
    help += "\n";
  }
  return help;
}

CommandRunner AddSimulateCommand(CLI::App& app, const GlobalOptions& global) {
  struct Settings {
    std::string preset = "easy", navigation = "fused", port = "none", board = "chessboard", out;
    std::uint64_t seed = 1;
    int width = 640, height = 480, images = 0, tracks = 0, calibration_boards = 0;
    double track_length = 0, altitude = 0;
    bool geometry_only = false, jpeg = false, cross_track = false;
    std::vector<std::string> overrides;
  };
  auto settings = std::make_shared<Settings>();
  app.footer(SimulateHelp());
  app.add_option("--preset", settings->preset, "survey preset (see below)")->capture_default_str();
  app.add_option("--navigation", settings->navigation,
                 "navigation error model: fused (DVL + USBL), random-walk, dvl-scale, usbl-fixes")
      ->capture_default_str();
  app.add_option("--out", settings->out, "workspace folder to write")->required();
  app.add_option("--seed", settings->seed, "random seed; same seed and options, same bytes")->capture_default_str();
  app.add_option("--width", settings->width, "image width, px")->capture_default_str();
  app.add_option("--height", settings->height, "image height, px")->capture_default_str();
  app.add_option("--images", settings->images, "approximate number of images (sets the track length, and the line count for a square area)");
  app.add_option("--tracks", settings->tracks, "number of survey lines (default: the preset's)");
  app.add_option("--track-length", settings->track_length, "length of each line, m (default: the preset's)");
  app.add_option("--altitude", settings->altitude, "altitude above the seafloor, m (default: the preset's)");
  app.add_flag("--cross-track", settings->cross_track, "add a line across all others, for loop closures");
  app.add_flag("--geometry-only", settings->geometry_only,
               "no images: keypoints, matches and verified geometries straight into database.db");
  app.add_flag("--jpeg", settings->jpeg, "JPEG instead of PNG images");
  app.add_option("--port", settings->port,
                 "the camera behind a port: none, flat or dome (rendered through it; camera.yaml holds the true "
                 "housing, camera.inwater.yaml the best-fit central calibration; --set housing.KEY=VALUE for its "
                 "geometry, e.g. housing.dome_centre=[0,0,0.005])")
      ->check(CLI::IsMember({"none", "flat", "dome"}))
      ->capture_default_str();
  app.add_option("--calibration-boards", settings->calibration_boards,
                 "also N images of a calibration board in air and, behind a port, in water, into "
                 "WS/calibration/air and water (for uwsfm calibrate)");
  app.add_option("--calibration-board", settings->board,
                 "chessboard (9x6 inner corners, 4 cm squares, whole in every view) or charuco (the same squares "
                 "with 3 cm DICT_5X5_100 markers, partly out of view in some); --set calibration_board.KEY=VALUE "
                 "for its size")
      ->check(CLI::IsMember({"chessboard", "charuco"}))
      ->capture_default_str();
  app.add_option("--set", settings->overrides, "override any parameter of sim.json: section.key=value (repeatable)");

  return [settings, &global] {
    sim::SimulationOptions options = sim::PresetOptions(settings->preset);
    sim::ApplyNavigationPreset(settings->navigation, &options.navigation);
    options.seed = settings->seed;
    options.width = settings->width;
    options.height = settings->height;
    options.approximate_images = settings->images;
    options.threads = global.threads;
    options.geometry_only = settings->geometry_only;
    options.jpeg = settings->jpeg;
    if (settings->tracks > 0) {
      options.trajectory.tracks = settings->tracks;
      options.square_area = false;
    }
    if (settings->track_length > 0) options.trajectory.track_length_m = settings->track_length;
    if (settings->altitude > 0) {
      options.trajectory.altitude_m = settings->altitude;
      options.appearance.exposure_altitude_m = settings->altitude;
    }
    if (settings->cross_track) options.trajectory.cross_track = true;
    options.calibration_boards = settings->calibration_boards;
    options.calibration_board.type = *BoardTypeFromName(settings->board);
    if (settings->port != "none") {
      options.housing = sim::SimulatedPort(settings->port == "flat" ? PortType::kFlat : PortType::kDome);
    }
    for (const std::string& assignment : settings->overrides) sim::ApplyOverride(assignment, &options);
    const sim::SimulationSummary summary = sim::RunSimulation(options, settings->out);
    std::printf("simulate: preset %s, %zu images on %d lines (spacing %.2f m, trigger every %.2f m), area %.1f x %.1f m\n",
                options.preset.c_str(), summary.num_images, summary.tracks, summary.line_spacing_m,
                summary.trigger_distance_m, summary.area_m.x(), summary.area_m.y());
    std::printf("navigation error against ground truth: RMSE %.2f m, max %.2f m, scale %.4f\n",
                summary.navigation_rmse_m, summary.navigation_max_error_m, summary.navigation_scale);
    if (options.housing.IsRefractive()) {
      std::printf("camera behind a %s: the best-fit central calibration (camera.inwater.yaml) is off by %.2f px RMS, "
                  "%.2f px at most over the survey's distances\n",
                  std::string(PortTypeName(options.housing.type)).c_str(), summary.inwater_rms_px,
                  summary.inwater_max_px);
    }
    if (options.geometry_only) {
      std::printf("geometry only: %zu seafloor points, %.0f keypoints per image, %zu verified pairs (%.0f inliers each), "
                  "%zu weak images\n",
                  summary.geometry.num_points, summary.geometry.mean_keypoints, summary.geometry.num_pairs,
                  summary.geometry.mean_inliers, summary.geometry.num_weak_images);
    }
    std::printf("wrote %s\n", settings->out.c_str());
    return 0;
  };
}

}  // namespace uwsfm::tools
