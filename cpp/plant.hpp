// The plant's RK4 steps in C++: forward dynamics of the true robot against a
// spring environment, torques held, as hic.Plant(integrator="rk4") runs them.
//
// hic::plant::Rk4 owns its own copy of the robot's model (rebuilt by
// hic::model::build from the same description as Step, model.hpp) and its
// Data, the environment's constants and the joint damping, and runs
//
//   per stage: aba, the RK4 update, computeFrameJacobian (LOCAL_WORLD_ALIGNED,
//   in contact) or forwardKinematics (off contact), updateFramePlacement,
//   the stage torque τ − J[:3]ᵀ f − D v
//
// with the arithmetic of the NumPy stage of hic.sim.integrators (rk4_steps
// and make_contact_function), so that the two agree to round-off.
// Vector-space joints only (q + dt v is the integration).
//
// This header includes no Pinocchio (the model lives behind a pointer), so
// the bindings (plant_bindings.cpp) compile without it.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "surfaces.hpp"

namespace hic::plant {

// Statuses of Rk4::load and Rk4::steps.
constexpr int STATUS_OK = 0;
// A stage's signed distance δ was NaN at a finite end-effector position (a
// sphere's centre, a cylinder's axis: no normal there). The first such
// position is Rk4::degenerate_position(); Python raises the surface's own
// error there. The steps still ran to the end, as the NumPy stage would if
// that error were not raised.
constexpr int STATUS_DEGENERATE = 1;

// The spring environment of hic.sim.environment on a closed-form surface
// (surfaces.hpp, the control step's), or no surface (free space).
struct Environment {
  hic::surfaces::Surface surface;
  double stiffness = 0.0;  // k_e [N/m]
  double friction = 0.0;   // μ
  double slope = 0.0;      // c [N s/m], the regularised Coulomb law's
};

class Rk4 {
 public:
  // The model as hic::model::Description lists it (model.hpp), the
  // environment and the joint damping D (nv entries, or none for no
  // damping). Throws std::invalid_argument for an inconsistent description,
  // a joint that is not a vector space (nq != nv) or a D of the wrong size.
  Rk4(const std::vector<std::string>& kinds, const std::vector<int>& parents,
      const std::vector<double>& axes, const std::vector<double>& placements,
      const std::vector<double>& masses, const std::vector<double>& levers,
      const std::vector<double>& rotational_inertias, const std::vector<double>& armature,
      const std::vector<double>& gravity, int frame_joint,
      const std::vector<double>& frame_placement, const Environment& environment,
      const std::vector<double>& damping);
  ~Rk4();
  Rk4(const Rk4&) = delete;
  Rk4& operator=(const Rk4&) = delete;

  int nq() const;
  int nv() const;

  // Sets the state to (q, v) (nv entries each) and evaluates the contact
  // there, the held torque zero until the next steps().
  int load(const double* q, const double* v);

  // `count` RK4 steps of `dt` with `tau` (nv entries) held.
  int steps(const double* tau, double dt, std::int64_t count);

  // The state and the contact at its end (valid until the next call).
  const double* q() const;         // nv
  const double* v() const;         // nv [rad/s]
  double force_normal() const;     // λ = k_e δ [N]
  double depth() const;            // δ [m]: 0 off contact, NaN if undefined
  const double* force() const;     // on the environment, world, 3 [N]
  const double* position() const;  // end effector, world, 3 [m]
  bool in_contact() const;         // δ > 0: jacobian() is the one there
  const double* jacobian() const;  // 6 x nv, column-major, LOCAL_WORLD_ALIGNED
  const double* degenerate_position() const;  // 3, see STATUS_DEGENERATE

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace hic::plant

