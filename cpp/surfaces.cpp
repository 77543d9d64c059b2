// See surfaces.hpp.
#include "surfaces.hpp"

#include <cmath>

#include "linalg.hpp"

namespace hic::surfaces {
namespace {

// x − c (sphere) or its part across the axis (cylinder), and the same of ẋ.
void radial(const Surface& s, const double* x, double* offset) {
  if (s.kind == SPHERE) {
    for (int i = 0; i < 3; ++i) offset[i] = x[i] - s.vector[i];
    return;
  }
  double tmp[3];
  for (int i = 0; i < 3; ++i) tmp[i] = x[i] - s.vector[i];
  const double along = tmp[0] * s.axis[0] + tmp[1] * s.axis[1] + tmp[2] * s.axis[2];
  for (int i = 0; i < 3; ++i) offset[i] = tmp[i] - along * s.axis[i];
}

}  // namespace

bool distance_and_normal(const Surface& s, const double* x, double* distance, double* normal) {
  if (s.kind == PLANE) {  // (a·x + b)/‖a‖, n̂ = a/‖a‖
    for (int i = 0; i < 3; ++i) normal[i] = s.axis[i];
    *distance =
        (s.vector[0] * x[0] + s.vector[1] * x[1] + s.vector[2] * x[2] + s.offset) / s.gradient_norm;
    return true;
  }
  if (s.kind != SPHERE && s.kind != CYLINDER) {
    *distance = -linalg::INF;
    for (int i = 0; i < 3; ++i) normal[i] = 0.0;
    return false;
  }
  // ρ − ‖offset‖; n̂ = ∇φ/‖∇φ‖ with ∇φ = −offset/‖offset‖
  double offset[3];
  radial(s, x, offset);
  const double norm = std::sqrt(linalg::dot(offset, offset, 3));
  *distance = s.radius - norm;
  if (norm < GRADIENT_EPS) return false;
  for (int i = 0; i < 3; ++i) normal[i] = -offset[i] / norm;
  const double norm2 = std::sqrt(linalg::dot(normal, normal, 3));
  if (!(std::isfinite(norm2) && norm2 >= GRADIENT_EPS)) return false;
  for (int i = 0; i < 3; ++i) normal[i] = normal[i] / norm2;
  return true;
}

bool normal_rate(const Surface& s, const double* x, const double* velocity, double* rate) {
  for (int i = 0; i < 3; ++i) rate[i] = 0.0;
  if (s.kind != SPHERE && s.kind != CYLINDER) return true;
  double offset[3];
  double across[3];  // ẋ, across the axis for a cylinder
  radial(s, x, offset);
  if (s.kind == SPHERE) {
    for (int i = 0; i < 3; ++i) across[i] = velocity[i];
  } else {
    const double va =
        velocity[0] * s.axis[0] + velocity[1] * s.axis[1] + velocity[2] * s.axis[2];
    for (int i = 0; i < 3; ++i) across[i] = velocity[i] - va * s.axis[i];
  }
  const double dist = std::sqrt(linalg::dot(offset, offset, 3));
  if (dist < GRADIENT_EPS) return false;
  double nn[3];
  for (int i = 0; i < 3; ++i) nn[i] = -offset[i] / dist;
  const double an = linalg::dot(across, nn, 3);
  for (int i = 0; i < 3; ++i) rate[i] = -(across[i] - an * nn[i]) / dist;
  return true;
}

}  // namespace hic::surfaces
