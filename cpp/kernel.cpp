// The compiled control step after the Pinocchio calls, translated line by
// line from hic/_kernel.py (_step_core and its helpers).
//
// It runs the arithmetic of the numba kernel in the same order, so that the
// two agree to rounding (~1e-15): the task dynamics of Eq. (9), the
// constraint frame of Eqs. (2)-(5) and its rate Ṙ, the contact detector
// (hic.control.contact), the bracket of Eq. (12), the law (Eq. (14) or Eqs.
// (15)-(19)), the null-space posture, priority saturation and the
// transactional commit of the state.
//
// Matrices are row-major (numpy C order) everywhere in `mem` and in the
// scratch; the Pinocchio inputs J6, Minv, M and placement are column-major
// (Eigen's default) and read as such. Scratch lives on the stack (sizes
// bounded by m <= 6, k <= 3, nv <= NV_MAX); nothing is allocated but in the
// rare branch that regularises W with an eigendecomposition.

#include "kernel.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

namespace hic::kernel {
namespace {

constexpr double EPS = std::numeric_limits<double>::epsilon();
constexpr double INF = std::numeric_limits<double>::infinity();
constexpr int M_MAX = 6;  // task dimension
constexpr int K_MAX = 3;  // translation dimension
constexpr double PI = 3.141592653589793;  // math.pi

// Python's min(a, b) and max(a, b): the first argument unless the second is
// strictly smaller (larger), as numba compiles them.
double py_min(double a, double b) { return b < a ? b : a; }
double py_max(double a, double b) { return b > a ? b : a; }

// ---------------------------------------------------------------- small algebra
// Row-major A of shape (rows, cols): A(i, j) = A[i * cols + j].

void cross(const double* a, const double* b, double* out) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

double dot(const double* a, const double* b, int n) {
  double s = 0.0;
  for (int i = 0; i < n; ++i) s += a[i] * b[i];
  return s;
}

// y = A x for A of shape (rows, cols).
void matvec(const double* A, const double* x, double* y, int rows, int cols) {
  for (int i = 0; i < rows; ++i) {
    double s = 0.0;
    for (int j = 0; j < cols; ++j) s += A[i * cols + j] * x[j];
    y[i] = s;
  }
}

// C = A B for A of shape (rows, inner), B of shape (inner, cols).
void matmul(const double* A, const double* B, double* C, int rows, int inner, int cols) {
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      double s = 0.0;
      for (int kk = 0; kk < inner; ++kk) s += A[i * inner + kk] * B[kk * cols + j];
      C[i * cols + j] = s;
    }
  }
}

// C = A Bᵀ for A of shape (rows, inner), B of shape (cols, inner).
void matmul_bt(const double* A, const double* B, double* C, int rows, int inner, int cols) {
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      double s = 0.0;
      for (int kk = 0; kk < inner; ++kk) s += A[i * inner + kk] * B[j * inner + kk];
      C[i * cols + j] = s;
    }
  }
}

// y = Aᵀ x for A of shape (rows, cols).
void matvec_t(const double* A, const double* x, double* y, int rows, int cols) {
  for (int j = 0; j < cols; ++j) {
    double s = 0.0;
    for (int i = 0; i < rows; ++i) s += A[i * cols + j] * x[i];
    y[j] = s;
  }
}

// The full symmetric n x n matrix (row-major) from the upper triangle (j >= i)
// of a column-major one, as Pinocchio's computeMinverse and crba fill it.
void symmetric_from_upper(const double* upper, int n, double* out) {
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) out[i * n + j] = j >= i ? upper[i + n * j] : upper[j + n * i];
}

