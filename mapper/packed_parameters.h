#pragma once

#include <map>
#include <unordered_map>
#include <vector>

#include "core/reconstruction.h"
#include "mapper/bundle_adjustment.h"

namespace uwsfm {

// The parameters of one bundle adjustment, copied into two buffers in id order and copied back
// after: the points in one; every pose (rotation as Eigen's x, y, z, w, then translation), the
// cameras' parameters and the rig in the other. Ceres orders the blocks of each elimination
// group by memory address, so packing makes that order the ids' (the same in every run and
// process) and lets the Schur ordering be given rather than searched for, which is the larger
// part of a large problem's set-up.
//
// The world is packed re-centred on the images' mean centre: with the ENU origin at the sea
// surface a survey at 4,000 m lies 4,000 m from it, where a camera's rotation and translation
// move its points almost alike and Levenberg-Marquardt takes many times the iterations. Every
// term is unchanged by the shift (reprojection, DESIGN.md's pose difference T' inverse(T),
// heights above points): terms made of poses that are not parameters take them through
// InPackedFrame.
class PackedParameters {
 public:
  // `points` sorted; the images and cameras in id order; `extra` more values after them, zero
  // (the navigation's drift knots: blocks of the adjustment that no model holds).
  PackedParameters(const Reconstruction& reconstruction, const std::vector<image_t>& images,
                   const std::vector<point3D_t>& points, const std::vector<camera_t>& cameras, const RigExtrinsic* rig,
                   std::size_t extra = 0);

  // A world's cam_from_world (a prior, a held pose) in the packed, re-centred world.
  Rigid3d InPackedFrame(const Rigid3d& cam_from_world) const;

  // A pose as one block of the adjustment (pose_block_cost.h): its rotation, then its translation.
  double* Pose(image_t image_id) { return &others_[pose_offset_.at(image_id)]; }
  double* Translation(image_t image_id) { return &others_[pose_offset_.at(image_id) + 4]; }
  double* Point(point3D_t point3D_id) { return &points_[3 * point_index_.at(point3D_id)]; }
  double* Params(camera_t camera_id) { return &others_[camera_offset_.at(camera_id)]; }
  double* RigPose() { return &others_[rig_offset_]; }
  double* Extra(std::size_t index) { return &others_[extra_offset_ + index]; }
  bool IsPoint(const double* block) const {
    return !points_.empty() && block >= points_.data() && block < points_.data() + points_.size();
  }

  // The adjusted values into the model (rotations normalized) and the rig; a pose the
  // adjustment did not move (one held constant) is left as it was, to the bit.
  void CopyBack(Reconstruction* reconstruction, RigExtrinsic* rig) const;

 private:
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();  // of the packed world, in the model's
  std::vector<double> points_, others_;
  std::vector<double> packed_others_;  // others_ as packed
  std::unordered_map<point3D_t, std::size_t> point_index_;
  std::map<image_t, std::size_t> pose_offset_;
  std::map<camera_t, std::size_t> camera_offset_;
  std::size_t rig_offset_ = 0;
  std::size_t extra_offset_ = 0;
};

}  // namespace uwsfm
