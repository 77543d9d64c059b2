// hic._core: the compiled control step, Pinocchio calls included, in one call.
//
// `Step` owns a copy of the robot's Pinocchio model (rebuilt joint by joint
// from what Python passes; the algorithms are libpinocchio_default's
// instantiations, CMakeLists.txt says why), its Data, and the step's
// typed Params, State and Output (step_types.hpp). `Step.call` checks the
// inputs' shapes, runs the floor's Pinocchio route
//
//   forwardKinematics(q, v, 0) + computeJointJacobians + getFrameJacobian
//   + getFrameClassicalAcceleration + computeMinverse + nonLinearEffects
//   (+ crba for a null-space posture)
//
// and hands the terms to hic::step::step_core (step.cpp). `Step` is the
// Kernel that hic._core.Shell (step_shell.hpp, the one-call fast path) runs;
// Python's hic/control/backends/native_shell.py turns a failed status into
// the readable step's exception.

#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/cholesky.hpp>

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "model.hpp"
#include "rotation.hpp"
#include "step.hpp"
#include "step_shell.hpp"
#include "surface_estimate.hpp"

namespace nb = nanobind;
namespace pin = pinocchio;

namespace {

using Vector = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using Matrix3 = nb::ndarray<const double, nb::shape<3, 3>, nb::c_contig, nb::device::cpu>;
namespace S = hic::step;

class Step : public hic::shell::Kernel {
 public:
  // The step's constants and the model as hic::model::Description lists it (model.hpp).
  Step(const S::Params& params, const std::vector<std::string>& kinds,
       const std::vector<int>& parents, const std::vector<double>& axes,
       const std::vector<double>& placements, const std::vector<double>& masses,
       const std::vector<double>& levers, const std::vector<double>& rotational_inertias,
       const std::vector<double>& armature, const std::vector<double>& gravity,
       int frame_joint, const std::vector<double>& frame_placement)
      : params_(params), output_(params.m, params.nv, params.nq) {
    frame_ = hic::model::build({kinds, parents, axes, placements, masses, levers,
                                rotational_inertias, armature, gravity, frame_joint,
                                frame_placement},
                               model_);
    data_ = pin::Data(model_);
    if (params_.nv != model_.nv || params_.nq != model_.nq)
      throw std::invalid_argument("Step: the params' nq, nv differ from the model's");
    if (model_.nv > S::NV_MAX || model_.nq > S::NQ_MAX)
      throw std::invalid_argument("Step: more than NV_MAX joint velocities");
    if (!(params_.m == 2 || params_.m == 3 || params_.m == 6) ||
        !(params_.k == 2 || params_.k == 3) || params_.normal_row != params_.k - 1)
      throw std::invalid_argument("Step: m must be 2, 3 or 6, k 2 or 3, normal_row k - 1");
    zero_ = Eigen::VectorXd::Zero(model_.nv);
    minv_ = Eigen::MatrixXd::Zero(model_.nv, model_.nv);
    jacobian_ = pin::Data::Matrix6x::Zero(6, model_.nv);  // getFrameJacobian writes the support only
    mass_ = Eigen::MatrixXd::Zero(model_.nv, model_.nv);
    identity_ = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>::Identity();
    reset();
  }

  // The state of a step that has not run: nothing held, the surface
  // estimate (if any) at the prior.
  void reset() {
    state_ = S::State();
    if (params_.surface_estimate.enabled)
      hic::surface_estimate::initial(params_.surface_estimate, &state_.surface_estimate);
  }

  int nq() const { return model_.nq; }
  int nv() const { return model_.nv; }

  /// One control step: (status, in_contact, saturated, task_scale, contact_gated,
  /// force_normal, inertia_regularized); the arrays in `output`.
  template <bool Trusted>
  nb::tuple call(Vector q, Vector v, Vector force, Vector position_desired,
                 Vector velocity_desired, Vector acceleration_desired, double force_desired,
                 Matrix3 rotation_desired) {
    const int status = run(q, v, force, position_desired, velocity_desired,
                           acceleration_desired, force_desired, rotation_desired, Trusted);
    const S::Output& o = output_;
    return nb::make_tuple(status, o.in_contact, o.saturated, o.task_scale, o.contact_gated,
                          o.force_normal, o.inertia_regularized);
  }

