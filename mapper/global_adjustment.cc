#include "mapper/global_adjustment.h"

#include <algorithm>
#include <vector>

#include <fmt/format.h>

#include "core/logging.h"
#include "mapper/point_refinement.h"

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
  // parameters.
  const std::vector<point3D_t> others = UnselectedPoints(*model, selected);
  const PointRefinementReport refined = RefinePointsAlone(options, others, model);
  report.refined_points = refined.refined;
  report.unrefined_points = refined.failed;
  report.message = fmt::format("{}; {} other points refined alone at those poses ({:.1f} iterations each){}",
                               report.poses.message, refined.refined,
                               refined.refined ? static_cast<double>(refined.iterations) / refined.refined : 0.0,
                               refined.failed ? fmt::format(", {} behind a camera left as they were", refined.failed) : "");
  return report;
}

}  // namespace uwsfm
