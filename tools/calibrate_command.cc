#include <cstdio>
#include <memory>

#include "core/error.h"
#include "pipeline/calibrate_stage.h"
#include "tools/commands.h"

namespace uwsfm::tools {

CommandRunner AddCalibrateCommand(CLI::App& app, const GlobalOptions& global) {
  struct Settings {
    std::string air, water, board = "9x6", board_type = "chessboard", dictionary = "DICT_5X5_100", model = "OPENCV",
                            port = "none", out = "camera.yaml";
    double square = 0.04, marker = 0.03, glass = 0.0, distance = 0.0, radius = 0.0;
    std::vector<double> centre{0, 0, 0}, normal{0, 0, 1};
    RefractiveIndices indices;
  };
  auto settings = std::make_shared<Settings>();
  app.add_option("--air", settings->air, "folder of images of the board in air")->required();
  app.add_option("--water", settings->water, "folder of the same board in water, through the port (with --port)");
  app.add_option("--board", settings->board, "inner corners, COLUMNSxROWS")->capture_default_str();
  app.add_option("--square", settings->square, "the board's square side, m")->capture_default_str();
  app.add_option("--board-type", settings->board_type,
                 "chessboard (found whole in a view, or not at all) or charuco (ArUco markers in the white squares: "
                 "the corners of part of the board)")
      ->check(CLI::IsMember({"chessboard", "charuco"}))
      ->capture_default_str();
  app.add_option("--marker", settings->marker, "charuco: the markers' side, m")->capture_default_str();
  app.add_option("--dictionary", settings->dictionary, "charuco: OpenCV's predefined ArUco dictionary of the markers")
      ->capture_default_str();
  app.add_option("--model", settings->model,
                 "camera model: SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, OPENCV_FISHEYE")
      ->capture_default_str();
  app.add_option("--port", settings->port, "none, flat or dome: the housing fitted from --water")
      ->check(CLI::IsMember({"none", "flat", "dome"}))
      ->capture_default_str();
  app.add_option("--glass-thickness", settings->glass, "the port's glass, m (held)");
  app.add_option("--interface-distance", settings->distance, "flat port: camera centre to the inner glass, m (start)");
  app.add_option("--interface-normal", settings->normal, "flat port: its normal x y z (start)")->expected(3);
  app.add_option("--dome-radius", settings->radius, "dome: inner radius, m (held)");
  app.add_option("--dome-centre", settings->centre, "dome: its centre x y z, m (start)")->expected(3);
  app.add_option("--n-air", settings->indices.air, "refractive index of the air in the housing")->capture_default_str();
  app.add_option("--n-glass", settings->indices.glass, "refractive index of the glass")->capture_default_str();
  app.add_option("--n-water", settings->indices.water, "refractive index of the water")->capture_default_str();
  app.add_option("--out", settings->out,
                 "camera.yaml to write; beside it STEM.json (per-image errors, images without a board) and "
                 "STEM_residuals_air/_water (.svg, .png)")
      ->capture_default_str();
  return [settings, &global] {
    CalibrateOptions options;
    options.air_images = settings->air;
    options.water_images = settings->water;
    const std::size_t x = settings->board.find('x');
    try {
      if (x == std::string::npos) throw std::invalid_argument(settings->board);
      options.board.inner_columns = std::stoi(settings->board.substr(0, x));
      options.board.inner_rows = std::stoi(settings->board.substr(x + 1));
    } catch (const std::exception&) {
      throw InputError("--board " + settings->board + ": expected COLUMNSxROWS of inner corners, e.g. 9x6");
    }
    options.board.type = *BoardTypeFromName(settings->board_type);
    options.board.square_m = settings->square;
    options.board.marker_m = settings->marker;
    options.board.dictionary = settings->dictionary;
    const std::optional<CameraModelId> model = CameraModelIdFromName(settings->model);
    if (!model) {
      throw InputError("--model: unknown camera model '" + settings->model + "' (known: " + SupportedCameraModelNames() + ")");
    }
    options.model = *model;
    if (settings->port != "none") {
      PortHousing& housing = options.housing;
      housing.type = settings->port == "flat" ? PortType::kFlat : PortType::kDome;
      housing.glass_thickness = settings->glass;
      housing.interface_distance = settings->distance;
      housing.interface_normal = Eigen::Vector3d(settings->normal[0], settings->normal[1], settings->normal[2]).normalized();
      housing.dome_radius = settings->radius;
      housing.dome_centre = Eigen::Vector3d(settings->centre[0], settings->centre[1], settings->centre[2]);
      housing.indices = settings->indices;
    }
    options.output = settings->out;
    options.threads = global.threads;
    const CalibrateSummary summary = RunCalibrate(options);
    std::printf("calibrate: %s from %zu views in air, %.3f px RMS", std::string(summary.camera.ModelName()).c_str(),
                summary.air_views, summary.air_rms_px);
    if (summary.camera.housing.IsRefractive()) {
      std::printf("; %s from %zu views in water, %.3f px RMS", std::string(PortTypeName(summary.camera.housing.type)).c_str(),
                  summary.water_views, summary.water_rms_px);
    }
    std::printf("; %zu images without the board\nwrote %s and %s\n", summary.without_board.size(),
                settings->out.c_str(), summary.report.string().c_str());
    return 0;
  };
}

}  // namespace uwsfm::tools
