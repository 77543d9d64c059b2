// hic._core.testing: each concept function of the compiled step, bound one
// by one so that tests/test_native_concepts.py can compare it with its
// Python twin on random inputs. Not for use outside the tests (it copies
// every argument).
#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/optional.h>

#include <optional>

#include "bindings.hpp"
#include "contact.hpp"
#include "frame.hpp"
#include "laws.hpp"
#include "schedule.hpp"
#include "step.hpp"
#include "surface_estimate.hpp"
#include "surfaces.hpp"
#include "torque.hpp"

namespace nb = nanobind;

namespace {

using Vec = Eigen::VectorXd;
using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
int size(const Vec& v) { return static_cast<int>(v.size()); }

}  // namespace

void bind_testing(nb::module_& parent) {
  nb::module_ mod = parent.def_submodule("testing", "The compiled step's concept functions.");
  namespace F = hic::surfaces;
  mod.def("distance_and_normal", [](const F::Surface& s, const Vec& x) {
    double distance;
    Vec normal(3);
    const bool ok = F::distance_and_normal(s, x.data(), &distance, normal.data());
    return nb::make_tuple(ok, distance, normal);
  });
  mod.def("normal_rate", [](const F::Surface& s, const Vec& x, const Vec& v) {
    Vec rate(3);
    const bool ok = F::normal_rate(s, x.data(), v.data(), rate.data());
    return nb::make_tuple(ok, rate);
  });
  mod.def("task_normal", [](const Vec& normal_world, int k) {
    Vec normal(k);
    double planar;
    const bool ok = hic::frame::task_normal(normal_world.data(), k, normal.data(), &planar);
    return nb::make_tuple(ok, normal, planar);
  });
  mod.def("task_normal_rate", [](const Vec& normal_world, const Vec& rate_world, int k) {
    Vec normal(k), rate(k);
    double planar;
    hic::frame::task_normal(normal_world.data(), k, normal.data(), &planar);
    hic::frame::task_normal_rate(normal_world.data(), rate_world.data(), k, planar, rate.data());
    return rate;
  });
  mod.def(
      "constraint_rotation",
      [](const Vec& normal, const Vec& vd, std::optional<Vec> previous, double min_speed) {
        const int k = size(normal);
        Mat R(k, k);
        Vec tangent(k);
        hic::frame::constraint_rotation(normal.data(), vd.data(),
                                        previous ? previous->data() : nullptr, min_speed, k,
                                        R.data(), tangent.data());
        return nb::make_tuple(R, tangent);
      },
      nb::arg("normal"), nb::arg("velocity_desired"), nb::arg("previous").none(),
      nb::arg("min_tangential_speed"));
  mod.def("constraint_rotation_rate", [](const Mat& R, const Vec& nrate, const Vec& vd,
                                         const Vec& ad, double min_speed) {
    const int k = static_cast<int>(R.rows());
    Mat rate(k, k);
    hic::frame::constraint_rotation_rate(R.data(), nrate.data(), vd.data(), ad.data(), min_speed,
                                         k, rate.data());
    return rate;
  });
  mod.def("propose_contact", [](const hic::contact::ContactParams& p,
                                const hic::contact::DetectorState& s, const Vec& force,
                                const Vec& normal, double distance) {
    hic::contact::Decision d;
    hic::contact::propose(p, s, force.data(), normal.data(), distance, size(force), &d);
    Vec tared = Eigen::Map<const Vec>(d.tared, size(force));
    return nb::make_tuple(d.in_contact, d.gated, tared, d.next);
  });
  mod.def("release_ticks", &hic::contact::release_ticks);
  mod.def("compute_switch", [](bool in_contact, bool wanted, int candidate_ticks, int dwell_ticks,
                               int release, bool clear) {
    bool next_in_contact;
    int next_candidate;
    hic::contact::compute_switch(in_contact, wanted, candidate_ticks, dwell_ticks, release, clear,
                                 &next_in_contact, &next_candidate);
    return nb::make_tuple(next_in_contact, next_candidate);
  });
  mod.def("selection", [](int m, int normal_row, bool in_contact) {
    Vec s(m), sf(m);
    hic::step::selection(m, normal_row, in_contact, s.data(), sf.data());
    return nb::make_tuple(s, sf);
  });
  mod.def("impedance_force", [](const Vec& damping, const Vec& stiffness, double alpha,
                                const Vec& s, const Vec& sf, const Vec& vd_c, const Vec& v_c,
                                const Vec& pe_c, double force_desired, int normal_row,
                                const Vec& force_c) {
    Vec out(size(s));
    hic::laws::impedance_force(damping.data(), stiffness.data(), alpha, s.data(), sf.data(),
                               vd_c.data(), v_c.data(), pe_c.data(), force_desired, normal_row,
                               force_c.data(), size(s), out.data());
    return out;
  });
  mod.def("model_based_force", [](const Mat& Wc, const Vec& s, const Vec& acc_c, const Vec& imp,
                                  const Vec& bias_c, const Vec& force_c) {
    Vec out(size(s));
    hic::laws::model_based_force(Wc.data(), s.data(), acc_c.data(), imp.data(), bias_c.data(),
                                 force_c.data(), size(s), out.data());
    return out;
  });
  mod.def("dob_reference_force", [](const Mat& Wc, const Vec& s, const Vec& acc_c,
                                    const Vec& imp, const Vec& force_c) {
    Vec out(size(s));
    hic::laws::dob_reference_force(Wc.data(), s.data(), acc_c.data(), imp.data(), force_c.data(),
                                   size(s), out.data());
    return out;
  });
  mod.def("disturbance", [](const Vec& applied, const Mat& W, const Vec& accel, const Vec& f) {
    Vec out(size(applied));
    const bool ok = hic::laws::disturbance(applied.data(), W.data(), accel.data(), f.data(),
                                           size(applied), out.data());
    return nb::make_tuple(ok, out);
  });
  mod.def("qfilter_output", [](const Vec& numerator, const Vec& input, const Vec& z1) {
    Vec out(size(input));
    hic::laws::qfilter_output(numerator.data(), input.data(), z1.data(), size(input), out.data());
    return out;
  });
  mod.def("qfilter_update", [](const Vec& numerator, const Vec& denominator, const Vec& input,
                               const Vec& output, Vec z1, Vec z2) {
    hic::laws::qfilter_update(numerator.data(), denominator.data(), input.data(), output.data(),
                              size(input), z1.data(), z2.data());
    return nb::make_tuple(z1, z2);
  });
  mod.def("posture_torque", [](const Mat& mass, const Vec& nle, const Vec& configuration,
                               const Vec& stiffness, const Vec& damping, const Vec& q,
                               const Vec& v) {
    Vec out(size(v));
    hic::torque::posture_torque(mass.data(), nle.data(), configuration.data(), stiffness.data(),
                                damping.data(), q.data(), v.data(), size(v), out.data());
    return out;
  });
  mod.def("null_space_torque",
          [](const Mat& J, const Mat& W, const Mat& minv_jt, const Vec& torque) {
            Vec out(size(torque));
            hic::torque::null_space_torque(J.data(), W.data(), minv_jt.data(), torque.data(),
                                           static_cast<int>(J.rows()), size(torque), out.data());
            return out;
          });
  mod.def("saturated_torque", [](const Mat& parts, const Vec& limit) {
    const int count = static_cast<int>(parts.rows());
    Vec out(size(limit)), scales(count);
    const bool saturated = hic::torque::saturated_torque(parts.data(), count, limit.data(),
                                                         size(limit), out.data(), scales.data());
    return nb::make_tuple(out, scales, saturated);
  });
  namespace G = hic::schedule;
  mod.def("interpolate_log", [](const Vec& values, double start, double step, double x) {
    return G::interpolate_log(values.data(), size(values), start, step, x);
  });
  mod.def("row_inertias", [](const Mat& inertia, const Mat& rotation) {
    const int m = static_cast<int>(inertia.rows());
    Vec out(m);
    const bool ok = G::row_inertias(inertia.data(), rotation.data(), m, out.data());
    return nb::make_tuple(ok, out);
  });
  mod.def("coupled_damping", [](const Mat& inverse_c, const Vec& damping, double period) {
    return G::coupled_damping(inverse_c.data(), damping.data(), period, size(damping));
  });
  mod.def("schedule_rows",
          [](const G::ScheduleParams& s, bool scheduled, const Mat& inertia, const Mat& rotation,
             const Vec& damping, const Vec& stiffness, double period, int normal_row,
             bool in_contact) {
            const int m = size(damping);
            G::Rows rows;
            G::schedule_rows(s, scheduled, inertia.data(), rotation.data(), damping.data(),
                             stiffness.data(), period, m, normal_row, in_contact, &rows);
            Vec b(m), w(m), low(m), high(m);
            for (int i = 0; i < m; ++i) {
              b[i] = rows.damping[i];
              w[i] = rows.row_inertia[i];
              low[i] = rows.low[i];
              high[i] = rows.high[i];
            }
            return nb::make_tuple(b, w, low, high, rows.unstable, rows.coupling);
          });
  namespace E = hic::surface_estimate;
  mod.def("initial_surface_estimate", [](const E::EstimateParams& p) {
    E::EstimateState s;
    E::initial(p, &s);
    return s;
  });
  mod.def("normal_at", [](const E::EstimateState& s, const Vec& x) {
    Vec normal(3);
    E::normal_at(s, x.data(), normal.data());
    return normal;
  });
  mod.def("band_distance", [](const E::EstimateParams& p, const Vec& x) {
    return E::band_distance(p, x.data());
  });
  mod.def(
      "detector_distance",
      [](const E::EstimateParams& p, const E::EstimateState& s, const Vec& x,
         std::optional<double> gate) {
        return E::detector_distance(p, s, x.data(), gate.has_value(), gate.value_or(0.0));
      },
      nb::arg("params"), nb::arg("state"), nb::arg("point"), nb::arg("distance_gate").none());
  mod.def("update_surface_estimate",
          [](const E::EstimateParams& p, const E::EstimateState& s, const Vec& position,
             const Vec& velocity, const Vec& velocity_desired, const Vec& force,
             bool in_contact) {
            E::EstimateState next;
            E::update(p, s, position.data(), velocity.data(), velocity_desired.data(),
                      force.data(), in_contact, &next);
            return next;
          });
}