  /// The Pinocchio terms at (q, v), as the step computes them (for the tests):
  /// (J (6 x nv, LOCAL_WORLD_ALIGNED), J̇q̇ (6), M⁻¹, h, M, placement (4x4)).
  nb::tuple terms(Vector q_in, Vector v_in) {
    const Eigen::Map<const Eigen::VectorXd> q(q_in.data(), model_.nq), v(v_in.data(), model_.nv);
    if (q_in.shape(0) != static_cast<std::size_t>(model_.nq) ||
        v_in.shape(0) != static_cast<std::size_t>(model_.nv))
      throw std::invalid_argument("terms: q or v has the wrong size");
    compute_terms(q, v, true);
    Eigen::MatrixXd minv = minv_;
    minv.triangularView<Eigen::StrictlyLower>() = minv.transpose();
    return nb::make_tuple(Eigen::MatrixXd(jacobian_), Eigen::VectorXd(drift_), minv,
                          Eigen::VectorXd(data_.nle), Eigen::MatrixXd(mass_),
                          Eigen::Matrix4d(data_.oMf[frame_].toHomogeneousMatrix()));
  }

  const S::Params& kernel_params() const override { return params_; }
  const S::Output& kernel_output() const override { return output_; }

  // Pinocchio at (q, v), then the step (inputs of the step's sizes).
  int run_inputs(const S::Inputs& in) override {
    // A non-finite q or v only makes Pinocchio's results NaN: the step
    // checks q and v first and returns STATUS_BAD_INPUT before it uses them.
    const Eigen::Map<const Eigen::VectorXd> q(in.q, model_.nq), v(in.v, model_.nv);
    compute_terms(q, v, params_.has_posture);
    const Eigen::Matrix4d placement = data_.oMf[frame_].toHomogeneousMatrix();
    const S::Terms terms{jacobian_.data(), drift_.data(), minv_.data(),
                         data_.nle.data(), mass_.data(), placement.data()};
    return S::step_core(params_, state_, output_, in, terms);
  }

  S::Params params_;
  S::State state_;
  S::Output output_;

 private:
  void compute_terms(const Eigen::Map<const Eigen::VectorXd>& q,
                     const Eigen::Map<const Eigen::VectorXd>& v, bool mass) {
    pin::forwardKinematics(model_, data_, q, v, zero_);
    pin::computeJointJacobians(model_, data_);
    pin::getFrameJacobian(model_, data_, frame_, pin::LOCAL_WORLD_ALIGNED, jacobian_);
    drift_ = pin::getFrameClassicalAcceleration(model_, data_, frame_, pin::LOCAL_WORLD_ALIGNED)
                 .toVector();
    if (mass) {
      // A posture needs M: crba (the upper triangle), then M⁻¹ from its sparse
      // Cholesky factor, as the reference step does, instead of a second pass.
      pin::crba(model_, data_, Eigen::Ref<const Eigen::VectorXd>(q));
      mass_ = data_.M;
      mass_.triangularView<Eigen::StrictlyLower>() = mass_.transpose();
      pin::cholesky::decompose(model_, data_);
      pin::cholesky::computeMinv(model_, data_, minv_);
    } else {
      pin::computeMinverse(model_, data_, q);  // the upper triangle
      minv_ = data_.Minv;  // Data::Minv is row-major; the kernel reads column-major
    }
    pin::nonLinearEffects(model_, data_, q, v);
  }

  int run(const Vector& q_in, const Vector& v_in, const Vector& force, const Vector& pd,
          const Vector& vd, const Vector& ad, double fd, const Matrix3& rd, bool trusted) {
    const int nq = model_.nq, nv = model_.nv;
    const std::size_t k = static_cast<std::size_t>(params_.k);
    const std::size_t m = static_cast<std::size_t>(params_.m);
    if (q_in.shape(0) != static_cast<std::size_t>(nq) ||
        v_in.shape(0) != static_cast<std::size_t>(nv) || force.shape(0) != k ||
        pd.shape(0) != k || vd.shape(0) != m || ad.shape(0) != m)
      return S::STATUS_BAD_SHAPE;
    return run_inputs({q_in.data(), v_in.data(), force.data(), pd.data(), vd.data(), ad.data(),
                       fd, params_.pose ? rd.data() : identity_.data(), trusted});
  }

