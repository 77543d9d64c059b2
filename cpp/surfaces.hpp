// The closed-form surfaces of hic.model.surfaces (Plane, Sphere, Cylinder):
// the signed distance δ, the unit normal n̂ of Eq. (2) and its rate, one
// implementation for the control step (step.cpp) and the plant (plant.cpp).
#pragma once

namespace hic::surfaces {

// Surface::kind.
inline constexpr int NONE = 0;
inline constexpr int PLANE = 1;
inline constexpr int SPHERE = 2;
inline constexpr int CYLINDER = 3;

// Below this distance to a sphere's centre or a cylinder's axis the normal is
// undefined (hic.model.surfaces._GRADIENT_EPS).
inline constexpr double GRADIENT_EPS = 1e-12;

struct Surface {
  int kind = NONE;
  // Plane: a of φ = a·x + b; sphere: the centre; cylinder: a point of the axis.
  double vector[3] = {0.0, 0.0, 0.0};
  // Plane: b.
  double offset = 0.0;
  // Plane: ‖a‖ (Plane.gradient_norm).
  double gradient_norm = 1.0;
  // Plane: a/‖a‖ (Plane.unit_normal); cylinder: the unit axis.
  double axis[3] = {0.0, 0.0, 0.0};
  // Sphere and cylinder: the radius [m].
  double radius = 0.0;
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
