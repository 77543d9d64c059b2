// The constraint frame's surface estimated online, one tick at a time:
// hic.control.surface_estimate (initial_estimate, band_distance,
// detector_distance, update_surface_estimate), with its constants
// (SurfaceEstimateParams) and its state (SurfaceEstimate). The step
// (step.cpp) builds Σ^c from the estimate's normal at x (normal_at) and Ṙ
// from its rate ω_e instead of the surface's, gives the contact detector detector_distance,
// and updates the estimate after the contact decision, committed with the
// rest of the state. The same arithmetic in the same order as the Python
// (compile with -ffp-contract=off).
//
// The tracker (the module docstring of hic/control/surface_estimate.py), a
// local sphere of curvature κ: dn̂/dt = −κ (I − n̂n̂ᵀ) ẋ. In contact, while
// both x and the path slide at |ẋ|, |ẋ_d| >= min_slip_speed, with the
// force's part across the slip |f − (f·v̂) v̂| >= min_force and its part
// along it |f·v̂| <= max_friction |f − (f·v̂) v̂| (else an impact, no slip),
// the sample n̂_meas = (f − (f·v̂) v̂) / |f − (f·v̂) v̂| updates
//
//   n⁺ = normalize(n̂ + T dn̂/dt),  e = (I − n⁺n⁺ᵀ) n̂_meas,
//   n̂ ← normalize(n⁺ + α e),
//   κ ← clamp(κ − β e·v̂ / (T max(|ẋ|, CURVATURE_REFERENCE_SPEED)), ±max_curvature)
//
// (κ only after burn_in samples and while |e| <= CURVATURE_INNOVATION_MAX);
// else n̂ holds. Then n̂
// turns at most max_step from the last n̂ and at most θ from the prior's,
// ω = −κ (I − n̂n̂ᵀ) ẋ capped at max_rate, and p_e ← x − λ_f (n̂·(x − p_e)) n̂
// clamped into the band's offset range.
#pragma once

#include "fields.hpp"

namespace hic::surface_estimate {

// hic.control.surface_estimate.SurfaceEstimateParams, field by field under
// the Python names (fields.hpp): hic.control.backends.native fills it by
// name. `enabled` is false when the surface is known (no estimate); the
// last two are the module's constants CURVATURE_REFERENCE_SPEED and
// CURVATURE_INNOVATION_MAX (one value, Python's).
#define HIC_ESTIMATE_PARAMS(FIELD, ARRAY)                                                    \
  FIELD(bool, enabled, false, "Estimate the surface (an EstimatedSurface).")                 \
  ARRAY(double, prior_normal, 3, "The prior's unit normal n̂_0, world.")                     \
  ARRAY(double, prior_point, 3, "A point of the prior (the anchor's foot) [m].")             \
  FIELD(bool, has_anchor, false, "The band widens with the tilt from prior_point.")          \
  FIELD(double, cos_tilt, 1.0, "The cosine of θ, the tilt uncertainty.")                     \
  FIELD(double, tan_tilt, 0.0, "The tangent of θ.")                                          \
  FIELD(double, offset_uncertainty, 0.0, "The band's offset d [m].")                         \
  FIELD(double, forgetting, 0.0, "The forgetting factor λ_f per tick.")                      \
  FIELD(double, alpha, 0.0, "The tracker's normal gain.")                                    \
  FIELD(double, beta, 0.0, "The tracker's curvature gain.")                                  \
  FIELD(int, burn_in, 0, "Samples before κ adapts.")                                         \
  FIELD(double, min_force, 0.0, "The least force across the slip for a sample [N].")         \
  FIELD(double, max_friction, 0.0, "μ_max: a larger force along the slip is no sample.")     \
  FIELD(double, min_slip_speed, 0.0, "The least |ẋ| and |ẋ_d| for a sample [m/s].")          \
  FIELD(double, max_step, 0.0, "The largest turn of n̂ in one tick [rad].")                  \
  FIELD(double, max_rate, 0.0, "The largest |dn̂/dt| [rad/s].")                              \
  FIELD(double, max_curvature, 0.0, "The largest |κ| [1/m].")                                \
  FIELD(double, control_period, 0.0, "The control period T [s].")                            \
  FIELD(double, curvature_reference_speed, 0.0, "Below it κ's gain stops growing [m/s].")    \
  FIELD(double, curvature_innovation_max, 0.0, "The largest |e| on which κ adapts [rad].")

struct EstimateParams {
  HIC_DECLARE_FIELDS(HIC_ESTIMATE_PARAMS)
};

// hic.control.surface_estimate.SurfaceEstimate.
#define HIC_ESTIMATE_STATE(FIELD, ARRAY)                                         \
  ARRAY(double, normal, 3, "n̂_e, unit, world (into the material).")             \
  ARRAY(double, point, 3, "p_e, a point of the estimated surface [m].")          \
  ARRAY(double, normal_rate, 3, "ω_e = dn̂_e/dt, world [1/s].")                  \
  FIELD(double, curvature, 0.0, "The local sphere's curvature κ [1/m].")        \
  FIELD(int, measurements, 0, "Force-and-slip samples used so far.")             \
  FIELD(bool, measured, false, "This tick's sample was used.")

struct EstimateState {
  HIC_DECLARE_FIELDS(HIC_ESTIMATE_STATE)
};

// The estimate before any contact: the prior (initial_estimate).
void initial(const EstimateParams& params, EstimateState* state);

// The local sphere's unit normal at x (3): n̂_e − κ (I − n̂n̂ᵀ)(x − p_e),
// normalised (normal_at), into normal (3).
void normal_at(const EstimateState& state, const double* point, double* normal);

// δ_prior(x) + d + ρ tan θ at x (3) [m]: the most penetrated plausible
// surface's signed distance (band_distance).
double band_distance(const EstimateParams& params, const double* point);

// The signed distance the contact detector gets at x (3) [m]
// (detector_distance): the band's clear of it, inside it the estimate's no
// farther out than the gate (the gate's edge −gate before any sample); the
// estimate's alone without a gate (has_gate false).
double detector_distance(const EstimateParams& params, const EstimateState& state,
                         const double* point, bool has_gate, double gate);

// One tick (update_surface_estimate): x, ẋ, the path's ẋ_d and the tared
// force on the environment, world, 3 each (planar tasks: z = 0) [m, m/s,
// m/s, N], σ of this tick.
void update(const EstimateParams& params, const EstimateState& state, const double* position,
            const double* velocity, const double* velocity_desired, const double* force,
            bool in_contact, EstimateState* next);

}  // namespace hic::surface_estimate
