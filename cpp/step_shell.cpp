// See step_shell.hpp. numpy's headers are not a build input: an array is
// read through the fields of numpy's array object (NumpyArray below), whose
// layout is checked once against a live array when a Shell is made; if it
// does not match, every call takes the Python fallback (Shell.fast is False).
#include "step_shell.hpp"

#include <cstdint>
#include <utility>

namespace nb = nanobind;

namespace hic::shell {
namespace {

namespace S = hic::step;

// The head of numpy's array object (numpy/ndarraytypes.h, PyArrayObject_fields;
// part of numpy's ABI, the same in numpy 1.7 to 2.x).
struct NumpyArray {
  PyObject_HEAD
  char* data;
  int nd;
  Py_ssize_t* dimensions;
  Py_ssize_t* strides;
  PyObject* base;
  PyObject* descr;
  int flags;
};
constexpr int NPY_C_CONTIGUOUS = 0x0001, NPY_ALIGNED = 0x0100;
constexpr int NPY_REQUIRED = NPY_C_CONTIGUOUS | NPY_ALIGNED;

const double IDENTITY3[9] = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};

nb::object intern(const char* name) { return nb::steal(PyUnicode_InternFromString(name)); }

// The keys of a LazyControlOutput's fields that change from step to step
// (hic/control/backends/native_shell.py _output), in this order.
const char* const OUTPUT_KEYS[] = {"saturated",     "in_contact",   "force_normal",
                                   "task_scale",    "force_held",   "contact_gated",
                                   "_flat",         "_regularized", "_selection",
                                   "unstable_rows"};
constexpr int OUTPUT_KEY_COUNT = 10;

class Shell {
 public:
  Shell(nb::object step, nb::object reference_type, nb::object output_type, nb::dict constants,
        nb::object force_hold, nb::object selection_free, nb::object selection_contact,
        nb::object buffer, nb::object force_last, nb::object fallback, double max_force,
        nb::object ndarray_type, nb::object float64, nb::object probe,
        std::uintptr_t probe_address, bool saturation_possible)
      : kernel_(&nb::cast<Kernel&>(step)),
        step_(std::move(step)),
        reference_type_(std::move(reference_type)),
        output_type_(std::move(output_type)),
        force_hold_(std::move(force_hold)),
        selections_{std::move(selection_free), std::move(selection_contact)},
        copy_(buffer.attr("copy")),
        force_last_(std::move(force_last)),
        fallback_(std::move(fallback)),
        max_force_(max_force),
        ndarray_type_(std::move(ndarray_type)),
        float64_(std::move(float64)),
        saturation_possible_(saturation_possible) {
    if (!PyType_Check(reference_type_.ptr()) || !PyType_Check(output_type_.ptr()))
      throw nb::type_error("Shell: reference_type and output_type must be types");
    template_ = nb::steal(PyDict_Copy(constants.ptr()));
    for (int i = 0; i < OUTPUT_KEY_COUNT; ++i) {
      keys_[i] = intern(OUTPUT_KEYS[i]);
      PyDict_SetItem(template_.ptr(), keys_[i].ptr(), Py_None);
    }
    position_ = intern("position");
    velocity_ = intern("velocity");
    acceleration_ = intern("acceleration");
    force_normal_ = intern("force_normal");
    rotation_ = intern("rotation");
    last_ = intern("last");
    held_ticks_ = intern("held_ticks");
    zero_ = nb::int_(0);
    empty_ = nb::steal(PyTuple_New(0));
    fast_ = layout_matches(probe.ptr(), probe_address);
  }

  // One step (step_shell.hpp): the output, or the fallback's result.
  nb::object step(nb::handle q, nb::handle v, nb::handle force, nb::handle reference) {
    if (fast_ && Py_TYPE(reference.ptr()) == type(reference_type_)) {
      nb::object output = try_fast(q.ptr(), v.ptr(), force.ptr(), reference.ptr());
      if (output.is_valid()) return output;
    }
    return fallback_(q, v, force, reference);
  }

  bool fast() const { return fast_; }

 private:
  static PyTypeObject* type(const nb::object& o) {
    return reinterpret_cast<PyTypeObject*>(o.ptr());
  }

  // numpy's array object laid out as NumpyArray: probe is a (2, 3) float64
  // array in C order whose data is at probe_address.
  bool layout_matches(PyObject* probe, std::uintptr_t probe_address) const {
    if (Py_TYPE(probe) != type(ndarray_type_)) return false;
    const auto* a = reinterpret_cast<const NumpyArray*>(probe);
    return a->nd == 2 && a->dimensions[0] == 2 && a->dimensions[1] == 3 &&
           a->strides[0] == 24 && a->strides[1] == 8 && a->descr == float64_.ptr() &&
           (a->flags & NPY_REQUIRED) == NPY_REQUIRED &&
           reinterpret_cast<std::uintptr_t>(a->data) == probe_address;
  }

  // The data of a float64, aligned, C-contiguous numpy array of shape
  // (rows,) or (rows, cols), or nullptr.
  const double* array(PyObject* o, Py_ssize_t rows, Py_ssize_t cols = 0) const {
    if (Py_TYPE(o) != type(ndarray_type_)) return nullptr;
    const auto* a = reinterpret_cast<const NumpyArray*>(o);
    if (a->descr != float64_.ptr() || (a->flags & NPY_REQUIRED) != NPY_REQUIRED) return nullptr;
    if (cols == 0 ? (a->nd != 1 || a->dimensions[0] != rows)
                  : (a->nd != 2 || a->dimensions[0] != rows || a->dimensions[1] != cols))
      return nullptr;
    return reinterpret_cast<const double*>(a->data);
  }

