// Test harness (not shipped): hic::kernel::step_core on numpy arrays, and
// the constants of kernel.hpp, for tests/test_kernel_cpp.py.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <chrono>
#include <string>

#include "kernel.hpp"

namespace nb = nanobind;
namespace K = hic::kernel;

namespace {

using Mem = nb::ndarray<double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using Vector = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using RowMajor = nb::ndarray<const double, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using ColMajor = nb::ndarray<const double, nb::ndim<2>, nb::f_contig, nb::device::cpu>;

void require(bool condition, const std::string& what) {
  if (!condition) throw nb::value_error(what.c_str());
}

// The sizes step_core reads, checked against mem's own parameters.
void check_shapes(const Mem& mem, const Vector& q, const Vector& v, const Vector& force,
                  const Vector& pd, const Vector& vd, const Vector& ad, const RowMajor& rd,
                  const ColMajor& J6, const Vector& drift6, const ColMajor& Minv,
                  const Vector& nle, const ColMajor& M, const ColMajor& placement) {
  require(mem.shape(0) > static_cast<size_t>(K::P_SIZE + K::S_SIZE), "mem is too short");
  const double* p = mem.data();
  const size_t m = static_cast<size_t>(p[K::P_M]);
  const size_t k = static_cast<size_t>(p[K::P_K]);
  const size_t nv = static_cast<size_t>(p[K::P_NV]);
  const size_t nq = static_cast<size_t>(p[K::P_NQ]);
  require(mem.shape(0) >= static_cast<size_t>(p[K::P_WORK]), "mem is shorter than its layout");
  require(q.shape(0) == nq && v.shape(0) == nv, "q or v has the wrong size");
  require(force.shape(0) >= k && pd.shape(0) >= k, "force or position_desired is too short");
  require(vd.shape(0) >= m && ad.shape(0) >= m, "velocity or acceleration is too short");
  require(rd.shape(0) == 3 && rd.shape(1) == 3, "rotation_desired is not 3x3");
  require(J6.shape(0) == 6 && J6.shape(1) == nv, "J6 is not 6 x nv");
  require(drift6.shape(0) == 6 && nle.shape(0) == nv, "drift6 or nle has the wrong size");
  require(Minv.shape(0) == nv && Minv.shape(1) == nv, "Minv is not nv x nv");
  require(M.shape(0) == nv && M.shape(1) == nv, "M is not nv x nv");
  require(placement.shape(0) == 4 && placement.shape(1) == 4, "placement is not 4x4");
}

int step(Mem mem, Vector q, Vector v, Vector force, Vector pd, Vector vd, Vector ad, double fd,
         RowMajor rd, ColMajor J6, Vector drift6, ColMajor Minv, Vector nle, ColMajor M,
         ColMajor placement) {
  check_shapes(mem, q, v, force, pd, vd, ad, rd, J6, drift6, Minv, nle, M, placement);
  return K::step_core(mem.data(), q.data(), v.data(), force.data(), pd.data(), vd.data(),
                      ad.data(), fd, rd.data(), J6.data(), drift6.data(), Minv.data(),
                      nle.data(), M.data(), placement.data());
}

// Nanoseconds per call of step_core alone, `calls` calls in a row on `mem`
// (the state evolves from call to call; the inputs stay the same).
double time_step(Mem mem, Vector q, Vector v, Vector force, Vector pd, Vector vd, Vector ad,
                 double fd, RowMajor rd, ColMajor J6, Vector drift6, ColMajor Minv, Vector nle,
                 ColMajor M, ColMajor placement, int calls) {
  check_shapes(mem, q, v, force, pd, vd, ad, rd, J6, drift6, Minv, nle, M, placement);
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < calls; ++i)
    K::step_core(mem.data(), q.data(), v.data(), force.data(), pd.data(), vd.data(), ad.data(),
                 fd, rd.data(), J6.data(), drift6.data(), Minv.data(), nle.data(), M.data(),
                 placement.data());
  const auto stop = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::nano>(stop - start).count() / calls;
}

