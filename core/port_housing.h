#pragma once

// A camera's port housing (DESIGN.md "Conventions"): the glass between the camera's air and the
// water. Behind a flat port, or a dome whose centre is off the lens' entrance pupil, the camera
// is no longer central: a pixel sees along a ray that starts on the outer glass surface and
// runs in water in a direction Snell's law bends at both surfaces. Everything is in the camera
// frame C (x right, y down, z along the optical axis), in metres.
//
// The geometry is templated on the scalar so that Ceres can differentiate the projection through
// the housing (and refine the housing) automatically; the refractive indices are constants.

#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

#include <Eigen/Core>

namespace uwsfm {

enum class PortType : int { kNone = 0, kFlat = 1, kDome = 2 };

std::string_view PortTypeName(PortType type);  // "NONE", "FLAT_PORT", "DOME_PORT"
std::optional<PortType> PortTypeFromName(std::string_view name);

struct RefractiveIndices {
  double air = 1.0;
  double glass = 1.49;    // acrylic / borosilicate glass
  double water = 1.334;   // sea water at about 15 degrees C
};

// The housing's geometric parameters in the order the templated functions take them:
//   flat port: interface normal (x, y, z; unit, pointing into the water), interface distance
//              (camera centre to the inner glass surface along the normal), glass thickness;
//   dome port: dome centre (x, y, z; its offset from the camera centre), inner radius, glass
//              thickness.
inline constexpr int kPortNumParams = 5;

struct PortHousing {
  PortType type = PortType::kNone;
  Eigen::Vector3d interface_normal = Eigen::Vector3d::UnitZ();  // flat port
  double interface_distance = 0.0;                               // flat port, m
  Eigen::Vector3d dome_centre = Eigen::Vector3d::Zero();        // dome port, m
  double dome_radius = 0.0;                                      // dome port, inner surface, m
  double glass_thickness = 0.0;                                  // m
  RefractiveIndices indices;

