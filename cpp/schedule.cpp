// See schedule.hpp; the arithmetic of hic/control/gain_schedule.py, in its order.
#include "schedule.hpp"

#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "linalg.hpp"

namespace hic::schedule {

double interpolate_log(const double* values, int n, double start, double step, double x) {
  const double u = (x - start) / step;
  const int last = n - 1;
  if (!(0.0 <= u && u <= last)) return std::numeric_limits<double>::quiet_NaN();
  int i = static_cast<int>(std::floor(u));
  if (i > last - 1) i = last - 1;
  const double t = u - i;
  return values[i] + t * (values[i + 1] - values[i]);
}

void motion_damping_interval(double stiffness, double inertia, double period, double* low,
                             double* high) {
  *low = 0.5 * stiffness * period;
  *high = 2.0 * inertia / period;
}

bool inverse_inertia_c(const double* inertia, const double* rotation, int m, double* out) {
  constexpr int MM = hic::step::M_MAX * hic::step::M_MAX;
  double inverse[MM], work[3 * MM], left[MM];
  if (!linalg::inverse_symmetric(inertia, inverse, m, work)) {
    for (int i = 0; i < m * m; ++i) out[i] = std::numeric_limits<double>::quiet_NaN();
    return false;
  }
  linalg::matmul(rotation, inverse, left, m, m, m);
  linalg::matmul_bt(left, rotation, out, m, m, m);
  return true;
}

bool row_inertias(const double* inertia, const double* rotation, int m, double* out) {
  double inverse_c[hic::step::M_MAX * hic::step::M_MAX];
  const bool ok = inverse_inertia_c(inertia, rotation, m, inverse_c);
  for (int i = 0; i < m; ++i) out[i] = 1.0 / inverse_c[i * m + i];
  return ok;
}

double coupled_damping(const double* inverse_c, const double* damping, double period, int m) {
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor, 6, 6>;
  Small matrix(m, m);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      matrix(i, j) = period * (std::sqrt(damping[i]) * inverse_c[i * m + j] * std::sqrt(damping[j]));
      if (!std::isfinite(matrix(i, j))) return std::numeric_limits<double>::quiet_NaN();
    }
  if (m == 2)  // the closed form of the larger eigenvalue of a symmetric 2 x 2
    return 0.5 * (matrix(0, 0) + matrix(1, 1)) +
           std::hypot(0.5 * (matrix(0, 0) - matrix(1, 1)), matrix(0, 1));
  const Eigen::SelfAdjointEigenSolver<Small> solver(matrix, Eigen::EigenvaluesOnly);
  return solver.eigenvalues()(m - 1);
}

double coupled_damping_bound(const double* inverse_c, const double* damping, double period,
                             int m) {
  double best = 0.0;
  for (int i = 0; i < m; ++i) {
    double total = 0.0;
    for (int j = 0; j < m; ++j)
      total += period * (std::sqrt(damping[i]) * std::fabs(inverse_c[i * m + j]) *
                         std::sqrt(damping[j]));
    if (!std::isfinite(total)) return std::numeric_limits<double>::quiet_NaN();
    best = linalg::py_max(best, total);
  }
  return best;
}

void schedule_rows(const ScheduleParams& s, bool scheduled, const double* inertia,
                   const double* rotation, const double* damping_fixed,
                   const double* stiffness, double period, int m, int normal_row,
                   bool in_contact, Rows* out) {
  double inverse_c[hic::step::M_MAX * hic::step::M_MAX];
  inverse_inertia_c(inertia, rotation, m, inverse_c);  // NaN if W is not invertible
  double* w = out->row_inertia;
  for (int i = 0; i < m; ++i) w[i] = 1.0 / inverse_c[i * m + i];
  out->unstable = 0;
  for (int i = 0; i < m; ++i) {
    double& damping = out->damping[i];
    double& low = out->low[i];
    double& high = out->high[i];
    damping = damping_fixed[i];
    if (i == normal_row && in_contact) {
      if (!s.has_force_table) {
        low = 0.0;
        high = linalg::INF;
      } else {
        const double x = std::log(w[i]);
        const double start = s.log_inertia_start, step = s.log_inertia_step;
        const int n = s.table_size;
        low = std::exp(interpolate_log(s.log_low, n, start, step, x));
        high = std::exp(interpolate_log(s.log_high, n, start, step, x));
        if (scheduled) {
          const double u = linalg::py_min(linalg::py_max(x, start), start + (n - 1) * step);
          damping = std::exp(interpolate_log(s.log_damping, n, start, step, u));
        }
      }
    } else {
      motion_damping_interval(stiffness[i], w[i], period, &low, &high);
      if (scheduled) {
        const double ratio = s.position_damping_ratio;
        damping = linalg::py_min(2.0 * ratio * std::sqrt(stiffness[i] * w[i]), w[i] / period);
      }
    }
  }
  double coupling = coupled_damping_bound(inverse_c, out->damping, period, m);
  if (!(coupling < 1.0)) coupling = coupled_damping(inverse_c, out->damping, period, m);
  if (scheduled && coupling > 1.0) {  // all rows together at half their limit, as each row
    for (int i = 0; i < m; ++i) out->damping[i] = out->damping[i] / coupling;
    coupling = 1.0;
  }
  out->coupling = coupling;
  for (int i = 0; i < m; ++i)
    if (!(out->low[i] < out->damping[i] && out->damping[i] < out->high[i]))
      out->unstable |= 1 << i;
  if (!(coupling < 2.0)) out->unstable |= 1 << m;
}

}  // namespace hic::schedule
