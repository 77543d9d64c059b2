// The compiled step's typed parameters, state and results, bound to Python
// by step_bindings.cpp (hic._core.Params, State, Output): Python fills Params
// once from a hic.control.step.StepDescription, reads State for StepState and
// reads Output through numpy views. Each concept's own parameters and state
// (ContactParams, DetectorState, Surface, LawParams, PostureParams) live in
// the concept's header, declared once by a field list (fields.hpp).
#pragma once

#include <string>
#include <vector>

#include "contact.hpp"
#include "dimensions.hpp"
#include "laws.hpp"
#include "schedule.hpp"
#include "surface_estimate.hpp"
#include "surfaces.hpp"
#include "torque.hpp"

namespace hic::step {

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

// Every constant of one step (hic.control.step.StepDescription).
struct Params {
  int m = 0, k = 0, nv = 0, nq = 0, normal_row = 0;
  bool pose = false;                // a pose task (m = 6, log3 error)
  bool rotating_frame_terms = false;
  hic::surfaces::Surface surface;
  bool dob = false;                 // the DOB law, else the model-based one
  hic::laws::LawParams law;         // the DOB's Q-filter
  bool has_posture = false;
  hic::torque::PostureParams posture;
  double max_task_inertia = 0.0;    // [kg]; inf: no cap
  double alpha = 0.0;
  double min_tangential_speed = 0.0;
  hic::contact::ContactParams contact;
  double control_period = 0.0;      // [s]
  double damping_free[M_MAX] = {};
  double damping_contact[M_MAX] = {};
  double stiffness[M_MAX] = {};
  double effort_limit[NV_MAX] = {};
  bool normal_only_feedback = false;
  hic::schedule::ScheduleParams schedule;  // the gains of each tick (gain_schedule)
  // The surface estimated online (an EstimatedSurface; `surface` is then its
  // prior plane, unused by the step): disabled for a known surface.
  hic::surface_estimate::EstimateParams surface_estimate;
};

// What the step remembers between ticks.
struct State {
  bool has_tangent = false;
  double tangent[K_MAX] = {};
  hic::contact::DetectorState detector;
  // The DOB: ẋ and the applied task force of the last step, Q f_dist, the Q-filter's state.
  bool has_previous = false;
  double previous_velocity[M_MAX] = {};
  bool has_applied = false;
  double applied[M_MAX] = {};
  double estimate[M_MAX] = {};
  double z1[M_MAX] = {};
  double z2[M_MAX] = {};
  double force_last[K_MAX] = {};  // the last force the step used
  bool safe_mode = false;         // scheduled gains from now on (the watchdog's "safe")
  // The estimated surface after the last committed step, when
  // Params.surface_estimate is enabled (hic._core.Step starts it, and its
  // reset() restarts it, at the prior: surface_estimate::initial).
  hic::surface_estimate::EstimateState surface_estimate;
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
  double *damping, *row_inertia, *damping_low, *damping_high, *coupling;  // gain_schedule
  // surface_estimate (when enabled): n̂_e, p_e, ω_e, κ, (measurements, measured as 0/1)
  double *surface_normal, *surface_point, *surface_rate, *surface_curvature, *surface_counts;

  bool in_contact = false, saturated = false, contact_gated = false, first_contact = false;
  bool inertia_regularized = false;
  double task_scale = 1.0, force_normal = 0.0;
  int unstable_rows = 0;  // bit i: row i's damping outside its stable interval

 private:
  double* add(const char* name, std::vector<int> shape);
};

}  // namespace hic::step
