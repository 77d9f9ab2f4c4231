#include "geometry/alignment.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>
#include <Eigen/SVD>

namespace uwsfm {
namespace {

std::optional<Eigen::Matrix4d> Umeyama(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                                       bool with_scale) {
  if (src.size() != dst.size()) throw std::invalid_argument("alignment needs as many source as target points");
  if (src.size() < 3) return std::nullopt;
  Eigen::Matrix3Xd src_matrix(3, src.size()), dst_matrix(3, dst.size());
  for (std::size_t i = 0; i < src.size(); ++i) {
    src_matrix.col(i) = src[i];
    dst_matrix.col(i) = dst[i];
  }
  // Collinear points leave the rotation about their line undetermined.
  const Eigen::Matrix3Xd centred = src_matrix.colwise() - src_matrix.rowwise().mean();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(centred * centred.transpose());
  if (svd.singularValues()[1] <= 1e-12 * std::max(1.0, svd.singularValues()[0])) return std::nullopt;
  const Eigen::Matrix4d transform = Eigen::umeyama(src_matrix, dst_matrix, with_scale);
  if (!transform.allFinite()) return std::nullopt;
  return transform;
}

}  // namespace

std::optional<Sim3d> EstimateSim3d(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst) {
  const auto transform = Umeyama(src, dst, true);
  if (!transform) return std::nullopt;
  return Sim3d::FromMatrix(*transform);
}

std::optional<Rigid3d> EstimateRigid3d(const std::vector<Eigen::Vector3d>& src,
                                       const std::vector<Eigen::Vector3d>& dst) {
  const auto transform = Umeyama(src, dst, false);
  if (!transform) return std::nullopt;
  return Rigid3d::FromMatrix(transform->topRows<3>());
}

double AlignmentRmse(const Sim3d& dst_from_src, const std::vector<Eigen::Vector3d>& src,
                     const std::vector<Eigen::Vector3d>& dst) {
  if (src.empty()) return 0.0;
  double sum = 0.0;
  for (std::size_t i = 0; i < src.size(); ++i) sum += (dst[i] - dst_from_src * src[i]).squaredNorm();
  return std::sqrt(sum / src.size());
}

}  // namespace uwsfm
