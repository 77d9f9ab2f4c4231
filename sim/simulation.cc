#include "sim/simulation.h"

#include <cstdio>
#include <limits>
#include <numbers>
#include <sstream>

#include <GeographicLib/LocalCartesian.hpp>
#include <opencv2/imgcodecs.hpp>
#include <spdlog/fmt/fmt.h>

#include "core/angles.h"
#include "core/error.h"
#include "core/logging.h"
#include "core/progress.h"
#include "core/thread_pool.h"
#include "io/atomic_file.h"
#include "io/calibration.h"
#include "io/camera_prior.h"
#include "io/database.h"
#include "io/geotiff.h"
#include "io/ground_truth.h"
#include "io/workspace.h"
#include "geometry/alignment.h"
#include "sim/board_images.h"
#include "sim/inwater_calibration.h"
#include "sim/noise.h"
#include "sim/options_json.h"

namespace uwsfm::sim {
namespace {

Camera SimulatedCamera(const SimulationOptions& options) {
  // Equidistant fisheye: the horizontal field of view spans the image width.
  const double focal = 0.5 * options.width / (0.5 * options.horizontal_fov_deg * kDegToRad);
  Camera camera = MakeDefaultCamera(CameraModelId::kOpenCVFisheye, options.width, options.height, focal);
  camera.camera_id = 1;
  camera.params[4] = 0.015;
  camera.params[5] = -0.004;
  camera.params[6] = 0.001;
  camera.housing = options.housing;
  return camera;
}

// The track length (and, keeping the area about square, the number of lines) that gives about
// `images` images, lines plus turns.
TrajectoryOptions WithImageCount(TrajectoryOptions trajectory, const Camera& camera, int images, bool square_area) {
  if (images <= 0) return trajectory;
  const double step = TriggerDistance(trajectory, camera), spacing = LineSpacing(trajectory, camera);
  // T lines of length L = T * spacing hold about T^2 * spacing / step images.
  if (square_area) {
    trajectory.tracks = std::max(trajectory.tracks, static_cast<int>(std::lround(std::sqrt(images * step / spacing))));
  }
  const double turn_images = trajectory.turns ? std::numbers::pi * 0.5 * spacing / step : 0.0;
  const double per_line = (images - (trajectory.tracks - 1) * turn_images) / trajectory.tracks;
  trajectory.track_length_m = std::max(5.0 * step, (per_line - 1.0) * step);
  return trajectory;
}

std::string NavigationCsv(const std::vector<std::string>& names, const std::vector<NavRecord>& records,
                          const SimulationOptions& options) {
  const GeographicLib::LocalCartesian enu(options.origin_lat_deg, options.origin_lon_deg, 0.0);
  std::ostringstream csv;
  const bool fixes = options.navigation.usbl_gain >= 1.0;  // fixes that reset the estimate are marked
  csv << "image,time,lat,lon,depth,yaw,pitch,roll,altitude,std_x,std_y,std_z,std_yaw,std_pitch,std_roll"
      << (fixes ? ",fix\n" : "\n");
  char line[512];
  for (std::size_t i = 0; i < records.size(); ++i) {
    const NavRecord& r = records[i];
    double lat, lon, h;
    enu.Reverse(r.position_world.x(), r.position_world.y(), r.position_world.z(), lat, lon, h);
    const Eigen::Vector3d& ypr = *r.yaw_pitch_roll_deg;
    const Eigen::Vector3d& ps = *r.position_std_m;
    const Eigen::Vector3d& as = *r.attitude_std_deg;
    std::snprintf(line, sizeof(line), "%s,%.3f,%.10f,%.10f,%.4f,%.5f,%.5f,%.5f,%.3f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f",
                  names[i].c_str(), *r.time_s, lat, lon, -h, ypr[0], ypr[1], ypr[2], *r.altitude_m, ps[0], ps[1], ps[2],
                  as[0], as[1], as[2]);
    csv << line << (fixes ? (r.fix ? ",1" : ",0") : "") << '\n';
  }
  return csv.str();
}

// The board images of a calibration session: in air (the camera without its port) and, behind
// a port, in water; PNG, as a user's camera would give them.
// The true seafloor in the files' world frame: gt_terrain.tif, the heights at the terrain's grid
// samples (the raster's cell centres; every k-th where a side would pass 8000), and
// gt_boulders.csv, each boulder's centre, radius, height and top.
void WriteTrueTerrain(const Terrain& terrain, const Eigen::Vector3d& written_from_scene, const Workspace& workspace) {
  const int step = 1 + std::max(terrain.GridCols(), terrain.GridRows()) / 8000;
  RasterGrid grid;
  grid.cell = step * terrain.GridResolution();
  grid.cols = (terrain.GridCols() + step - 1) / step;
  grid.rows = (terrain.GridRows() + step - 1) / step;
  grid.west = terrain.MinXY().x() + written_from_scene.x() - 0.5 * grid.cell;
  grid.north = terrain.MinXY().y() + written_from_scene.y() + (grid.rows - 1) * grid.cell + 0.5 * grid.cell;
  grid.epsg = 0;
  std::vector<float> heights(static_cast<std::size_t>(grid.cols) * grid.rows);
  for (int row = 0; row < grid.rows; ++row) {
    const int sample_row = (grid.rows - 1 - row) * step;  // row 0 is the north edge
    for (int col = 0; col < grid.cols; ++col) {
      heights[static_cast<std::size_t>(row) * grid.cols + col] = static_cast<float>(
          terrain.BaseHeight() + terrain.GridHeights()[static_cast<std::size_t>(sample_row) * terrain.GridCols() + col * step]);
    }
  }
  WriteGeoTiffFloat(workspace.GroundTruthTerrain(), grid, heights, -32767.f);
  std::string csv = "x,y,radius,height,top_z\n";
  for (const Boulder& boulder : terrain.Boulders()) {
    csv += fmt::format("{:.4f},{:.4f},{:.4f},{:.4f},{:.4f}\n", boulder.centre.x() + written_from_scene.x(),
                       boulder.centre.y() + written_from_scene.y(), boulder.radius, boulder.height, boulder.top_z);
  }
  WriteFileAtomically(workspace.GroundTruthBoulders(), csv);
}

void WriteCalibrationBoards(const Camera& camera, const SimulationOptions& options, const std::filesystem::path& root) {
  const CalibrationBoard& board = options.calibration_board;
  const auto write = [&](const Camera& seen_by, const std::string& folder, double min_m, double max_m,
                         std::uint64_t seed) {
    const BoardRenderer renderer(seen_by, board);
    const std::vector<Rigid3d> poses = BoardPoses(seen_by, board, options.calibration_boards, min_m, max_m, seed);
    const std::filesystem::path directory = root / "calibration" / folder;
    std::filesystem::create_directories(directory);
    ParallelFor(poses.size(), options.threads, [&](std::size_t i) {
      std::vector<unsigned char> bytes;
      cv::imencode(".png", renderer.Render(poses[i], 1.0, Hash(seed, static_cast<std::int64_t>(i), 0)), bytes);
      char name[32];
      std::snprintf(name, sizeof(name), "board_%03zu.png", i + 1);
      WriteFileAtomically(directory / name, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
    });
  };
  Camera in_air = camera;
  in_air.housing = PortHousing{};
  write(in_air, "air", 0.4, 1.0, options.seed + 6);
  if (camera.housing.IsRefractive()) write(camera, "water", 0.35, 1.6, options.seed + 7);
}

}  // namespace

PortHousing SimulatedPort(PortType type) {
  PortHousing housing;
  housing.type = type;
  if (type == PortType::kFlat) {
    housing.interface_distance = 0.02;
    housing.glass_thickness = 0.015;
  } else if (type == PortType::kDome) {
    housing.dome_radius = 0.05;
    housing.glass_thickness = 0.008;
  }
  return housing;
}

SimulationSummary RunSimulation(const SimulationOptions& options, const std::filesystem::path& root) {
  const Workspace workspace{root};
  if (const std::string error = options.housing.ParamsError(); !error.empty()) {
    throw InputError("housing (--port, --set housing.*): " + error);
  }
  if (options.calibration_boards > 0) {
    if (const std::string error = BoardError(options.calibration_board); !error.empty()) {
      throw InputError("calibration_board (--set calibration_board.*): " + error);
    }
  }
  const Camera camera = SimulatedCamera(options);
  const TrajectoryOptions trajectory = WithImageCount(options.trajectory, camera, options.approximate_images, options.square_area);
  const auto [min_xy, max_xy] = LawnmowerExtent(trajectory, camera);
  TerrainOptions terrain_options = options.terrain;
  if (options.geometry_only) terrain_options.grid_resolution_m = std::max(terrain_options.grid_resolution_m, 0.1);
  const Terrain terrain(terrain_options, min_xy, max_xy, -options.seafloor_depth_m, options.seed, options.threads);
  const std::vector<TrajectoryPoint> truth = PlanLawnmower(trajectory, camera, terrain, options.seed + 1);
  std::vector<NavRecord> navigation = SimulateNavigation(truth, options.navigation, options.seed + 2);

  // The files use the world frame that `uwsfm priors` will build by default: the ENU plane at
  // the first navigation record's latitude and longitude. So everything written is shifted by
  // that record's horizontal position; the scene (terrain, renderer) keeps its own frame.
  const Eigen::Vector3d written_from_scene(-navigation.front().position_world.x(),
                                           -navigation.front().position_world.y(), 0.0);
  for (NavRecord& record : navigation) record.position_world += written_from_scene;
  std::vector<std::string> names(truth.size());
  std::vector<Rigid3d> cams_from_scene(truth.size()), cams_from_world(truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "img_%05zu.%s", i + 1, options.jpeg ? "jpg" : "png");
    names[i] = name;
    cams_from_scene[i] = options.body_from_camera.Inverse() * truth[i].world_from_body.Inverse();
    cams_from_world[i] = cams_from_scene[i] * Rigid3d(Eigen::Quaterniond::Identity(), -written_from_scene);
  }

