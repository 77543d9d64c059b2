// hic._core.Surface, ContactParams, Params, DetectorState, State, Output:
// the typed structs of step_types.hpp for Python. Scalars are attributes,
// fixed arrays are numpy views of the struct's own storage (writable for
// Params and State, read-only for Output), alive as long as the struct.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <cstring>
#include <new>

#include "bindings.hpp"
#include "step_types.hpp"

namespace nb = nanobind;

namespace {

using Array = nb::ndarray<nb::numpy, double, nb::ndim<1>>;

// A writable numpy view of a member array of the object `self`.
template <class C, std::size_t N>
void array(nb::class_<C>& cls, const char* name, double (C::*member)[N], const char* doc) {
  cls.def_prop_ro(
      name,
      [member](nb::handle self) {
        C& c = nb::cast<C&>(self);
        return Array(c.*member, {N}, self);
      },
      doc);
}

// State and DetectorState are plain data: pickled (and deep-copied) as
// their bytes; snapshot() and restore() do the same on a live object.
template <class C>
void plain_data(nb::class_<C>& cls) {
  const auto snapshot = [](const C& c) {
    return nb::bytes(reinterpret_cast<const char*>(&c), sizeof(C));
  };
  const auto restore = [](C& c, nb::bytes data) {
    if (data.size() != sizeof(C)) throw std::invalid_argument("state of another build");
    std::memcpy(static_cast<void*>(&c), data.c_str(), sizeof(C));
  };
  cls.def("snapshot", snapshot, "The state's bytes.")
      .def("restore", restore, nb::arg("data"), "Set the state from snapshot()'s bytes.")
      .def("__getstate__", snapshot)
      .def("__setstate__", [restore](C& c, nb::bytes data) {
        new (&c) C();
        restore(c, data);
      });
}

}  // namespace

