#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/calibration_board.h"
#include "core/camera.h"

namespace uwsfm {

// `uwsfm calibrate`: a camera from images of a chessboard or ChArUco board, and its port from
// images of the same board in water.
struct CalibrateOptions {
  std::filesystem::path air_images;    // folder of the board in air (required)
  std::filesystem::path water_images;  // folder of the board in water, through the port (optional)
  CalibrationBoard board;              // a 9x6 chessboard of 4 cm squares by default
  CameraModelId model = CameraModelId::kOpenCV;
  // The port: its type, glass thickness and indices (held), and the drawing's interface distance
  // and normal (flat) or dome centre, where the fit starts. NONE: no housing is fitted.
  PortHousing housing;
  std::filesystem::path output = "camera.yaml";  // and, beside it, stem.json and stem_residuals.svg/.png
  int threads = 0;
};

struct CalibrateSummary {
  Camera camera;  // with the fitted housing, if any
  std::size_t air_views = 0, water_views = 0;
  double air_rms_px = 0, water_rms_px = 0;
  std::vector<std::string> without_board;  // images where the board was not found (left out)
  std::filesystem::path report;            // the JSON report
};

// Throws InputError for a missing folder, a folder without images, too few views of the board
// (3), a board's size or dictionary that cannot be, or a port without the water images it needs.
CalibrateSummary RunCalibrate(const CalibrateOptions& options);

}  // namespace uwsfm
