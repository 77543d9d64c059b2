// See plant.hpp. The RK4 stage, operation for operation as hic.sim.integrators
// (rk4_steps, make_contact_function) and hic.sim.environment.compute_friction_force
// compute it; only the order of a few sums differs (J[:3] v and J[:3]ᵀ f as
// running sums over the joints, the RK4 weights accumulated stage by stage),
// so the two agree to round-off.
//
// Per RK4 step of dt, from (q, v) with the contact there already evaluated
// (stage 1 is the previous step's end):
//
//   stage s = 1..4:  a_s = aba(q_s, v_s, τ − J[:3]ᵀ f_s − D v_s)
//                    (q_{s+1}, v_{s+1}) = (q + c_s dt v_s, v + c_s dt a_s),
//                    c = (½, ½, 1); after stage 4 the step's end
//                    (q, v) += dt/6 (k1 + 2 k2 + 2 k3 + k4)
//                    then the kinematics and the contact at the new state.
//
// The contact at a state: the surface's signed distance δ and normal n̂ at
// the end-effector position, λ = k_e δ for δ > 0, f = λ n̂ plus the
// regularised Coulomb friction min(μλ, c‖v_t‖) v_t/‖v_t‖ at the tangential
// velocity v_t of J[:3] v (force on the environment; the robot feels −f).
// The frame Jacobian is computed only in contact: a stage that was in
// contact computes it directly (computeFrameJacobian includes the forward
// kinematics), one that was not runs forwardKinematics and computes it only
// if it finds δ > 0.

#include "plant.hpp"

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/kinematics.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "model.hpp"

namespace pin = pinocchio;

namespace hic::plant {
namespace {

constexpr double NAN_VALUE = std::numeric_limits<double>::quiet_NaN();

// Python's min(a, b): the first argument unless the second is strictly smaller.
double py_min(double a, double b) { return b < a ? b : a; }

}  // namespace

// Pinocchio's algorithms taken as Eigen::Ref: the arguments of the
// instantiations in libpinocchio_default (CMakeLists.txt), not compiled here.
using Ref = Eigen::Ref<const Eigen::VectorXd>;

struct Rk4::State {
  pin::Model model;
  pin::Data data;
  pin::FrameIndex frame = 0;
  Environment environment;
  bool damped = false;
  int nv = 0;
  // q, v at the step's start (the state between calls); q_s, v_s the stage's
  // state; the two RK4 sums; τ held, τ − resistance handed to aba, the
  // resistance J[:3]ᵀ f + D v_s; D.
  Eigen::VectorXd q, v, qs, vs, sum_q, sum_v, tau, total, resist, damping;
  // The frame Jacobian (6 x nv): valid while in_contact. Columns outside the
  // frame's support stay zero (computeFrameJacobian writes the support only).
  pin::Data::Matrix6x jacobian;
  bool in_contact = false;
  double force_normal = 0.0, depth = 0.0;
  double force[3] = {0.0, 0.0, 0.0};
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d degenerate = Eigen::Vector3d::Constant(NAN_VALUE);
  bool degenerate_seen = false;