  std::filesystem::create_directories(root);
  WriteCameraYaml(workspace.CameraYaml().string(), camera);
  SimulationSummary summary;
  if (options.calibration_boards > 0) WriteCalibrationBoards(camera, options, root);
  if (camera.housing.IsRefractive()) {
    // Beside the true housing, the calibration a user without a refractive model would bring:
    // the camera's own model fitted in water over the distances the survey sees its floor at.
    double min_height = std::numeric_limits<double>::infinity(), max_height = 0;
    for (const Rigid3d& cam_from_scene : cams_from_scene) {
      const Eigen::Vector3d centre = cam_from_scene.InverseTranslation();
      const double height = centre.z() - terrain.Height(centre.x(), centre.y());
      min_height = std::min(min_height, height);
      max_height = std::max(max_height, height);
    }
    const CentralCalibration central = FitCentralCalibration(camera, 0.8 * min_height, 1.25 * max_height);
    WriteCameraYaml((root / "camera.inwater.yaml").string(), central.camera);
    summary.inwater_rms_px = central.rms_px;
    summary.inwater_max_px = central.max_px;
  }
  WriteRigYaml(workspace.RigYaml().string(), options.body_from_camera);
  WriteGroundTruthPoses(workspace.GroundTruth().string(), names, cams_from_world);
  WriteTrueTerrain(terrain, written_from_scene, workspace);
  WriteFileAtomically(workspace.Navigation(), NavigationCsv(names, navigation, options));
  SimulationOptions effective = options;
  effective.trajectory = trajectory;  // with the track length an image count asked for
  WriteFileAtomically(root / "sim.json", ToJson(effective).dump(2) + "\n");

