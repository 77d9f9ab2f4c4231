#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "core/rigid3.h"
#include "core/sim3.h"

namespace uwsfm {

// Least-squares alignment of corresponding points (Umeyama 1991): dst ~ dst_from_src * src.
// nullopt for fewer than three points or a degenerate (collinear) configuration.
std::optional<Sim3d> EstimateSim3d(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst);
// The same without scale: for metric models, whose scale must not be corrected away.
std::optional<Rigid3d> EstimateRigid3d(const std::vector<Eigen::Vector3d>& src,
                                       const std::vector<Eigen::Vector3d>& dst);

// Root mean square of ||dst_i - dst_from_src * src_i||.
double AlignmentRmse(const Sim3d& dst_from_src, const std::vector<Eigen::Vector3d>& src,
                     const std::vector<Eigen::Vector3d>& dst);

}  // namespace uwsfm
