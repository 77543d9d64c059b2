// The joint torque: the null-space posture (hic.control.posture) and
// priority saturation (hic.control.saturation).
#pragma once

#include "dimensions.hpp"
#include "fields.hpp"

namespace hic::torque {

// hic.control.posture.NullSpacePosture (on joints whose configuration is a
// vector), field by field under the Python names (fields.hpp):
// hic.control.backends.native fills it by name.
#define HIC_POSTURE_PARAMS(FIELD, ARRAY)                                         \
  ARRAY(double, configuration, hic::step::NV_MAX, "q_0 (nv used).")               \
  ARRAY(double, stiffness, hic::step::NV_MAX, "K_q (nv used) [1/s²].")            \
  ARRAY(double, damping, hic::step::NV_MAX, "D_q (nv used) [1/s].")

struct PostureParams {
  HIC_DECLARE_FIELDS(HIC_POSTURE_PARAMS)
};

// τ_0 = M (K_q (q_0 − q) − D_q q̇) + h, the posture's torque (NullSpacePosture.compute_torque
// before the projection). M is nv x nv row-major.
void posture_torque(const double* mass, const double* nonlinear_effects,
                    const double* configuration, const double* stiffness, const double* damping,
                    const double* q, const double* v, int nv, double* out);

// Nᵀ τ_0 = τ_0 − Jᵀ W J M⁻¹ τ_0 (compute_null_space_torque). J is m x nv,
// M⁻¹ Jᵀ nv x m, W m x m, row-major.
void null_space_torque(const double* jacobian, const double* inertia, const double* minv_jt,
                       const double* torque, int m, int nv, double* out);

// The sum of `parts` (count x nv, in order of priority) limited to `limit`,
// scaling the parts in turn (compute_saturated_torque): the torque into
// `out`, each part's scale into `scales` (count); returns whether it saturated.
bool saturated_torque(const double* parts, int count, const double* limit, int nv, double* out,
                      double* scales);

}  // namespace hic::torque