// Mirror of hic.model._linalg.inverse_symmetric (m x m, row-major); false if it
// fails. Closed forms for m = 2 and 3 (which write `out` only on success),
// Cholesky above. `w` is scratch of at least 3 m² floats (used for m > 3).
bool inverse_symmetric(const double* A, double* out, int m, double* w) {
  if (m == 2) {
    const double a = A[0];
    const double b = 0.5 * (A[1] + A[2]);
    const double d = A[3];
    if (!(a > 0.0)) return false;
    const double l21 = b / a;
    const double d2 = d - l21 * b;
    if (!(d2 > 0.0)) return false;
    out[0] = 1.0 / a + l21 * l21 / d2;
    out[1] = -l21 / d2;
    out[2] = -l21 / d2;
    out[3] = 1.0 / d2;
    return true;
  }
  if (m == 3) {
    const double a = A[0];
    const double b = 0.5 * (A[1] + A[3]);
    const double c = 0.5 * (A[2] + A[6]);
    const double d = A[4];
    const double e = 0.5 * (A[5] + A[7]);
    const double f = A[8];
    const double d1 = a;
    if (!(d1 > 0.0)) return false;
    const double l21 = b / d1;
    const double l31 = c / d1;
    const double d2 = d - l21 * b;
    if (!(d2 > 0.0)) return false;
    const double l32 = (e - l31 * b) / d2;
    const double d3 = f - l31 * c - l32 * l32 * d2;
    if (!(d3 > 0.0)) return false;
    const double m1 = -l21;
    const double m2 = l21 * l32 - l31;
    const double m3 = -l32;
    const double i1 = 1.0 / d1;
    const double i2 = 1.0 / d2;
    const double i3 = 1.0 / d3;
    const double x01 = m1 * i2 + m2 * m3 * i3;
    const double x02 = m2 * i3;
    const double x12 = m3 * i3;
    out[0] = i1 + m1 * m1 * i2 + m2 * m2 * i3;
    out[1] = x01;
    out[2] = x02;
    out[3] = x01;
    out[4] = i2 + m3 * m3 * i3;
    out[5] = x12;
    out[6] = x02;
    out[7] = x12;
    out[8] = i3;
    return true;
  }
  double* sym = w;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) sym[i * m + j] = 0.5 * (A[i * m + j] + A[j * m + i]);
  // Cholesky A = L Lᵀ, then A⁻¹ = L⁻ᵀ L⁻¹ (the reference uses LAPACK; the
  // two agree to rounding).
  double* L = w + m * m;
  for (int i = 0; i < m * m; ++i) L[i] = 0.0;
  for (int j = 0; j < m; ++j) {
    double s = sym[j * m + j];
    for (int k = 0; k < j; ++k) s -= L[j * m + k] * L[j * m + k];
    if (!(s > 0.0)) return false;
    L[j * m + j] = std::sqrt(s);
    for (int i = j + 1; i < m; ++i) {
      s = sym[i * m + j];
      for (int k = 0; k < j; ++k) s -= L[i * m + k] * L[j * m + k];
      L[i * m + j] = s / L[j * m + j];
    }
  }
  double* Li = w + 2 * m * m;
  for (int i = 0; i < m * m; ++i) Li[i] = 0.0;
  for (int j = 0; j < m; ++j) {
    Li[j * m + j] = 1.0 / L[j * m + j];
    for (int i = j + 1; i < m; ++i) {
      double s = 0.0;
      for (int k = j; k < i; ++k) s -= L[i * m + k] * Li[k * m + j];
      Li[i * m + j] = s / L[i * m + i];
    }
  }
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) {
      double s = 0.0;
      for (int k = 0; k < m; ++k) s += Li[k * m + i] * Li[k * m + j];
      out[i * m + j] = s;
    }
  }
  for (int i = 0; i < m * m; ++i)
    if (!std::isfinite(out[i])) return false;
  for (int i = 0; i < m; ++i) {
    for (int j = i + 1; j < m; ++j) {
      const double x = 0.5 * (out[i * m + j] + out[j * m + i]);
      out[i * m + j] = x;
      out[j * m + i] = x;
    }
  }
  return true;
}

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

// The tangent held while ẋ_d has no tangential part: the previous one
// projected on the surface, or one perpendicular to n̂.
void held_tangent(const double* normal, const double* st, int k, double* out) {
  if (st[S_HAS_TANGENT] > 0.0) {
    const double* prev = st + S_TANGENT;
    const double pn = dot(prev, normal, k);
    double norm = 0.0;
    for (int i = 0; i < k; ++i) {
      out[i] = prev[i] - pn * normal[i];
      norm += out[i] * out[i];
    }
    norm = std::sqrt(norm);
    if (norm > 1e-6) {
      for (int i = 0; i < k; ++i) out[i] = out[i] / norm;
      return;
    }
  }
  if (k == 2) {
    out[0] = normal[1];
    out[1] = -normal[0];
    return;
  }
  int best = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(normal[i]) < std::abs(normal[best])) best = i;
  // n̂ × e_best, as the cross product with the unit vector computes it
  const double a0 = best == 0 ? 1.0 : 0.0;
  const double a1 = best == 1 ? 1.0 : 0.0;
  const double a2 = best == 2 ? 1.0 : 0.0;
  out[0] = normal[1] * a2 - normal[2] * a1;
  out[1] = normal[2] * a0 - normal[0] * a2;
  out[2] = normal[0] * a1 - normal[1] * a0;
  const double norm = std::sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2]);
  for (int i = 0; i < 3; ++i) out[i] = out[i] / norm;
}

