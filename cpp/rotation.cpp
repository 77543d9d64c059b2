// See rotation.hpp.
#include "rotation.hpp"

#include <cmath>

#include "linalg.hpp"
#include "step_types.hpp"

namespace hic::rotation {
namespace {

using linalg::EPS;
using linalg::py_max;
constexpr double PI = 3.141592653589793;  // math.pi
constexpr double ROTATION_TOLERANCE = hic::step::ROTATION_TOLERANCE;

// Pinocchio's internal::compute_theta_axis<i0>: the angle near π; the unit
// axis into `axis`. R is 3x3 row-major.
double theta_axis(int i0, double val, const double* R, double* axis) {
  const int i1 = (i0 + 1) % 3;
  const int i2 = (i0 + 2) % 3;
  const double sign = R[i2 * 3 + i1] >= R[i1 * 3 + i2] ? 1.0 : -1.0;
  const double s = std::sqrt(val + EPS + EPS * EPS) * sign;
  axis[i0] = s / 2.0;
  axis[i1] = 1.0 / (2.0 * s) * (R[i1 * 3 + i0] + R[i0 * 3 + i1]);
  axis[i2] = 1.0 / (2.0 * s) * (R[i2 * 3 + i0] + R[i0 * 3 + i2]);
  const double w = 1.0 / (2.0 * s) * (R[i2 * 3 + i1] - R[i1 * 3 + i2]);
  const double norm = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
  const double angle = 2.0 * std::atan2(norm, w);
  for (int i = 0; i < 3; ++i) axis[i] = axis[i] / norm;
  return angle;
}

// pin.log3(R) into `out`, operation for operation (Pinocchio's log3_impl).
// Pinocchio renormalises R, then uses acos of (tr R − 1)/2 away from 0 and
// π, a series near 0 and the axis from the largest diagonal entry near π.
// R is 3x3 row-major; Rn is 3x3 scratch.
void log3_impl(const double* R, double* out, double* Rn) {
  for (int c = 0; c < 2; ++c) {  // columns 0 and 1 normalised, then re-orthogonalised by crosses
    const double norm = std::sqrt(R[0 * 3 + c] * R[0 * 3 + c] + R[1 * 3 + c] * R[1 * 3 + c] +
                                  R[2 * 3 + c] * R[2 * 3 + c]);
    for (int i = 0; i < 3; ++i) Rn[i * 3 + c] = R[i * 3 + c] / norm;
  }
  Rn[0 * 3 + 2] = Rn[1 * 3 + 0] * Rn[2 * 3 + 1] - Rn[2 * 3 + 0] * Rn[1 * 3 + 1];
  Rn[1 * 3 + 2] = Rn[2 * 3 + 0] * Rn[0 * 3 + 1] - Rn[0 * 3 + 0] * Rn[2 * 3 + 1];
  Rn[2 * 3 + 2] = Rn[0 * 3 + 0] * Rn[1 * 3 + 1] - Rn[1 * 3 + 0] * Rn[0 * 3 + 1];
  Rn[0 * 3 + 0] = Rn[1 * 3 + 1] * Rn[2 * 3 + 2] - Rn[2 * 3 + 1] * Rn[1 * 3 + 2];
  Rn[1 * 3 + 0] = Rn[2 * 3 + 1] * Rn[0 * 3 + 2] - Rn[0 * 3 + 1] * Rn[2 * 3 + 2];
  Rn[2 * 3 + 0] = Rn[0 * 3 + 1] * Rn[1 * 3 + 2] - Rn[1 * 3 + 1] * Rn[0 * 3 + 2];
  const double tr = Rn[0] + (Rn[4] + Rn[8]);  // Eigen's reduction tree for 3 terms
  const double cos_value = (tr - 1.0) / 2.0;
  const double prec = LOG3_PRECISION;
  if (cos_value >= -1.0 + prec) {
    const double acos_expansion = std::sqrt(2.0 * (1.0 - cos_value) + EPS * EPS);
    double theta;
    if (tr <= 3.0 - prec)
      theta = tr >= -1.0 + prec ? std::acos(cos_value) : PI - acos_expansion;
    else
      theta = acos_expansion;
    const double a0 = 0.5 * (Rn[2 * 3 + 1] - Rn[1 * 3 + 2]);
    const double a1 = 0.5 * (Rn[0 * 3 + 2] - Rn[2 * 3 + 0]);
    const double a2 = 0.5 * (Rn[1 * 3 + 0] - Rn[0 * 3 + 1]);
    double t;
    if (theta >= prec) {
      t = theta / std::sin(theta);
    } else {
      const double squared = a0 * a0 + a1 * a1 + a2 * a2;
      t = 1.0 + squared / 6.0 + squared * squared * 3.0 / 40.0;
    }
    out[0] = t * a0;
    out[1] = t * a1;
    out[2] = t * a2;
    return;
  }
  const double v0 = 2.0 * Rn[0] - tr + 1.0;
  const double v1 = 2.0 * Rn[4] - tr + 1.0;
  const double v2 = 2.0 * Rn[8] - tr + 1.0;
  int i0;
  if (v0 >= v1)
    i0 = v0 >= v2 ? 0 : 2;
  else
    i0 = v1 >= v2 ? 1 : 2;
  const double val = i0 == 0 ? v0 : (i0 == 1 ? v1 : v2);
  const double theta = theta_axis(i0, val, Rn, out);
  for (int i = 0; i < 3; ++i) out[i] = theta * out[i];
}

}  // namespace

// R Rᵀ = I and row0 × row1 = row2 within ROTATION_TOLERANCE, all finite (as
// hic._validation.check_rotation). R is 3x3 row-major.
bool is_rotation(const double* r) {
  for (int i = 0; i < 9; ++i)
    if (!std::isfinite(r[i])) return false;
  double worst = 0.0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const double gram = r[i * 3 + 0] * r[j * 3 + 0] + r[i * 3 + 1] * r[j * 3 + 1] +
                          r[i * 3 + 2] * r[j * 3 + 2];
      worst = py_max(worst, std::abs(gram - (i == j ? 1.0 : 0.0)));
    }
  }
  worst = py_max(worst, std::abs(r[1] * r[5] - r[2] * r[4] - r[6]));
  worst = py_max(worst, std::abs(r[2] * r[3] - r[0] * r[5] - r[7]));
  worst = py_max(worst, std::abs(r[0] * r[4] - r[1] * r[3] - r[8]));
  return worst <= ROTATION_TOLERANCE;
}

void log3(const double* rotation, double* out) {
  double scratch[9];
  log3_impl(rotation, out, scratch);
}

}  // namespace hic::rotation
