// σ(λ) of Eq. (11) with tare, hysteresis, dwell, release, low-pass and distance gate:
// hic.control.contact.ContactDetector.propose, with its parameters and state.
#pragma once

#include "dimensions.hpp"
#include "fields.hpp"

namespace hic::contact {

// The thresholds' factors (hic.control.contact BEHIND_SURFACE_FACTOR, OFF_FACTOR).
inline constexpr double BEHIND_SURFACE_FACTOR = 0.4;
inline constexpr double OFF_FACTOR = 0.2;

// hic.control.contact.ContactDetection and its DetectorTiming (the time
// parameters in control ticks), field by field under the Python names
// (fields.hpp): hic.control.backends.native fills it by name. A field `x`
// that is None-able in Python is `has_x` and `x` (0 when None) here.
#define HIC_CONTACT_PARAMS(FIELD, ARRAY)                                                 \
  FIELD(double, on_threshold, 0.0, "Floor of the on-threshold [N].")                     \
  FIELD(double, off_threshold, 0.0, "Floor of the off-threshold [N].")                   \
  FIELD(double, noise_factor, 0.0, "The thresholds' multiple of the noise σ̂.")           \
  FIELD(bool, has_noise_std, false, "A known noise_std (else estimated).")               \
  FIELD(double, noise_std, 0.0, "The known sensor noise σ [N], if has_noise_std.")       \
  FIELD(int, dwell_ticks, 0, "Ticks a new state must hold before S switches.")           \
  FIELD(double, release_s, 0.0, "λ below the off-threshold this long ends contact [s].")  \
  FIELD(double, control_period, 0.0, "T [s], for the release in ticks.")                  \
  FIELD(double, smoothing, 1.0, "The low-pass's gain per tick (1: no filter).")          \
  FIELD(bool, has_distance_gate_m, false, "A distance gate.")                            \
  FIELD(double, distance_gate_m, 0.0, "The gate [m], if has_distance_gate_m.")           \
  FIELD(bool, auto_tare, false, "Estimate the bias farther than the gate.")              \
  FIELD(int, tare_max_samples, 1, "Samples of the running mean's memory.")               \
  FIELD(bool, force_in_free_motion, false, "Feed the force to the loop also while σ = 0.")

struct ContactParams {
  HIC_DECLARE_FIELDS(HIC_CONTACT_PARAMS)
};

// The detector's memory (hic.control.contact._DetectorState and the tare).
#define HIC_DETECTOR_STATE(FIELD, ARRAY)                                          \
  FIELD(bool, in_contact, false, "σ at the last committed step.")                 \
  FIELD(int, candidate_ticks, 0, "Ticks the wanted state has differed from σ.")   \
  FIELD(double, filtered, 0.0, "The low-passed λ [N].")                           \
  ARRAY(double, bias, hic::step::K_MAX, "The running bias (k used) [N].")         \
  FIELD(double, variance, 0.0, "The running variance [N²].")                      \
  FIELD(int, samples, 0, "Samples behind the bias and variance.")                 \
  FIELD(bool, tared, false, "The bias fixed by a tare.")                          \
  ARRAY(double, fixed_bias, hic::step::K_MAX, "The tare's bias (k used) [N].")

struct DetectorState {
  HIC_DECLARE_FIELDS(HIC_DETECTOR_STATE)
};

struct Decision {
  bool in_contact = false;  // σ after this step
  bool gated = false;       // λ above the threshold, held at 0 by the distance gate
  bool clear = false;       // farther than the gate from the surface
  double tared[hic::step::K_MAX] = {};  // the force the loops get, world (zero if σ = 0)
  DetectorState next;                   // the state to commit
};

// The decision for the measured force (k, world) [N], the task normal n̂ (k)
// and the signed distance δ [m]; `state` is unchanged.
void propose(const ContactParams& params, const DetectorState& state, const double* force,
             const double* normal, double distance, int k, Decision* decision);

// The release in ticks, round(release_s / T) half to even (hic.control.contact.release_ticks).
int release_ticks(double release_s, double control_period);

// The switch rule of S (hic.control.contact.compute_switch): σ takes the
// wanted state once it has differed for more than dwell_ticks ticks in a
// row; σ = 1 ends only after more than max(dwell_ticks, release_ticks),
// unless clear of the surface (farther than the gate), where the dwell
// alone applies. σ and the counter after this tick into *next_in_contact
// and *next_candidate.
void compute_switch(bool in_contact, bool wanted, int candidate_ticks, int dwell_ticks,
                    int release, bool clear, bool* next_in_contact, int* next_candidate);

// The on- and off-thresholds [N] at noise σ̂ [N] (hic.control.contact._thresholds).
void thresholds(const ContactParams& params, double noise, bool behind_surface, double* on,
                double* off);

}  // namespace hic::contact