  // The contact and the stage torque at (q_s, v_s), the placements of `data`
  // up to date; returns δ (NaN where undefined). With `jacobian_ready`
  // false a δ > 0 writes nothing: the caller computes the Jacobian and calls
  // again.
  double stage_torque(bool jacobian_ready) {
    const Eigen::Vector3d& p = data.oMf[frame].translation();
    const Environment& e = environment;
    double depth_here = -1.0;
    double n[3] = {0.0, 0.0, 0.0};
    if (e.surface.kind != hic::surfaces::NONE) {  // the control step's δ and n̂
      const double x[3] = {p[0], p[1], p[2]};
      const bool ok = hic::surfaces::distance_and_normal(e.surface, x, &depth_here, n);
      if (depth_here > 0.0 && !ok) return NAN_VALUE;  // no normal at a centre or on an axis
    }
    const double nx = n[0], ny = n[1], nz = n[2];
    if (!(depth_here > 0.0)) {  // off contact (or δ NaN): τ − D v_s
      force_normal = 0.0;
      depth = std::isnan(depth_here) ? depth_here : 0.0;
      force[0] = force[1] = force[2] = 0.0;
      for (int j = 0; j < nv; ++j) {
        const double r = damped ? damping[j] * vs[j] : 0.0;
        resist[j] = r;
        total[j] = tau[j] - r;
      }
      return depth_here;
    }
    if (!jacobian_ready) return depth_here;
    // λ = k_e δ along n̂; friction at v_t = (I − n̂ n̂ᵀ) J[:3] v_s.
    const double normal_force = e.stiffness * depth_here;
    double fx = normal_force * nx, fy = normal_force * ny, fz = normal_force * nz;
    if (e.friction > 0.0) {
      double wx = 0.0, wy = 0.0, wz = 0.0;
      for (int j = 0; j < nv; ++j) {
        const double vj = vs[j];
        wx += jacobian(0, j) * vj;
        wy += jacobian(1, j) * vj;
        wz += jacobian(2, j) * vj;
      }
      const double along = wx * nx + wy * ny + wz * nz;
      const double tx = wx - along * nx, ty = wy - along * ny, tz = wz - along * nz;
      const double speed = std::sqrt(tx * tx + ty * ty + tz * tz);
      const double bound = e.friction * normal_force;
      if (speed != 0.0 && bound > 0.0) {
        const double scale = py_min(bound, e.slope * speed) / speed;
        fx = fx + scale * tx;
        fy = fy + scale * ty;
        fz = fz + scale * tz;
      }
    }
    force_normal = normal_force;
    depth = depth_here;
    force[0] = fx;
    force[1] = fy;
    force[2] = fz;
    // The resistance J[:3]ᵀ f + D v_s, and τ minus it for aba.
    for (int j = 0; j < nv; ++j) {
      double r = jacobian(0, j) * fx + jacobian(1, j) * fy + jacobian(2, j) * fz;
      if (damped) r += damping[j] * vs[j];
      resist[j] = r;
      total[j] = tau[j] - r;
    }
    return depth_here;
  }

  // Stage `stage` (1-4) with slope (v_s, a) into the RK4 sums; the next
  // stage's state, or after stage 4 the step's end (also the next stage 1).
  void stage_update(const Eigen::VectorXd& acceleration, int stage, double dt) {
    if (stage == 4) {
      const double sixth = dt / 6.0;
      for (int j = 0; j < nv; ++j) {
        q[j] += sixth * (sum_q[j] + vs[j]);
        v[j] += sixth * (sum_v[j] + acceleration[j]);
        qs[j] = q[j];
        vs[j] = v[j];
      }
      return;
    }
    const double weight = stage == 1 ? 1.0 : 2.0;
    const double step = stage < 3 ? 0.5 * dt : dt;
    for (int j = 0; j < nv; ++j) {
      const double slope_q = vs[j], slope_v = acceleration[j];
      if (stage == 1) {
        sum_q[j] = slope_q;
        sum_v[j] = slope_v;
      } else {
        sum_q[j] += weight * slope_q;
        sum_v[j] += weight * slope_v;
      }
      qs[j] = q[j] + step * slope_q;
      vs[j] = v[j] + step * slope_v;
    }
  }

  void frame_jacobian() {
    pin::computeFrameJacobian(model, data, qs, frame, pin::LOCAL_WORLD_ALIGNED, jacobian);
  }

  // A NaN δ: remembered at the first finite position (the surface's normal
  // is undefined there; Python raises its error). At a non-finite position
  // the state has diverged, which the plant's check reports.
  void not_a_number() {
    const Eigen::Vector3d& p = data.oMf[frame].translation();
    if (!degenerate_seen && std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])) {
      degenerate = p;
      degenerate_seen = true;
    }
  }

  int finish(bool contact) {
    in_contact = contact;
    position = data.oMf[frame].translation();
    return degenerate_seen ? STATUS_DEGENERATE : STATUS_OK;
  }
};

