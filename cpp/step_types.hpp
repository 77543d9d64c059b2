// The compiled step's typed parameters, state and results, bound to Python
// by module.cpp (hic._core.Params, State, Output): Python fills Params once
// from a hic.control.step.StepDescription, reads State for StepState and
// reads Output through numpy views.
#pragma once

#include <string>
#include <vector>

#include "surfaces.hpp"

namespace hic::step {

// Largest number of joint velocities (and, doubled, of configuration entries).
inline constexpr int NV_MAX = 32;
inline constexpr int NQ_MAX = 2 * NV_MAX;
inline constexpr int M_MAX = 6;  // task dimension
inline constexpr int K_MAX = 3;  // force dimension

// What step_core returns.
enum Status : int {
  STATUS_OK = 0,
  STATUS_BAD_INPUT = 1,      // a non-finite q, v or reference
  STATUS_DEGENERATE = 2,     // the surface normal is undefined at x
  STATUS_SINGULAR = 3,       // J M⁻¹ Jᵀ not invertible, no cap on W
  STATUS_BAD_DISTURBANCE = 4,
  STATUS_BAD_TORQUE = 5,
  STATUS_BAD_ROTATION = 6,   // the shell's own validation decides the error
  STATUS_BAD_FORCE = 7,      // idem
  STATUS_BAD_SHAPE = 8,      // an input of the wrong size (module.cpp)
};

// (MAX_FORCE (1 - 1e-9))², MAX_FORCE = 1e6 N: the fast check of |force|² [N²].
inline constexpr double FORCE_SQUARED_FAST = (1e6 * (1.0 - 1e-9)) * (1e6 * (1.0 - 1e-9));
// |R Rᵀ - I| and the handedness error allowed for a reference rotation.
inline constexpr double ROTATION_TOLERANCE = 1e-6;
// The contact thresholds' factors (hic.control.contact BEHIND_SURFACE_FACTOR, OFF_FACTOR).
inline constexpr double BEHIND_SURFACE_FACTOR = 0.4;
inline constexpr double OFF_FACTOR = 0.2;

// hic.control.contact.ContactDetection in control ticks.
struct ContactParams {
  double on_threshold = 0.0;   // [N]
  double off_threshold = 0.0;  // [N]
  double noise_factor = 0.0;
  bool has_noise_std = false;
  double noise_std = 0.0;      // [N], if has_noise_std
  int dwell_ticks = 0;
  double smoothing = 1.0;
  bool has_gate = false;
  double gate = 0.0;           // distance_gate_m [m], if has_gate
  bool auto_tare = false;
  int tare_max_samples = 1;
  bool force_in_free_motion = false;
};

// Every constant of one step (hic.control.step.StepDescription).
struct Params {
  int m = 0, k = 0, nv = 0, nq = 0, normal_row = 0;
  bool pose = false;                // a pose task (m = 6, log3 error)
  bool rotating_frame_terms = false;
  hic::surfaces::Surface surface;
  bool dob = false;                 // the DOB law, else the model-based one
  bool posture = false;
  double max_task_inertia = 0.0;    // [kg]; inf: no cap
  double alpha = 0.0;
  double min_tangential_speed = 0.0;
  ContactParams contact;
  double control_period = 0.0;      // [s]
  double q_numerator[3] = {0.0, 0.0, 0.0};    // b0, b1, b2
  double q_denominator[3] = {1.0, 0.0, 0.0};  // 1, a1, a2
  double damping_free[M_MAX] = {};
  double damping_contact[M_MAX] = {};
  double stiffness[M_MAX] = {};
  double effort_limit[NV_MAX] = {};
  double posture_configuration[NV_MAX] = {};
  double posture_stiffness[NV_MAX] = {};
  double posture_damping[NV_MAX] = {};
  bool normal_only_feedback = false;
};

// The contact detector's memory (hic.control.contact._DetectorState and the tare).
struct DetectorState {
  bool in_contact = false;
  int candidate_ticks = 0;
  double filtered = 0.0;
  double bias[K_MAX] = {};
  double variance = 0.0;
  int samples = 0;
  bool tared = false;
  double fixed_bias[K_MAX] = {};
};

// What the step remembers between ticks.
struct State {
  bool has_tangent = false;
  double tangent[K_MAX] = {};
  DetectorState detector;
  // The DOB: ẋ and the applied task force of the last step, Q f_dist, the Q-filter's state.
  bool has_previous = false;
  double previous_velocity[M_MAX] = {};
  bool has_applied = false;
  double applied[M_MAX] = {};
  double estimate[M_MAX] = {};
  double z1[M_MAX] = {};
  double z2[M_MAX] = {};
  double force_last[K_MAX] = {};  // the last force the step used
};

// The results of one step, in one contiguous buffer (so that Python copies a
// step with one copy). Matrices are row-major.
class Output {
 public:
  Output(int m, int nv, int nq);
  Output(const Output&) = delete;
  Output& operator=(const Output&) = delete;

  // name, offset in buffer, shape: the views Python builds.
  struct Field {
    std::string name;
    int offset;
    std::vector<int> shape;
  };
  std::vector<double> buffer;
  std::vector<Field> fields;

  double *tau, *tau_unsaturated, *tau_null, *task_force_c, *rotation, *rotation_rate;
  double *error_world, *velocity, *inertia, *bias_force, *minv_jt, *jacobian, *mass_matrix;
  double *q, *v, *position, *ee_rotation, *jacobian_dot_v, *nonlinear_effects, *estimate;

  bool in_contact = false, saturated = false, contact_gated = false, first_contact = false;
  bool inertia_regularized = false;
  double task_scale = 1.0, force_normal = 0.0;

 private:
  double* add(const char* name, std::vector<int> shape);
};

}  // namespace hic::step
