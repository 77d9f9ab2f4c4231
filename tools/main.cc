// The `uwsfm` command: parses options and calls the libraries; no algorithm lives here.

#include <cstdio>
#include <exception>
#include <map>

#include "core/error.h"
#include "core/logging.h"
#include "tools/commands.h"

#ifndef UWSFM_VERSION
#define UWSFM_VERSION "unknown"
#endif

int main(int argc, char** argv) {
  using namespace uwsfm;
  CLI::App app("uwsfm: navigation-aided hierarchical Structure-from-Motion for robotic visual seafloor mapping");
  app.set_version_flag("--version", std::string("uwsfm ") + UWSFM_VERSION);
  app.require_subcommand(1);
  tools::GlobalOptions global;
  app.add_option("--log-level", global.log_level, "trace, debug, info, warn, error, critical or off")
      ->capture_default_str();
  app.add_option("--threads", global.threads, "worker threads (0: all hardware threads)")->capture_default_str();
  // The shared options may also follow the sub-command: `uwsfm simulate --threads 1`. Every
  // sub-command made below inherits this.
  app.fallthrough();

  std::map<CLI::App*, tools::CommandRunner> runners;
  auto add = [&](const char* name, const char* description, auto add_command) {
    CLI::App* command = app.add_subcommand(name, description);
    runners[command] = add_command(*command, global);
    if (std::string_view(name) == "report") command->alias("plot");
  };
  add("priors", "navigation -> camera prior poses with covariance, into the database and priors.csv",
      tools::AddPriorsCommand);
  add("simulate", "synthetic lawnmower survey with ground truth (rendered images or geometry only)",
      tools::AddSimulateCommand);
  add("normalize", "colour normalization of artificially lit images into WS/normalized/",
      tools::AddNormalizeCommand);
  add("extract", "SIFT / DSP-SIFT features of every image into the database", tools::AddExtractCommand);
  add("match", "pair selection, descriptor matching and geometric verification: the view graph",
      tools::AddMatchCommand);
  add("cluster", "normalized-cut clusters of the view graph as job folders WS/clusters/NNNN/", tools::AddClusterCommand);
  add("map", "navigation-aided hierarchical (or incremental) SfM into WS/sparse/", tools::AddMapCommand);
  add("local-sfm", "one cluster job of a run split for a batch scheduler (map --emit-jobs, then --collect)",
      tools::AddLocalSfmCommand);
  add("dense", "depth maps, a fused dense cloud, DEM and true orthomosaic into WS/dense/", tools::AddDenseCommand);
  add("eval", "the paper's evaluation table (N, N_c, L, RE, ATE, T) of one or more models", tools::AddEvalCommand);
  add("report", "top-view plots (SVG, PNG) and WS/reports/report.html (alias: plot)", tools::AddReportCommand);
  add("export", "COLMAP model, PLY, trajectory (CSV, GeoJSON), OpenMVS workspace, DEM and orthomosaic GeoTIFF",
      tools::AddExportCommand);
  add("run", "the whole pipeline on a workspace, resumable, with one config file", tools::AddRunCommand);
  add("calibrate", "a camera from chessboard images in air, and its flat or dome port from images in water",
      tools::AddCalibrateCommand);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return app.exit(error);
  }
  try {
    InitLogging(global.log_level);
    for (const auto& [command, run] : runners) {
      if (command->parsed()) return run();
    }
    return 1;
  } catch (const InputError& error) {
    std::fprintf(stderr, "uwsfm: error: %s\n", OneLine(error.what()).c_str());
    return 2;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "uwsfm: error: %s\n", OneLine(error.what()).c_str());
    return 1;
  }
}
