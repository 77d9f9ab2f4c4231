#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "dense/dense_stage.h"
#include "features/color_normalization.h"
#include "features/extract_stage.h"
#include "features/match_stage.h"
#include "io/priors_stage.h"
#include "mapper/eval_stage.h"
#include "mapper/map_stage.h"

namespace uwsfm {

// `uwsfm report`: the plots and WS/reports/report.html.
struct ReportOptions {
  int png_width = 1600;  // px of every PNG plot (SVGs scale freely)
};

// `uwsfm export`: the products written to WS/export/<format>/.
struct ExportOptions {
  // colmap, ply, trajectory, openmvs, geotiff (the DEM and the orthomosaic).
  std::vector<std::string> formats{"colmap", "ply", "trajectory", "openmvs", "geotiff"};
  bool colmap_binary = false;     // colmap: .bin instead of .txt
  // openmvs: the undistorted pinhole view of a fisheye keeps this fraction of its field of view
  // (0: the largest rectangle with valid pixels only, 1: every pixel, with black corners).
  double fisheye_balance = 0.5;
  // geotiff: cell size of the DEM and of the orthomosaic, m (0: from the data: twice the
  // mean spacing of the sparse points for the DEM, the images' ground sampling distance for the
  // orthomosaic).
  double dem_cell_m = 0;
  double orthomosaic_cell_m = 0;
  int max_raster_side = 8000;     // cells; a larger raster gets coarser cells
};

// Every option of every stage of `uwsfm run`, as one JSON config file (every key optional;
// a missing key keeps its default). The workspace and thread count come from the command line.
struct RunConfig {
  PriorsOptions priors;
  NormalizeOptions normalize;
  ExtractOptions extract;
  MatchOptions match;
  MapOptions map;
  DenseOptions dense;
  EvalOptions eval;
  ReportOptions report;
  ExportOptions exports;

  RunConfig();  // run's defaults: extract reads the normalized images
};

// The stages of `uwsfm run`, in order. `cluster` writes the job folders that `map` runs; its
// options are map.hierarchical.clustering.
inline constexpr std::array<std::string_view, 10> kRunStages{"priors", "normalize", "extract", "match",  "cluster",
                                                             "map",    "dense",     "eval",    "report", "export"};

// The part of the config (RunConfigToJson) a stage runs with.
const nlohmann::json& StageConfig(const nlohmann::json& config, std::string_view stage);

// JSON in the config file's layout: one object per stage, named as in kRunStages.
nlohmann::json RunConfigToJson(const RunConfig& config);
// Throws InputError naming `source` and the key for an unknown key, a value of the wrong type
// or an unknown name (camera model, pairing mode, matcher, loss).
RunConfig RunConfigFromJson(const nlohmann::json& json, const std::string& source);
RunConfig ReadRunConfig(const std::filesystem::path& path);

}  // namespace uwsfm
