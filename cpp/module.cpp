// hic._core: the compiled control step, Pinocchio calls included, in one call.
//
// `Step` owns a copy of the robot's Pinocchio model (rebuilt joint by joint
// from what Python passes, so this module is header-only Pinocchio and does
// not depend on the ABI of the installed `pin`), its Data, and a reference to
// the controller's float64 buffer `mem` (hic/_kernel.py: params, state, out,
// scratch). `Step.call` checks the inputs' shapes, runs the floor's Pinocchio
// route
//
//   forwardKinematics(q, v, 0) + computeJointJacobians + getFrameJacobian
//   + getFrameClassicalAcceleration + computeMinverse + nonLinearEffects
//   (+ crba for a null-space posture)
//
// and hands the terms to hic::kernel::step_core (cpp/kernel.cpp): Eq. (9),
// the constraint frame of Eqs. (2)-(5), the detector, Eq. (12) and the law of
// Eq. (14) or Eqs. (15)-(19). Python's hic/_fast_shell.py turns a failed
// status into the reference path's exception.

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

#include "kernel.hpp"
#include "model.hpp"
#include "plant.hpp"

namespace nb = nanobind;
namespace pin = pinocchio;

namespace {

using Vector = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using Matrix3 = nb::ndarray<const double, nb::shape<3, 3>, nb::c_contig, nb::device::cpu>;
using Buffer = nb::ndarray<double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

/// A status that is not the kernel's: an input of the wrong shape.
constexpr int STATUS_BAD_SHAPE = -1;

class Step {
 public:
  // The model as hic::model::Description lists it (model.hpp), the
  // controller's buffer `mem` (its params already written) and whether a
  // null-space posture needs M.
  Step(Buffer mem, const std::vector<std::string>& kinds, const std::vector<int>& parents,
       const std::vector<double>& axes, const std::vector<double>& placements,
       const std::vector<double>& masses, const std::vector<double>& levers,
       const std::vector<double>& rotational_inertias, const std::vector<double>& armature,
       const std::vector<double>& gravity, int frame_joint,
       const std::vector<double>& frame_placement, bool posture)
      : mem_(mem), posture_(posture) {
    frame_ = hic::model::build({kinds, parents, axes, placements, masses, levers,
                                rotational_inertias, armature, gravity, frame_joint,
                                frame_placement},
                               model_);
    data_ = pin::Data(model_);
    namespace K = hic::kernel;
    const double* p = mem_.data();
    m_ = static_cast<int>(p[K::P_M]);
    k_ = static_cast<int>(p[K::P_K]);
    pose_ = p[K::P_POSE] > 0.0;
    if (static_cast<int>(p[K::P_NV]) != model_.nv || static_cast<int>(p[K::P_NQ]) != model_.nq)
      throw std::invalid_argument("Step: mem's nq, nv differ from the model's");
    zero_ = Eigen::VectorXd::Zero(model_.nv);
    minv_ = Eigen::MatrixXd::Zero(model_.nv, model_.nv);
    jacobian_ = Eigen::MatrixXd::Zero(6, model_.nv);  // getFrameJacobian writes the support only
    mass_ = Eigen::MatrixXd::Zero(model_.nv, model_.nv);
    identity_ = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>::Identity();
  }

  int nq() const { return model_.nq; }
  int nv() const { return model_.nv; }

  /// One control step: (status, in_contact, saturated, task_scale, contact_gated,
  /// first_contact, force_normal, inertia_regularized), as hic.control.backends.native_layout.step.
  nb::tuple call(Vector q, Vector v, Vector force, Vector position_desired,
                 Vector velocity_desired, Vector acceleration_desired, double force_desired,
                 Matrix3 rotation_desired) {
    const int status = run(q, v, force, position_desired, velocity_desired,
                           acceleration_desired, force_desired, rotation_desired);
    namespace K = hic::kernel;
    const double* f = mem_.data() + static_cast<std::size_t>(mem_.data()[K::P_FLAGS]);
    return nb::make_tuple(status, f[0] > 0.0, f[1] > 0.0, f[2], f[3] > 0.0, f[4] > 0.0, f[5],
                          f[6] > 0.0);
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
      pin::crba(model_, data_, q);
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
          const Vector& vd, const Vector& ad, double fd, const Matrix3& rd) {
    const int nq = model_.nq, nv = model_.nv;
    if (q_in.shape(0) != static_cast<std::size_t>(nq) ||
        v_in.shape(0) != static_cast<std::size_t>(nv) ||
        force.shape(0) != static_cast<std::size_t>(k_) ||
        pd.shape(0) != static_cast<std::size_t>(k_) ||
        vd.shape(0) != static_cast<std::size_t>(m_) || ad.shape(0) != static_cast<std::size_t>(m_))
      return STATUS_BAD_SHAPE;
    // A non-finite q or v only makes Pinocchio's results NaN: the kernel
    // checks q and v first and returns STATUS_BAD_INPUT before it uses them.
    const Eigen::Map<const Eigen::VectorXd> q(q_in.data(), nq), v(v_in.data(), nv);
    compute_terms(q, v, posture_);
    const Eigen::Matrix4d placement = data_.oMf[frame_].toHomogeneousMatrix();
    const double* rotation = pose_ ? rd.data() : identity_.data();
    return hic::kernel::step_core(mem_.data(), q_in.data(), v_in.data(), force.data(), pd.data(),
                                  vd.data(), ad.data(), fd, rotation, jacobian_.data(),
                                  drift_.data(), minv_.data(), data_.nle.data(),
                                  mass_.data(), placement.data());
  }

