// The gains of one tick for the current W(q), scheduled and checked:
// hic.control.gain_schedule (schedule_rows and its parts), with its
// parameters (hic.control.gain_schedule.GainSchedule and its ForceRowTable).
#pragma once

#include "dimensions.hpp"
#include "fields.hpp"

namespace hic::schedule {

// Most samples of the force row's table (hic.control.scheduled_gains caps the range).
inline constexpr int TABLE_MAX = 64;

// hic.control.gain_schedule.GainSchedule, field by field under the Python
// names (fields.hpp): hic.control.backends.native fills it by name.
#define HIC_SCHEDULE_PARAMS(FIELD, ARRAY)                                                   \
  FIELD(bool, enabled, false, "Schedule or check the gains every tick.")                   \
  FIELD(bool, scheduled, false, "Damping from the schedule (else the fixed B_d, checked).") \
  FIELD(double, position_damping_ratio, 1.0, "ζ_p of the scheduled motion rows.")          \
  FIELD(bool, has_force_table, false, "A force-row table (k_e known).")                    \
  FIELD(int, table_size, 0, "Samples of the table.")                                       \
  FIELD(double, log_inertia_start, 0.0, "ln W_nn of the first sample.")                    \
  FIELD(double, log_inertia_step, 1.0, "Spacing of the samples in ln W_nn.")               \
  ARRAY(double, log_damping, TABLE_MAX, "ln of the designed B_fd.")                        \
  ARRAY(double, log_low, TABLE_MAX, "ln of the stable interval's lower end.")              \
  ARRAY(double, log_high, TABLE_MAX, "ln of the stable interval's upper end.")

struct ScheduleParams {
  HIC_DECLARE_FIELDS(HIC_SCHEDULE_PARAMS)
};

// What schedule_rows gives (hic.control.gain_schedule.ScheduledRows).
struct Rows {
  double damping[hic::step::M_MAX];
  double row_inertia[hic::step::M_MAX];
  double low[hic::step::M_MAX];
  double high[hic::step::M_MAX];
  double coupling = 0.0;  // T λ_max(W_c⁻¹ B) (stable below 2), or its bound when below 1
  int unstable = 0;
};

// Linear interpolation of values[0..n) at start + i step; NaN outside (interpolate_log).
double interpolate_log(const double* values, int n, double start, double step, double x);

// (K T / 2, 2 w / T): a sampled motion row's stable damping (motion_damping_interval).
void motion_damping_interval(double stiffness, double inertia, double period, double* low,
                             double* high);

// W_c⁻¹ = R W⁻¹ Rᵀ (inverse_inertia_c); false (and NaN) if W is not invertible.
bool inverse_inertia_c(const double* inertia, const double* rotation, int m, double* out);

// w_i = 1 / (R W⁻¹ Rᵀ)_ii (row_inertias); false if W is not invertible.
bool row_inertias(const double* inertia, const double* rotation, int m, double* out);

// T λ_max(W_c⁻¹ B) for the diagonal B = damping (coupled_damping); NaN if not finite.
double coupled_damping(const double* inverse_c, const double* damping, double period, int m);

// Gershgorin's bound on it: max_i Σ_j T √B_i |W_c⁻¹_ij| √B_j (coupled_damping_bound).
double coupled_damping_bound(const double* inverse_c, const double* damping, double period,
                             int m);

// The damping of this tick and its check, row by row (schedule_rows).
void schedule_rows(const ScheduleParams& s, bool scheduled, const double* inertia,
                   const double* rotation, const double* damping_fixed,
                   const double* stiffness, double period, int m, int normal_row,
                   bool in_contact, Rows* out);

}  // namespace hic::schedule