  nb::object attribute(PyObject* o, const nb::object& name) const {
    PyObject* value = PyObject_GetAttr(o, name.ptr());
    if (value == nullptr) PyErr_Clear();  // the fallback raises the readable error
    return nb::steal(value);
  }

  // The step on the Python objects' memory, or an invalid object for the fallback.
  nb::object try_fast(PyObject* q, PyObject* v, PyObject* force, PyObject* reference) {
    const S::Params& p = kernel_->kernel_params();
    const nb::object force_desired = attribute(reference, force_normal_);
    if (!force_desired.is_valid() || !PyFloat_CheckExact(force_desired.ptr())) return {};
    const double fd = PyFloat_AS_DOUBLE(force_desired.ptr());
    if (!(0.0 <= fd && fd <= max_force_)) return {};
    const nb::object position = attribute(reference, position_);
    const nb::object velocity = attribute(reference, velocity_);
    const nb::object acceleration = attribute(reference, acceleration_);
    if (!position.is_valid() || !velocity.is_valid() || !acceleration.is_valid()) return {};
    nb::object rotation;
    const double* rd = IDENTITY3;
    if (p.pose) {
      rotation = attribute(reference, rotation_);
      if (!rotation.is_valid() || (rd = array(rotation.ptr(), 3, 3)) == nullptr) return {};
    }
    const S::Inputs in{array(q, p.nq),
                       array(v, p.nv),
                       array(force, p.k),
                       array(position.ptr(), p.k),
                       array(velocity.ptr(), p.m),
                       array(acceleration.ptr(), p.m),
                       fd,
                       rd,
                       false};
    if (!in.q || !in.v || !in.force || !in.position_desired || !in.velocity_desired ||
        !in.acceleration_desired)
      return {};
    if (kernel_->run_inputs(in) != S::STATUS_OK) return {};
    // ForceHold.accept(force_last): the kernel's copy of this force.
    if (PyObject_SetAttr(force_hold_.ptr(), last_.ptr(), force_last_.ptr()) != 0 ||
        PyObject_SetAttr(force_hold_.ptr(), held_ticks_.ptr(), zero_.ptr()) != 0)
      throw nb::python_error();
    return output();
  }

  // The LazyControlOutput of the step just run (native_shell._output).
  nb::object output() const {
    const S::Output& o = kernel_->kernel_output();
    nb::object snapshot = nb::steal(PyObject_CallNoArgs(copy_.ptr()));
    if (!snapshot.is_valid()) throw nb::python_error();
    const nb::object values[OUTPUT_KEY_COUNT] = {
        saturation_possible_ ? nb::object(nb::bool_(o.saturated)) : nb::none(),
        nb::bool_(o.in_contact),
        nb::float_(o.force_normal), nb::float_(o.task_scale),
        nb::bool_(false),          nb::bool_(o.contact_gated),
        snapshot,                  nb::bool_(o.inertia_regularized),
        selections_[o.in_contact ? 1 : 0], nb::int_(o.unstable_rows)};
    nb::object fields = nb::steal(PyDict_Copy(template_.ptr()));
    if (!fields.is_valid()) throw nb::python_error();
    for (int i = 0; i < OUTPUT_KEY_COUNT; ++i)
      if (PyDict_SetItem(fields.ptr(), keys_[i].ptr(), values[i].ptr()) != 0)
        throw nb::python_error();
    // object.__new__(LazyControlOutput), then its fields as its __dict__.
    nb::object result =
        nb::steal(PyBaseObject_Type.tp_new(type(output_type_), empty_.ptr(), nullptr));
    if (!result.is_valid() || PyObject_GenericSetDict(result.ptr(), fields.ptr(), nullptr) != 0)
      throw nb::python_error();
    return result;
  }

  Kernel* kernel_;
  nb::object step_;  // keeps the kernel alive
  nb::object reference_type_, output_type_, force_hold_;
  nb::object selections_[2];
  nb::object copy_;  // Output.buffer's copy method
  nb::object force_last_, fallback_;
  double max_force_;
  nb::object ndarray_type_, float64_;
  bool saturation_possible_;  // a finite effort limit: else `saturated` is None
  nb::object template_;
  nb::object keys_[OUTPUT_KEY_COUNT];
  nb::object position_, velocity_, acceleration_, force_normal_, rotation_, last_, held_ticks_;
  nb::object zero_, empty_;
  bool fast_ = false;
};

}  // namespace

void bind_shell(nb::module_& mod) {
  nb::class_<Kernel>(mod, "Kernel", "The base of hic._core.Step: what a Shell runs.");
  nb::class_<Shell>(mod, "Shell",
                    "The compiled step's one-call fast path (cpp/step_shell.hpp) and its "
                    "Python fallback.")
      .def(nb::init<nb::object, nb::object, nb::object, nb::dict, nb::object, nb::object,
                    nb::object, nb::object, nb::object, nb::object, double, nb::object,
                    nb::object, nb::object, std::uintptr_t, bool>(),
           nb::arg("step"), nb::arg("reference_type"), nb::arg("output_type"),
           nb::arg("constants"), nb::arg("force_hold"), nb::arg("selection_free"),
           nb::arg("selection_contact"), nb::arg("buffer"), nb::arg("force_last"),
           nb::arg("fallback"), nb::arg("max_force"), nb::arg("ndarray_type"),
           nb::arg("float64"), nb::arg("probe"), nb::arg("probe_address"),
           nb::arg("saturation_possible"))
      .def("step", &Shell::step, nb::arg("q").none(), nb::arg("v").none(),
           nb::arg("force").none(), nb::arg("reference").none(),
           "One step: the output, or the fallback's (which raises the readable error).")
      .def_prop_ro("fast", &Shell::fast,
                   "Whether numpy's array layout matched (else every call falls back).");
}

}  // namespace hic::shell