  bool IsRefractive() const { return type != PortType::kNone; }
  std::array<double, kPortNumParams> Params() const;
  void SetParams(const double* params);
  // Empty when the housing is physically meaningful (a unit normal facing the camera's view, the
  // camera inside the dome, positive sizes, indices >= 1), else what is wrong.
  std::string ParamsError() const;
};

// A housing from its stored form (database row, model file): the type's name, the parameters in
// Params()' order, the indices. nullopt, and the reason in `error`, for an unknown name or
// parameters ParamsError refuses.
std::optional<PortHousing> PortHousingFromStored(std::string_view type_name, const double* params,
                                                 const RefractiveIndices& indices, std::string* error);

struct Ray3d {
  Eigen::Vector3d origin;     // on the outer glass surface (the camera centre without a housing)
  Eigen::Vector3d direction;  // unit, in water
};

// The ray in water of a direction in the camera's air (from the camera centre, any length);
// nullopt where it misses the port or is totally reflected. Without a housing: the direction.
std::optional<Ray3d> WaterRayOfAirDirection(const PortHousing& housing, const Eigen::Vector3d& air_direction);

// The unit direction in the camera's air whose ray in water passes through the point (camera
// frame); nullopt where no ray does (the point inside or behind the port).
std::optional<Eigen::Vector3d> AirDirectionToPoint(const PortHousing& housing, const Eigen::Vector3d& point);

namespace port_internal {

template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;

template <typename T>
double ScalarPart(const T& value) {
  if constexpr (std::is_floating_point_v<T>) {
    return value;
  } else {
    return value.a;  // ceres::Jet
  }
}

// Snell's law in vector form. `normal` is the surface's unit normal on the side the ray goes to
// (normal . direction > 0), eta = n_from / n_to. False for total internal reflection.
template <typename T>
bool Refract(const Vec3<T>& direction, const Vec3<T>& normal, double eta, Vec3<T>* refracted) {
  using std::sqrt;
  const T cos_in = normal.dot(direction);
  const T cos_out_squared = T(1) - T(eta * eta) * (T(1) - cos_in * cos_in);
  if (!(cos_out_squared > T(0))) return false;
  *refracted = T(eta) * direction + (sqrt(cos_out_squared) - T(eta) * cos_in) * normal;
  return true;
}

// The far intersection of the ray origin + s direction (unit) with a sphere that contains the
// origin: the s > 0 root of |origin + s direction - centre| = radius.
template <typename T>
bool ExitSphere(const Vec3<T>& origin, const Vec3<T>& direction, const Vec3<T>& centre, const T& radius, T* s) {
  using std::sqrt;
  const Vec3<T> offset = origin - centre;
  const T half_b = direction.dot(offset);
  const T discriminant = half_b * half_b - offset.squaredNorm() + radius * radius;
  if (!(discriminant > T(0))) return false;
  *s = -half_b + sqrt(discriminant);
  return *s > T(0);
}

}  // namespace port_internal

// The ray in water of a unit air direction, through a port with parameters `params` (layout
// above). False where the ray misses the port or is totally reflected.
template <typename T>
bool TraceThroughPort(PortType type, const T* params, const RefractiveIndices& indices,
                      const port_internal::Vec3<T>& air_direction, port_internal::Vec3<T>* origin,
                      port_internal::Vec3<T>* water_direction) {
  using port_internal::Refract;
  using port_internal::Vec3;
  const T& thickness = params[4];
  Vec3<T> glass_direction;
  if (type == PortType::kFlat) {
    const Vec3<T> normal = Vec3<T>(params[0], params[1], params[2]).normalized();
    const T cos_air = normal.dot(air_direction);
    if (!(cos_air > T(0))) return false;
    const Vec3<T> inner = air_direction * (params[3] / cos_air);
    if (!Refract(air_direction, normal, indices.air / indices.glass, &glass_direction)) return false;
    *origin = inner + glass_direction * (thickness / normal.dot(glass_direction));
    return Refract(glass_direction, normal, indices.glass / indices.water, water_direction);
  }
  if (type == PortType::kDome) {
    const Vec3<T> centre(params[0], params[1], params[2]);
    const T& radius = params[3];
    T s;
    if (!port_internal::ExitSphere(Vec3<T>::Zero().eval(), air_direction, centre, radius, &s)) return false;
    const Vec3<T> inner = air_direction * s;
    if (!Refract(air_direction, ((inner - centre) / radius).eval(), indices.air / indices.glass, &glass_direction)) {
      return false;
    }
    const T outer_radius = radius + thickness;
    if (!port_internal::ExitSphere(inner, glass_direction, centre, outer_radius, &s)) return false;
    *origin = inner + glass_direction * s;
    return Refract(glass_direction, ((*origin - centre) / outer_radius).eval(), indices.glass / indices.water,
                   water_direction);
  }
  *origin = Vec3<T>::Zero();
  *water_direction = air_direction;
  return true;
}

// Where the projection through a port is solved in double: the air direction, and the
// linearization that carries derivatives through it (below).
struct PortProjectionSolution {
  Eigen::Vector3d base;           // the air direction is normalize(base + u axis_u + v axis_v)
  Eigen::Vector3d axis_u, axis_v;
  Eigen::Vector2d uv;              // the solution
  Eigen::Matrix2d miss_jacobian_inverse;  // of the miss (below) in (u, v) at the solution
};

// Solves for the air direction through the point in double; false where there is none.
bool SolvePortProjection(PortType type, const double* params, const RefractiveIndices& indices,
                         const Eigen::Vector3d& point, PortProjectionSolution* solution);

// The miss of the ray traced along normalize(base + u axis_u + v axis_v): the point's offset
// from the water ray, perpendicular to it, along axis_u and axis_v. Zero at the solution.
template <typename T>
bool PortProjectionMiss(PortType type, const T* params, const RefractiveIndices& indices,
                        const port_internal::Vec3<T>& point, const PortProjectionSolution& frame, const T& u,
                        const T& v, T* miss) {
  using port_internal::Vec3;
  const Vec3<T> air_direction =
      (frame.base.cast<T>() + u * frame.axis_u.cast<T>() + v * frame.axis_v.cast<T>()).normalized();
  Vec3<T> origin, water_direction;
  if (!TraceThroughPort(type, params, indices, air_direction, &origin, &water_direction)) return false;
  const Vec3<T> offset = point - origin;
  const T along = offset.dot(water_direction);
  if (!(along > T(0))) return false;  // the point is behind the port
  const Vec3<T> across = offset - along * water_direction;
  miss[0] = across.dot(frame.axis_u.cast<T>());
  miss[1] = across.dot(frame.axis_v.cast<T>());
  return true;
}

// The unit air direction whose ray in water passes through the point, differentiable in the
// point and the port's parameters: the root is found in double, then one Newton step in T from
// it carries the implicit function's derivatives (its value stays the root's).
template <typename T>
bool AirDirectionThroughPort(PortType type, const T* params, const RefractiveIndices& indices,
                             const port_internal::Vec3<T>& point, port_internal::Vec3<T>* air_direction) {
  using port_internal::ScalarPart;
  using port_internal::Vec3;
  if (type == PortType::kNone) {
    *air_direction = point.normalized();
    return true;
  }
  double params_value[kPortNumParams];
  for (int i = 0; i < kPortNumParams; ++i) params_value[i] = ScalarPart(params[i]);
  const Eigen::Vector3d point_value(ScalarPart(point[0]), ScalarPart(point[1]), ScalarPart(point[2]));
  PortProjectionSolution solution;
  if (!SolvePortProjection(type, params_value, indices, point_value, &solution)) return false;
  T miss[2];
  if (!PortProjectionMiss(type, params, indices, point, solution, T(solution.uv.x()), T(solution.uv.y()), miss)) {
    return false;
  }
  const Eigen::Matrix2d& inverse = solution.miss_jacobian_inverse;
  const T u = T(solution.uv.x()) - (T(inverse(0, 0)) * miss[0] + T(inverse(0, 1)) * miss[1]);
  const T v = T(solution.uv.y()) - (T(inverse(1, 0)) * miss[0] + T(inverse(1, 1)) * miss[1]);
  *air_direction =
      (solution.base.cast<T>() + u * solution.axis_u.cast<T>() + v * solution.axis_v.cast<T>()).normalized();
  return true;
}

}  // namespace uwsfm
