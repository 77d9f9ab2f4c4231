#include "mapper/cluster_jobs.h"

#include <fstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/thread_pool.h"
#include "io/atomic_file.h"
#include "io/colmap_model.h"
#include "mapper/cluster_stage.h"

namespace uwsfm {

std::unique_ptr<Reconstruction> RunClusterJob(const ClusterJobInputs& inputs, ClusterJobKind kind,
                                              const std::vector<image_t>& images, const std::filesystem::path& folder,
                                              LocalSolverReport* solved) {
  if (!folder.empty()) {
    WriteClusterImageList(folder, images, inputs.names);
    std::filesystem::remove(folder / "report.json");  // what an earlier attempt left is not a result
  }
  LocalSolverReport local_report;
  LocalSolverReport& report = solved ? *solved : local_report;
  auto model =
      std::make_unique<Reconstruction>(SolveLocally(inputs.database, inputs.priors, images, inputs.For(kind), &report));
  if (model->NumRegisteredImages() < 2) throw std::runtime_error("no initial pair");
  if (!folder.empty()) {
    WriteModelText(folder / "sparse", *model);
    const nlohmann::json json = {{"solver", report.solver},
                                 {"fallback", report.fallback},
                                 {"images", report.num_images},
                                 {"registered", report.registered},
                                 {"points", report.points},
                                 {"mean_track_length", report.mean_track_length},
                                 {"mean_reprojection_error_px", report.mean_reprojection_error_px},
                                 {"unregistered", report.unregistered},
                                 {"seconds", report.seconds}};
    // Written last: a folder with report.json holds a complete sub-model.
    WriteFileAtomically(folder / "report.json", json.dump(2) + "\n");
  }
  return model;
}

std::vector<image_t> ReadClusterJobImages(const std::filesystem::path& folder, const std::map<image_t, std::string>& names) {
  std::map<std::string, image_t> ids;
  for (const auto& [id, name] : names) ids[name] = id;
  std::ifstream file(folder / "images.txt");
  if (!file) throw InputError((folder / "images.txt").string() + ": no job here (missing)");
  std::vector<image_t> images;
  int line_number = 0;
  for (std::string line; std::getline(file, line);) {
    ++line_number;
    if (line.empty()) continue;
    const auto id = ids.find(line);
    if (id == ids.end()) {
      throw InputError(fmt::format("{}:{}: image '{}' is not in the database", (folder / "images.txt").string(),
                                   line_number, line));
    }
    images.push_back(id->second);
  }
  return images;
}

ClusterJobOutcome ReadClusterJobResult(const std::filesystem::path& folder) {
  ClusterJobOutcome outcome;
  std::ifstream file(folder / "report.json");
  if (!file) return outcome;
  const nlohmann::json report = nlohmann::json::parse(file, nullptr, false);
  if (report.is_discarded()) return outcome;
  outcome.model = std::make_unique<Reconstruction>(ReadModelText(folder / "sparse"));
  outcome.solver = report.value("solver", "incremental");  // jobs of before the choice
  outcome.fallback = report.value("fallback", "");
  return outcome;
}

std::vector<ClusterJobOutcome> ThreadedClusterJobRunner::Run(const ClusterJobInputs& inputs, ClusterJobKind kind,
                                                             const std::vector<std::vector<image_t>>& images,
                                                             const std::vector<std::filesystem::path>& folders) {
  std::vector<ClusterJobOutcome> outcomes(images.size());
  ParallelFor(images.size(), threads_, [&](std::size_t k) {
    outcomes[k].attempts = 1;
    try {
      LocalSolverReport report;
      outcomes[k].model = RunClusterJob(inputs, kind, images[k], folders[k], &report);
      outcomes[k].solver = report.solver;
      outcomes[k].fallback = report.fallback;
    } catch (const std::exception& error) {
      outcomes[k].error = error.what();
    }
  });
  return outcomes;
}

}  // namespace uwsfm
