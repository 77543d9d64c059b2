// The compiled step's results in one contiguous buffer (step_types.hpp
// Output): the layout Python reads its numpy views from (Output.fields).
#include "step_types.hpp"

namespace hic::step {

Output::Output(int m, int nv, int nq) {
  double** slots[] = {&tau, &tau_unsaturated, &tau_null, &task_force_c, &rotation,
                      &rotation_rate, &error_world, &velocity, &inertia, &bias_force, &minv_jt,
                      &jacobian, &mass_matrix, &q, &v, &position, &ee_rotation, &jacobian_dot_v,
                      &nonlinear_effects, &estimate, &damping, &row_inertia, &damping_low,
                      &damping_high, &coupling, &surface_normal, &surface_point,
                      &surface_rate, &surface_curvature, &surface_counts};
  const Field layout[] = {
      {"tau", 0, {nv}},
      {"tau_unsaturated", 0, {nv}},
      {"tau_null", 0, {nv}},
      {"task_force_c", 0, {m}},
      {"rotation", 0, {m, m}},
      {"rotation_rate", 0, {m, m}},
      {"error_world", 0, {m}},
      {"velocity", 0, {m}},
      {"inertia", 0, {m, m}},
      {"bias_force", 0, {m}},
      {"minv_jt", 0, {nv, m}},
      {"jacobian", 0, {m, nv}},
      {"mass_matrix", 0, {nv, nv}},
      {"q", 0, {nq}},
      {"v", 0, {nv}},
      {"position", 0, {3}},
      {"ee_rotation", 0, {3, 3}},
      {"jacobian_dot_v", 0, {m}},
      {"nonlinear_effects", 0, {nv}},
      {"estimate", 0, {m}},
      {"damping", 0, {m}},
      {"row_inertia", 0, {m}},
      {"damping_low", 0, {m}},
      {"damping_high", 0, {m}},
      {"coupling", 0, {1}},
      {"surface_normal", 0, {3}},
      {"surface_point", 0, {3}},
      {"surface_rate", 0, {3}},
      {"surface_curvature", 0, {1}},
      {"surface_counts", 0, {2}},
  };
  int offset = 0;
  for (const Field& field : layout) {
    int size = 1;
    for (int n : field.shape) size *= n;
    fields.push_back({field.name, offset, field.shape});
    offset += size;
  }
  buffer.assign(static_cast<std::size_t>(offset), 0.0);
  for (std::size_t i = 0; i < fields.size(); ++i) *slots[i] = buffer.data() + fields[i].offset;
}

}  // namespace hic::step
