#include <cstdio>
#include <memory>

#include "core/error.h"
#include "io/priors_stage.h"
#include "tools/commands.h"

namespace uwsfm::tools {

CommandRunner AddPriorsCommand(CLI::App& app, const GlobalOptions&) {
  struct Settings {
    PriorsOptions options;
    std::string workspace;
    std::vector<double> origin;
    std::vector<double> position_std{1.0, 1.0, 0.2};
    std::vector<double> attitude_std{2.0, 0.5, 0.5};
  };
  auto settings = std::make_shared<Settings>();
  app.add_option("--workspace", settings->workspace, "survey workspace (images/, nav.csv, camera.yaml, rig.yaml)")
      ->required();
  app.add_option("--origin", settings->origin, "world origin LAT,LON in degrees (default: first navigation record)")
      ->delimiter(',')
      ->expected(2);
  app.add_option("--image-times", settings->options.image_times_path,
                 "image,time list for navigation logged at its own rate (default: WS/image_times.csv)");
  app.add_flag("--from-exif", settings->options.from_exif,
               "positions from the images' EXIF GPS (lat, lon, altitude, accuracy) instead of nav.csv");
  app.add_option("--default-position-std", settings->position_std,
                 "E,N,U position std (m) where nav.csv has no std columns")
      ->delimiter(',')
      ->expected(3)
      ->capture_default_str();
  app.add_option("--default-attitude-std", settings->attitude_std,
                 "yaw,pitch,roll std (deg) where nav.csv has no std columns")
      ->delimiter(',')
      ->expected(3)
      ->capture_default_str();

  return [settings] {
    PriorsOptions& options = settings->options;
    options.workspace.root = settings->workspace;
    if (!settings->origin.empty()) {
      options.navigation.origin_lat_deg = settings->origin[0];
      options.navigation.origin_lon_deg = settings->origin[1];
    }
    options.camera_prior.default_position_std_m = Eigen::Vector3d(settings->position_std.data());
    options.camera_prior.default_attitude_std_deg = Eigen::Vector3d(settings->attitude_std.data());
    const PriorsSummary summary = RunPriors(options);

    std::printf("priors: %zu images, %zu with a prior (%zu with attitude), %zu without\n", summary.num_images,
                summary.with_prior, summary.with_attitude, summary.images_without_prior.size());
    if (summary.with_prior > 0) {
      const Eigen::Vector3d size = summary.extent_max - summary.extent_min;
      std::printf("extent: east %.2f..%.2f m, north %.2f..%.2f m, up %.2f..%.2f m (%.1f x %.1f x %.1f m)\n",
                  summary.extent_min.x(), summary.extent_max.x(), summary.extent_min.y(), summary.extent_max.y(),
                  summary.extent_min.z(), summary.extent_max.z(), size.x(), size.y(), size.z());
    }
    if (summary.origin_lat_deg) {
      std::printf("origin: lat %.8f, lon %.8f, at the sea surface (ENU)\n", *summary.origin_lat_deg,
                  *summary.origin_lon_deg);
    } else {
      std::printf("origin: the local x,y,z frame of nav.csv\n");
    }
    std::printf("wrote %s and %s\n", options.workspace.Database().c_str(), options.workspace.PriorsCsv().c_str());
    return 0;
  };
}

}  // namespace uwsfm::tools
