// See step.hpp. Matrices are row-major (numpy C order) in Output and in the
// scratch; the Pinocchio terms are column-major and read as such. Scratch
// lives on the stack (m <= 6, k <= 3, nv <= NV_MAX); nothing is allocated
// but in the rare branch that regularises W with an eigendecomposition.
#include "step.hpp"

#include <cmath>

#include "contact.hpp"
#include "frame.hpp"
#include "laws.hpp"
#include "linalg.hpp"
#include "rotation.hpp"
#include "schedule.hpp"
#include "surface_estimate.hpp"
#include "surfaces.hpp"
#include "torque.hpp"

namespace hic::step {
namespace {

using linalg::INF;
using linalg::matmul;
using linalg::matmul_bt;
using linalg::matvec;
using linalg::matvec_t;

// Finite q, v and reference; the force within MAX_FORCE and R_d a rotation
// unless the shell checked them (as hic._validation does).
int check_inputs(const Params& p, const Inputs& in) {
  for (int i = 0; i < p.nq; ++i)
    if (!std::isfinite(in.q[i])) return STATUS_BAD_INPUT;
  for (int i = 0; i < p.nv; ++i)
    if (!std::isfinite(in.v[i])) return STATUS_BAD_INPUT;
  if (!in.trusted) {
    double squared = 0.0;
    for (int i = 0; i < p.k; ++i) squared += in.force[i] * in.force[i];
    if (!(squared <= FORCE_SQUARED_FAST)) return STATUS_BAD_FORCE;
  }
  for (int i = 0; i < p.k; ++i)
    if (!std::isfinite(in.position_desired[i])) return STATUS_BAD_INPUT;
  for (int i = 0; i < p.m; ++i)
    if (!(std::isfinite(in.velocity_desired[i]) && std::isfinite(in.acceleration_desired[i])))
      return STATUS_BAD_INPUT;
  if (p.pose && !in.trusted && !rotation::is_rotation(in.rotation_desired))
    return STATUS_BAD_ROTATION;
  return STATUS_OK;
}

// The task dynamics of Eq. (9) into `out`: x, R_ee, J, M⁻¹ Jᵀ, W (capped at
// max_task_inertia), η = W (J M⁻¹ h − J̇ q̇), ẋ = J q̇ (hic.model.task_space).
int task_dynamics(const Params& p, const Inputs& in, const Terms& t, Output& o) {
  const int m = p.m, nv = p.nv;
  for (int i = 0; i < 3; ++i) {
    o.position[i] = t.placement[i + 12];
    for (int j = 0; j < 3; ++j) o.ee_rotation[i * 3 + j] = t.placement[i + 4 * j];
  }
  double* J = o.jacobian;  // the first m rows of the 6 x nv frame Jacobian
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < nv; ++j) J[i * nv + j] = t.jacobian[i + 6 * j];
  double Mi[NV_MAX * NV_MAX];
  linalg::symmetric_from_upper(t.minv, nv, Mi);  // computeMinverse fills the upper triangle
  matmul_bt(Mi, J, o.minv_jt, nv, nv, m);         // M⁻¹ Jᵀ
  double A[M_MAX * M_MAX];
  matmul(J, o.minv_jt, A, m, nv, m);  // J M⁻¹ Jᵀ
  double* W = o.inertia;
  double work[3 * M_MAX * M_MAX];
  const bool ok = linalg::inverse_symmetric(A, W, m, work);
  o.inertia_regularized = false;
  if (p.max_task_inertia == INF) {
    if (!ok) return STATUS_SINGULAR;
  } else {
    double trace = 0.0;
    for (int i = 0; i < m; ++i) trace += W[i * m + i];
    if (!(ok && trace <= p.max_task_inertia))
      o.inertia_regularized = linalg::regularized_inverse(A, p.max_task_inertia, m, W);
  }
  double g[M_MAX];  // J M⁻¹ h − J̇ q̇
  matvec_t(o.minv_jt, t.nle, g, nv, m);
  for (int i = 0; i < m; ++i) g[i] = g[i] - t.drift[i];
  matvec(W, g, o.bias_force, m, m);
  matvec(J, in.v, o.velocity, m, nv);
  return STATUS_OK;
}

// ẋ, translation, padded to 3-D (z = 0 for a planar task) [m/s].
void point_velocity(const Params& p, const Output& o, double* vp) {
  for (int i = 0; i < 3; ++i) vp[i] = i < p.k ? o.velocity[i] : 0.0;
}

// Ṙ (into out.rotation_rate) and its terms: acc_c += Ṙ ẋ_d, frv = Ṙ ẋ. The
// normal's rate is the surface's at x, or the estimate's (its local sphere's).
int rotating_frame(const Params& p, const State& st, const Inputs& in, const double* normal3,
                   double planar_norm, const double* Rk, Output& o, double* acc_c,
                   double* frv) {
  const int m = p.m, k = p.k;
  double nrate3[3];
  if (p.surface_estimate.enabled) {
    for (int i = 0; i < 3; ++i) nrate3[i] = st.surface_estimate.normal_rate[i];
  } else {
    double vp[3];
    point_velocity(p, o, vp);
    if (!surfaces::normal_rate(p.surface, o.position, vp, nrate3)) return STATUS_DEGENERATE;
  }
  double nrate[K_MAX];
  frame::task_normal_rate(normal3, nrate3, k, planar_norm, nrate);
  double Rdot_k[K_MAX * K_MAX];
  frame::constraint_rotation_rate(Rk, nrate, in.velocity_desired, in.acceleration_desired,
                                  p.min_tangential_speed, k, Rdot_k);
  frame::expand_to_task(Rdot_k, k, m, o.rotation_rate);
  double rv[M_MAX];
  matvec(o.rotation_rate, in.velocity_desired, rv, m, m);
  for (int i = 0; i < m; ++i) acc_c[i] = acc_c[i] + rv[i];
  matvec(o.rotation_rate, o.velocity, frv, m, m);
  return STATUS_OK;
}

}  // namespace

