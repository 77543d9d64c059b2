// The parts of hic._core, each bound in its own translation unit.
#pragma once

namespace nanobind {
class module_;
}

// Surface, ContactParams, Params, DetectorState, State, Output, Status (step_bindings.cpp).
void bind_step_types(nanobind::module_& mod);
// hic._core.testing: each concept's function, for the twin tests (testing_bindings.cpp).
void bind_testing(nanobind::module_& mod);
// PlantRk4 (plant_bindings.cpp).
void bind_plant(nanobind::module_& mod);
