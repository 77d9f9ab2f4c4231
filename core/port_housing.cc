#include "core/port_housing.h"

#include <algorithm>

#include <Eigen/Geometry>
#include <Eigen/LU>

namespace uwsfm {
namespace {

constexpr int kMaxNewtonIterations = 30;
constexpr double kMissTolerance = 1e-13;  // times max(1 m, the point's distance)
constexpr double kJacobianStep = 1e-6;    // in (u, v), the tangent of an angle

bool IsFiniteNonNegative(double value) { return std::isfinite(value) && value >= 0; }

// A unit direction orthogonal to `axis` (unit).
Eigen::Vector3d AnyOrthogonal(const Eigen::Vector3d& axis) {
  const Eigen::Vector3d helper = std::abs(axis.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return axis.cross(helper).normalized();
}

double TangentOfSine(double sine) { return sine / std::sqrt(1 - sine * sine); }

// A flat port bends a ray only within the plane of the normal and the point, so there the air
// direction is one angle: its sine s solves radial_offset(s) = the point's distance from the
// axis, an increasing function, found by bisection.
std::optional<Eigen::Vector3d> FlatPortDirection(const double* params, const RefractiveIndices& indices,
                                                 const Eigen::Vector3d& point) {
  const Eigen::Vector3d normal = Eigen::Vector3d(params[0], params[1], params[2]).normalized();
  const double distance = params[3], thickness = params[4];
  const double along = normal.dot(point);
  const double water_depth = along - distance - thickness;
  if (!(water_depth > 0)) return std::nullopt;
  const Eigen::Vector3d radial = point - along * normal;
  const double offset = radial.norm();
  if (offset <= 1e-15 * point.norm()) return normal;
  const auto radial_offset = [&](double sine) {
    return distance * TangentOfSine(sine) + thickness * TangentOfSine(sine * indices.air / indices.glass) +
           water_depth * TangentOfSine(sine * indices.air / indices.water);
  };
  double low = 0, high = std::nextafter(1.0, 0.0);
  if (radial_offset(high) < offset) return std::nullopt;
  for (int i = 0; i < 64 && low < high; ++i) {
    const double middle = 0.5 * (low + high);
    (radial_offset(middle) < offset ? low : high) = middle;
  }
  const double sine = 0.5 * (low + high);
  return std::sqrt(1 - sine * sine) * normal + sine * (radial / offset);
}

bool MissJacobian(PortType type, const double* params, const RefractiveIndices& indices, const Eigen::Vector3d& point,
                  const PortProjectionSolution& frame, const Eigen::Vector2d& uv, Eigen::Matrix2d* jacobian) {
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d plus = uv, minus = uv;
    plus[k] += kJacobianStep;
    minus[k] -= kJacobianStep;
    double miss_plus[2], miss_minus[2];
    if (!PortProjectionMiss(type, params, indices, point, frame, plus.x(), plus.y(), miss_plus) ||
        !PortProjectionMiss(type, params, indices, point, frame, minus.x(), minus.y(), miss_minus)) {
      return false;
    }
    jacobian->col(k) = (Eigen::Vector2d(miss_plus[0], miss_plus[1]) - Eigen::Vector2d(miss_minus[0], miss_minus[1])) /
                       (2 * kJacobianStep);
  }
  return std::abs(jacobian->determinant()) > 1e-300;
}

}  // namespace

std::string_view PortTypeName(PortType type) {
  switch (type) {
    case PortType::kFlat: return "FLAT_PORT";
    case PortType::kDome: return "DOME_PORT";
    case PortType::kNone: break;
  }
  return "NONE";
}

std::optional<PortType> PortTypeFromName(std::string_view name) {
  for (const PortType type : {PortType::kNone, PortType::kFlat, PortType::kDome}) {
    if (name == PortTypeName(type)) return type;
  }
  return std::nullopt;
}

std::array<double, kPortNumParams> PortHousing::Params() const {
  const Eigen::Vector3d& vector = type == PortType::kDome ? dome_centre : interface_normal;
  const double size = type == PortType::kDome ? dome_radius : interface_distance;
  return {vector.x(), vector.y(), vector.z(), size, glass_thickness};
}

void PortHousing::SetParams(const double* params) {
  Eigen::Vector3d& vector = type == PortType::kDome ? dome_centre : interface_normal;
  double& size = type == PortType::kDome ? dome_radius : interface_distance;
  vector = Eigen::Vector3d(params[0], params[1], params[2]);
  size = params[3];
  glass_thickness = params[4];
}

std::optional<PortHousing> PortHousingFromStored(std::string_view type_name, const double* params,
                                                 const RefractiveIndices& indices, std::string* error) {
  const std::optional<PortType> type = PortTypeFromName(type_name);
  if (!type) {
    *error = "unknown port '" + std::string(type_name) + "' (known: FLAT_PORT, DOME_PORT)";
    return std::nullopt;
  }
  PortHousing housing;
  housing.type = *type;
  housing.SetParams(params);
  housing.indices = indices;
  *error = housing.ParamsError();
  if (!error->empty()) return std::nullopt;
  return housing;
}

std::string PortHousing::ParamsError() const {
  if (type == PortType::kNone) return "";
  for (const auto& [name, index] : {std::pair{"n_air", indices.air}, std::pair{"n_glass", indices.glass},
                                    std::pair{"n_water", indices.water}}) {
    if (!(std::isfinite(index) && index >= 1)) return std::string(name) + " must be a refractive index >= 1";
  }
  if (!IsFiniteNonNegative(glass_thickness)) return "glass_thickness must be >= 0 m";
  if (type == PortType::kFlat) {
    if (!interface_normal.allFinite() || std::abs(interface_normal.norm() - 1) > 1e-6) {
      return "interface_normal must be a unit vector";
    }
    if (!(interface_normal.z() > 0)) return "interface_normal must point along the optical axis (z > 0)";
    if (!IsFiniteNonNegative(interface_distance)) return "interface_distance must be >= 0 m";
    return "";
  }
  if (!dome_centre.allFinite()) return "dome_centre must be finite";
  if (!(std::isfinite(dome_radius) && dome_radius > 0)) return "dome_radius must be > 0 m";
  if (!(dome_centre.norm() < dome_radius)) return "dome_centre must lie within dome_radius of the camera centre";
  return "";
}

std::optional<Ray3d> WaterRayOfAirDirection(const PortHousing& housing, const Eigen::Vector3d& air_direction) {
  const std::array<double, kPortNumParams> params = housing.Params();
  Ray3d ray;
  if (!TraceThroughPort(housing.type, params.data(), housing.indices, air_direction.normalized().eval(), &ray.origin,
                        &ray.direction)) {
    return std::nullopt;
  }
  return ray;
}

std::optional<Eigen::Vector3d> AirDirectionToPoint(const PortHousing& housing, const Eigen::Vector3d& point) {
  const std::array<double, kPortNumParams> params = housing.Params();
  Eigen::Vector3d direction;
  if (!AirDirectionThroughPort(housing.type, params.data(), housing.indices, point, &direction)) return std::nullopt;
  return direction;
}

bool SolvePortProjection(PortType type, const double* params, const RefractiveIndices& indices,
                         const Eigen::Vector3d& point, PortProjectionSolution* solution) {
  if (!point.allFinite() || !(point.norm() > 0)) return false;
  // The start: the flat port's exact in-plane solution, or the direction to the point (exact
  // for a centred dome, whose rays all meet its surfaces at right angles).
  if (type == PortType::kFlat) {
    const std::optional<Eigen::Vector3d> start = FlatPortDirection(params, indices, point);
    if (!start) return false;
    solution->base = *start;
  } else {
    solution->base = point.normalized();
  }
  solution->axis_u = AnyOrthogonal(solution->base);
  solution->axis_v = solution->base.cross(solution->axis_u);
  // Newton in (u, v), halving a step that does not reduce the miss.
  const double tolerance = kMissTolerance * std::max(1.0, point.norm());
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
  double miss[2];
  if (!PortProjectionMiss(type, params, indices, point, *solution, uv.x(), uv.y(), miss)) return false;
  double miss_norm = std::hypot(miss[0], miss[1]);
  Eigen::Matrix2d jacobian;
  const auto accept = [&] {
    solution->uv = uv;
    solution->miss_jacobian_inverse = jacobian.inverse();
    return true;
  };
  for (int iteration = 0; iteration < kMaxNewtonIterations; ++iteration) {
    if (!MissJacobian(type, params, indices, point, *solution, uv, &jacobian)) return false;
    if (miss_norm <= tolerance) return accept();
    Eigen::Vector2d step = -jacobian.inverse() * Eigen::Vector2d(miss[0], miss[1]);
    for (int halving = 0;; ++halving) {
      // At a round-off floor above the tolerance: accept what is still far below a micrometre.
      if (halving == 20) return !(miss_norm > 1e3 * tolerance) && accept();
      const Eigen::Vector2d candidate = uv + step;
      double candidate_miss[2];
      if (PortProjectionMiss(type, params, indices, point, *solution, candidate.x(), candidate.y(), candidate_miss) &&
          std::hypot(candidate_miss[0], candidate_miss[1]) < miss_norm) {
        uv = candidate;
        std::copy(candidate_miss, candidate_miss + 2, miss);
        miss_norm = std::hypot(miss[0], miss[1]);
        break;
      }
      step *= 0.5;
    }
  }
  return false;
}

}  // namespace uwsfm
