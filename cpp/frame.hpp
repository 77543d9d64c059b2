// The constraint frame Σ^c of Eqs. (2)-(5) and its rate Ṙ, as
// hic.control.constraint_frame computes them. k = 2 (planar task, rows t̂,
// n̂) or 3 (rows t̂1, t̂2, n̂); matrices row-major.
#pragma once

namespace hic::frame {

// n̂ in the task's translational axes (task_normal): the world normal for
// k = 3, its x-y part renormalised for k = 2 (‖n̂_xy‖ into planar_norm, 1 for
// k = 3). Returns false if a planar normal has no x-y part (DegenerateSurface).
bool task_normal(const double* normal_world, int k, double* normal, double* planar_norm);

// dn̂/dt of task_normal (task_normal_rate): the world rate for k = 3.
void task_normal_rate(const double* normal_world, const double* rate_world, int k,
                      double planar_norm, double* rate);

// R (k x k) of Eqs. (3)-(5) and the tangent to hold (compute_constraint_rotation);
// `previous` is the held tangent (k) or nullptr.
void constraint_rotation(const double* normal, const double* velocity_desired,
                         const double* previous, double min_tangential_speed, int k,
                         double* rotation, double* tangent);

// Ṙ (k x k) of R (compute_constraint_rotation_rate).
void constraint_rotation_rate(const double* rotation, const double* normal_rate,
                              const double* velocity_desired, const double* acceleration_desired,
                              double min_tangential_speed, int k, double* rate);

// The m x m matrix acting on task vectors: R, or blockdiag(R, R) for m = 6 (expand_to_task).
void expand_to_task(const double* rotation, int k, int m, double* full);

}  // namespace hic::frame
