#include "mapper/map_stage.h"

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/calibration.h"
#include "io/colmap_model.h"
#include "io/database.h"

namespace uwsfm {

IncrementalMapperReport RunMap(const MapOptions& options) {
  const Workspace& workspace = options.workspace;
  if (!std::filesystem::exists(workspace.Database())) {
    throw InputError(workspace.Database().string() + ": no database (run extract and match first)");
  }
  const Database database(workspace.Database().string());
  const std::map<image_t, PosePrior> priors = options.use_priors ? database.ReadAllPosePriors() : std::map<image_t, PosePrior>{};
  IncrementalMapperOptions mapper = options.incremental;
  mapper.threads = options.threads;
  IncrementalMapperReport report;
  std::optional<RigExtrinsic> rig;
  if (mapper.bundle_adjustment.refine_body_from_camera && !priors.empty()) {
    if (!std::filesystem::exists(workspace.RigYaml())) {
      throw InputError(workspace.RigYaml().string() + ": needed to refine body_from_camera, but missing");
    }
    const Rigid3d nominal = ReadRigYaml(workspace.RigYaml().string());
    rig = RigExtrinsic{nominal, nominal};
  }
  const Reconstruction reconstruction = RunIncrementalMapper(database, priors, {}, mapper, &report, rig ? &*rig : nullptr);
  WriteModelText(workspace.Sparse(), reconstruction);
  WriteModelBinary(workspace.Sparse(), reconstruction);
  std::filesystem::create_directories(workspace.Reports());
  nlohmann::json json = {{"mode", "incremental"},
                               {"images", report.num_images},
                               {"registered", report.registered},
                               {"points", report.points},
                               {"mean_track_length", report.mean_track_length},
                               {"mean_reprojection_error_px", report.mean_reprojection_error_px},
                               {"metric", !priors.empty()},
                               {"unregistered", report.unregistered},
                               {"seconds", report.seconds}};
  if (rig) {
    const Eigen::Quaterniond& q = rig->refined.rotation;
    const Eigen::Vector3d& t = rig->refined.translation;
    json["body_from_camera"] = {{"rotation", {q.w(), q.x(), q.y(), q.z()}}, {"translation", {t.x(), t.y(), t.z()}}};
  }
  WriteFileAtomically(workspace.Reports() / "map.json", json.dump(2) + "\n");
  return report;
}

}  // namespace uwsfm
