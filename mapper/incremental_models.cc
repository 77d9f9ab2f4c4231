#include "mapper/incremental_models.h"

#include <algorithm>

#include <spdlog/spdlog.h>

#include "io/database.h"
#include "mapper/observation_filter.h"

namespace uwsfm {
namespace {

// Adds the registered images and the points of `model` (images `into` has but has not
// registered) to `into`: both in the world frame.
void AppendModel(const Reconstruction& model, Reconstruction* into) {
  for (const image_t image_id : model.RegisteredImageIds()) {
    Image& image = into->GetImage(image_id);
    image.cam_from_world = model.GetImage(image_id).cam_from_world;
    into->RegisterImage(image_id);
  }
  for (const auto& [point3D_id, point] : model.Points3D()) into->AddPoint3D(point.xyz, point.track, point.color);
}

std::vector<image_t> UnregisteredImages(const Reconstruction& model) {
  std::vector<image_t> images;
  for (const auto& [image_id, image] : model.Images()) {
    if (!image.registered) images.push_back(image_id);
  }
  return images;
}

}  // namespace

Reconstruction RunIncrementalModels(const Database& database, const std::map<image_t, PosePrior>& priors,
                                    const std::vector<image_t>& images, const IncrementalMapperOptions& options,
                                    IncrementalModelsReport* report,
                                    std::vector<Reconstruction>* others, RigExtrinsic* rig) {
  IncrementalModelsReport local_report;
  if (!report) report = &local_report;
  std::vector<Reconstruction> models;
  Reconstruction first;  // the result where no model reaches min_model_images
  std::vector<image_t> remaining = images;  // empty: every image
  // A seed that does not grow costs little: up to three per model.
  for (int attempt = 0; attempt < 3 * std::max(1, options.max_models); ++attempt) {
    IncrementalMapperReport model_report;
    Reconstruction model = RunIncrementalMapper(database, priors, remaining, options, &model_report, rig);
    for (const auto& [phase, seconds] : model_report.seconds) report->total.seconds[phase] += seconds;
    report->total.merged_tracks += model_report.merged_tracks;
    report->total.completed_observations += model_report.completed_observations;
    const std::vector<image_t> registered = model.RegisteredImageIds();
    std::vector<image_t> left = UnregisteredImages(model);
    if (static_cast<int>(registered.size()) < options.min_model_images && attempt == 0) first = std::move(model);
    if (registered.empty()) break;  // no initial pair among what is left
    if (static_cast<int>(registered.size()) >= options.min_model_images) {
      if (!models.empty()) {
        spdlog::info("map: model {} of {} images, from the {} images the others left", models.size() + 1,
                     registered.size(), remaining.size());
      }
      report->model_images.push_back(registered.size());
      models.push_back(std::move(model));
    }
    // A seed that did not grow: its images are left out of the next attempts.
    remaining = std::move(left);
    if (remaining.size() < 2 || static_cast<int>(models.size()) == std::max(1, options.max_models)) break;
  }
  if (models.empty()) models.push_back(std::move(first));

  Reconstruction result;
  if (!priors.empty()) {
    result = std::move(models.front());
    for (std::size_t k = 1; k < models.size(); ++k) AppendModel(models[k], &result);
    if (models.size() > 1) {
      BundleAdjustmentOptions ba = options.bundle_adjustment;
      ba.threads = options.threads;
      const BundleAdjustmentReport joined = RunBundleAdjustment(ba, priors, &result, {}, nullptr, rig);
      FilterObservations(options.max_reprojection_error_px, options.min_triangulation_angle_deg, {}, &result);
      spdlog::info("map: {} models joined in the world frame: {}", models.size(), joined.message);
    }
  } else {
    std::stable_sort(models.begin(), models.end(), [](const Reconstruction& a, const Reconstruction& b) {
      return a.NumRegisteredImages() > b.NumRegisteredImages();
    });
    result = std::move(models.front());
    if (others) {
      for (std::size_t k = 1; k < models.size(); ++k) others->push_back(std::move(models[k]));
    }
  }
  result.UpdatePointErrors();
  IncrementalMapperReport& total = report->total;
  std::vector<image_t> wanted = images;
  std::map<image_t, std::string> names;
  for (const DatabaseImage& image : database.ReadAllImages()) {
    names[image.image_id] = image.name;
    if (images.empty()) wanted.push_back(image.image_id);
  }
  total.num_images = wanted.size();
  total.registered = result.NumRegisteredImages();
  total.points = result.Points3D().size();
  total.mean_track_length = result.MeanTrackLength();
  total.mean_reprojection_error_px = result.MeanReprojectionError();
  std::vector<image_t> registered = result.RegisteredImageIds();
  for (const image_t image_id : wanted) {
    if (!std::binary_search(registered.begin(), registered.end(), image_id)) total.unregistered.push_back(names.at(image_id));
  }
  return result;
}

}  // namespace uwsfm
