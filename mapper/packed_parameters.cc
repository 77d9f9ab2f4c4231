#include "mapper/packed_parameters.h"

#include <algorithm>

namespace uwsfm {

PackedParameters::PackedParameters(const Reconstruction& reconstruction, const std::vector<image_t>& images,
                                   const std::vector<point3D_t>& points, const std::vector<camera_t>& cameras,
                                   const RigExtrinsic* rig, std::size_t extra) {
  for (const image_t image_id : images) origin_ += reconstruction.GetImage(image_id).CentreInWorld();
  if (!images.empty()) origin_ /= static_cast<double>(images.size());
  points_.reserve(3 * points.size());
  for (const point3D_t point3D_id : points) {
    point_index_[point3D_id] = point_index_.size();
    const Eigen::Vector3d xyz = reconstruction.GetPoint3D(point3D_id).xyz - origin_;
    points_.insert(points_.end(), xyz.data(), xyz.data() + 3);
  }
  const auto append = [&](const double* values, std::size_t count) {
    const std::size_t offset = others_.size();
    others_.insert(others_.end(), values, values + count);
    return offset;
  };
  for (const image_t image_id : images) {
    const Rigid3d pose = InPackedFrame(reconstruction.GetImage(image_id).cam_from_world);
    pose_offset_[image_id] = append(pose.rotation.coeffs().data(), 4);
    append(pose.translation.data(), 3);
  }
  for (const camera_t camera_id : cameras) {
    const std::vector<double>& params = reconstruction.GetCamera(camera_id).params;
    camera_offset_[camera_id] = append(params.data(), params.size());
  }
  if (rig) {
    rig_offset_ = append(rig->refined.rotation.coeffs().data(), 4);
    append(rig->refined.translation.data(), 3);
  }
  extra_offset_ = others_.size();
  others_.resize(others_.size() + extra, 0.0);
  packed_others_ = others_;
}

// x_model = x_packed + origin: cam_from_packed = cam_from_world * translation(origin).
Rigid3d PackedParameters::InPackedFrame(const Rigid3d& cam_from_world) const {
  return Rigid3d(cam_from_world.rotation, cam_from_world.translation + cam_from_world.rotation * origin_);
}

void PackedParameters::CopyBack(Reconstruction* reconstruction, RigExtrinsic* rig) const {
  for (const auto& [point3D_id, index] : point_index_) {
    reconstruction->GetPoint3D(point3D_id).xyz = Eigen::Map<const Eigen::Vector3d>(&points_[3 * index]) + origin_;
  }
  for (const auto& [image_id, offset] : pose_offset_) {
    if (std::equal(&others_[offset], &others_[offset] + 7, &packed_others_[offset])) continue;
    Rigid3d& pose = reconstruction->GetImage(image_id).cam_from_world;
    pose.rotation.coeffs() = Eigen::Map<const Eigen::Vector4d>(&others_[offset]);
    pose.rotation.normalize();
    pose.translation = Eigen::Map<const Eigen::Vector3d>(&others_[offset + 4]) - pose.rotation * origin_;
  }
  for (const auto& [camera_id, offset] : camera_offset_) {
    Camera& camera = const_cast<Camera&>(reconstruction->GetCamera(camera_id));
    std::copy(&others_[offset], &others_[offset] + camera.params.size(), camera.params.begin());
  }
  if (rig) {
    rig->refined.rotation.coeffs() = Eigen::Map<const Eigen::Vector4d>(&others_[rig_offset_]);
    rig->refined.rotation.normalize();
    rig->refined.translation = Eigen::Map<const Eigen::Vector3d>(&others_[rig_offset_ + 4]);
  }
}

}  // namespace uwsfm
