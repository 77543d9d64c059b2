// See frame.hpp.
#include "frame.hpp"

#include <cmath>

#include "linalg.hpp"

namespace hic::frame {
namespace {

using linalg::cross;
using linalg::dot;

// The tangent held while ẋ_d has no tangential part: the previous one
// projected on the surface, or one perpendicular to n̂.
void held_tangent(const double* normal, const double* prev, int k, double* out) {
  if (prev != nullptr) {
    const double pn = dot(prev, normal, k);
    double norm = 0.0;
    for (int i = 0; i < k; ++i) {
      out[i] = prev[i] - pn * normal[i];
      norm += out[i] * out[i];
    }
    norm = std::sqrt(norm);
    if (norm > 1e-6) {
      for (int i = 0; i < k; ++i) out[i] = out[i] / norm;
      return;
    }
  }
  if (k == 2) {
    out[0] = normal[1];
    out[1] = -normal[0];
    return;
  }
  int best = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(normal[i]) < std::abs(normal[best])) best = i;
  // n̂ × e_best, as the cross product with the unit vector computes it
  const double a0 = best == 0 ? 1.0 : 0.0;
  const double a1 = best == 1 ? 1.0 : 0.0;
  const double a2 = best == 2 ? 1.0 : 0.0;
  out[0] = normal[1] * a2 - normal[2] * a1;
  out[1] = normal[2] * a0 - normal[0] * a2;
  out[2] = normal[0] * a1 - normal[1] * a0;
  const double norm = std::sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2]);
  for (int i = 0; i < 3; ++i) out[i] = out[i] / norm;
}

}  // namespace

bool task_normal(const double* normal_world, int k, double* normal, double* planar_norm) {
  if (k == 2) {
    *planar_norm = std::hypot(normal_world[0], normal_world[1]);
    if (*planar_norm < 1e-9) return false;
    normal[0] = normal_world[0] / *planar_norm;
    normal[1] = normal_world[1] / *planar_norm;
    return true;
  }
  *planar_norm = 1.0;
  for (int i = 0; i < 3; ++i) normal[i] = normal_world[i];
  return true;
}

void task_normal_rate(const double* normal_world, const double* rate_world, int k,
                      double planar_norm, double* rate) {
  if (k != 2) {
    for (int i = 0; i < 3; ++i) rate[i] = rate_world[i];
    return;
  }
  const double unit0 = normal_world[0] / planar_norm;
  const double unit1 = normal_world[1] / planar_norm;
  const double ur = unit0 * rate_world[0] + unit1 * rate_world[1];
  rate[0] = (rate_world[0] - ur * unit0) / planar_norm;
  rate[1] = (rate_world[1] - ur * unit1) / planar_norm;
}

void constraint_rotation(const double* normal, const double* velocity_desired,
                         const double* previous, double min_speed, int k, double* Rk,
                         double* tangent) {
  if (k == 2) {
    const double vn = velocity_desired[0] * normal[0] + velocity_desired[1] * normal[1];
    const double t0 = velocity_desired[0] - vn * normal[0];
    const double t1 = velocity_desired[1] - vn * normal[1];
    const double speed = std::hypot(t0, t1);
    if (speed > min_speed) {
      tangent[0] = t0 / speed;
      tangent[1] = t1 / speed;
    } else {
      held_tangent(normal, previous, 2, tangent);
    }
    Rk[0] = tangent[0];
    Rk[1] = tangent[1];
    Rk[2] = normal[0];
    Rk[3] = normal[1];
    return;
  }
  double cross_nv[3];
  cross(normal, velocity_desired, cross_nv);
  const double speed = std::sqrt(dot(cross_nv, cross_nv, 3));
  if (speed > min_speed) {
    for (int i = 0; i < 3; ++i) tangent[i] = cross_nv[i] / speed;  // Eq. (3)
  } else {
    held_tangent(normal, previous, 3, tangent);
  }
  double t1v[3];
  cross(tangent, normal, t1v);  // Eq. (4)
  for (int i = 0; i < 3; ++i) {  // Eq. (5)
    Rk[0 * 3 + i] = t1v[i];
    Rk[1 * 3 + i] = tangent[i];
    Rk[2 * 3 + i] = normal[i];
  }
}

void constraint_rotation_rate(const double* Rk, const double* nrate,
                              const double* velocity_desired, const double* acceleration_desired,
                              double min_speed, int k, double* Rdot) {
  if (k == 2) {  // t̂ = s n̂⊥ with s = t̂ × n̂ = ±1, so ṫ = s ṅ⊥
    const double sign = Rk[0] * Rk[3] - Rk[1] * Rk[2] > 0.0 ? 1.0 : -1.0;
    Rdot[0] = sign * nrate[1];
    Rdot[1] = -sign * nrate[0];
    Rdot[2] = nrate[0];
    Rdot[3] = nrate[1];
    return;
  }
  const double* t2 = Rk + 3;
  const double* normal = Rk + 6;
  double cross_nv[3];
  cross(normal, velocity_desired, cross_nv);
  const double speed = std::sqrt(dot(cross_nv, cross_nv, 3));
  double t2_rate[3];
  if (speed > min_speed) {
    double c1[3];
    double c2[3];
    cross(nrate, velocity_desired, c1);
    cross(normal, acceleration_desired, c2);
    double crate[3];  // d(n̂ × ẋ_d)/dt
    for (int i = 0; i < 3; ++i) crate[i] = c1[i] + c2[i];
    const double tc = dot(t2, crate, 3);
    for (int i = 0; i < 3; ++i) t2_rate[i] = (crate[i] - tc * t2[i]) / speed;
  } else {  // the held tangent is only re-projected
    const double tn = dot(t2, nrate, 3);
    for (int i = 0; i < 3; ++i) t2_rate[i] = -tn * normal[i];
  }
  double c1[3];
  double c2[3];
  cross(t2_rate, normal, c1);
  cross(t2, nrate, c2);
  for (int i = 0; i < 3; ++i) {
    Rdot[0 * 3 + i] = c1[i] + c2[i];
    Rdot[1 * 3 + i] = t2_rate[i];
    Rdot[2 * 3 + i] = nrate[i];
  }
}

void expand_to_task(const double* Rk, int k, int m, double* R) {
  for (int i = 0; i < m * m; ++i) R[i] = 0.0;
  for (int i = 0; i < k; ++i) {
    for (int j = 0; j < k; ++j) {
      R[i * m + j] = Rk[i * k + j];
      if (m == 6) R[(3 + i) * m + 3 + j] = Rk[i * k + j];
    }
  }
}

}  // namespace hic::frame
