#include "pipeline/calibrate_stage.h"

#include <algorithm>
#include <mutex>
#include <optional>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/logging.h"
#include "core/progress.h"
#include "core/thread_pool.h"
#include "features/board_detection.h"
#include "io/atomic_file.h"
#include "io/calibration.h"
#include "io/image_list.h"
#include "io/plot_canvas.h"
#include "mapper/camera_calibration.h"

namespace uwsfm {
namespace {

struct DetectedFolder {
  std::vector<BoardView> views;
  std::vector<std::string> without_board;
  int width = 0, height = 0;
};

// The board's corners in every image of a folder, in parallel; an image where it is not found
// (or that cannot be read) is listed, not fatal.
DetectedFolder DetectFolder(const std::filesystem::path& folder, const BoardDetector& detector,
                            const CalibrateOptions& options) {
  if (!std::filesystem::is_directory(folder)) throw InputError(folder.string() + ": no such folder of board images");
  const std::vector<std::string> names = ListImages(folder);
  if (names.empty()) throw InputError(folder.string() + ": no images found");
  std::vector<std::optional<BoardDetection>> corners(names.size());
  std::vector<cv::Size> sizes(names.size());  // empty: the image could not be read
  Progress progress("calibrate: " + folder.filename().string(), names.size(), "images");
  ParallelFor(names.size(), options.threads, [&](std::size_t i) {
    const cv::Mat image = cv::imread((folder / names[i]).string(), cv::IMREAD_GRAYSCALE);
    if (!image.empty()) {
      sizes[i] = image.size();
      corners[i] = detector.Detect(image);
    }
    progress.Advance();
  });
  progress.Finish();
  DetectedFolder detected;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (!corners[i]) {
      detected.without_board.push_back((folder / names[i]).string() + (sizes[i].empty() ? " (unreadable)" : ""));
      continue;
    }
    if (detected.views.empty()) {
      detected.width = sizes[i].width;
      detected.height = sizes[i].height;
    } else if (sizes[i].width != detected.width || sizes[i].height != detected.height) {
      throw InputError((folder / names[i]).string() + ": " + std::to_string(sizes[i].width) + "x" +
                       std::to_string(sizes[i].height) + ", the other images are " + std::to_string(detected.width) +
                       "x" + std::to_string(detected.height));
    }
    detected.views.push_back({names[i], std::move(corners[i]->corner_ids), std::move(corners[i]->pixels)});
  }
  for (const std::string& name : detected.without_board) spdlog::warn("calibrate: no board found in {}", name);
  if (detected.views.size() < 3) {
    throw InputError(folder.string() + ": the " + std::to_string(options.board.inner_columns) + "x" +
                     std::to_string(options.board.inner_rows) + " " + std::string(BoardTypeName(options.board.type)) +
                     " found in " + std::to_string(detected.views.size()) +
                     " of " + std::to_string(names.size()) + " images; calibration needs 3 at least");
  }
  return detected;
}

nlohmann::json ViewsJson(const std::vector<BoardView>& views, const CameraCalibration& calibration) {
  nlohmann::json json = nlohmann::json::array();
  for (std::size_t v = 0; v < views.size(); ++v) {
    json.push_back({{"image", views[v].name},
                    {"corners", views[v].corners.size()},
                    {"rms_px", calibration.rms_px[v]},
                    {"used", static_cast<bool>(calibration.used[v])}});
  }
  return json;
}

// Every corner's residual as an arrow from where it was detected, magnified, over the image.
void PlotResiduals(const std::vector<Eigen::Vector3d>& board, const std::vector<BoardView>& views,
                   const CameraCalibration& calibration, const std::string& title, double magnification,
                   const std::filesystem::path& stem) {
  const Camera& camera = calibration.camera;
  PlotCanvas canvas(title, "x, px", "y, px (down)", Eigen::Vector2d(0, -camera.height), Eigen::Vector2d(camera.width, 0),
                    true);
  for (std::size_t v = 0; v < views.size(); ++v) {
    for (std::size_t k = 0; k < views[v].corners.size(); ++k) {
      const std::optional<Eigen::Vector2d> pixel =
          camera.ImgFromPoint(calibration.cam_from_board[v] * board[views[v].corner_ids[k]]);
      if (!pixel) continue;
      const Eigen::Vector2d from(views[v].corners[k].x(), -views[v].corners[k].y());
      const Eigen::Vector2d residual = *pixel - views[v].corners[k];
      canvas.Line(from, from + magnification * Eigen::Vector2d(residual.x(), -residual.y()), {200, 40, 40}, 1.0);
      canvas.Dot(from, 1.0, {40, 40, 40});
    }
  }
  canvas.LegendEntry("residual x" + std::to_string(static_cast<int>(magnification)), {200, 40, 40});
  canvas.Write(stem);
}

}  // namespace

