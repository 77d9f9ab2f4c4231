#include "mapper/global_adjustment.h"

#include <algorithm>
#include <set>
#include <vector>

#include <fmt/format.h>

#include "core/logging.h"
#include "core/progress.h"

namespace uwsfm {

GlobalAdjustmentReport AdjustGlobally(const BundleAdjustmentOptions& options, const TrackSelectionOptions& selection,
                                      const std::map<image_t, PosePrior>& priors, Reconstruction* model,
                                      RigExtrinsic* rig) {
  GlobalAdjustmentReport report;
  const std::size_t observations = model->NumObservations();
  if (observations <= selection.above_observations) {
    report.poses = RunBundleAdjustment(options, priors, model, {}, nullptr, rig);
    report.message = report.poses.message;
    return report;
  }

  model->UpdatePointErrors();
  const std::vector<point3D_t> selected = SelectTracks(*model, selection);
  for (const point3D_t point3D_id : selected) report.selected_observations += model->GetPoint3D(point3D_id).track.size();
  report.selected_points = selected.size();
  spdlog::info("map: global bundle adjustment on {} of {} points ({} of {} observations)", selected.size(),
               model->Points3D().size(), report.selected_observations, observations);
  report.poses = RunBundleAdjustment(options, priors, model, {}, nullptr, rig, &selected);

  // The other points at the adjusted poses and intrinsics: independent problems of three
  // parameters, solved a batch at a time.
  const std::vector<point3D_t> others = UnselectedPoints(*model, selected);
  BundleAdjustmentOptions alone = options;
  alone.refine_focal_length = alone.refine_principal_point = alone.refine_extra_params = false;
  const std::vector<image_t> registered = model->RegisteredImageIds();
  const std::set<image_t> held(registered.begin(), registered.end());
  Progress progress("global_ba", others.size(), "points refined");
  std::vector<point3D_t> batch;
  std::size_t batch_observations = 0;
  const auto refine = [&] {
    RunBundleAdjustment(alone, priors, model, held, nullptr, nullptr, &batch);
    progress.Advance(batch.size());
    report.refined_points += batch.size();
    ++report.refine_batches;
    batch.clear();
    batch_observations = 0;
  };
  for (const point3D_t point3D_id : others) {
    batch.push_back(point3D_id);
    batch_observations += model->GetPoint3D(point3D_id).track.size();
    if (batch_observations >= selection.refine_batch_observations) refine();
  }
  if (!batch.empty()) refine();
  progress.Finish();
  report.message = fmt::format("{}; {} other points refined at those poses in {} batches", report.poses.message,
                               report.refined_points, report.refine_batches);
  return report;
}

}  // namespace uwsfm