  Buffer mem_;
  bool posture_;
  pin::Model model_;
  pin::Data data_;
  pin::FrameIndex frame_ = 0;
  int m_ = 0, k_ = 0;
  bool pose_ = false;
  Eigen::VectorXd zero_;
  Eigen::MatrixXd jacobian_;
  Eigen::Matrix<double, 6, 1> drift_;
  Eigen::MatrixXd mass_;
  Eigen::MatrixXd minv_;
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> identity_;
};

}  // namespace

NB_MODULE(_core, mod) {
  namespace K = hic::kernel;
  mod.doc() = "hic's compiled control step (Pinocchio and the kernel in C++).";
  mod.attr("STATUS_BAD_SHAPE") = STATUS_BAD_SHAPE;
#if defined(__clang__)
  mod.attr("COMPILER") = "clang " __clang_version__ " " HIC_OPTIMIZATION;
#elif defined(__GNUC__)
  mod.attr("COMPILER") = "g++ " __VERSION__ " " HIC_OPTIMIZATION;
#else
  mod.attr("COMPILER") = "unknown compiler " HIC_OPTIMIZATION;
#endif
  // The kernel's layout constants, checked against hic.control.backends.native_layout's in the tests.
  nb::dict constants;
  constants["NV_MAX"] = K::NV_MAX;
  constants["P_M"] = K::P_M;
  constants["P_K"] = K::P_K;
  constants["P_NV"] = K::P_NV;
  constants["P_NQ"] = K::P_NQ;
  constants["P_NORMAL_ROW"] = K::P_NORMAL_ROW;
  constants["P_POSE"] = K::P_POSE;
  constants["P_ROTATING"] = K::P_ROTATING;
  constants["P_SURFACE"] = K::P_SURFACE;
  constants["P_FLAT"] = K::P_FLAT;
  constants["P_LAW"] = K::P_LAW;
  constants["P_POSTURE"] = K::P_POSTURE;
  constants["P_MAX_INERTIA"] = K::P_MAX_INERTIA;
  constants["P_ALPHA"] = K::P_ALPHA;
  constants["P_MIN_SPEED"] = K::P_MIN_SPEED;
  constants["P_ON"] = K::P_ON;
  constants["P_OFF"] = K::P_OFF;
  constants["P_NOISE_FACTOR"] = K::P_NOISE_FACTOR;
  constants["P_NOISE_STD"] = K::P_NOISE_STD;
  constants["P_HAS_NOISE_STD"] = K::P_HAS_NOISE_STD;
  constants["P_DWELL"] = K::P_DWELL;
  constants["P_SMOOTHING"] = K::P_SMOOTHING;
  constants["P_GATE"] = K::P_GATE;
  constants["P_HAS_GATE"] = K::P_HAS_GATE;
  constants["P_AUTO_TARE"] = K::P_AUTO_TARE;
  constants["P_MAX_SAMPLES"] = K::P_MAX_SAMPLES;
  constants["P_FREE_FORCE"] = K::P_FREE_FORCE;
  constants["P_PERIOD"] = K::P_PERIOD;
  constants["P_B0"] = K::P_B0;
  constants["P_B1"] = K::P_B1;
  constants["P_B2"] = K::P_B2;
  constants["P_A1"] = K::P_A1;
  constants["P_A2"] = K::P_A2;
  constants["P_SURF"] = K::P_SURF;
  constants["P_DAMP0"] = K::P_DAMP0;
  constants["P_DAMP1"] = K::P_DAMP1;
  constants["P_STIFF"] = K::P_STIFF;
  constants["P_LIMIT"] = K::P_LIMIT;
  constants["P_Q0"] = K::P_Q0;
  constants["P_KQ"] = K::P_KQ;
  constants["P_DQ"] = K::P_DQ;
  constants["P_NORMAL_ONLY"] = K::P_NORMAL_ONLY;
  constants["P_TRUSTED"] = K::P_TRUSTED;
  constants["P_OUT"] = K::P_OUT;
  constants["P_FLAGS"] = K::P_FLAGS;
  constants["P_WORK"] = K::P_WORK;
  constants["P_SIZE"] = K::P_SIZE;
  constants["SURFACE_PLANE"] = K::SURFACE_PLANE;
  constants["SURFACE_SPHERE"] = K::SURFACE_SPHERE;
  constants["SURFACE_CYLINDER"] = K::SURFACE_CYLINDER;
  constants["LAW_MODEL_BASED"] = K::LAW_MODEL_BASED;
  constants["LAW_DOB"] = K::LAW_DOB;
  constants["S_TANGENT"] = K::S_TANGENT;
  constants["S_HAS_TANGENT"] = K::S_HAS_TANGENT;
  constants["S_IN_CONTACT"] = K::S_IN_CONTACT;
  constants["S_CANDIDATE"] = K::S_CANDIDATE;
  constants["S_FILTERED"] = K::S_FILTERED;
  constants["S_BIAS"] = K::S_BIAS;
  constants["S_VARIANCE"] = K::S_VARIANCE;
  constants["S_SAMPLES"] = K::S_SAMPLES;
  constants["S_FIXED_BIAS"] = K::S_FIXED_BIAS;
  constants["S_HAS_FIXED_BIAS"] = K::S_HAS_FIXED_BIAS;
  constants["S_PREV_VELOCITY"] = K::S_PREV_VELOCITY;
  constants["S_HAS_PREV"] = K::S_HAS_PREV;
  constants["S_APPLIED"] = K::S_APPLIED;
  constants["S_HAS_APPLIED"] = K::S_HAS_APPLIED;
  constants["S_ESTIMATE"] = K::S_ESTIMATE;
  constants["S_Z1"] = K::S_Z1;
  constants["S_Z2"] = K::S_Z2;
  constants["S_FORCE_LAST"] = K::S_FORCE_LAST;
  constants["S_SIZE"] = K::S_SIZE;
  constants["STATUS_OK"] = K::STATUS_OK;
  constants["STATUS_BAD_INPUT"] = K::STATUS_BAD_INPUT;
  constants["STATUS_DEGENERATE"] = K::STATUS_DEGENERATE;
  constants["STATUS_SINGULAR"] = K::STATUS_SINGULAR;
  constants["STATUS_BAD_DISTURBANCE"] = K::STATUS_BAD_DISTURBANCE;
  constants["STATUS_BAD_TORQUE"] = K::STATUS_BAD_TORQUE;
  constants["STATUS_BAD_ROTATION"] = K::STATUS_BAD_ROTATION;
  constants["STATUS_BAD_FORCE"] = K::STATUS_BAD_FORCE;
  constants["FORCE_SQUARED_FAST"] = K::FORCE_SQUARED_FAST;
  constants["ROTATION_TOLERANCE"] = K::ROTATION_TOLERANCE;
  constants["LOG3_PRECISION"] = K::LOG3_PRECISION;
  mod.attr("CONSTANTS") = constants;
  mod.def(
      "log3",
      [](Matrix3 rotation) {
        double out[3];
        K::rotation_log(rotation.data(), out);
        return nb::make_tuple(out[0], out[1], out[2]);
      },
      nb::arg("rotation").noconvert(), "The kernel's log3 of a rotation (3x3, C order).");
  mod.def(
      "is_rotation", [](Matrix3 rotation) { return K::is_rotation(rotation.data()); },
      nb::arg("matrix").noconvert(), "The kernel's check of a reference rotation.");
  nb::class_<Step>(mod, "Step")
      .def(nb::init<Buffer, const std::vector<std::string>&, const std::vector<int>&,
                    const std::vector<double>&, const std::vector<double>&,
                    const std::vector<double>&, const std::vector<double>&,
                    const std::vector<double>&, const std::vector<double>&,
                    const std::vector<double>&, int, const std::vector<double>&, bool>(),
           nb::arg("mem"), nb::arg("kinds"), nb::arg("parents"), nb::arg("axes"),
           nb::arg("placements"), nb::arg("masses"), nb::arg("levers"),
           nb::arg("rotational_inertias"), nb::arg("armature"), nb::arg("gravity"),
           nb::arg("frame_joint"), nb::arg("frame_placement"), nb::arg("posture"))
      .def_prop_ro("nq", &Step::nq)
      .def_prop_ro("nv", &Step::nv)
      .def("call", &Step::call, nb::arg("q").noconvert(), nb::arg("v").noconvert(),
           nb::arg("force").noconvert(), nb::arg("position_desired").noconvert(),
           nb::arg("velocity_desired").noconvert(), nb::arg("acceleration_desired").noconvert(),
           nb::arg("force_desired"), nb::arg("rotation_desired").noconvert())
      .def("terms", &Step::terms, nb::arg("q"), nb::arg("v"));
  bind_plant(mod);
}
