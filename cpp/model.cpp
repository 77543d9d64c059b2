// See model.hpp.
#include "model.hpp"

#include <cstddef>
#include <stdexcept>

namespace pin = pinocchio;

namespace hic::model {
namespace {

pin::SE3 se3_from_rows(const std::vector<double>& h, std::size_t at) {
  // 4x4 homogeneous matrix, row-major, starting at h[at].
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) rotation(i, j) = h[at + 4 * i + j];
    translation(i) = h[at + 4 * i + 3];
  }
  return pin::SE3(rotation, translation);
}

pin::JointModel joint_model(const std::string& kind, const Eigen::Vector3d& axis) {
  if (kind == "JointModelRX") return pin::JointModelRX();
  if (kind == "JointModelRY") return pin::JointModelRY();
  if (kind == "JointModelRZ") return pin::JointModelRZ();
  if (kind == "JointModelRUBX") return pin::JointModelRUBX();
  if (kind == "JointModelRUBY") return pin::JointModelRUBY();
  if (kind == "JointModelRUBZ") return pin::JointModelRUBZ();
  if (kind == "JointModelPX") return pin::JointModelPX();
  if (kind == "JointModelPY") return pin::JointModelPY();
  if (kind == "JointModelPZ") return pin::JointModelPZ();
  if (kind == "JointModelRevoluteUnaligned") return pin::JointModelRevoluteUnaligned(axis);
  if (kind == "JointModelRevoluteUnboundedUnaligned")
    return pin::JointModelRevoluteUnboundedUnaligned(axis);
  if (kind == "JointModelPrismaticUnaligned") return pin::JointModelPrismaticUnaligned(axis);
  throw std::invalid_argument("joint kind " + kind + " is not supported by the compiled step");
}

}  // namespace

pin::FrameIndex build(const Description& d, pin::Model& model) {
  const std::size_t n = d.kinds.size();
  if (d.parents.size() != n || d.axes.size() != 3 * n || d.placements.size() != 16 * n ||
      d.masses.size() != n || d.levers.size() != 3 * n || d.rotational_inertias.size() != 9 * n ||
      d.gravity.size() != 6 || d.frame_placement.size() != 16)
    throw std::invalid_argument("inconsistent model description");
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d axis(d.axes[3 * i], d.axes[3 * i + 1], d.axes[3 * i + 2]);
    const pin::JointIndex id = model.addJoint(
        static_cast<pin::JointIndex>(d.parents[i]), joint_model(d.kinds[i], axis),
        se3_from_rows(d.placements, 16 * i), "joint_" + std::to_string(i + 1));
    Eigen::Matrix3d inertia;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) inertia(r, c) = d.rotational_inertias[9 * i + 3 * r + c];
    const Eigen::Vector3d lever(d.levers[3 * i], d.levers[3 * i + 1], d.levers[3 * i + 2]);
    model.appendBodyToJoint(id, pin::Inertia(d.masses[i], lever, inertia));
  }
  if (d.armature.size() != static_cast<std::size_t>(model.nv))
    throw std::invalid_argument("the armature must have nv entries");
  for (int i = 0; i < model.nv; ++i) model.armature[i] = d.armature[i];
  model.gravity = pin::Motion(Eigen::Vector3d(d.gravity[0], d.gravity[1], d.gravity[2]),
                              Eigen::Vector3d(d.gravity[3], d.gravity[4], d.gravity[5]));
  return model.addFrame(pin::Frame("end_effector", static_cast<pin::JointIndex>(d.frame_joint),
                                   se3_from_rows(d.frame_placement, 0), pin::OP_FRAME));
}

}  // namespace hic::model