void bind_step_types(nb::module_& mod) {
  namespace S = hic::step;
  namespace F = hic::surfaces;
  mod.attr("NV_MAX") = S::NV_MAX;
  mod.attr("SURFACE_NONE") = F::NONE;
  mod.attr("SURFACE_PLANE") = F::PLANE;
  mod.attr("SURFACE_SPHERE") = F::SPHERE;
  mod.attr("SURFACE_CYLINDER") = F::CYLINDER;
  mod.attr("BEHIND_SURFACE_FACTOR") = S::BEHIND_SURFACE_FACTOR;
  mod.attr("OFF_FACTOR") = S::OFF_FACTOR;
  nb::enum_<S::Status>(mod, "Status", "What a compiled step returns (cpp/step_types.hpp).")
      .value("OK", S::STATUS_OK)
      .value("BAD_INPUT", S::STATUS_BAD_INPUT)
      .value("DEGENERATE", S::STATUS_DEGENERATE)
      .value("SINGULAR", S::STATUS_SINGULAR)
      .value("BAD_DISTURBANCE", S::STATUS_BAD_DISTURBANCE)
      .value("BAD_TORQUE", S::STATUS_BAD_TORQUE)
      .value("BAD_ROTATION", S::STATUS_BAD_ROTATION)
      .value("BAD_FORCE", S::STATUS_BAD_FORCE)
      .value("BAD_SHAPE", S::STATUS_BAD_SHAPE);

  nb::class_<F::Surface> surface(mod, "Surface",
                                 "A closed-form surface (cpp/surfaces.hpp): plane, sphere, cylinder.");
  surface.def(nb::init<>())
      .def_rw("kind", &F::Surface::kind, "SURFACE_NONE, _PLANE, _SPHERE or _CYLINDER.")
      .def_rw("offset", &F::Surface::offset, "Plane: b of φ = a·x + b.")
      .def_rw("gradient_norm", &F::Surface::gradient_norm, "Plane: ‖a‖.")
      .def_rw("radius", &F::Surface::radius, "Sphere, cylinder: the radius [m].");
  array(surface, "vector", &F::Surface::vector, "Plane: a; sphere: the centre; cylinder: a point.");
  array(surface, "axis", &F::Surface::axis, "Plane: a/‖a‖; cylinder: the unit axis.");

  nb::class_<S::ContactParams> contact(mod, "ContactParams",
                                       "hic.control.contact.ContactDetection in control ticks.");
  contact.def(nb::init<>())
      .def_rw("on_threshold", &S::ContactParams::on_threshold)
      .def_rw("off_threshold", &S::ContactParams::off_threshold)
      .def_rw("noise_factor", &S::ContactParams::noise_factor)
      .def_rw("has_noise_std", &S::ContactParams::has_noise_std)
      .def_rw("noise_std", &S::ContactParams::noise_std)
      .def_rw("dwell_ticks", &S::ContactParams::dwell_ticks)
      .def_rw("smoothing", &S::ContactParams::smoothing)
      .def_rw("has_gate", &S::ContactParams::has_gate)
      .def_rw("gate", &S::ContactParams::gate)
      .def_rw("auto_tare", &S::ContactParams::auto_tare)
      .def_rw("tare_max_samples", &S::ContactParams::tare_max_samples)
      .def_rw("force_in_free_motion", &S::ContactParams::force_in_free_motion);

  nb::class_<S::Params> params(mod, "Params",
                               "Every constant of one compiled step (a StepDescription).");
  params.def(nb::init<>())
      .def_rw("m", &S::Params::m)
      .def_rw("k", &S::Params::k)
      .def_rw("nv", &S::Params::nv)
      .def_rw("nq", &S::Params::nq)
      .def_rw("normal_row", &S::Params::normal_row)
      .def_rw("pose", &S::Params::pose)
      .def_rw("rotating_frame_terms", &S::Params::rotating_frame_terms)
      .def_rw("surface", &S::Params::surface)
      .def_rw("dob", &S::Params::dob)
      .def_rw("posture", &S::Params::posture)
      .def_rw("max_task_inertia", &S::Params::max_task_inertia)
      .def_rw("alpha", &S::Params::alpha)
      .def_rw("min_tangential_speed", &S::Params::min_tangential_speed)
      .def_rw("contact", &S::Params::contact)
      .def_rw("control_period", &S::Params::control_period)
      .def_rw("normal_only_feedback", &S::Params::normal_only_feedback);
  array(params, "q_numerator", &S::Params::q_numerator, "b0, b1, b2 of the Q-filter.");
  array(params, "q_denominator", &S::Params::q_denominator, "1, a1, a2 of the Q-filter.");
  array(params, "damping_free", &S::Params::damping_free, "B_d out of contact (m used).");
  array(params, "damping_contact", &S::Params::damping_contact, "B_d in contact (m used).");
  array(params, "stiffness", &S::Params::stiffness, "K_d (m used).");
  array(params, "effort_limit", &S::Params::effort_limit, "Actuator limits (nv used).");
  array(params, "posture_configuration", &S::Params::posture_configuration, "q_0 (nv used).");
  array(params, "posture_stiffness", &S::Params::posture_stiffness, "K_q (nv used).");
  array(params, "posture_damping", &S::Params::posture_damping, "D_q (nv used).");

  nb::class_<S::DetectorState> detector(mod, "DetectorState", "The contact detector's memory.");
  detector.def(nb::init<>())
      .def_rw("in_contact", &S::DetectorState::in_contact)
      .def_rw("candidate_ticks", &S::DetectorState::candidate_ticks)
      .def_rw("filtered", &S::DetectorState::filtered)
      .def_rw("variance", &S::DetectorState::variance)
      .def_rw("samples", &S::DetectorState::samples)
      .def_rw("tared", &S::DetectorState::tared);
  array(detector, "bias", &S::DetectorState::bias, "The running bias (k used) [N].");
  array(detector, "fixed_bias", &S::DetectorState::fixed_bias, "The tare's bias (k used) [N].");
  plain_data(detector);

  nb::class_<S::State> state(mod, "State", "What a compiled step remembers between ticks.");
  state.def(nb::init<>())
      .def_rw("has_tangent", &S::State::has_tangent)
      .def_rw("detector", &S::State::detector)
      .def_rw("has_previous", &S::State::has_previous)
      .def_rw("has_applied", &S::State::has_applied)
      .def("reset", [](S::State& s) { s = S::State(); }, "Forget everything.");
  array(state, "tangent", &S::State::tangent, "The held tangent (k used).");
  array(state, "previous_velocity", &S::State::previous_velocity, "DOB: ẋ of the last step.");
  array(state, "applied", &S::State::applied, "DOB: the task force applied last step [N].");
  array(state, "estimate", &S::State::estimate, "DOB: Q f_dist [N] (m used).");
  array(state, "z1", &S::State::z1, "DOB: the Q-filter's state.");
  array(state, "z2", &S::State::z2, "DOB: the Q-filter's state.");
  array(state, "force_last", &S::State::force_last, "The last force the step used (k) [N].");
  plain_data(state);

  nb::class_<S::Output>(mod, "Output", "The results of one compiled step, one buffer.")
      .def_prop_ro(
          "buffer",
          [](nb::handle self) {
            S::Output& o = nb::cast<S::Output&>(self);
            return nb::ndarray<nb::numpy, const double, nb::ndim<1>>(o.buffer.data(),
                                                                     {o.buffer.size()}, self);
          },
          "Every array result, row-major, at the offsets of `fields`.")
      .def_prop_ro(
          "fields",
          [](const S::Output& o) {
            nb::dict fields;
            for (const S::Output::Field& f : o.fields) {
              nb::list shape;
              for (int n : f.shape) shape.append(n);
              fields[f.name.c_str()] = nb::make_tuple(f.offset, nb::tuple(shape));
            }
            return fields;
          },
          "name: (offset, shape) of each array in `buffer`.")
      .def_ro("in_contact", &S::Output::in_contact)
      .def_ro("saturated", &S::Output::saturated)
      .def_ro("contact_gated", &S::Output::contact_gated)
      .def_ro("first_contact", &S::Output::first_contact)
      .def_ro("inertia_regularized", &S::Output::inertia_regularized)
      .def_ro("task_scale", &S::Output::task_scale)
      .def_ro("force_normal", &S::Output::force_normal);
}