Rk4::Rk4(const std::vector<std::string>& kinds, const std::vector<int>& parents,
         const std::vector<double>& axes, const std::vector<double>& placements,
         const std::vector<double>& masses, const std::vector<double>& levers,
         const std::vector<double>& rotational_inertias, const std::vector<double>& armature,
         const std::vector<double>& gravity, int frame_joint,
         const std::vector<double>& frame_placement, const Environment& environment,
         const std::vector<double>& damping)
    : s_(new State) {
  State& s = *s_;
  s.frame = hic::model::build({kinds, parents, axes, placements, masses, levers,
                               rotational_inertias, armature, gravity, frame_joint,
                               frame_placement},
                              s.model);
  if (s.model.nq != s.model.nv)
    throw std::invalid_argument("PlantRk4: the joints must be vector spaces (nq == nv)");
  s.data = pin::Data(s.model);
  const int nv = s.nv = s.model.nv;
  if (environment.surface.kind < hic::surfaces::NONE ||
      environment.surface.kind > hic::surfaces::CYLINDER)
    throw std::invalid_argument("PlantRk4: unknown surface kind");
  s.environment = environment;
  s.damped = !damping.empty();
  if (s.damped && damping.size() != static_cast<std::size_t>(nv))
    throw std::invalid_argument("PlantRk4: the damping must have nv entries (or none)");
  for (Eigen::VectorXd* row :
       {&s.q, &s.v, &s.qs, &s.vs, &s.sum_q, &s.sum_v, &s.tau, &s.total, &s.resist, &s.damping})
    *row = Eigen::VectorXd::Zero(nv);
  for (int j = 0; s.damped && j < nv; ++j) s.damping[j] = damping[j];
  s.jacobian = pin::Data::Matrix6x::Zero(6, nv);
  // The neutral configuration (zero for vector-space joints) until load().
  load(s.q.data(), s.v.data());
}

Rk4::~Rk4() = default;

int Rk4::nq() const { return s_->model.nq; }
int Rk4::nv() const { return s_->nv; }

int Rk4::load(const double* q, const double* v) {
  State& s = *s_;
  for (int j = 0; j < s.nv; ++j) {
    s.q[j] = s.qs[j] = q[j];
    s.v[j] = s.vs[j] = v[j];
    s.tau[j] = 0.0;
  }
  s.degenerate_seen = false;
  s.degenerate.setConstant(NAN_VALUE);
  // The kinematics, then the Jacobian only in contact.
  pin::forwardKinematics(s.model, s.data, s.qs);
  pin::updateFramePlacement(s.model, s.data, s.frame);
  const double depth = s.stage_torque(false);
  bool contact = false;
  if (depth > 0.0) {
    s.frame_jacobian();
    s.stage_torque(true);
    contact = true;
  } else if (std::isnan(depth)) {
    s.not_a_number();
  }
  return s.finish(contact);
}

int Rk4::steps(const double* tau, double dt, std::int64_t count) {
  State& s = *s_;
  for (int j = 0; j < s.nv; ++j) {
    s.tau[j] = tau[j];
    s.total[j] = s.tau[j] - s.resist[j];  // the resistance at the current state
  }
  s.degenerate_seen = false;
  s.degenerate.setConstant(NAN_VALUE);
  bool contact = s.in_contact;
  for (std::int64_t i = 0; i < count; ++i) {
    for (int stage = 1; stage <= 4; ++stage) {
      s.stage_update(pin::aba(s.model, s.data, Ref(s.qs), Ref(s.vs), Ref(s.total)), stage, dt);
      if (contact)
        s.frame_jacobian();
      else
        pin::forwardKinematics(s.model, s.data, s.qs);
      pin::updateFramePlacement(s.model, s.data, s.frame);
      const double depth = s.stage_torque(contact);
      if (depth > 0.0) {
        if (!contact) {  // entering contact: the Jacobian, then the force again
          s.frame_jacobian();
          s.stage_torque(true);
          contact = true;
        }
      } else {
        contact = false;
        if (std::isnan(depth)) s.not_a_number();
      }
    }
  }
  return s.finish(contact);
}

const double* Rk4::q() const { return s_->q.data(); }
const double* Rk4::v() const { return s_->v.data(); }
double Rk4::force_normal() const { return s_->force_normal; }
double Rk4::depth() const { return s_->depth; }
const double* Rk4::force() const { return s_->force; }
const double* Rk4::position() const { return s_->position.data(); }
bool Rk4::in_contact() const { return s_->in_contact; }
const double* Rk4::jacobian() const { return s_->jacobian.data(); }
const double* Rk4::degenerate_position() const { return s_->degenerate.data(); }

}  // namespace hic::plant
