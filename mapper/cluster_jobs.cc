#include "mapper/cluster_jobs.h"

#include <fstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/thread_pool.h"
#include "io/atomic_file.h"
#include "io/colmap_model.h"
#include "mapper/cluster_stage.h"
#include "mapper/incremental_models.h"

namespace uwsfm {

std::unique_ptr<Reconstruction> RunClusterJob(const ClusterJobInputs& inputs, const std::vector<image_t>& images,
                                              const std::filesystem::path& folder) {
  if (!folder.empty()) {
    WriteClusterImageList(folder, images, inputs.names);
    std::filesystem::remove(folder / "report.json");  // what an earlier attempt left is not a result
  }
  IncrementalModelsReport models;
  auto model = std::make_unique<Reconstruction>(
      RunIncrementalModels(inputs.database, inputs.priors, images, inputs.options, &models, nullptr));
  const IncrementalMapperReport& report = models.total;
  if (model->NumRegisteredImages() < 2) throw std::runtime_error("no initial pair");
  if (!folder.empty()) {
    WriteModelText(folder / "sparse", *model);
    const nlohmann::json json = {{"images", report.num_images},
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

std::unique_ptr<Reconstruction> ReadClusterJobResult(const std::filesystem::path& folder) {
  if (!std::filesystem::exists(folder / "report.json")) return nullptr;
  return std::make_unique<Reconstruction>(ReadModelText(folder / "sparse"));
}

std::vector<ClusterJobOutcome> ThreadedClusterJobRunner::Run(const ClusterJobInputs& inputs,
                                                             const std::vector<std::vector<image_t>>& images,
                                                             const std::vector<std::filesystem::path>& folders) {
  std::vector<ClusterJobOutcome> outcomes(images.size());
  ParallelFor(images.size(), threads_, [&](std::size_t k) {
    outcomes[k].attempts = 1;
    try {
      outcomes[k].model = RunClusterJob(inputs, images[k], folders[k]);
    } catch (const std::exception& error) {
      outcomes[k].error = error.what();
    }
  });
  return outcomes;
}

}  // namespace uwsfm
