#pragma once

// The navigation's drift (navigation_drift.h) in a Ceres problem: the drift at an image taken
// out of its prior, and the process's own terms over its knots. The bundle adjustments
// (mapper/bundle_adjustment.cc) and the pose graph (pose_graph.cc) share them.

#include <ceres/ceres.h>

#include <algorithm>
#include <map>
#include <utility>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/angles.h"
#include "core/pose_prior.h"
#include "core/rigid3.h"
#include "core/types.h"
#include "pgo/navigation_drift.h"

namespace uwsfm {

// The navigation's drift at an image (navigation_drift.h): interpolated between two knots
// (east, north), b = (1 - w) a + w b, plus dead reckoning's own error since the
// segment began, (k I + psi J) d with d the navigation's displacement since then, k the DVL's
// scale error and psi its heading bias (J turns by 90 degrees). The prior's centre without it
// is c' - b, so its translation t' = -R' c' becomes t' + R' [b; 0].
template <typename T>
Eigen::Matrix<T, 3, 1> WithoutDrift(const Eigen::Quaternion<T>& q_prior, const Eigen::Matrix<T, 3, 1>& t_prior,
                                    const T* knot_a, const T* knot_b, const T* dead_reckoning,
                                    const DriftKnots::Place& place) {
  const double w = place.weight;
  const Eigen::Vector2d& d = place.displacement;
  const T& k = dead_reckoning[0];
  const T& psi = dead_reckoning[1];
  const Eigen::Matrix<T, 3, 1> drift(T(1 - w) * knot_a[0] + T(w) * knot_b[0] + k * d.x() - psi * d.y(),
                                     T(1 - w) * knot_a[1] + T(w) * knot_b[1] + k * d.y() + psi * d.x(), T(0));
  return t_prior + q_prior * drift;
}

// A prior's rotation, and its translation less the drift at the image (WithoutDrift).
template <typename T>
std::pair<Eigen::Quaternion<T>, Eigen::Matrix<T, 3, 1>> PriorWithoutDrift(const Rigid3d& prior, const T* knot_a,
                                                                          const T* knot_b, const T* dead_reckoning,
                                                                          const DriftKnots::Place& place) {
  const Eigen::Quaternion<T> q_prior = prior.rotation.cast<T>();
  return {q_prior, WithoutDrift<T>(q_prior, prior.translation.cast<T>(), knot_a, knot_b, dead_reckoning, place)};
}

// The dead reckoning's scale error and heading bias against what a DVL and compass are good to:
// (k / k_std, psi / psi_std).
class DeadReckoningPriorCost {
 public:
  DeadReckoningPriorCost(double scale_std, double heading_std_rad) : scale_std_(scale_std), heading_std_(heading_std_rad) {}

  static ceres::CostFunction* Create(double scale_std, double heading_std_rad) {
    return new ceres::AutoDiffCostFunction<DeadReckoningPriorCost, 2, 2>(new DeadReckoningPriorCost(scale_std, heading_std_rad));
  }

  template <typename T>
  bool operator()(const T* dead_reckoning, T* residuals) const {
    residuals[0] = dead_reckoning[0] / T(scale_std_);
    residuals[1] = dead_reckoning[1] / T(heading_std_);
    return true;
  }

 private:
  const double scale_std_, heading_std_;
};

// One step of the drift's first-order Gauss-Markov process between consecutive knots:
// (b_to - phi b_from) / std, with phi = exp(-spacing / L) (1 for a random walk).
class DriftStepCost {
 public:
  DriftStepCost(double phi, double std_m) : phi_(phi), std_m_(std_m) {}

  static ceres::CostFunction* Create(double phi, double std_m) {
    return new ceres::AutoDiffCostFunction<DriftStepCost, 2, 2, 2>(new DriftStepCost(phi, std_m));
  }

  template <typename T>
  bool operator()(const T* from, const T* to, T* residuals) const {
    for (int k = 0; k < 2; ++k) residuals[k] = (to[k] - T(phi_) * from[k]) / T(std_m_);
    return true;
  }

 private:
  const double phi_, std_m_;
};

// Where the drift starts (the launch, or a fix that resets it): b / std.
class DriftStartCost {
 public:
  explicit DriftStartCost(double std_m) : std_m_(std_m) {}

  static ceres::CostFunction* Create(double std_m) {
    return new ceres::AutoDiffCostFunction<DriftStartCost, 2, 2>(new DriftStartCost(std_m));
  }

  template <typename T>
  bool operator()(const T* knot, T* residuals) const {
    for (int k = 0; k < 2; ++k) residuals[k] = knot[k] / T(std_m_);
    return true;
  }

 private:
  const double std_m_;
};

// The drift process's own terms over `values`, knot k at values + 2 k and dead reckoning's
// (k, psi) after the last knot: a step between each two consecutive knots, a start at the launch
// and at each fix (the navigation's horizontal std there), and dead reckoning against what a DVL
// and compass are good to. Every 1 / std is multiplied by `scale` (the pose graph weighs them as
// its priors; the bundle adjustments pass 1 and weigh them through the losses). `add(cost, loss,
// blocks...)` adds a residual block, so that a caller that keeps its costs can keep these.
template <typename AddResidual>
void AddDriftProcessTerms(const DriftParameters& parameters, const DriftKnots& knots,
                          const std::map<image_t, PosePrior>& priors, const NavigationErrorModel& model, double scale,
                          double* values, ceres::LossFunction* step_loss, ceres::LossFunction* prior_loss,
                          AddResidual&& add) {
  const auto knot = [values](int k) { return values + 2 * k; };
  for (const DriftKnots::Step& step : knots.Steps()) {
    const auto [phi, std_m] = DriftStep(parameters, step.length_m);
    add(DriftStepCost::Create(phi, std_m / scale), step_loss, knot(step.from), knot(step.from + 1));
  }
  for (const DriftKnots::Start& start : knots.Starts()) {
    const double std_m = std::max(HorizontalStd(priors.at(start.image_id)), 1e-3);
    add(DriftStartCost::Create(std_m / scale), prior_loss, knot(start.knot));
  }
  add(DeadReckoningPriorCost::Create(model.dvl_scale_std / scale, model.dvl_heading_std_deg * kDegToRad / scale),
      prior_loss, knot(knots.size()));
}

}  // namespace uwsfm
