// The laws of the step in Σ^c, as hic.control.impedance and hic.control.laws
// compute them: the bracket of Eq. (12), the model-based law of Eq. (14) and
// the DOB of Eqs. (15)-(19) with its discrete Q-filter. Vectors of m entries,
// m x m matrices row-major, diagonals as vectors.
#pragma once

#include "fields.hpp"

namespace hic::laws {

// hic.control.step.LawDescription's Q-filter, field by field under the
// Python names (fields.hpp): hic.control.backends.native fills it by name.
#define HIC_LAW_PARAMS(FIELD, ARRAY)                                              \
  ARRAY(double, q_numerator, 3, "(b0, b1, b2) of the Q-filter of Eq. (19) (DOB).") \
  ARRAY(double, q_denominator, 3, "(1, a1, a2) of the same (DOB).")                       \
  FIELD(bool, hold_at_switch, false, "Hold Q f_dist on a tick where σ changes (DOB).")

struct LawParams {
  HIC_DECLARE_FIELDS(HIC_LAW_PARAMS)
};

// B_d (S ṙ_d − ṙ) + K_d S (r_d − r) + α (S̃ f_d^c − f^c), Eq. (12)
// (compute_impedance_force; f_d^c is λ_d on the normal row).
void impedance_force(const double* damping, const double* stiffness, double alpha,
                     const double* s, const double* s_force, const double* velocity_desired_c,
                     const double* velocity_c, const double* position_error_c,
                     double force_desired, int normal_row, const double* force_c, int m,
                     double* out);

// W_c S r̈_d + [Eq. (12)] + η_c + f^c, Eq. (14) (compute_model_based_force).
void model_based_force(const double* inertia_c, const double* s, const double* acceleration_c,
                       const double* impedance_c, const double* bias_force_c,
                       const double* force_c, int m, double* out);

// f_ref = Ŵ_c S r̈_d + [Eq. (12)] + f^c, Eq. (18) (compute_dob_reference_force).
void dob_reference_force(const double* inertia_c, const double* s, const double* acceleration_c,
                         const double* impedance_c, const double* force_c, int m, double* out);

// f_dist = f_in − Ŵ r̈ − f, Eq. (16) (compute_disturbance); false if not finite.
bool disturbance(const double* applied, const double* inertia, const double* acceleration,
                 const double* force, int m, double* out);

// The Q-filter of Eq. (19) (hic.control.qfilter.QFilter, transposed direct
// form II): the output b0 d + z1, and the state update.
void qfilter_output(const double* numerator, const double* input, const double* z1, int m,
                    double* out);
void qfilter_update(const double* numerator, const double* denominator, const double* input,
                    const double* output, int m, double* z1, double* z2);

}  // namespace hic::laws
