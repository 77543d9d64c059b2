// See torque.hpp.
#include "torque.hpp"

#include <cmath>

#include "linalg.hpp"
#include "step_types.hpp"

namespace hic::torque {
namespace {

using linalg::INF;
using linalg::py_max;
using linalg::py_min;
using hic::step::M_MAX;
using hic::step::NV_MAX;

// The largest s in [0, 1] with |base + s extra| <= limit on every joint.
double largest_scale(const double* base, const double* extra, const double* limit, int nv) {
  double upper = INF;
  double lower = INF;
  for (int i = 0; i < nv; ++i) {
    if (extra[i] > 0.0)
      upper = py_min(upper, (limit[i] - base[i]) / extra[i]);
    else if (extra[i] < 0.0)
      lower = py_min(lower, (-limit[i] - base[i]) / extra[i]);
  }
  return py_max(py_min(py_min(1.0, upper), lower), 0.0);
}

}  // namespace

void posture_torque(const double* M, const double* nle, const double* q0, const double* kq,
                    const double* dq, const double* q, const double* v, int nv, double* out) {
  double a0[NV_MAX];  // the posture's joint acceleration
  for (int i = 0; i < nv; ++i) a0[i] = kq[i] * (q0[i] - q[i]) - dq[i] * v[i];
  linalg::matvec(M, a0, out, nv, nv);
  for (int i = 0; i < nv; ++i) out[i] = out[i] + nle[i];
}

void null_space_torque(const double* J, const double* W, const double* minv_jt,
                       const double* torque, int m, int nv, double* out) {
  double tmp[M_MAX];
  linalg::matvec_t(minv_jt, torque, tmp, nv, m);  // J M⁻¹ τ_0
  double tf[M_MAX];
  linalg::matvec(W, tmp, tf, m, m);  // the task force of τ_0
  double jt[NV_MAX];
  linalg::matvec_t(J, tf, jt, m, nv);
  for (int i = 0; i < nv; ++i) out[i] = torque[i] - jt[i];
}

bool saturated_torque(const double* parts, int count, const double* limit, int nv, double* out,
                      double* scales) {
  bool saturated = false;
  for (int i = 0; i < nv; ++i) {
    double total = parts[i];
    for (int r = 1; r < count; ++r) total = total + parts[r * nv + i];
    out[i] = total;
    if (!(std::abs(total) <= limit[i])) saturated = true;
  }
  for (int r = 0; r < count; ++r) scales[r] = 1.0;
  if (!saturated) return false;
  double applied[NV_MAX];
  for (int i = 0; i < nv; ++i) applied[i] = 0.0;
  for (int r = 0; r < count; ++r) {
    scales[r] = largest_scale(applied, parts + r * nv, limit, nv);
    for (int i = 0; i < nv; ++i) applied[i] = applied[i] + scales[r] * parts[r * nv + i];
  }
  for (int i = 0; i < nv; ++i) out[i] = py_min(py_max(applied[i], -limit[i]), limit[i]);
  return true;
}

}  // namespace hic::torque
