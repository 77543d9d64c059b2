// hic._core.Shell: the compiled step's validate-once fast path, one call
// from Python to torque (hic/control/backends/native_shell.py is its
// readable counterpart and its fallback).
//
// Shell.step(q, v, force, reference) takes the Python objects themselves:
// if the reference is a TaskReference with a float λ_d in [0, MAX_FORCE] and
// every array is a float64, aligned, C-contiguous numpy array of the step's
// shape, it runs the compiled step on their memory and, on STATUS_OK, keeps
// the force as the last valid sample (ForceHold.accept) and returns the
// lazily built output (a LazyControlOutput: one copy of Output.buffer and
// the flags). Anything else (another type, a shape, a non-finite value, a
// failed status) goes to the Python fallback, the readable step's
// validation, which converts the inputs or raises the readable step's error
// before any state changes.
#pragma once

#include <nanobind/nanobind.h>

#include "step.hpp"

namespace hic::shell {

// What the shell needs of a compiled step (module.cpp's Step, which owns
// the Pinocchio model): its constants, its results, and one step on inputs
// whose sizes the shell checked.
class Kernel {
 public:
  virtual ~Kernel() = default;
  virtual const step::Params& kernel_params() const = 0;
  virtual const step::Output& kernel_output() const = 0;
  virtual int run_inputs(const step::Inputs& inputs) = 0;
};

// hic._core.Kernel (the base of hic._core.Step) and hic._core.Shell.
void bind_shell(nanobind::module_& mod);

}  // namespace hic::shell
