// σ(λ) of Eq. (11) with tare, hysteresis, dwell, low-pass and distance gate:
// hic.control.contact.ContactDetector.propose.
#pragma once

#include "step_types.hpp"

namespace hic::contact {

struct Decision {
  bool in_contact = false;  // σ after this step
  bool gated = false;       // λ above the threshold, held at 0 by the distance gate
  bool clear = false;       // farther than the gate from the surface
  double tared[hic::step::K_MAX] = {};  // the force the loops get, world (zero if σ = 0)
  hic::step::DetectorState next;        // the state to commit
};

// The decision for the measured force (k, world) [N], the task normal n̂ (k)
// and the signed distance δ [m]; `state` is unchanged.
void propose(const hic::step::ContactParams& params, const hic::step::DetectorState& state,
             const double* force, const double* normal, double distance, int k,
             Decision* decision);

// The on- and off-thresholds [N] at noise σ̂ [N] (hic.control.contact._thresholds).
void thresholds(const hic::step::ContactParams& params, double noise, bool behind_surface,
                double* on, double* off);

}  // namespace hic::contact
