// The closed-form surfaces of hic.model.surfaces (Plane, Sphere, Cylinder):
// the signed distance δ, the unit normal n̂ of Eq. (2) and its rate, one
// implementation for the control step (step.cpp) and the plant (plant.cpp).
#pragma once

#include "fields.hpp"

namespace hic::surfaces {

// Surface::kind.
inline constexpr int NONE = 0;
inline constexpr int PLANE = 1;
inline constexpr int SPHERE = 2;
inline constexpr int CYLINDER = 3;

// Below this distance to a sphere's centre or a cylinder's axis the normal is
// undefined (hic.model.surfaces._GRADIENT_EPS).
inline constexpr double GRADIENT_EPS = 1e-12;

// One struct for the three kinds (fields.hpp): hic.control.backends.native
// fills it by name from a Plane, Sphere or Cylinder (native_surface).
#define HIC_SURFACE_FIELDS(FIELD, ARRAY)                                                  \
  FIELD(int, kind, NONE, "SURFACE_NONE, _PLANE, _SPHERE or _CYLINDER.")                   \
  ARRAY(double, vector, 3, "Plane: a of φ = a·x + b; sphere: the centre; cylinder: a point.") \
  FIELD(double, offset, 0.0, "Plane: b.")                                                 \
  FIELD(double, gradient_norm, 1.0, "Plane: ‖a‖ (Plane.gradient_norm).")                  \
  ARRAY(double, axis, 3, "Plane: a/‖a‖ (Plane.unit_normal); cylinder: the unit axis.")    \
  FIELD(double, radius, 0.0, "Sphere and cylinder: the radius [m].")

struct Surface {
  HIC_DECLARE_FIELDS(HIC_SURFACE_FIELDS)
  // Plane: the normal does not turn (Surface.flat).
  bool flat() const { return kind == PLANE; }
};

// δ = signed distance at x (> 0 behind the surface) [m] and n̂ at x, as
// Surface.signed_distance and Surface.normal compute them. Returns false
// where n̂ is undefined (DegenerateSurface in Python), δ still written.
bool distance_and_normal(const Surface& surface, const double* x, double* distance,
                         double* normal);

// dn̂/dt at x moving at ẋ (3) [1/s], as Surface.normal_rate (zero on a
// plane). Returns false where n̂ is undefined.
bool normal_rate(const Surface& surface, const double* x, const double* velocity,
                 double* rate);

}  // namespace hic::surfaces