  pin::Model model_;
  pin::Data data_;
  pin::FrameIndex frame_ = 0;
  Eigen::VectorXd zero_;
  pin::Data::Matrix6x jacobian_;  // the type of libpinocchio's instantiation
  Eigen::Matrix<double, 6, 1> drift_;
  Eigen::MatrixXd mass_;
  Eigen::MatrixXd minv_;
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> identity_;
};

}  // namespace

NB_MODULE(_core, mod) {
  mod.doc() = "hic's compiled control step (Pinocchio and the step in C++) and plant.";
#if defined(__clang__)
  mod.attr("COMPILER") = "clang " __clang_version__ " " HIC_OPTIMIZATION;
#elif defined(__GNUC__)
  mod.attr("COMPILER") = "g++ " __VERSION__ " " HIC_OPTIMIZATION;
#else
  mod.attr("COMPILER") = "unknown compiler " HIC_OPTIMIZATION;
#endif
  bind_step_types(mod);
  hic::shell::bind_shell(mod);  // Kernel, Step's base, first
  mod.def(
      "log3",
      [](Matrix3 rotation) {
        double out[3];
        hic::rotation::log3(rotation.data(), out);
        return nb::make_tuple(out[0], out[1], out[2]);
      },
      nb::arg("rotation").noconvert(), "The step's log3 of a rotation (3x3, C order).");
  mod.def(
      "is_rotation", [](Matrix3 rotation) { return hic::rotation::is_rotation(rotation.data()); },
      nb::arg("matrix").noconvert(), "The step's check of a reference rotation.");
  nb::class_<Step, hic::shell::Kernel>(mod, "Step", "One controller's compiled step: its model, params, state, output.")
      .def(nb::init<const S::Params&, const std::vector<std::string>&, const std::vector<int>&,
                    const std::vector<double>&, const std::vector<double>&,
                    const std::vector<double>&, const std::vector<double>&,
                    const std::vector<double>&, const std::vector<double>&,
                    const std::vector<double>&, int, const std::vector<double>&>(),
           nb::arg("params"), nb::arg("kinds"), nb::arg("parents"), nb::arg("axes"),
           nb::arg("placements"), nb::arg("masses"), nb::arg("levers"),
           nb::arg("rotational_inertias"), nb::arg("armature"), nb::arg("gravity"),
           nb::arg("frame_joint"), nb::arg("frame_placement"))
      .def_prop_ro("nq", &Step::nq)
      .def_prop_ro("nv", &Step::nv)
      .def_prop_ro(
          "params", [](Step& s) -> const S::Params& { return s.params_; },
          nb::rv_policy::reference_internal, "The step's constants (read them only).")
      .def_prop_ro(
          "state", [](Step& s) -> S::State& { return s.state_; },
          nb::rv_policy::reference_internal, "The step's live state.")
      .def_prop_ro(
          "output", [](Step& s) -> S::Output& { return s.output_; },
          nb::rv_policy::reference_internal, "The last step's results (live).")
      .def("call", &Step::call<false>, nb::arg("q").noconvert(), nb::arg("v").noconvert(),
           nb::arg("force").noconvert(), nb::arg("position_desired").noconvert(),
           nb::arg("velocity_desired").noconvert(), nb::arg("acceleration_desired").noconvert(),
           nb::arg("force_desired"), nb::arg("rotation_desired").noconvert(),
           "One step; checks the force and R_d itself.")
      .def("call_trusted", &Step::call<true>, nb::arg("q").noconvert(),
           nb::arg("v").noconvert(), nb::arg("force").noconvert(),
           nb::arg("position_desired").noconvert(), nb::arg("velocity_desired").noconvert(),
           nb::arg("acceleration_desired").noconvert(), nb::arg("force_desired"),
           nb::arg("rotation_desired").noconvert(),
           "One step on a force and R_d the caller validated.")
      .def("reset", &Step::reset,
           "Forget the state; the surface estimate (if any) starts again at the prior.")
      .def("terms", &Step::terms, nb::arg("q"), nb::arg("v"));
  bind_testing(mod);
  bind_plant(mod);
}