CalibrateSummary RunCalibrate(const CalibrateOptions& options) {
  if (const std::string error = BoardError(options.board); !error.empty()) throw InputError("calibrate: --board: " + error);
  const BoardDetector detector = [&] {
    try {
      return BoardDetector(options.board);
    } catch (const std::invalid_argument& error) {
      throw InputError(std::string("calibrate: --dictionary: ") + error.what());
    }
  }();
  const std::vector<Eigen::Vector3d> board = BoardCorners(options.board);
  if (options.housing.IsRefractive() && options.water_images.empty()) {
    throw InputError("calibrate: a " + std::string(PortTypeName(options.housing.type)) +
                     " is fitted from images of the board in water (--water)");
  }
  if (const std::string error = options.housing.ParamsError(); !error.empty()) {
    throw InputError("calibrate: housing: " + error);
  }
  CalibrateSummary summary;
  const DetectedFolder air = DetectFolder(options.air_images, detector, options);
  const CameraCalibration in_air = CalibrateInAir(options.model, air.width, air.height, board, air.views);
  summary.camera = in_air.camera;
  summary.air_views = std::count(in_air.used.begin(), in_air.used.end(), true);
  for (std::size_t v = 0; v < air.views.size(); ++v) {
    if (in_air.used[v]) continue;
    spdlog::warn("calibrate: {} left out: {:.3f} px RMS, more than {}x the median view's", air.views[v].name,
                 in_air.rms_px[v], kViewRejectionRatio);
  }
  summary.air_rms_px = in_air.total_rms_px;
  summary.without_board = air.without_board;
  spdlog::info("calibrate: {} {}x{} from {} views in air, {:.3f} px RMS", in_air.camera.ModelName(), air.width,
               air.height, summary.air_views, in_air.total_rms_px);
  if (options.output.has_parent_path()) std::filesystem::create_directories(options.output.parent_path());
  const std::filesystem::path stem = options.output.parent_path() / options.output.stem();
  nlohmann::json report = {{"camera", {{"model", std::string(in_air.camera.ModelName())}, {"params", in_air.camera.params}}},
                           {"in_air", {{"rms_px", in_air.total_rms_px}, {"views", ViewsJson(air.views, in_air)}}}};
  PlotResiduals(board, air.views, in_air, "calibration residuals in air", 100, stem.string() + "_residuals_air");
  if (options.housing.IsRefractive()) {
    const DetectedFolder water = DetectFolder(options.water_images, detector, options);
    if (water.width != air.width || water.height != air.height) {
      throw InputError(options.water_images.string() + ": images of " + std::to_string(water.width) + "x" +
                       std::to_string(water.height) + ", those in air are " + std::to_string(air.width) + "x" +
                       std::to_string(air.height));
    }
    const CameraCalibration in_water = CalibrateHousing(in_air, air.views, options.housing, board, water.views);
    summary.camera = in_water.camera;
    summary.water_views = water.views.size();
    summary.water_rms_px = in_water.total_rms_px;
    summary.without_board.insert(summary.without_board.end(), water.without_board.begin(), water.without_board.end());
    spdlog::info("calibrate: {} from {} views in water, {:.3f} px RMS", PortTypeName(in_water.camera.housing.type),
                 water.views.size(), in_water.total_rms_px);
    const std::array<double, kPortNumParams> params = in_water.camera.housing.Params();
    report["housing"] = {{"type", std::string(PortTypeName(in_water.camera.housing.type))}, {"params", params}};
    report["in_water"] = {{"rms_px", in_water.total_rms_px}, {"views", ViewsJson(water.views, in_water)}};
    PlotResiduals(board, water.views, in_water, "calibration residuals in water", 100, stem.string() + "_residuals_water");
  }
  report["camera"] = {{"model", std::string(summary.camera.ModelName())}, {"params", summary.camera.params}};
  report["without_board"] = summary.without_board;
  WriteCameraYaml(options.output.string(), summary.camera);
  summary.report = stem.string() + ".json";
  WriteFileAtomically(summary.report, report.dump(2) + "\n");
  return summary;
}

}  // namespace uwsfm
