#pragma once

// The three terms of DESIGN.md's pose-graph cost, each a weighted d(., .) of core/pose_error.h.
// Parameter blocks: cam_from_world rotation (Eigen quaternion coefficients) and translation.

#include <ceres/ceres.h>

#include "core/pose_error.h"
#include "core/rigid3.h"
#include "pgo/drift_costs.h"

namespace uwsfm {

// The relative pose of two vertices, cam2_from_cam1 = T2 * inverse(T1), against a sub-model's.
class RelativePoseCost {
 public:
  RelativePoseCost(const Rigid3d& cam2_from_cam1, double weight) : measured_(cam2_from_cam1), weight_(weight) {}

  static ceres::CostFunction* Create(const Rigid3d& cam2_from_cam1, double weight) {
    return new ceres::AutoDiffCostFunction<RelativePoseCost, 6, 4, 3, 4, 3>(new RelativePoseCost(cam2_from_cam1, weight));
  }

  template <typename T>
  bool operator()(const T* q1, const T* t1, const T* q2, const T* t2, T* residuals) const {
    const auto [q, t] = Relative<T>(q1, t1, q2, t2);
    Eigen::Map<Eigen::Matrix<T, 6, 1>> out(residuals);
    out = T(weight_) * PoseError<T>(q, t, measured_.rotation.cast<T>(), measured_.translation.cast<T>());
    return true;
  }

  // cam2_from_cam1 of two cam_from_world poses.
  template <typename T>
  static std::pair<Eigen::Quaternion<T>, Eigen::Matrix<T, 3, 1>> Relative(const T* q1, const T* t1, const T* q2,
                                                                           const T* t2) {
    const Eigen::Map<const Eigen::Quaternion<T>> r1(q1), r2(q2);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> p1(t1), p2(t2);
    const Eigen::Quaternion<T> q = r2 * r1.conjugate();
    return {q, p2 - q * p1};
  }

 private:
  const Rigid3d measured_;
  const double weight_;
};

// A vertex against its navigation prior; a position-only prior weighs the camera centre alone.
class AbsolutePoseCost {
 public:
  AbsolutePoseCost(const Rigid3d& prior, bool with_rotation, double weight)
      : prior_(prior), with_rotation_(with_rotation), weight_(weight) {}

  static ceres::CostFunction* Create(const Rigid3d& prior, bool with_rotation, double weight) {
    return new ceres::AutoDiffCostFunction<AbsolutePoseCost, 6, 4, 3>(new AbsolutePoseCost(prior, with_rotation, weight));
  }

  template <typename T>
  bool operator()(const T* rotation, const T* translation, T* residuals) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(rotation);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(translation);
    Eigen::Map<Eigen::Matrix<T, 6, 1>> out(residuals);
    if (with_rotation_) {
      out = T(weight_) * PoseError<T>(q, t, prior_.rotation.cast<T>(), prior_.translation.cast<T>());
    } else {
      out.template head<3>().setZero();
      out.template tail<3>() = T(weight_) * (-(q.conjugate() * t) - prior_.InverseTranslation().cast<T>());
    }
    return true;
  }

 private:
  const Rigid3d prior_;
  const bool with_rotation_;
  const double weight_;
};

// AbsolutePoseCost against the prior less the navigation's drift at the vertex (WithoutDrift).
class AbsolutePoseDriftCost {
 public:
  AbsolutePoseDriftCost(const Rigid3d& prior, bool with_rotation, double weight, const DriftKnots::Place& place)
      : prior_(prior), with_rotation_(with_rotation), weight_(weight), place_(place) {}

  static ceres::CostFunction* Create(const Rigid3d& prior, bool with_rotation, double weight,
                                     const DriftKnots::Place& place) {
    return new ceres::AutoDiffCostFunction<AbsolutePoseDriftCost, 6, 4, 3, 2, 2, 2>(
        new AbsolutePoseDriftCost(prior, with_rotation, weight, place));
  }

  template <typename T>
  bool operator()(const T* rotation, const T* translation, const T* knot_a, const T* knot_b, const T* dead_reckoning,
                  T* residuals) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(rotation);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(translation);
    const auto [q_prior, t_prior] = PriorWithoutDrift<T>(prior_, knot_a, knot_b, dead_reckoning, place_);
    Eigen::Map<Eigen::Matrix<T, 6, 1>> out(residuals);
    if (with_rotation_) {
      out = T(weight_) * PoseError<T>(q, t, q_prior, t_prior);
    } else {
      out.template head<3>().setZero();
      out.template tail<3>() = T(weight_) * (q_prior.conjugate() * t_prior - q.conjugate() * t);
    }
    return true;
  }

 private:
  const Rigid3d prior_;
  const bool with_rotation_;
  const double weight_;
  const DriftKnots::Place place_;
};

// Constant velocity through a vertex: the motion into it, T_i * inverse(T_(i-1)), against the
// motion out of it, T_(i+1) * inverse(T_i).
class SmoothMotionCost {
 public:
  explicit SmoothMotionCost(double weight) : weight_(weight) {}

  static ceres::CostFunction* Create(double weight) {
    return new ceres::AutoDiffCostFunction<SmoothMotionCost, 6, 4, 3, 4, 3, 4, 3>(new SmoothMotionCost(weight));
  }

  template <typename T>
  bool operator()(const T* q0, const T* t0, const T* q1, const T* t1, const T* q2, const T* t2, T* residuals) const {
    const auto [q_in, t_in] = RelativePoseCost::Relative<T>(q0, t0, q1, t1);
    const auto [q_out, t_out] = RelativePoseCost::Relative<T>(q1, t1, q2, t2);
    Eigen::Map<Eigen::Matrix<T, 6, 1>> out(residuals);
    out = T(weight_) * PoseError<T>(q_in, t_in, q_out, t_out);
    return true;
  }

 private:
  const double weight_;
};

}  // namespace uwsfm
