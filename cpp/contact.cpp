// See contact.hpp.
#include "contact.hpp"

#include <cmath>

#include "linalg.hpp"

namespace hic::contact {

using hic::linalg::py_max;
using hic::linalg::py_min;

void thresholds(const ContactParams& p, double noise, bool behind_surface, double* on,
                double* off) {
  const double scaled = p.noise_factor * noise;
  *on = py_max(p.on_threshold, behind_surface ? scaled * BEHIND_SURFACE_FACTOR : scaled);
  *off = py_max(p.off_threshold, OFF_FACTOR * scaled);
}

int release_ticks(double release_s, double control_period) {
  if (!(release_s > 0.0)) return 0;
  return static_cast<int>(std::nearbyint(release_s / control_period));  // as Python's round
}

void compute_switch(bool in_contact, bool wanted, int candidate_ticks, int dwell_ticks,
                    int release, bool clear, bool* next_in_contact, int* next_candidate) {
  *next_in_contact = in_contact;
  *next_candidate = 0;
  if (wanted == in_contact) return;
  const int candidate = candidate_ticks + 1;
  int wait = dwell_ticks;
  if (in_contact && !clear && release > wait) wait = release;  // the release waits longer
  if (candidate > wait)
    *next_in_contact = wanted;
  else
    *next_candidate = candidate;
}

void propose(const ContactParams& p, const DetectorState& s, const double* force,
             const double* normal, double distance, int k, Decision* d) {
  DetectorState& next = d->next;
  next = s;
  const bool clear = p.has_distance_gate_m && distance < -p.distance_gate_m;
  if (p.auto_tare && clear && !s.tared) {  // running mean and variance away from the surface
    next.samples = s.samples + 1 < p.tare_max_samples ? s.samples + 1 : p.tare_max_samples;
    const double weight = 1.0 / next.samples;
    double dev[hic::step::K_MAX];
    double sq = 0.0;
    for (int i = 0; i < k; ++i) {
      dev[i] = force[i] - s.bias[i];
      sq += dev[i] * dev[i];
    }
    for (int i = 0; i < k; ++i) next.bias[i] = s.bias[i] + weight * dev[i];
    next.variance = (1.0 - weight) * (s.variance + weight * (sq / k));
  }
  double* tared = d->tared;
  for (int i = 0; i < k; ++i) tared[i] = force[i] - (s.tared ? s.fixed_bias[i] : next.bias[i]);
  double lam = 0.0;  // λ = n̂ · f
  for (int i = 0; i < k; ++i) lam += tared[i] * normal[i];
  next.filtered = s.filtered + p.smoothing * (lam - s.filtered);
  const double noise = p.has_noise_std ? p.noise_std : std::sqrt(py_max(next.variance, 0.0));
  double on, off;
  thresholds(p, noise, distance >= 0.0, &on, &off);
  bool wanted = next.filtered > (s.in_contact ? off : on);
  d->gated = false;
  if (wanted && clear) {
    wanted = false;
    d->gated = true;
  }
  compute_switch(s.in_contact, wanted, s.candidate_ticks, p.dwell_ticks,
                 release_ticks(p.release_s, p.control_period), clear, &next.in_contact,
                 &next.candidate_ticks);
  d->in_contact = next.in_contact;
  d->clear = clear;
  // σ = 0 says there is no contact force (and farther than the gate there
  // cannot be one): the force loop gets none of the reading.
  if (!(next.in_contact || p.force_in_free_motion) || clear)
    for (int i = 0; i < k; ++i) tared[i] = 0.0;
}

}  // namespace hic::contact
