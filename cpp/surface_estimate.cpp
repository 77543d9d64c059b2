// See surface_estimate.hpp; the arithmetic of hic/control/surface_estimate.py, in its order.
#include "surface_estimate.hpp"

#include <cmath>

#include "linalg.hpp"

namespace hic::surface_estimate {
namespace {

using linalg::dot;

void copy3(const double* from, double* to) {
  for (int i = 0; i < 3; ++i) to[i] = from[i];
}

// v / |v| (_unit), in place.
void unit(double* v) {
  const double norm = std::sqrt(dot(v, v, 3));
  for (int i = 0; i < 3; ++i) v[i] = v[i] / norm;
}

// The unit vector `angle` [rad] from unit `start` towards unit `target` (_turn_towards).
void turn_towards(const double* start, const double* target, double angle, double* out) {
  const double along = dot(target, start, 3);
  double side[3];
  for (int i = 0; i < 3; ++i) side[i] = target[i] - along * start[i];
  const double norm = std::sqrt(dot(side, side, 3));
  if (norm == 0.0) {
    copy3(start, out);
    return;
  }
  const double c = std::cos(angle), s = std::sin(angle);
  for (int i = 0; i < 3; ++i) out[i] = c * start[i] + s * (side[i] / norm);
}

// `target` (unit), or the unit vector `max_angle` from `start` towards it (_limit_turn), in place.
void limit_turn(const double* start, double* target, double max_angle) {
  const double cosine = dot(start, target, 3);
  if (cosine >= std::cos(max_angle)) return;
  double turned[3];
  turn_towards(start, target, max_angle, turned);
  copy3(turned, target);
}

// dn̂/dt = −κ (I − n̂n̂ᵀ) ẋ of the local sphere of curvature κ [1/s] (_rate).
void sphere_rate(double curvature, const double* normal, const double* velocity, double* rate) {
  const double along = dot(velocity, normal, 3);
  for (int i = 0; i < 3; ++i) rate[i] = -curvature * (velocity[i] - along * normal[i]);
}

// `point` moved along the prior's normal into the band's offset range (_clamp_point).
void clamp_point(const EstimateParams& p, const double* point, double* out) {
  const double* n0 = p.prior_normal;
  double relative[3];
  for (int i = 0; i < 3; ++i) relative[i] = point[i] - p.prior_point[i];
  const double depth = dot(n0, relative, 3);
  double bound = p.offset_uncertainty;
  if (p.has_anchor) {
    double along[3];
    for (int i = 0; i < 3; ++i) along[i] = relative[i] - depth * n0[i];
    bound += std::sqrt(dot(along, along, 3)) * p.tan_tilt;
  }
  if (depth > bound) {
    for (int i = 0; i < 3; ++i) out[i] = point[i] - (depth - bound) * n0[i];
  } else if (depth < -bound) {
    for (int i = 0; i < 3; ++i) out[i] = point[i] - (depth + bound) * n0[i];
  } else {
    copy3(point, out);
  }
}

// sphere_rate, scaled down to max_rate if faster (_limited_rate).
void limited_rate(const EstimateParams& p, double curvature, const double* normal,
                  const double* velocity, double* rate) {
  sphere_rate(curvature, normal, velocity, rate);
  const double rate_norm = std::sqrt(dot(rate, rate, 3));
  if (rate_norm > p.max_rate) {
    const double scale = p.max_rate / rate_norm;
    for (int i = 0; i < 3; ++i) rate[i] = rate[i] * scale;
  }
}

}  // namespace

void initial(const EstimateParams& p, EstimateState* s) {
  *s = EstimateState();
  copy3(p.prior_normal, s->normal);
  copy3(p.prior_point, s->point);
}

void normal_at(const EstimateState& s, const double* point, double* normal) {
  double offset[3];
  for (int i = 0; i < 3; ++i) offset[i] = point[i] - s.point[i];
  const double along = dot(offset, s.normal, 3);
  for (int i = 0; i < 3; ++i) offset[i] = offset[i] - along * s.normal[i];
  for (int i = 0; i < 3; ++i) normal[i] = s.normal[i] - s.curvature * offset[i];
  unit(normal);
}

double band_distance(const EstimateParams& p, const double* point) {
  const double* n0 = p.prior_normal;
  double along[3];
  for (int i = 0; i < 3; ++i) along[i] = point[i] - p.prior_point[i];
  const double depth = dot(n0, along, 3);
  double widening = 0.0;
  if (p.has_anchor) {
    const double normal_part = dot(along, n0, 3);
    for (int i = 0; i < 3; ++i) along[i] = along[i] - normal_part * n0[i];
    widening = std::sqrt(dot(along, along, 3)) * p.tan_tilt;
  }
  return depth + p.offset_uncertainty + widening;
}

double detector_distance(const EstimateParams& p, const EstimateState& s, const double* point,
                         bool has_gate, double gate) {
  double relative[3];
  for (int i = 0; i < 3; ++i) relative[i] = point[i] - s.point[i];
  const double estimate = dot(s.normal, relative, 3);
  if (!has_gate) return estimate;
  const double band = band_distance(p, point);
  if (band < -gate) return band;
  if (s.measurements == 0) return -gate;
  return linalg::py_max(estimate, -gate);
}

void update(const EstimateParams& p, const EstimateState& s, const double* position,
            const double* velocity, const double* velocity_desired, const double* force,
            bool in_contact, EstimateState* next) {
  if (!in_contact) {  // held, its rate at this ẋ (the local sphere's, as normal_at)
    *next = s;
    limited_rate(p, s.curvature, s.normal, velocity, next->normal_rate);
    next->measured = false;
    return;
  }
  const double lam = p.forgetting, period = p.control_period;
  const double* normal = s.normal;
  double curvature = s.curvature;
  double target[3];
  bool measured = false;
  const double speed = std::sqrt(dot(velocity, velocity, 3));
  const double path_speed = std::sqrt(dot(velocity_desired, velocity_desired, 3));
  if (speed >= p.min_slip_speed && path_speed >= p.min_slip_speed) {
    double slip[3], reaction[3];
    for (int i = 0; i < 3; ++i) slip[i] = velocity[i] / speed;
    const double along = dot(force, slip, 3);
    for (int i = 0; i < 3; ++i) reaction[i] = force[i] - along * slip[i];
    const double magnitude = std::sqrt(dot(reaction, reaction, 3));
    // A force along the motion beyond the friction cone is no slip (an
    // impact: x moves into the surface, along the reaction).
    if (magnitude >= p.min_force && std::fabs(along) <= p.max_friction * magnitude) {
      measured = true;
      double sample[3], predicted[3], innovation[3];
      for (int i = 0; i < 3; ++i) sample[i] = reaction[i] / magnitude;
      sphere_rate(curvature, normal, velocity, predicted);
      for (int i = 0; i < 3; ++i) predicted[i] = normal[i] + period * predicted[i];
      unit(predicted);
      const double agreement = dot(sample, predicted, 3);
      for (int i = 0; i < 3; ++i) innovation[i] = sample[i] - agreement * predicted[i];
      // The first samples with a growing memory (1/n), then the forgetting factor's.
      const double gain_n = linalg::py_max(p.alpha, 1.0 / (s.measurements + 1));
      for (int i = 0; i < 3; ++i) target[i] = predicted[i] + gain_n * innovation[i];
      unit(target);
      const double largest = p.curvature_innovation_max;
      if (s.measurements >= p.burn_in && dot(innovation, innovation, 3) <= largest * largest) {
        const double gain = p.beta / (period * linalg::py_max(speed, p.curvature_reference_speed));
        curvature = curvature - gain * dot(innovation, slip, 3);
        curvature = linalg::py_min(linalg::py_max(curvature, -p.max_curvature), p.max_curvature);
      }
    }
  }
  if (!measured) copy3(normal, target);
  limit_turn(normal, target, p.max_step);
  limit_turn(p.prior_normal, target, std::acos(p.cos_tilt));
  double rate[3];
  limited_rate(p, curvature, target, velocity, rate);
  // The offset: the plane through the discounted mean of the contact points
  // met, its anchor moved to the contact point's foot.
  double relative[3], foot[3];
  for (int i = 0; i < 3; ++i) relative[i] = position[i] - s.point[i];
  const double residual = dot(target, relative, 3);
  const double shift = lam * residual;
  for (int i = 0; i < 3; ++i) foot[i] = position[i] - shift * target[i];
  const int measurements = s.measurements + (measured ? 1 : 0);
  clamp_point(p, foot, next->point);
  copy3(target, next->normal);
  copy3(rate, next->normal_rate);
  next->curvature = curvature;
  next->measurements = measurements;
  next->measured = measured;
}

}  // namespace hic::surface_estimate