// R Rᵀ = I and row0 × row1 = row2 within ROTATION_TOLERANCE, all finite (as
// hic._validation.check_rotation). R is 3x3 row-major.
bool rotation_ok(const double* r) {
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
void log3(const double* R, double* out, double* Rn) {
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

// W = (sym(A) regularised)⁻¹: the eigenvalues of ½ (A + Aᵀ) below 1/cap
// raised to 1/cap (the rare branch near a singularity, np.linalg.eigh in the
// numba kernel). Returns whether an eigenvalue was raised.
bool regularized_inverse(const double* A, double cap, int m, double* W) {
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, M_MAX, M_MAX>;
  Small sym(m, m);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) sym(i, j) = 0.5 * (A[i * m + j] + A[j * m + i]);
  const Eigen::SelfAdjointEigenSolver<Small> solver(sym);  // eigenvalues in ascending order
  const auto& values = solver.eigenvalues();
  const auto& vectors = solver.eigenvectors();
  const double floor = 1.0 / cap;
  bool regularized = false;
  for (int i = 0; i < m; ++i)
    if (values[i] < floor) regularized = true;
  Small scaled(m, m);  // the eigenvectors, column j divided by max(λ_j, 1/cap)
  for (int j = 0; j < m; ++j) {
    const double value = values[j] >= floor ? values[j] : floor;  // np.maximum
    for (int i = 0; i < m; ++i) scaled(i, j) = vectors(i, j) / value;
  }
  const Small inv = scaled * vectors.transpose();
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) W[i * m + j] = 0.5 * (inv(i, j) + inv(j, i));
  return regularized;
}

}  // namespace

