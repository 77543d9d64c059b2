// The robot's Pinocchio model, rebuilt in C++ from what Python passes.
//
// hic._core does not share the Python model's C++ object (that would tie it
// to the C++ types of pin's Python bindings): Python
// (hic/_fast_step.py: model_description) lists the model joint by joint and
// build() adds the same joints, bodies, armature, gravity and one frame.
#pragma once

#include <pinocchio/multibody.hpp>

#include <string>
#include <vector>

namespace hic::model {

// The model joint by joint in Pinocchio's order (joint 0, the universe,
// excluded): kinds (JointModel.shortname()), parents, axes (3 per joint, for
// the unaligned kinds), placements (16 per joint: jointPlacements'
// homogeneous matrix, row-major), body inertias (mass, lever (3), rotational
// inertia about the centre of mass (9, row-major)); then the armature (nv),
// gravity (6: linear, angular), the end effector's parent joint and its
// placement (16, row-major).
struct Description {
  const std::vector<std::string>& kinds;
  const std::vector<int>& parents;
  const std::vector<double>& axes;
  const std::vector<double>& placements;
  const std::vector<double>& masses;
  const std::vector<double>& levers;
  const std::vector<double>& rotational_inertias;
  const std::vector<double>& armature;
  const std::vector<double>& gravity;
  int frame_joint;
  const std::vector<double>& frame_placement;
};

// Fills `model` (empty) from `description`; returns the end effector's frame
// index. Throws std::invalid_argument for inconsistent sizes or a joint kind
// it does not rebuild.
pinocchio::FrameIndex build(const Description& description, pinocchio::Model& model);

}  // namespace hic::model
