#include "io/priors_stage.h"

#include <sstream>
#include <unordered_map>

#include "core/error.h"
#include "core/logging.h"
#include "io/atomic_file.h"
#include "io/calibration.h"
#include "io/database.h"
#include "io/exif.h"
#include "io/image_list.h"
#include "io/workspace_images.h"

namespace uwsfm {
namespace {

std::string PriorsCsv(const std::vector<std::pair<std::string, PosePrior>>& priors) {
  std::ostringstream csv;
  csv.precision(17);
  csv << "image,qw,qx,qy,qz,tx,ty,tz,std_x,std_y,std_z,std_rx,std_ry,std_rz,altitude\n";
  for (const auto& [name, prior] : priors) {
    const Eigen::Quaterniond& q = prior.cam_from_world.rotation;
    const Eigen::Vector3d& t = prior.cam_from_world.translation;
    const Eigen::Vector3d centre_std = PriorCentreStd(prior), rotation_std = PriorRotationStdDeg(prior);
    csv << name << "," << q.w() << "," << q.x() << "," << q.y() << "," << q.z() << "," << t.x() << "," << t.y()
        << "," << t.z() << "," << centre_std.x() << "," << centre_std.y() << "," << centre_std.z() << ","
        << rotation_std.x() << "," << rotation_std.y() << "," << rotation_std.z() << ",";
    if (prior.altitude_m) csv << *prior.altitude_m;  // empty where the navigation has none
    csv << "\n";
  }
  return csv.str();
}

}  // namespace

PriorsSummary RunPriors(const PriorsOptions& options) {
  const Workspace& workspace = options.workspace;
  PriorsSummary summary;

  Navigation navigation;
  if (options.from_exif) {
    navigation = ReadExifNavigation(workspace.Images(), ListImages(workspace.Images()), options.navigation);
    if (navigation.records.empty()) throw InputError(workspace.Images().string() + ": no image has EXIF GPS");
    spdlog::info("priors: {} images with EXIF GPS: position-only priors with their stated accuracy",
                 navigation.records.size());
  } else {
    navigation = ReadNavigation(workspace.Navigation().string(), options.navigation);
  }
  if (!navigation.HasImages()) {
    const std::string times_path =
        options.image_times_path.empty() ? workspace.ImageTimes().string() : options.image_times_path;
    if (!std::filesystem::exists(times_path)) {
      throw InputError(workspace.Navigation().string() + ":1: no 'image' column, and no image,time list at " +
                       times_path + " to interpolate the navigation to");
    }
    std::vector<std::string> outside;
    navigation = InterpolateToImages(navigation, ReadImageTimes(times_path), &outside);
    if (!outside.empty()) {
      spdlog::warn("{}: {} images lie outside the navigation's time span (first: {})", times_path, outside.size(),
                   outside.front());
    }
  }
  summary.origin_lat_deg = navigation.origin_lat_deg;
  summary.origin_lon_deg = navigation.origin_lon_deg;

  Rigid3d body_from_camera;
  if (std::filesystem::exists(workspace.RigYaml())) {
    body_from_camera = ReadRigYaml(workspace.RigYaml().string());
  } else {
    summary.default_rig = true;
    spdlog::warn("{}: not found; taking the camera frame as the vehicle frame (identity body_from_camera)",
                 workspace.RigYaml().string());
  }

  std::unordered_map<std::string, const NavRecord*> record_of_image;
  for (const NavRecord& record : navigation.records) record_of_image.emplace(record.image, &record);

  Database database(workspace.Database().string());
  std::vector<std::pair<std::string, PosePrior>> priors;
  {
    Database::Transaction transaction(&database);
    const std::vector<DatabaseImage> images = EnsureDatabaseImages(
        workspace, options.default_camera_model, &database, &summary.created_images, &summary.guessed_camera);
    summary.num_images = images.size();
    std::size_t matched_records = 0;
    for (const DatabaseImage& image : images) {
      const auto it = record_of_image.find(image.name);
      if (it == record_of_image.end()) {
        summary.images_without_prior.push_back(image.name);
        database.DeletePosePrior(image.image_id);
        continue;
      }
      ++matched_records;
      const PosePrior prior = CameraPriorFromNav(*it->second, body_from_camera, options.camera_prior);
      database.WritePosePrior(image.image_id, prior);
      if (prior.HasRotation()) ++summary.with_attitude;
      const Eigen::Vector3d centre = prior.CentreInWorld();
      summary.extent_min = priors.empty() ? centre : summary.extent_min.cwiseMin(centre);
      summary.extent_max = priors.empty() ? centre : summary.extent_max.cwiseMax(centre);
      priors.emplace_back(image.name, prior);
    }
    summary.with_prior = priors.size();
    summary.navigation_without_image = navigation.records.size() - matched_records;
    if (navigation.origin_lat_deg) {
      database.WriteWorldOrigin(GeodeticOrigin{*navigation.origin_lat_deg, *navigation.origin_lon_deg});
    } else {
      database.WriteWorldOrigin(std::nullopt);
    }
    WriteFileAtomically(workspace.PriorsCsv(), PriorsCsv(priors));
    transaction.Commit();
  }

  if (!summary.images_without_prior.empty()) {
    spdlog::warn("{} of {} images have no navigation and are kept without a prior (first: {})",
                 summary.images_without_prior.size(), summary.num_images, summary.images_without_prior.front());
  }
  if (summary.navigation_without_image > 0) {
    spdlog::warn("{}: {} navigation records name no image of the workspace", workspace.Navigation().string(),
                 summary.navigation_without_image);
  }
  return summary;
}

}  // namespace uwsfm
