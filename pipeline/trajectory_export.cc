#include "pipeline/trajectory_export.h"

#include <sstream>

#include <nlohmann/json.hpp>
#include <spdlog/fmt/fmt.h>

#include "core/natural_order.h"
#include "io/atomic_file.h"
#include "io/geo_frame.h"
#include "io/navigation.h"

namespace uwsfm {
namespace {

struct TrajectoryRow {
  std::string image;
  Rigid3d world_from_body;
  Eigen::Vector3d camera_centre;
  const char* source;  // vision or pose_graph
};

}  // namespace

void ExportTrajectory(const Reconstruction& model, const std::map<std::string, Rigid3d>& interpolated,
                      const Rigid3d& body_from_camera, const std::optional<GeodeticOrigin>& origin,
                      const std::filesystem::path& directory) {
  std::vector<TrajectoryRow> rows;
  const auto add = [&](const std::string& name, const Rigid3d& cam_from_world, const char* source) {
    rows.push_back({name, (body_from_camera * cam_from_world).Inverse(), cam_from_world.InverseTranslation(), source});
  };
  for (const auto& [image_id, image] : model.Images()) {
    if (image.registered) add(image.name, image.cam_from_world, "vision");
  }
  for (const auto& [name, cam_from_world] : interpolated) add(name, cam_from_world, "pose_graph");
  std::sort(rows.begin(), rows.end(), [](const TrajectoryRow& a, const TrajectoryRow& b) {
    return NaturalLess(a.image, b.image);
  });

  std::optional<GeoFrame> frame;
  if (origin) frame.emplace(*origin);
  std::ostringstream csv;
  csv << (frame ? "image,lat,lon,depth,yaw,pitch,roll,camera_lat,camera_lon,camera_depth,source\n"
                : "image,x,y,z,yaw,pitch,roll,camera_x,camera_y,camera_z,source\n");
  nlohmann::json features = nlohmann::json::array();
  for (const TrajectoryRow& row : rows) {
    const Eigen::Vector3d ypr = YawPitchRollFromWorldFromBody(row.world_from_body.rotation.toRotationMatrix());
    const Eigen::Vector3d& position = row.world_from_body.translation;
    if (frame) {
      const Eigen::Vector3d geodetic = frame->LatLonHeightFromWorld(position);
      const Eigen::Vector3d camera = frame->LatLonHeightFromWorld(row.camera_centre);
      csv << fmt::format("{},{:.9f},{:.9f},{:.4f},{:.4f},{:.4f},{:.4f},{:.9f},{:.9f},{:.4f},{}\n", row.image,
                         geodetic.x(), geodetic.y(), -geodetic.z(), ypr[0], ypr[1], ypr[2], camera.x(), camera.y(),
                         -camera.z(), row.source);
      features.push_back({{"type", "Feature"},
                          {"geometry", {{"type", "Point"}, {"coordinates", {geodetic.y(), geodetic.x(), geodetic.z()}}}},
                          {"properties",
                           {{"image", row.image},
                            {"depth", -geodetic.z()},
                            {"yaw", ypr[0]},
                            {"pitch", ypr[1]},
                            {"roll", ypr[2]},
                            {"camera", {camera.y(), camera.x(), camera.z()}},
                            {"source", row.source}}}});
    } else {
      csv << fmt::format("{},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{}\n", row.image,
                         position.x(), position.y(), position.z(), ypr[0], ypr[1], ypr[2], row.camera_centre.x(),
                         row.camera_centre.y(), row.camera_centre.z(), row.source);
    }
  }
  std::filesystem::create_directories(directory);
  WriteFileAtomically(directory / "trajectory.csv", csv.str());
  if (frame) {
    const nlohmann::json geojson = {{"type", "FeatureCollection"}, {"features", features}};
    WriteFileAtomically(directory / "trajectory.geojson", geojson.dump(1) + "\n");
  }
}

}  // namespace uwsfm
