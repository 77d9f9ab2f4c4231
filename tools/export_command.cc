#include <cstdio>
#include <memory>

#include "pipeline/export_stage.h"
#include "tools/commands.h"

namespace uwsfm::tools {

CommandRunner AddExportCommand(CLI::App& app, const GlobalOptions& global) {
  auto options = std::make_shared<ExportOptions>();
  auto workspace = std::make_shared<std::string>();
  auto formats = std::make_shared<std::vector<std::string>>();
  app.add_option("--workspace", *workspace, "mapped workspace; writes WS/export/")->required();
  app.add_option("--format", *formats, "colmap, ply, trajectory, openmvs or geotiff (repeatable; default: all)")
      ->check(CLI::IsMember({"colmap", "ply", "trajectory", "openmvs", "geotiff"}));
  app.add_flag("--binary", options->colmap_binary, "colmap: binary (.bin) instead of text");
  app.add_option("--fisheye-balance", options->fisheye_balance,
                 "openmvs: field of view kept, 0 (valid pixels only) .. 1 (all, black corners)")
      ->capture_default_str();
  app.add_option("--dem-cell", options->dem_cell_m, "geotiff: DEM cell, m (0: twice the sparse points' spacing)")
      ->capture_default_str();
  app.add_option("--ortho-cell", options->orthomosaic_cell_m, "geotiff: orthomosaic cell, m (0: the images' GSD)")
      ->capture_default_str();
  return [=, &global] {
    if (!formats->empty()) options->formats = *formats;
    const ExportSummary summary = RunExport(Workspace{*workspace}, *options, global.threads);
    std::printf("export: %s\n", summary.summary.c_str());
    return 0;
  };
}

}  // namespace uwsfm::tools
