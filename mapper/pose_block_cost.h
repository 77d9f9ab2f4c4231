#pragma once

#include <cstdint>
#include <memory>

#include <ceres/ceres.h>

namespace uwsfm {

// A cost function whose (rotation, translation) parameter-block pairs (4 and 3 values, adjacent
// in memory as PackedParameters lays a pose out) Ceres sees as one pose block of 7 values. A
// bundle adjustment's reduced camera system then holds one 6x6 cell per pair of images seeing a
// point, where separate blocks made four, and with every camera block of one size Ceres' Schur
// eliminator runs its fixed-size kernels: the terms stay written on the two halves.
class PoseBlockCost final : public ceres::CostFunction {
 public:
  // Bit k of `joined`: the inner blocks k and k + 1 (of sizes 4 and 3) are one pose.
  PoseBlockCost(std::unique_ptr<ceres::CostFunction> inner, std::uint32_t joined);

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  bool Joined(std::size_t k) const;

  std::unique_ptr<ceres::CostFunction> inner_;
  std::uint32_t joined_;
};

// An autodiff functor written on a pose's two halves, taking the pose as one block: the
// reprojection terms, one per observation, take this form rather than PoseBlockCost's, which
// would add a second object to each.
template <typename Functor>
struct OnPoseBlock {
  Functor functor;

  template <typename T, typename... Rest>
  bool operator()(const T* pose, Rest... rest) const {
    return functor(pose, pose + 4, rest...);
  }
};

// A pose's two blocks as one argument of a term: the address of its rotation, its translation
// after it.
struct PoseBlock {
  double* values;
};

// The manifold of a pose block: the unit quaternion (Eigen's x, y, z, w), then the translation.
ceres::Manifold* PoseManifold();
// The same with one translation coordinate held (COLMAP's gauge of the scale).
ceres::Manifold* PoseManifoldHoldingTranslation(int coordinate);

}  // namespace uwsfm
