// See laws.hpp.
#include "laws.hpp"

#include <cmath>

#include "linalg.hpp"
#include "step_types.hpp"

namespace hic::laws {

using hic::step::M_MAX;

void impedance_force(const double* damp, const double* stiff, double alpha, const double* s,
                     const double* sf, const double* vd_c, const double* v_c, const double* pe_c,
                     double force_desired, int nr, const double* force_c, int m, double* imp) {
  for (int i = 0; i < m; ++i) {
    const double fd = force_desired * (i == nr ? 1.0 : 0.0);
    imp[i] = damp[i] * (s[i] * vd_c[i] - v_c[i]) + stiff[i] * s[i] * pe_c[i] +
             alpha * (sf[i] * fd - force_c[i]);
  }
}

void model_based_force(const double* Wc, const double* s, const double* acc_c, const double* imp,
                       const double* bias_c, const double* force_c, int m, double* f) {
  double sa[M_MAX];
  for (int i = 0; i < m; ++i) sa[i] = s[i] * acc_c[i];
  double wsa[M_MAX];
  linalg::matvec(Wc, sa, wsa, m, m);
  for (int i = 0; i < m; ++i) f[i] = wsa[i] + imp[i] + bias_c[i] + force_c[i];
}

void dob_reference_force(const double* Wc, const double* s, const double* acc_c,
                         const double* imp, const double* force_c, int m, double* f) {
  double sa[M_MAX];
  for (int i = 0; i < m; ++i) sa[i] = s[i] * acc_c[i];
  double wsa[M_MAX];
  linalg::matvec(Wc, sa, wsa, m, m);
  for (int i = 0; i < m; ++i) f[i] = wsa[i] + imp[i] + force_c[i];
}

bool disturbance(const double* applied, const double* W, const double* accel,
                 const double* force, int m, double* out) {
  double wacc[M_MAX];
  linalg::matvec(W, accel, wacc, m, m);
  for (int i = 0; i < m; ++i) {
    out[i] = applied[i] - wacc[i] - force[i];
    if (!std::isfinite(out[i])) return false;
  }
  return true;
}

void qfilter_output(const double* b, const double* d, const double* z1, int m, double* out) {
  for (int i = 0; i < m; ++i) out[i] = b[0] * d[i] + z1[i];
}

void qfilter_update(const double* b, const double* a, const double* d, const double* e, int m,
                    double* z1, double* z2) {
  for (int i = 0; i < m; ++i) {
    z1[i] = b[1] * d[i] - a[1] * e[i] + z2[i];
    z2[i] = b[2] * d[i] - a[2] * e[i];
  }
}

}  // namespace hic::laws
