// hic._core.PlantRk4: hic::plant::Rk4 (plant.hpp) for Python.
//
// hic/sim/compiled_rk4.py (CompiledRk4) drives it: load(q, v), steps(tau, dt,
// steps), then reads the state and the contact through read-only views of
// the object's own storage (live until its next call), copying what it keeps.

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "plant.hpp"

namespace nb = nanobind;

namespace {

using Rk4 = hic::plant::Rk4;
using Vector = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using View = nb::ndarray<nb::numpy, const double>;

// A read-only numpy view of `data` (shape, strides in elements) kept alive by `owner`.
View view(const Rk4& owner, const double* data, std::initializer_list<std::size_t> shape,
          std::initializer_list<std::int64_t> strides = {}) {
  return View(data, shape, nb::find(&owner), strides);
}

void check_size(const Vector& array, int size, const char* name) {
  if (array.shape(0) != static_cast<std::size_t>(size))
    throw std::invalid_argument(std::string("PlantRk4: ") + name + " must have nv = " +
                                std::to_string(size) + " entries");
}

}  // namespace

void bind_plant(nb::module_& mod) {
  namespace P = hic::plant;
  mod.attr("PLANT_STATUS_OK") = P::STATUS_OK;
  mod.attr("PLANT_STATUS_DEGENERATE") = P::STATUS_DEGENERATE;
  nb::class_<Rk4>(mod, "PlantRk4",
                  "The plant's RK4 steps (aba, kinematics, spring contact) in C++ (cpp/plant.hpp).")
      .def(
          "__init__",
          [](Rk4* self, const std::vector<std::string>& kinds, const std::vector<int>& parents,
             const std::vector<double>& axes, const std::vector<double>& placements,
             const std::vector<double>& masses, const std::vector<double>& levers,
             const std::vector<double>& rotational_inertias,
             const std::vector<double>& armature, const std::vector<double>& gravity,
             int frame_joint, const std::vector<double>& frame_placement,
             const hic::surfaces::Surface& surface, double stiffness, double friction,
             double slope, const std::vector<double>& damping) {
            hic::plant::Environment environment;
            environment.surface = surface;
            environment.stiffness = stiffness;
            environment.friction = friction;
            environment.slope = slope;
            new (self) Rk4(kinds, parents, axes, placements, masses, levers,
                           rotational_inertias, armature, gravity, frame_joint, frame_placement,
                           environment, damping);
          },
          nb::arg("kinds"), nb::arg("parents"), nb::arg("axes"), nb::arg("placements"),
          nb::arg("masses"), nb::arg("levers"), nb::arg("rotational_inertias"),
          nb::arg("armature"), nb::arg("gravity"), nb::arg("frame_joint"),
          nb::arg("frame_placement"), nb::arg("surface"), nb::arg("stiffness"),
          nb::arg("friction"), nb::arg("slope"), nb::arg("damping"))
      .def_prop_ro("nq", &Rk4::nq)
      .def_prop_ro("nv", &Rk4::nv)
      .def(
          "load",
          [](Rk4& self, Vector q, Vector v) {
            check_size(q, self.nv(), "q");
            check_size(v, self.nv(), "v");
            return self.load(q.data(), v.data());
          },
          nb::arg("q"), nb::arg("v"), "Set the state to (q, v) and evaluate the contact; a status.")
      .def(
          "steps",
          [](Rk4& self, Vector tau, double dt, std::int64_t steps) {
            check_size(tau, self.nv(), "tau");
            if (steps < 0) throw std::invalid_argument("PlantRk4: steps must be >= 0");
            return self.steps(tau.data(), dt, steps);
          },
          nb::arg("tau"), nb::arg("dt"), nb::arg("steps"),
          "`steps` RK4 steps of `dt` with `tau` held; a status.")
      .def_prop_ro("q", [](const Rk4& s) { return view(s, s.q(), {std::size_t(s.nv())}); })
      .def_prop_ro("v", [](const Rk4& s) { return view(s, s.v(), {std::size_t(s.nv())}); })
      .def_prop_ro("force_normal", &Rk4::force_normal)
      .def_prop_ro("depth", &Rk4::depth)
      .def_prop_ro("force", [](const Rk4& s) { return view(s, s.force(), {3}); })
      .def_prop_ro("position", [](const Rk4& s) { return view(s, s.position(), {3}); })
      .def_prop_ro("in_contact", &Rk4::in_contact)
      .def_prop_ro("jacobian",
                   [](const Rk4& s) {  // column-major 6 x nv: strides (1, 6)
                     return view(s, s.jacobian(), {6, std::size_t(s.nv())}, {1, 6});
                   })
      .def_prop_ro("degenerate_position",
                   [](const Rk4& s) { return view(s, s.degenerate_position(), {3}); });
}
