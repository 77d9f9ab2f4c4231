#include "mapper/pose_block_cost.h"

#include <array>

#include <ceres/product_manifold.h>

namespace uwsfm {

namespace {

constexpr int kMaxInnerBlocks = 10;
// A pose term's residuals at most (a pose prior's 6): larger ones take the heap.
constexpr int kStackResiduals = 6;

}  // namespace

bool PoseBlockCost::Joined(std::size_t k) const { return (joined_ >> k) & 1u; }

PoseBlockCost::PoseBlockCost(std::unique_ptr<ceres::CostFunction> inner, std::uint32_t joined)
    : inner_(std::move(inner)), joined_(joined) {
  const std::vector<int32_t>& sizes = inner_->parameter_block_sizes();
  CHECK_LE(sizes.size(), kMaxInnerBlocks);
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    if (Joined(k)) {
      CHECK(k + 1 < sizes.size() && sizes[k] == 4 && sizes[k + 1] == 3) << "a pose block is a quaternion and a translation";
      mutable_parameter_block_sizes()->push_back(7);
      ++k;
    } else {
      mutable_parameter_block_sizes()->push_back(sizes[k]);
    }
  }
  set_num_residuals(inner_->num_residuals());
}

bool PoseBlockCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const int rows = num_residuals();
  std::array<const double*, kMaxInnerBlocks> inner_parameters{};
  std::array<double*, kMaxInnerBlocks> inner_jacobians{};
  // The halves' Jacobians of each pose block, interleaved into its 7 columns after.
  std::array<double, 2 * 7 * kStackResiduals> stack;
  std::vector<double> heap;
  double* scratch = stack.data();
  if (rows > kStackResiduals) {
    heap.resize(2 * 7 * static_cast<std::size_t>(rows));
    scratch = heap.data();
  }
  std::size_t k = 0;
  int pose = 0;  // pose blocks so far, of at most two with scratch
  for (std::size_t outer = 0; outer < parameter_block_sizes().size(); ++outer, ++k) {
    inner_parameters[k] = parameters[outer];
    if (!Joined(k)) {
      if (jacobians) inner_jacobians[k] = jacobians[outer];
      continue;
    }
    inner_parameters[k + 1] = parameters[outer] + 4;
    if (jacobians && jacobians[outer]) {
      CHECK_LT(pose, 2) << "more than two pose blocks in one term";
      inner_jacobians[k] = scratch + pose * 7 * rows;
      inner_jacobians[k + 1] = inner_jacobians[k] + 4 * rows;
      ++pose;
    }
    ++k;
  }
  if (!inner_->Evaluate(inner_parameters.data(), residuals, jacobians ? inner_jacobians.data() : nullptr)) return false;
  if (!jacobians) return true;
  k = 0;
  for (std::size_t outer = 0; outer < parameter_block_sizes().size(); ++outer, ++k) {
    if (!Joined(k)) continue;
    if (jacobians[outer]) {
      const double* rotation = inner_jacobians[k];
      const double* translation = inner_jacobians[k + 1];
      for (int row = 0; row < rows; ++row) {
        double* out = jacobians[outer] + 7 * row;
        for (int c = 0; c < 4; ++c) out[c] = rotation[4 * row + c];
        for (int c = 0; c < 3; ++c) out[4 + c] = translation[3 * row + c];
      }
    }
    ++k;
  }
  return true;
}

ceres::Manifold* PoseManifold() {
  return new ceres::ProductManifold<ceres::EigenQuaternionManifold, ceres::EuclideanManifold<3>>;
}

ceres::Manifold* PoseManifoldHoldingTranslation(int coordinate) {
  return new ceres::ProductManifold<ceres::EigenQuaternionManifold, ceres::SubsetManifold>(
      ceres::EigenQuaternionManifold{}, ceres::SubsetManifold(3, {coordinate}));
}

}  // namespace uwsfm