nb::dict constants() {
  nb::dict d;
  d["NV_MAX"] = K::NV_MAX;
  d["P_M"] = K::P_M;
  d["P_K"] = K::P_K;
  d["P_NV"] = K::P_NV;
  d["P_NQ"] = K::P_NQ;
  d["P_NORMAL_ROW"] = K::P_NORMAL_ROW;
  d["P_POSE"] = K::P_POSE;
  d["P_ROTATING"] = K::P_ROTATING;
  d["P_SURFACE"] = K::P_SURFACE;
  d["P_FLAT"] = K::P_FLAT;
  d["P_LAW"] = K::P_LAW;
  d["P_POSTURE"] = K::P_POSTURE;
  d["P_MAX_INERTIA"] = K::P_MAX_INERTIA;
  d["P_ALPHA"] = K::P_ALPHA;
  d["P_MIN_SPEED"] = K::P_MIN_SPEED;
  d["P_ON"] = K::P_ON;
  d["P_OFF"] = K::P_OFF;
  d["P_NOISE_FACTOR"] = K::P_NOISE_FACTOR;
  d["P_NOISE_STD"] = K::P_NOISE_STD;
  d["P_HAS_NOISE_STD"] = K::P_HAS_NOISE_STD;
  d["P_DWELL"] = K::P_DWELL;
  d["P_SMOOTHING"] = K::P_SMOOTHING;
  d["P_GATE"] = K::P_GATE;
  d["P_HAS_GATE"] = K::P_HAS_GATE;
  d["P_AUTO_TARE"] = K::P_AUTO_TARE;
  d["P_MAX_SAMPLES"] = K::P_MAX_SAMPLES;
  d["P_FREE_FORCE"] = K::P_FREE_FORCE;
  d["P_PERIOD"] = K::P_PERIOD;
  d["P_B0"] = K::P_B0;
  d["P_B1"] = K::P_B1;
  d["P_B2"] = K::P_B2;
  d["P_A1"] = K::P_A1;
  d["P_A2"] = K::P_A2;
  d["P_SURF"] = K::P_SURF;
  d["P_DAMP0"] = K::P_DAMP0;
  d["P_DAMP1"] = K::P_DAMP1;
  d["P_STIFF"] = K::P_STIFF;
  d["P_LIMIT"] = K::P_LIMIT;
  d["P_Q0"] = K::P_Q0;
  d["P_KQ"] = K::P_KQ;
  d["P_DQ"] = K::P_DQ;
  d["P_NORMAL_ONLY"] = K::P_NORMAL_ONLY;
  d["P_TRUSTED"] = K::P_TRUSTED;
  d["P_OUT"] = K::P_OUT;
  d["P_FLAGS"] = K::P_FLAGS;
  d["P_WORK"] = K::P_WORK;
  d["P_SIZE"] = K::P_SIZE;
  d["SURFACE_PLANE"] = K::SURFACE_PLANE;
  d["SURFACE_SPHERE"] = K::SURFACE_SPHERE;
  d["SURFACE_CYLINDER"] = K::SURFACE_CYLINDER;
  d["LAW_MODEL_BASED"] = K::LAW_MODEL_BASED;
  d["LAW_DOB"] = K::LAW_DOB;
  d["S_TANGENT"] = K::S_TANGENT;
  d["S_HAS_TANGENT"] = K::S_HAS_TANGENT;
  d["S_IN_CONTACT"] = K::S_IN_CONTACT;
  d["S_CANDIDATE"] = K::S_CANDIDATE;
  d["S_FILTERED"] = K::S_FILTERED;
  d["S_BIAS"] = K::S_BIAS;
  d["S_VARIANCE"] = K::S_VARIANCE;
  d["S_SAMPLES"] = K::S_SAMPLES;
  d["S_FIXED_BIAS"] = K::S_FIXED_BIAS;
  d["S_HAS_FIXED_BIAS"] = K::S_HAS_FIXED_BIAS;
  d["S_PREV_VELOCITY"] = K::S_PREV_VELOCITY;
  d["S_HAS_PREV"] = K::S_HAS_PREV;
  d["S_APPLIED"] = K::S_APPLIED;
  d["S_HAS_APPLIED"] = K::S_HAS_APPLIED;
  d["S_ESTIMATE"] = K::S_ESTIMATE;
  d["S_Z1"] = K::S_Z1;
  d["S_Z2"] = K::S_Z2;
  d["S_FORCE_LAST"] = K::S_FORCE_LAST;
  d["S_SIZE"] = K::S_SIZE;
  d["STATUS_OK"] = K::STATUS_OK;
  d["STATUS_BAD_INPUT"] = K::STATUS_BAD_INPUT;
  d["STATUS_DEGENERATE"] = K::STATUS_DEGENERATE;
  d["STATUS_SINGULAR"] = K::STATUS_SINGULAR;
  d["STATUS_BAD_DISTURBANCE"] = K::STATUS_BAD_DISTURBANCE;
  d["STATUS_BAD_TORQUE"] = K::STATUS_BAD_TORQUE;
  d["STATUS_BAD_ROTATION"] = K::STATUS_BAD_ROTATION;
  d["STATUS_BAD_FORCE"] = K::STATUS_BAD_FORCE;
  d["FORCE_SQUARED_FAST"] = K::FORCE_SQUARED_FAST;
  d["ROTATION_TOLERANCE"] = K::ROTATION_TOLERANCE;
  d["LOG3_PRECISION"] = K::LOG3_PRECISION;
  return d;
}

}  // namespace

NB_MODULE(kernel_harness, module) {
  module.doc() = "Test harness of hic's C++ kernel core (hic::kernel::step_core).";
  module.def("step", &step, "One control step on mem (C-contiguous, written in place); the status.");
  module.def("time_step", &time_step, "Nanoseconds per step_core call, `calls` calls in a row.");
  module.attr("constants") = constants();
}
