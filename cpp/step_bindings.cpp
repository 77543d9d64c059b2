// hic._core.Surface, ContactParams, LawParams, PostureParams, ScheduleParams,
// EstimateParams, Params, DetectorState, EstimateState, State, Output: the
// typed structs of step_types.hpp and of the concepts' headers for Python.
// Scalars are attributes, fixed arrays are numpy views of the struct's own
// storage (writable for Params and State, read-only for Output), alive as
// long as the struct. A concept's struct is
// bound from its field list (fields.hpp, HIC_BIND_FIELDS): adding a field
// to the list adds it here.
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

// The members of a struct bound from its field list, and FIELDS, their
// names in order (what hic.control.backends.native fills by name).
template <class C>
struct Fields {
  nb::class_<C>& cls;
  nb::list names;

  template <class T>
  void scalar(const char* name, T C::*member, const char* doc) {
    cls.def_rw(name, member, doc);
    names.append(name);
  }
  template <std::size_t N>
  void vector(const char* name, double (C::*member)[N], const char* doc) {
    array(cls, name, member, doc);
    names.append(name);
  }
};

#define HIC_BIND_FIELD_(type, name, init, doc) fields.scalar(#name, &Struct::name, doc);
#define HIC_BIND_ARRAY_(type, name, size, doc) fields.vector(#name, &Struct::name, doc);
// Binds every field of LIST, the field list of TYPE, on its nb::class_ CLS.
#define HIC_BIND_FIELDS(TYPE, CLS, LIST)             \
  {                                                  \
    using Struct = TYPE;                             \
    Fields<Struct> fields{CLS, nb::list()};          \
    LIST(HIC_BIND_FIELD_, HIC_BIND_ARRAY_)           \
    CLS.attr("FIELDS") = nb::tuple(fields.names);    \
  }

}  // namespace

void bind_step_types(nb::module_& mod) {
  namespace S = hic::step;
  namespace C = hic::contact;
  namespace F = hic::surfaces;
  mod.attr("NV_MAX") = S::NV_MAX;
  mod.attr("SURFACE_NONE") = F::NONE;
  mod.attr("SURFACE_PLANE") = F::PLANE;
  mod.attr("SURFACE_SPHERE") = F::SPHERE;
  mod.attr("SURFACE_CYLINDER") = F::CYLINDER;
  mod.attr("BEHIND_SURFACE_FACTOR") = C::BEHIND_SURFACE_FACTOR;
  mod.attr("OFF_FACTOR") = C::OFF_FACTOR;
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

  nb::class_<F::Surface> surface(
      mod, "Surface", "A closed-form surface (cpp/surfaces.hpp): plane, sphere, cylinder.");
  surface.def(nb::init<>());
  HIC_BIND_FIELDS(F::Surface, surface, HIC_SURFACE_FIELDS)

  nb::class_<C::ContactParams> contact(
      mod, "ContactParams",
      "hic.control.contact.ContactDetection and its DetectorTiming (cpp/contact.hpp).");
  contact.def(nb::init<>());
  HIC_BIND_FIELDS(C::ContactParams, contact, HIC_CONTACT_PARAMS)

  nb::class_<hic::laws::LawParams> law(
      mod, "LawParams", "hic.control.step.LawDescription's Q-filter (cpp/laws.hpp).");
  law.def(nb::init<>());
  HIC_BIND_FIELDS(hic::laws::LawParams, law, HIC_LAW_PARAMS)

  nb::class_<hic::torque::PostureParams> posture(
      mod, "PostureParams", "hic.control.posture.NullSpacePosture (cpp/torque.hpp).");
  posture.def(nb::init<>());
  HIC_BIND_FIELDS(hic::torque::PostureParams, posture, HIC_POSTURE_PARAMS)

  nb::class_<hic::schedule::ScheduleParams> schedule(
      mod, "ScheduleParams", "hic.control.gain_schedule.GainSchedule (cpp/schedule.hpp).");
  schedule.def(nb::init<>());
  HIC_BIND_FIELDS(hic::schedule::ScheduleParams, schedule, HIC_SCHEDULE_PARAMS)
  mod.attr("SCHEDULE_TABLE_MAX") = hic::schedule::TABLE_MAX;

  namespace E = hic::surface_estimate;
  nb::class_<E::EstimateParams> estimate_params(
      mod, "EstimateParams",
      "hic.control.surface_estimate.SurfaceEstimateParams (cpp/surface_estimate.hpp).");
  estimate_params.def(nb::init<>());
  HIC_BIND_FIELDS(E::EstimateParams, estimate_params, HIC_ESTIMATE_PARAMS)

  nb::class_<E::EstimateState> estimate_state(
      mod, "EstimateState",
      "hic.control.surface_estimate.SurfaceEstimate (cpp/surface_estimate.hpp).");
  estimate_state.def(nb::init<>());
  HIC_BIND_FIELDS(E::EstimateState, estimate_state, HIC_ESTIMATE_STATE)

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
      .def_rw("law", &S::Params::law)
      .def_rw("has_posture", &S::Params::has_posture)
      .def_rw("posture", &S::Params::posture)
      .def_rw("max_task_inertia", &S::Params::max_task_inertia)
      .def_rw("alpha", &S::Params::alpha)
      .def_rw("min_tangential_speed", &S::Params::min_tangential_speed)
      .def_rw("contact", &S::Params::contact)
      .def_rw("control_period", &S::Params::control_period)
      .def_rw("normal_only_feedback", &S::Params::normal_only_feedback)
      .def_rw("schedule", &S::Params::schedule)
      .def_rw("surface_estimate", &S::Params::surface_estimate);
  array(params, "damping_free", &S::Params::damping_free, "B_d out of contact (m used).");
  array(params, "damping_contact", &S::Params::damping_contact, "B_d in contact (m used).");
  array(params, "stiffness", &S::Params::stiffness, "K_d (m used).");
  array(params, "effort_limit", &S::Params::effort_limit, "Actuator limits (nv used).");

  nb::class_<C::DetectorState> detector(mod, "DetectorState",
                                        "The contact detector's memory (cpp/contact.hpp).");
  detector.def(nb::init<>());
  HIC_BIND_FIELDS(C::DetectorState, detector, HIC_DETECTOR_STATE)
  plain_data(detector);

  nb::class_<S::State> state(mod, "State", "What a compiled step remembers between ticks.");
  state.def(nb::init<>())
      .def_rw("has_tangent", &S::State::has_tangent)
      .def_rw("detector", &S::State::detector)
      .def_rw("has_previous", &S::State::has_previous)
      .def_rw("has_applied", &S::State::has_applied)
      .def_rw("safe_mode", &S::State::safe_mode)
      .def_rw("surface_estimate", &S::State::surface_estimate)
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
      .def_ro("force_normal", &S::Output::force_normal)
      .def_ro("unstable_rows", &S::Output::unstable_rows);
}