int step_core(double* mem,
              const double* q, const double* v, const double* force,
              const double* position_desired, const double* velocity_desired,
              const double* acceleration_desired, double force_desired,
              const double* rotation_desired, const double* J6, const double* drift6,
              const double* Minv, const double* nle, const double* M,
              const double* placement) {
  const double* p = mem;
  double* st = mem + P_SIZE;
  double* out = mem + static_cast<int>(p[P_OUT]);
  const int m = static_cast<int>(p[P_M]);
  const int k = static_cast<int>(p[P_K]);
  const int nv = static_cast<int>(p[P_NV]);
  const int nq = static_cast<int>(p[P_NQ]);
  const int nr = static_cast<int>(p[P_NORMAL_ROW]);
  // --- the views of `out`, in the order of hic.control.backends.native_layout.out_layout (row-major)
  int o = 0;
  double* o_tau = out + o;
  o += nv;
  double* o_tau_unsat = out + o;
  o += nv;
  double* o_tau_null = out + o;
  o += nv;
  double* o_task_force_c = out + o;
  o += m;
  double* o_rotation = out + o;  // (m, m)
  o += m * m;
  double* o_rotation_rate = out + o;  // (m, m)
  o += m * m;
  double* o_error = out + o;
  o += m;
  double* o_velocity = out + o;
  o += m;
  double* o_inertia = out + o;  // (m, m)
  o += m * m;
  double* o_bias = out + o;
  o += m;
  double* o_minv_jt = out + o;  // (nv, m)
  o += nv * m;
  double* o_jacobian = out + o;  // (m, nv)
  o += m * nv;
  double* o_mass = out + o;  // (nv, nv)
  o += nv * nv;
  double* o_flags = out + o;  // 8
  o += 8;
  const int o_inputs = o;  // q, v, position, ee_rotation, J̇q̇, h, Q f_dist: copied at the end

  // --- inputs finite (the shell checked types and shapes)
  for (int i = 0; i < nq; ++i)
    if (!std::isfinite(q[i])) return STATUS_BAD_INPUT;
  for (int i = 0; i < nv; ++i)
    if (!std::isfinite(v[i])) return STATUS_BAD_INPUT;
  const bool trusted = p[P_TRUSTED] > 0.0;  // the shell validated force and rotation itself
  if (!trusted) {  // finite and within MAX_FORCE, as hic._validation.as_force_vector
    double squared = 0.0;
    for (int i = 0; i < k; ++i) squared += force[i] * force[i];
    if (!(squared <= FORCE_SQUARED_FAST)) return STATUS_BAD_FORCE;
  }
  for (int i = 0; i < k; ++i)
    if (!std::isfinite(position_desired[i])) return STATUS_BAD_INPUT;
  for (int i = 0; i < m; ++i)
    if (!(std::isfinite(velocity_desired[i]) && std::isfinite(acceleration_desired[i])))
      return STATUS_BAD_INPUT;
  const bool pose = p[P_POSE] > 0.0;
  if (pose && !trusted && !rotation_ok(rotation_desired)) return STATUS_BAD_ROTATION;

  // --- end-effector placement; the orientation error log3(R_d Rᵀ) of a pose
  // task, as hic.control.impedance.compute_task_error
  double position[3];
  double ee_rotation[9];  // row-major
  for (int i = 0; i < 3; ++i) {
    position[i] = placement[i + 12];
    for (int j = 0; j < 3; ++j) ee_rotation[i * 3 + j] = placement[i + 4 * j];
  }
  double rotation_error[3] = {0.0, 0.0, 0.0};
  if (pose) {
    double relative[9];
    double normalized[9];
    matmul_bt(rotation_desired, ee_rotation, relative, 3, 3, 3);
    log3(relative, rotation_error, normalized);
  }

  // --- task dynamics, Eq. (9)
  double* J = o_jacobian;  // the first m rows of the 6 x nv frame Jacobian
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < nv; ++j) J[i * nv + j] = J6[i + 6 * j];
  double drift[M_MAX];  // J̇ q̇
  for (int i = 0; i < m; ++i) drift[i] = drift6[i];
  // computeMinverse fills the upper triangle only.
  double Mi[NV_MAX * NV_MAX];
  symmetric_from_upper(Minv, nv, Mi);
  double* minv_jt = o_minv_jt;
  matmul_bt(Mi, J, minv_jt, nv, nv, m);  // M⁻¹ Jᵀ
  double A[M_MAX * M_MAX];
  matmul(J, minv_jt, A, m, nv, m);  // J M⁻¹ Jᵀ
  double* W = o_inertia;  // W = (J M⁻¹ Jᵀ)⁻¹
  const double cap = p[P_MAX_INERTIA];
  double inverse_work[3 * M_MAX * M_MAX];
  const bool ok = inverse_symmetric(A, W, m, inverse_work);
  bool regularized = false;
  if (cap == INF) {
    if (!ok) return STATUS_SINGULAR;
  } else {
    double trace = 0.0;
    for (int i = 0; i < m; ++i) trace += W[i * m + i];
    if (!(ok && trace <= cap)) regularized = regularized_inverse(A, cap, m, W);
  }
  double g[M_MAX];  // J M⁻¹ h − J̇ q̇
  matvec_t(minv_jt, nle, g, nv, m);
  for (int i = 0; i < m; ++i) g[i] = g[i] - drift[i];
  double* eta = o_bias;  // η = W (J M⁻¹ h − J̇ q̇)
  matvec(W, g, eta, m, m);
  double* vel = o_velocity;  // ẋ = J q̇
  matvec(J, v, vel, m, nv);

  // --- surface normal (world) and signed distance
  const double surf = p[P_SURFACE];
  const double* sp = p + P_SURF;
  double normal3[3];
  double distance;
  if (surf == SURFACE_PLANE) {
    for (int i = 0; i < 3; ++i) normal3[i] = sp[6 + i];
    distance = (sp[0] * position[0] + sp[1] * position[1] + sp[2] * position[2] + sp[3]) / sp[4];
  } else {
    double offset[3];
    if (surf == SURFACE_SPHERE) {
      for (int i = 0; i < 3; ++i) offset[i] = position[i] - sp[i];
    } else {
      double tmp[3];
      for (int i = 0; i < 3; ++i) tmp[i] = position[i] - sp[i];
      const double along = tmp[0] * sp[3] + tmp[1] * sp[4] + tmp[2] * sp[5];
      for (int i = 0; i < 3; ++i) offset[i] = tmp[i] - along * sp[3 + i];
    }
    const double norm = std::sqrt(dot(offset, offset, 3));
    distance = sp[6] - norm;
    if (norm < 1e-12) return STATUS_DEGENERATE;
    for (int i = 0; i < 3; ++i) normal3[i] = -offset[i] / norm;
    const double norm2 = std::sqrt(dot(normal3, normal3, 3));
    if (!(std::isfinite(norm2) && norm2 >= 1e-12)) return STATUS_DEGENERATE;
    for (int i = 0; i < 3; ++i) normal3[i] = normal3[i] / norm2;
  }

  // --- constraint frame, Eqs. (2)-(5)
  double normal[K_MAX];
  double planar_norm = 1.0;
  if (k == 2) {
    planar_norm = std::hypot(normal3[0], normal3[1]);
    if (planar_norm < 1e-9) return STATUS_DEGENERATE;
    normal[0] = normal3[0] / planar_norm;
    normal[1] = normal3[1] / planar_norm;
  } else {
    for (int i = 0; i < 3; ++i) normal[i] = normal3[i];
  }
  const double min_speed = p[P_MIN_SPEED];
  double tangent[K_MAX];
  double Rk[K_MAX * K_MAX];  // (k, k): rows t̂ (and t̂₁ × ... in 3D), n̂ last
  if (k == 2) {
    const double vn = velocity_desired[0] * normal[0] + velocity_desired[1] * normal[1];
    const double t0 = velocity_desired[0] - vn * normal[0];
    const double t1 = velocity_desired[1] - vn * normal[1];
    const double speed = std::hypot(t0, t1);
    if (speed > min_speed) {
      tangent[0] = t0 / speed;
      tangent[1] = t1 / speed;
    } else {
      held_tangent(normal, st, 2, tangent);
    }
    Rk[0] = tangent[0];
    Rk[1] = tangent[1];
    Rk[2] = normal[0];
    Rk[3] = normal[1];
  } else {
    double cross_nv[3];
    cross(normal, velocity_desired, cross_nv);
    const double speed = std::sqrt(dot(cross_nv, cross_nv, 3));
    if (speed > min_speed) {
      for (int i = 0; i < 3; ++i) tangent[i] = cross_nv[i] / speed;
    } else {
      held_tangent(normal, st, 3, tangent);
    }
    double t1v[3];
    cross(tangent, normal, t1v);
    for (int i = 0; i < 3; ++i) {
      Rk[0 * 3 + i] = t1v[i];
      Rk[1 * 3 + i] = tangent[i];
      Rk[2 * 3 + i] = normal[i];
    }
  }
  double* R = o_rotation;  // blockdiag(R_k, R_k) for a pose task
  for (int i = 0; i < m * m; ++i) R[i] = 0.0;
  for (int i = 0; i < k; ++i) {
    for (int j = 0; j < k; ++j) {
      R[i * m + j] = Rk[i * k + j];
      if (m == 6) R[(3 + i) * m + 3 + j] = Rk[i * k + j];
    }
  }
  double acc_c[M_MAX];  // R ẍ_d (+ Ṙ ẋ_d below)
  matvec(R, acceleration_desired, acc_c, m, m);
  double* Rdot = o_rotation_rate;
  for (int i = 0; i < m * m; ++i) Rdot[i] = 0.0;
  double frv[M_MAX];  // Ṙ ẋ
  for (int i = 0; i < m; ++i) frv[i] = 0.0;
  bool skip = false;
  if (p[P_FLAT] > 0.0) {
    skip = k == 2;
    if (!skip) {
      skip = true;
      for (int i = 0; i < k; ++i)
        if (acceleration_desired[i] != 0.0) skip = false;
    }
  }
  if (p[P_ROTATING] > 0.0 && !skip) {
    double vp[3] = {0.0, 0.0, 0.0};  // ẋ, translation, padded to 3D
    for (int i = 0; i < k; ++i) vp[i] = vel[i];
    double nrate3[3] = {0.0, 0.0, 0.0};  // dn̂/dt (zero on a plane)
    if (surf != SURFACE_PLANE) {
      // Sphere and cylinder: the closed form of Surface.normal_rate.
      double offset[3];
      double across[3];
      if (surf == SURFACE_SPHERE) {
        for (int i = 0; i < 3; ++i) offset[i] = position[i] - sp[i];
        for (int i = 0; i < 3; ++i) across[i] = vp[i];
      } else {
        double tmp[3];
        for (int i = 0; i < 3; ++i) tmp[i] = position[i] - sp[i];
        const double along = tmp[0] * sp[3] + tmp[1] * sp[4] + tmp[2] * sp[5];
        for (int i = 0; i < 3; ++i) offset[i] = tmp[i] - along * sp[3 + i];
        const double va = vp[0] * sp[3] + vp[1] * sp[4] + vp[2] * sp[5];
        for (int i = 0; i < 3; ++i) across[i] = vp[i] - va * sp[3 + i];
      }
      const double dist = std::sqrt(dot(offset, offset, 3));
      if (dist < 1e-12) return STATUS_DEGENERATE;
      double nn[3];
      for (int i = 0; i < 3; ++i) nn[i] = -offset[i] / dist;
      const double an = dot(across, nn, 3);
      for (int i = 0; i < 3; ++i) nrate3[i] = -(across[i] - an * nn[i]) / dist;
    }
    double nrate[K_MAX];
    if (k == 2) {
      const double unit0 = normal3[0] / planar_norm;
      const double unit1 = normal3[1] / planar_norm;
      const double ur = unit0 * nrate3[0] + unit1 * nrate3[1];
      nrate[0] = (nrate3[0] - ur * unit0) / planar_norm;
      nrate[1] = (nrate3[1] - ur * unit1) / planar_norm;
      const double sign = Rk[0] * Rk[3] - Rk[1] * Rk[2] > 0.0 ? 1.0 : -1.0;
      const double rk0 = sign * nrate[1];
      const double rk1 = -sign * nrate[0];
      Rdot[0 * m + 0] = rk0;
      Rdot[0 * m + 1] = rk1;
      Rdot[1 * m + 0] = nrate[0];
      Rdot[1 * m + 1] = nrate[1];
    } else {
      for (int i = 0; i < 3; ++i) nrate[i] = nrate3[i];
      const double* t2 = tangent;
      double cross_nv[3];
      cross(normal, velocity_desired, cross_nv);
      const double speed = std::sqrt(dot(cross_nv, cross_nv, 3));
      double t2_rate[3];
      if (speed > min_speed) {
        double c1[3];
        double c2[3];
        cross(nrate, velocity_desired, c1);
        cross(normal, acceleration_desired, c2);
        double crate[3];  // d(n̂ × ẋ_d)/dt
        for (int i = 0; i < 3; ++i) crate[i] = c1[i] + c2[i];
        const double tc = dot(t2, crate, 3);
        for (int i = 0; i < 3; ++i) t2_rate[i] = (crate[i] - tc * t2[i]) / speed;
      } else {
        const double tn = dot(t2, nrate, 3);
        for (int i = 0; i < 3; ++i) t2_rate[i] = -tn * normal[i];
      }
      double c1[3];
      double c2[3];
      cross(t2_rate, normal, c1);
      cross(t2, nrate, c2);
      for (int i = 0; i < 3; ++i) {
        Rdot[0 * m + i] = c1[i] + c2[i];
        Rdot[1 * m + i] = t2_rate[i];
        Rdot[2 * m + i] = nrate[i];
      }
    }
    if (m == 6) {
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) Rdot[(3 + i) * m + 3 + j] = Rdot[i * m + j];
    }
    double rv[M_MAX];
    matvec(Rdot, velocity_desired, rv, m, m);
    for (int i = 0; i < m; ++i) acc_c[i] = acc_c[i] + rv[i];
    matvec(Rdot, vel, frv, m, m);
  }

  // --- contact detector (hic.control.contact.ContactDetector.propose)
  const double gate = p[P_GATE];
  const bool has_gate = p[P_HAS_GATE] > 0.0;
  const bool clear = has_gate && distance < -gate;
  double bias[3];
  for (int i = 0; i < 3; ++i) bias[i] = st[S_BIAS + i];
  double variance = st[S_VARIANCE];
  double samples = st[S_SAMPLES];
  const bool has_fixed = st[S_HAS_FIXED_BIAS] > 0.0;
  if (p[P_AUTO_TARE] > 0.0 && clear && !has_fixed) {  // running mean and variance away from it
    samples = py_min(samples + 1.0, p[P_MAX_SAMPLES]);
    const double weight = 1.0 / samples;
    double dev[K_MAX];
    double sq = 0.0;
    for (int i = 0; i < k; ++i) {
      dev[i] = force[i] - bias[i];
      sq += dev[i] * dev[i];
    }
    for (int i = 0; i < k; ++i) bias[i] = bias[i] + weight * dev[i];
    variance = (1.0 - weight) * (variance + weight * (sq / k));
  }
  double tared[K_MAX];
  for (int i = 0; i < k; ++i) tared[i] = force[i] - (has_fixed ? st[S_FIXED_BIAS + i] : bias[i]);
  double lam = 0.0;  // λ = n̂ · f
  for (int i = 0; i < k; ++i) lam += tared[i] * R[nr * m + i];
  const bool old_contact = st[S_IN_CONTACT] > 0.0;
  const double filtered = st[S_FILTERED] + p[P_SMOOTHING] * (lam - st[S_FILTERED]);
  const double noise = p[P_HAS_NOISE_STD] > 0.0 ? p[P_NOISE_STD] : std::sqrt(py_max(variance, 0.0));
  const double scaled = p[P_NOISE_FACTOR] * noise;
  double on = distance >= 0.0 ? scaled * 0.4 : scaled;
  on = py_max(p[P_ON], on);
  const double off = py_max(p[P_OFF], 0.2 * scaled);
  bool wanted = filtered > (old_contact ? off : on);
  bool gated = false;
  if (wanted && has_gate && distance < -gate) {
    wanted = false;
    gated = true;
  }
  bool in_contact = old_contact;
  double candidate = 0.0;
  if (wanted != old_contact) {
    candidate = st[S_CANDIDATE] + 1.0;
    if (candidate > p[P_DWELL]) {
      in_contact = wanted;
      candidate = 0.0;
    }
  }
  if (!(in_contact || p[P_FREE_FORCE] > 0.0) || clear)
    for (int i = 0; i < k; ++i) tared[i] = 0.0;
  if (p[P_NORMAL_ONLY] > 0.0) {  // feed back λ n̂ only (tangential_force_feedback)
    double along = 0.0;
    for (int i = 0; i < k; ++i) along += tared[i] * R[nr * m + i];
    for (int i = 0; i < k; ++i) tared[i] = along * R[nr * m + i];
  }
  double force_world[M_MAX];
  for (int i = 0; i < m; ++i) force_world[i] = 0.0;
  for (int i = 0; i < k; ++i) force_world[i] = tared[i];
  double force_c[M_MAX];  // the measured force in the constraint frame
  matvec(R, force_world, force_c, m, m);
  const double force_normal = force_c[nr];

  // --- selection S of Eq. (11), the error, the bracket of Eq. (12)
  double s[M_MAX];
  for (int i = 0; i < m; ++i) s[i] = 1.0;
  if (in_contact) s[nr] = 0.0;
  double sf[M_MAX];  // S~ = I − S
  for (int i = 0; i < m; ++i) sf[i] = 1.0 - s[i];
  const double* damp = in_contact ? p + P_DAMP1 : p + P_DAMP0;
  double* err = o_error;
  for (int i = 0; i < k; ++i) err[i] = position_desired[i] - position[i];
  if (m == 6)
    for (int i = 0; i < 3; ++i) err[3 + i] = rotation_error[i];
  double vd_c[M_MAX];
  double v_c[M_MAX];
  double pe_c[M_MAX];
  matvec(R, velocity_desired, vd_c, m, m);
  matvec(R, vel, v_c, m, m);
  matvec(R, err, pe_c, m, m);
  const double alpha = p[P_ALPHA];
  double imp[M_MAX];
  for (int i = 0; i < m; ++i) {
    const double fd = force_desired * (i == nr ? 1.0 : 0.0);
    imp[i] = damp[i] * (s[i] * vd_c[i] - v_c[i]) + p[P_STIFF + i] * s[i] * pe_c[i] +
             alpha * (sf[i] * fd - force_c[i]);
  }

  // --- the law: Eq. (14) (model-based) or Eqs. (15)-(19) (DOB)
  double RW[M_MAX * M_MAX];
  matmul(R, W, RW, m, m, m);
  double Wc[M_MAX * M_MAX];
  matmul_bt(RW, R, Wc, m, m, m);  // W_c = R W Rᵀ
  double sa[M_MAX];
  for (int i = 0; i < m; ++i) sa[i] = s[i] * acc_c[i];
  double wsa[M_MAX];
  matvec(Wc, sa, wsa, m, m);
  double wfr[M_MAX];
  matvec(Wc, frv, wfr, m, m);
  double* f = o_task_force_c;
  const bool dob = p[P_LAW] == LAW_DOB;
  double disturbance[M_MAX];
  for (int i = 0; i < m; ++i) disturbance[i] = 0.0;
  double estimate[M_MAX];  // Q f_dist
  for (int i = 0; i < m; ++i) estimate[i] = st[S_ESTIMATE + i];
  bool has_disturbance = false;
  if (!dob) {
    double reta[M_MAX];
    matvec(R, eta, reta, m, m);
    for (int i = 0; i < m; ++i) {
      const double bias_c = reta[i] - wfr[i];
      f[i] = wsa[i] + imp[i] + bias_c + force_c[i];
    }
  } else {
    if (st[S_HAS_PREV] > 0.0 && st[S_HAS_APPLIED] > 0.0) {  // f_dist of Eq. (16)
      double accel[M_MAX];
      for (int i = 0; i < m; ++i) accel[i] = (vel[i] - st[S_PREV_VELOCITY + i]) / p[P_PERIOD];
      double wacc[M_MAX];
      matvec(W, accel, wacc, m, m);
      for (int i = 0; i < m; ++i) {
        disturbance[i] = st[S_APPLIED + i] - wacc[i] - force_world[i];
        if (!std::isfinite(disturbance[i])) return STATUS_BAD_DISTURBANCE;
      }
      for (int i = 0; i < m; ++i) estimate[i] = p[P_B0] * disturbance[i] + st[S_Z1 + i];
      has_disturbance = true;
    }
    double rest[M_MAX];
    matvec(R, estimate, rest, m, m);
    for (int i = 0; i < m; ++i) {
      const double reference = wsa[i] + imp[i] + force_c[i];
      f[i] = reference - wfr[i] + rest[i];
    }
  }

  // --- torque τ = Jᵀ Rᵀ f (+ posture) and saturation
  double tfw[M_MAX];  // Rᵀ f: the task force in the world
  matvec_t(R, f, tfw, m, m);
  double tau_task[NV_MAX];
  matvec_t(J, tfw, tau_task, m, nv);
  double* tau_null = o_tau_null;
  if (p[P_POSTURE] > 0.0) {
    symmetric_from_upper(M, nv, o_mass);  // crba fills the upper triangle only
    double a0[NV_MAX];  // the posture's joint acceleration
    for (int i = 0; i < nv; ++i) a0[i] = p[P_KQ + i] * (p[P_Q0 + i] - q[i]) - p[P_DQ + i] * v[i];
    double torque[NV_MAX];  // M a0 + h
    matvec(o_mass, a0, torque, nv, nv);
    for (int i = 0; i < nv; ++i) torque[i] = torque[i] + nle[i];
    double tmp[M_MAX];
    matvec_t(minv_jt, torque, tmp, nv, m);
    double tf[M_MAX];
    matvec(W, tmp, tf, m, m);
    double jt[NV_MAX];
    matvec_t(J, tf, jt, m, nv);
    for (int i = 0; i < nv; ++i) tau_null[i] = torque[i] - jt[i];  // (I − Jᵀ J̄ᵀ) torque
  } else {
    for (int i = 0; i < nv; ++i) tau_null[i] = 0.0;
  }
  for (int i = 0; i < nv; ++i) {
    o_tau_unsat[i] = tau_task[i] + tau_null[i];
    if (!std::isfinite(o_tau_unsat[i])) return STATUS_BAD_TORQUE;
  }
  const double* limit = p + P_LIMIT;
  // Priority parts: in contact (task without the normal force, posture,
  // normal force), else (task, posture); each scaled in turn to the limits.
  const int nparts = in_contact ? 3 : 2;
  double parts[3 * NV_MAX];  // (nparts, nv)
  if (in_contact) {
    double jn[NV_MAX];
    matvec_t(J, R + nr * m, jn, m, nv);
    for (int i = 0; i < nv; ++i) {
      const double tn = jn[i] * f[nr];
      parts[0 * nv + i] = tau_task[i] - tn;
      parts[1 * nv + i] = tau_null[i];
      parts[2 * nv + i] = tn;
    }
  } else {
    for (int i = 0; i < nv; ++i) {
      parts[0 * nv + i] = tau_task[i];
      parts[1 * nv + i] = tau_null[i];
    }
  }
  bool saturated = false;
  for (int i = 0; i < nv; ++i) {
    double total = parts[i];
    for (int r = 1; r < nparts; ++r) total = total + parts[r * nv + i];
    o_tau[i] = total;
    if (!(std::abs(total) <= limit[i])) saturated = true;
  }
  double task_scale = 1.0;
  if (saturated) {
    double applied[NV_MAX];
    for (int i = 0; i < nv; ++i) applied[i] = 0.0;
    for (int r = 0; r < nparts; ++r) {
      const double scale = largest_scale(applied, parts + r * nv, limit, nv);
      for (int i = 0; i < nv; ++i) applied[i] = applied[i] + scale * parts[r * nv + i];
      if ((in_contact && r == 2) || (!in_contact && r == 0)) task_scale = scale;
    }
    for (int i = 0; i < nv; ++i) o_tau[i] = py_min(py_max(applied[i], -limit[i]), limit[i]);
  }

  // --- commit (nothing above failed)
  for (int i = 0; i < k; ++i) st[S_TANGENT + i] = tangent[i];
  st[S_HAS_TANGENT] = 1.0;
  const bool first_contact = in_contact && !old_contact;
  st[S_IN_CONTACT] = in_contact ? 1.0 : 0.0;
  st[S_CANDIDATE] = candidate;
  st[S_FILTERED] = filtered;
  for (int i = 0; i < 3; ++i) st[S_BIAS + i] = bias[i];
  st[S_VARIANCE] = variance;
  st[S_SAMPLES] = samples;
  if (dob) {
    if (has_disturbance) {  // the Q filter's state, Eq. (17)
      for (int i = 0; i < m; ++i) {
        const double d = disturbance[i];
        const double e = estimate[i];
        st[S_Z1 + i] = p[P_B1] * d - p[P_A1] * e + st[S_Z2 + i];
        st[S_Z2 + i] = p[P_B2] * d - p[P_A2] * e;
        st[S_ESTIMATE + i] = e;
      }
    }
    for (int i = 0; i < m; ++i) st[S_PREV_VELOCITY + i] = vel[i];
    st[S_HAS_PREV] = 1.0;
    if (saturated) {  // the task force the saturated torque applies: W J M⁻¹ τ
      double tmp[M_MAX];
      matvec_t(minv_jt, o_tau, tmp, nv, m);
      double ap[M_MAX];
      matvec(W, tmp, ap, m, m);
      for (int i = 0; i < m; ++i) st[S_APPLIED + i] = ap[i];
    } else {
      for (int i = 0; i < m; ++i) st[S_APPLIED + i] = tfw[i];
    }
    st[S_HAS_APPLIED] = 1.0;
  }
  o_flags[0] = in_contact ? 1.0 : 0.0;
  o_flags[1] = saturated ? 1.0 : 0.0;
  o_flags[2] = task_scale;
  o_flags[3] = gated ? 1.0 : 0.0;
  o_flags[4] = first_contact ? 1.0 : 0.0;
  o_flags[5] = force_normal;
  o_flags[6] = regularized ? 1.0 : 0.0;
  for (int i = 0; i < k; ++i) st[S_FORCE_LAST + i] = force[i];
  o = o_inputs;
  for (int i = 0; i < nq; ++i) out[o + i] = q[i];
  o += nq;
  for (int i = 0; i < nv; ++i) out[o + i] = v[i];
  o += nv;
  for (int i = 0; i < 3; ++i) {
    out[o + i] = position[i];
    for (int j = 0; j < 3; ++j) out[o + 3 + 3 * i + j] = ee_rotation[i * 3 + j];
  }
  o += 12;
  for (int i = 0; i < m; ++i) out[o + i] = drift6[i];
  o += m;
  for (int i = 0; i < nv; ++i) out[o + i] = nle[i];
  o += nv;
  for (int i = 0; i < m; ++i) out[o + i] = dob ? st[S_ESTIMATE + i] : 0.0;
  return STATUS_OK;
}

void rotation_log(const double* rotation, double* out) {
  double scratch[9];
  log3(rotation, out, scratch);
}

bool is_rotation(const double* rotation) { return rotation_ok(rotation); }

}  // namespace hic::kernel
