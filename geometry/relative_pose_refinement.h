#pragma once

// Shared by the central and the generalized relative pose: the local optimization of a RANSAC
// result with OpenGV's non-linear refinement.

#include <numeric>
#include <vector>

#include <opengv/relative_pose/RelativeAdapterBase.hpp>
#include <opengv/relative_pose/methods.hpp>
#include <opengv/types.hpp>

#include "geometry/local_optimization.h"

namespace uwsfm {

// The RANSAC model (cam1_from_cam2, OpenGV's [R t]) refined on its inliers by OpenGV's
// non-linear optimization and its inliers re-selected by the problem's own distances, for any
// relative adapter and sample-consensus problem.
template <typename Ransac>
void RefineRelativePose(opengv::relative_pose::RelativeAdapterBase& adapter, const Ransac& ransac,
                        std::size_t num_correspondences, opengv::transformation_t* cam1_from_cam2,
                        std::vector<int>* inliers) {
  std::vector<int> all(num_correspondences);
  std::iota(all.begin(), all.end(), 0);
  *cam1_from_cam2 = ransac.model_coefficients_;
  *inliers = ransac.inliers_;
  LocallyOptimize(
      cam1_from_cam2, inliers, 4,
      [&](const opengv::transformation_t& model, const std::vector<int>& indices) {
        adapter.sett12(model.col(3));
        adapter.setR12(model.leftCols<3>());
        return opengv::relative_pose::optimize_nonlinear(adapter, indices);
      },
      [&](const opengv::transformation_t& model) {
        std::vector<double> distances;
        ransac.sac_model_->getSelectedDistancesToModel(model, all, distances);
        return IndicesBelow(distances, ransac.threshold_);
      });
}

}  // namespace uwsfm
