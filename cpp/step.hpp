// One control step after the Pinocchio calls (module.cpp makes them): the
// readable step's functions in its order (hic/control/backends/python.py),
// each concept in its own file:
//
//   task dynamics, Eq. (9)                         (here)
//   surface δ, n̂, ṅ                                surfaces.cpp
//   or the surface estimated online, n̂_e, ω_e      surface_estimate.cpp
//   constraint frame R, Ṙ, Eqs. (2)-(5)            frame.cpp
//   contact detection σ, Eq. (11)                  contact.cpp
//   selection S, S̃, Eq. (11); Eq. (12); the law    laws.cpp
//   posture and priority saturation                torque.cpp
//
// then the transactional commit of the state. No Pinocchio and no Python
// here. Compile without fast-math and with -ffp-contract=off.
#pragma once

#include "step_types.hpp"

namespace hic::step {

// The measurements and the reference of one step (validated shapes).
struct Inputs {
  const double* q;                     // nq
  const double* v;                     // nv
  const double* force;                 // k [N]
  const double* position_desired;      // k [m]
  const double* velocity_desired;      // m
  const double* acceleration_desired;  // m
  double force_desired;                // λ_d [N]
  const double* rotation_desired;      // 3x3 row-major; read only for a pose task
  bool trusted;  // the shell validated force and rotation itself: skip their checks
};

// Pinocchio's terms at (q, v), column-major as Eigen stores them.
struct Terms {
  const double* jacobian;         // 6 x nv, LOCAL_WORLD_ALIGNED
  const double* drift;            // 6: J̇ q̇ (classical acceleration at zero q̈)
  const double* minv;             // nv x nv, upper triangle (j >= i) valid
  const double* nle;              // nv: h
  const double* mass;             // nv x nv, upper triangle (only with a posture)
  const double* placement;        // 4x4 homogeneous
};

// One step; returns a Status. On STATUS_OK the results are in `out` and the
// state is committed; on any other status `state` is untouched (parts of
// `out` may have been written).
int step_core(const Params& params, State& state, Output& out, const Inputs& in,
              const Terms& terms);

// S and S̃ = I − S of Eq. (11) (hic.control.selection.compute_selection).
void selection(int m, int normal_row, bool in_contact, double* s, double* s_force);

}  // namespace hic::step