void selection(int m, int normal_row, bool in_contact, double* s, double* sf) {
  for (int i = 0; i < m; ++i) s[i] = 1.0;
  if (in_contact) s[normal_row] = 0.0;
  for (int i = 0; i < m; ++i) sf[i] = 1.0 - s[i];
}

namespace {

// What the parts of one step hand each other before the commit.
struct Scratch {
  double tangent[K_MAX];      // the constraint frame's tangent, to hold
  double distance;            // δ [m] (of the known surface)
  double acc_c[M_MAX];        // r̈_d = R ẍ_d (+ Ṙ ẋ_d)
  double frv[M_MAX] = {};     // Ṙ ẋ
  contact::Decision decision;
  surface_estimate::EstimateState surface_next;  // the estimate after this tick (when enabled)
  double force_world[M_MAX] = {};  // the tared force fed back, world [N]
  double force_c[M_MAX];           // R of it [N]
  double s[M_MAX], sf[M_MAX];      // S, S̃ of Eq. (11)
  double imp[M_MAX];               // the bracket of Eq. (12)
  double disturbance[M_MAX] = {};  // f_dist of Eq. (16)
  double estimate[M_MAX];          // Q f_dist
  bool has_disturbance = false;
  double tfw[M_MAX];  // Rᵀ f: the task force in the world [N]
  schedule::Rows rows;  // the gains of this tick (when the schedule is enabled)
};

// The surface and the constraint frame, Eqs. (2)-(5): R (into out.rotation),
// Ṙ (out.rotation_rate), r̈_d and Ṙ ẋ. Estimating the surface, n̂ is the last
// tick's estimate's at x and Ṙ is computed as on a curved surface.
int constraint_frame(const Params& p, const State& st, const Inputs& in, Output& o,
                     Scratch& w) {
  const int m = p.m, k = p.k;
  const bool estimating = p.surface_estimate.enabled;
  double normal3[3];
  if (estimating) {
    surface_estimate::normal_at(st.surface_estimate, o.position, normal3);
  } else if (!surfaces::distance_and_normal(p.surface, o.position, &w.distance, normal3)) {
    return STATUS_DEGENERATE;
  }
  double normal[K_MAX], planar_norm;
  if (!frame::task_normal(normal3, k, normal, &planar_norm)) return STATUS_DEGENERATE;
  double Rk[K_MAX * K_MAX];
  frame::constraint_rotation(normal, in.velocity_desired, st.has_tangent ? st.tangent : nullptr,
                             p.min_tangential_speed, k, Rk, w.tangent);
  double* R = o.rotation;
  frame::expand_to_task(Rk, k, m, R);
  matvec(R, in.acceleration_desired, w.acc_c, m, m);
  for (int i = 0; i < m * m; ++i) o.rotation_rate[i] = 0.0;
  bool still = false;  // Ṙ = 0: a plane (not estimated), and no turn of ẋ_d
  if (p.surface.flat() && !estimating) {
    still = k == 2;
    if (!still) {
      still = true;
      for (int i = 0; i < k; ++i)
        if (in.acceleration_desired[i] != 0.0) still = false;
    }
  }
  if (p.rotating_frame_terms && !still)
    return rotating_frame(p, st, in, normal3, planar_norm, Rk, o, w.acc_c, w.frv);
  return STATUS_OK;
}

// Contact detection, the force in Σ^c, S of Eq. (11), the error of Eq. (13)
// (into out.error_world) and the bracket of Eq. (12). Estimating the
// surface, the detector gets the band's (or the estimate's) distance, and
// the estimate learns from this tick's tared force before any projection.
void contact_and_bracket(const Params& p, const State& st, const Inputs& in,
                         const double* rotation_error, Output& o, Scratch& w) {
  const int m = p.m, k = p.k, nr = p.normal_row;
  const double* R = o.rotation;
  const surface_estimate::EstimateParams& e = p.surface_estimate;
  const double distance =
      e.enabled ? surface_estimate::detector_distance(e, st.surface_estimate, o.position,
                                                      p.contact.has_distance_gate_m,
                                                      p.contact.distance_gate_m)
                : w.distance;
  contact::propose(p.contact, st.detector, in.force, R + nr * m, distance, k, &w.decision);
  const bool in_contact = w.decision.in_contact;
  double* tared = w.decision.tared;
  if (e.enabled) {  // x, ẋ, ẋ_d and the force padded to 3-D (planar: z = 0)
    double vp[3], vdp[3], force3[3];
    point_velocity(p, o, vp);
    for (int i = 0; i < 3; ++i) {
      vdp[i] = i < k ? in.velocity_desired[i] : 0.0;
      force3[i] = i < k ? tared[i] : 0.0;
    }
    surface_estimate::update(e, st.surface_estimate, o.position, vp, vdp, force3, in_contact,
                             &w.surface_next);
  }
  if (p.normal_only_feedback) {  // feed back λ n̂ only (tangential_force_feedback)
    double along = 0.0;
    for (int i = 0; i < k; ++i) along += tared[i] * R[nr * m + i];
    for (int i = 0; i < k; ++i) tared[i] = along * R[nr * m + i];
  }
  for (int i = 0; i < k; ++i) w.force_world[i] = tared[i];
  matvec(R, w.force_world, w.force_c, m, m);
  selection(m, nr, in_contact, w.s, w.sf);
  double* err = o.error_world;
  for (int i = 0; i < k; ++i) err[i] = in.position_desired[i] - o.position[i];
  if (m == 6)
    for (int i = 0; i < 3; ++i) err[3 + i] = rotation_error[i];
  double vd_c[M_MAX], v_c[M_MAX], pe_c[M_MAX];
  matvec(R, in.velocity_desired, vd_c, m, m);
  matvec(R, o.velocity, v_c, m, m);
  matvec(R, err, pe_c, m, m);
  const double* damping = in_contact ? p.damping_contact : p.damping_free;
  if (p.schedule.enabled) {  // the gains for this W (hic.control.gain_schedule)
    schedule::schedule_rows(p.schedule, p.schedule.scheduled || st.safe_mode, o.inertia, R,
                            damping, p.stiffness, p.control_period, m, nr, in_contact, &w.rows);
    damping = w.rows.damping;
  }
  laws::impedance_force(damping, p.stiffness, p.alpha, w.s, w.sf, vd_c, v_c, pe_c,
                        in.force_desired, nr, w.force_c, m, w.imp);
}

// The law: Eq. (14) (model-based) or Eqs. (15)-(19) (DOB), f into
// out.task_force_c, and Rᵀ f.
int task_force(const Params& p, const State& st, Output& o, Scratch& w) {
  const int m = p.m;
  const double* R = o.rotation;
  const double* W = o.inertia;
  double RW[M_MAX * M_MAX], Wc[M_MAX * M_MAX];
  matmul(R, W, RW, m, m, m);
  matmul_bt(RW, R, Wc, m, m, m);  // W_c = R W Rᵀ
  double wfr[M_MAX];
  matvec(Wc, w.frv, wfr, m, m);
  double* f = o.task_force_c;
  for (int i = 0; i < m; ++i) w.estimate[i] = st.estimate[i];
  if (!p.dob) {
    double bias_c[M_MAX];  // η_c = R η − W_c Ṙ ẋ
    matvec(R, o.bias_force, bias_c, m, m);
    for (int i = 0; i < m; ++i) bias_c[i] = bias_c[i] - wfr[i];
    laws::model_based_force(Wc, w.s, w.acc_c, w.imp, bias_c, w.force_c, m, f);
  } else {
    // On a tick where σ changes, Eq. (16)'s f^c (sampled at the end of a period
    // in which λ jumped) is the impact, not a disturbance: with hold_at_switch
    // Q f_dist is held (ObserverParams.hold_at_switch).
    const bool held = p.law.hold_at_switch && w.decision.in_contact != st.detector.in_contact;
    if (st.has_previous && st.has_applied && !held) {  // f_dist of Eq. (16), Q of Eq. (19)
      double accel[M_MAX];
      for (int i = 0; i < m; ++i)
        accel[i] = (o.velocity[i] - st.previous_velocity[i]) / p.control_period;
      if (!laws::disturbance(st.applied, W, accel, w.force_world, m, w.disturbance))
        return STATUS_BAD_DISTURBANCE;
      laws::qfilter_output(p.law.q_numerator, w.disturbance, st.z1, m, w.estimate);
      w.has_disturbance = true;
    }
    double reference[M_MAX], rest[M_MAX];
    laws::dob_reference_force(Wc, w.s, w.acc_c, w.imp, w.force_c, m, reference);
    matvec(R, w.estimate, rest, m, m);
    for (int i = 0; i < m; ++i) f[i] = reference[i] - wfr[i] + rest[i];
  }
  matvec_t(R, f, w.tfw, m, m);
  return STATUS_OK;
}

// τ = Jᵀ Rᵀ f (+ posture), checked finite, then priority saturation.
int joint_torque(const Params& p, const Inputs& in, const Terms& t, Output& o,
                 const Scratch& w) {
  const int m = p.m, nv = p.nv, nr = p.normal_row;
  const bool in_contact = w.decision.in_contact;
  const double* R = o.rotation;
  const double* f = o.task_force_c;
  double tau_task[NV_MAX];
  matvec_t(o.jacobian, w.tfw, tau_task, m, nv);
  if (p.has_posture) {
    linalg::symmetric_from_upper(t.mass, nv, o.mass_matrix);  // crba fills the upper triangle
    double torque[NV_MAX];
    torque::posture_torque(o.mass_matrix, t.nle, p.posture.configuration, p.posture.stiffness,
                           p.posture.damping, in.q, in.v, nv, torque);
    torque::null_space_torque(o.jacobian, o.inertia, o.minv_jt, torque, m, nv, o.tau_null);
  } else {
    for (int i = 0; i < nv; ++i) o.tau_null[i] = 0.0;
  }
  for (int i = 0; i < nv; ++i) {
    o.tau_unsaturated[i] = tau_task[i] + o.tau_null[i];
    if (!std::isfinite(o.tau_unsaturated[i])) return STATUS_BAD_TORQUE;
  }
  // Parts in order of priority: in contact (task without the normal force,
  // posture, normal force), else (task, posture).
  const int count = in_contact ? 3 : 2;
  double parts[3 * NV_MAX];
  if (in_contact) {
    double jn[NV_MAX];
    matvec_t(o.jacobian, R + nr * m, jn, m, nv);
    for (int i = 0; i < nv; ++i) {
      const double tn = jn[i] * f[nr];
      parts[0 * nv + i] = tau_task[i] - tn;
      parts[1 * nv + i] = o.tau_null[i];
      parts[2 * nv + i] = tn;
    }
  } else {
    for (int i = 0; i < nv; ++i) {
      parts[0 * nv + i] = tau_task[i];
      parts[1 * nv + i] = o.tau_null[i];
    }
  }
  double scales[3];
  o.saturated = torque::saturated_torque(parts, count, p.effort_limit, nv, o.tau, scales);
  o.task_scale = o.saturated ? scales[in_contact ? 2 : 0] : 1.0;
  return STATUS_OK;
}

// The transactional commit of a step in which nothing failed: the state,
// then the results that only copy.
void commit(const Params& p, State& st, const Inputs& in, const Terms& t, Output& o,
            const Scratch& w) {
  const int m = p.m, k = p.k, nv = p.nv;
  const bool in_contact = w.decision.in_contact;
  for (int i = 0; i < k; ++i) st.tangent[i] = w.tangent[i];
  st.has_tangent = true;
  o.first_contact = in_contact && !st.detector.in_contact;
  st.detector = w.decision.next;
  if (p.dob) {
    if (w.has_disturbance) {
      laws::qfilter_update(p.law.q_numerator, p.law.q_denominator, w.disturbance, w.estimate, m,
                           st.z1, st.z2);
      for (int i = 0; i < m; ++i) st.estimate[i] = w.estimate[i];
    }
    for (int i = 0; i < m; ++i) st.previous_velocity[i] = o.velocity[i];
    st.has_previous = true;
    if (o.saturated) {  // the task force the saturated torque applies: W J M⁻¹ τ
      double tmp[M_MAX];
      matvec_t(o.minv_jt, o.tau, tmp, nv, m);
      matvec(o.inertia, tmp, st.applied, m, m);
    } else {
      for (int i = 0; i < m; ++i) st.applied[i] = w.tfw[i];
    }
    st.has_applied = true;
  }
  o.in_contact = in_contact;
  o.contact_gated = w.decision.gated;
  o.force_normal = w.force_c[p.normal_row];
  for (int i = 0; i < k; ++i) st.force_last[i] = in.force[i];
  for (int i = 0; i < p.nq; ++i) o.q[i] = in.q[i];
  for (int i = 0; i < nv; ++i) o.v[i] = in.v[i];
  for (int i = 0; i < m; ++i) o.jacobian_dot_v[i] = t.drift[i];
  for (int i = 0; i < nv; ++i) o.nonlinear_effects[i] = t.nle[i];
  for (int i = 0; i < m; ++i) o.estimate[i] = p.dob ? st.estimate[i] : 0.0;
  o.unstable_rows = p.schedule.enabled ? w.rows.unstable : 0;
  if (p.schedule.enabled) {
    for (int i = 0; i < m; ++i) {
      o.damping[i] = w.rows.damping[i];
      o.row_inertia[i] = w.rows.row_inertia[i];
      o.damping_low[i] = w.rows.low[i];
      o.damping_high[i] = w.rows.high[i];
    }
    o.coupling[0] = w.rows.coupling;
  }
  if (p.surface_estimate.enabled) {
    const surface_estimate::EstimateState& e = w.surface_next;
    st.surface_estimate = e;
    for (int i = 0; i < 3; ++i) {
      o.surface_normal[i] = e.normal[i];
      o.surface_point[i] = e.point[i];
      o.surface_rate[i] = e.normal_rate[i];
    }
    o.surface_curvature[0] = e.curvature;
    o.surface_counts[0] = e.measurements;
    o.surface_counts[1] = e.measured ? 1.0 : 0.0;
  }
}

}  // namespace

int step_core(const Params& p, State& st, Output& o, const Inputs& in, const Terms& t) {
  int status = check_inputs(p, in);
  if (status != STATUS_OK) return status;
  status = task_dynamics(p, in, t, o);
  if (status != STATUS_OK) return status;
  // The orientation error log3(R_d Rᵀ) of a pose task (hic.control.impedance.compute_task_error).
  double rotation_error[3] = {0.0, 0.0, 0.0};
  if (p.pose) {
    double relative[9];
    matmul_bt(in.rotation_desired, o.ee_rotation, relative, 3, 3, 3);
    rotation::log3(relative, rotation_error);
  }
  Scratch w;
  status = constraint_frame(p, st, in, o, w);
  if (status != STATUS_OK) return status;
  contact_and_bracket(p, st, in, rotation_error, o, w);
  status = task_force(p, st, o, w);
  if (status != STATUS_OK) return status;
  status = joint_torque(p, in, t, o, w);
  if (status != STATUS_OK) return status;
  commit(p, st, in, t, o, w);
  return STATUS_OK;
}

}  // namespace hic::step