  summary.num_images = truth.size();
  summary.tracks = trajectory.tracks;
  summary.area_m = max_xy - min_xy;
  summary.line_spacing_m = LineSpacing(trajectory, camera);
  summary.trigger_distance_m = TriggerDistance(trajectory, camera);
  double squared_sum = 0;
  std::vector<Eigen::Vector3d> navigation_centres, true_centres;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const PosePrior prior = CameraPriorFromNav(navigation[i], options.body_from_camera);
    navigation_centres.push_back(prior.CentreInWorld());
    true_centres.push_back(cams_from_world[i].InverseTranslation());
    const double error = (prior.CentreInWorld() - cams_from_world[i].InverseTranslation()).norm();
    squared_sum += error * error;
    summary.navigation_max_error_m = std::max(summary.navigation_max_error_m, error);
  }
  summary.navigation_rmse_m = truth.empty() ? 0 : std::sqrt(squared_sum / truth.size());
  if (const auto alignment = EstimateSim3d(navigation_centres, true_centres)) summary.navigation_scale = 1.0 / alignment->scale;

  if (options.geometry_only) {
    // The simulator owns this workspace's database: start it afresh.
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(workspace.Database().string() + suffix);
    Database database(workspace.Database().string());
    summary.geometry = WriteGeometryOnlySurvey(terrain, camera, names, cams_from_scene, options.geometry,
                                               options.seed + 3, options.threads, &database);
    return summary;
  }

  std::filesystem::create_directories(workspace.Images());
  const Renderer renderer(terrain, camera, options.appearance, options.seed + 4);
  const std::vector<int> encoding = options.jpeg ? std::vector<int>{cv::IMWRITE_JPEG_QUALITY, options.jpeg_quality}
                                                 : std::vector<int>{cv::IMWRITE_PNG_COMPRESSION, 3};
  Progress progress("simulate", truth.size(), "images");
  ParallelFor(truth.size(), options.threads, [&](std::size_t i) {
    const cv::Mat image = renderer.Render(cams_from_scene[i], Hash(options.seed + 5, static_cast<std::int64_t>(i), 0));
    std::vector<unsigned char> bytes;
    if (!cv::imencode(options.jpeg ? ".jpg" : ".png", image, bytes, encoding)) {
      throw std::runtime_error("cannot encode " + names[i]);
    }
    WriteFileAtomically(workspace.Images() / names[i],
                        std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
    progress.Advance();
  });
  progress.Finish();
  return summary;
}

}  // namespace uwsfm::sim
