// See linalg.hpp.
#include "linalg.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace hic::linalg {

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

// As hic.model._linalg.inverse_symmetric (m x m, row-major); false if it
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

// W = (sym(A) regularised)⁻¹: the eigenvalues of ½ (A + Aᵀ) below 1/cap
// raised to 1/cap (the rare branch near a singularity; the reference uses
// np.linalg.eigh). Returns whether an eigenvalue was raised.
bool regularized_inverse(const double* A, double cap, int m, double* W) {
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, 6, 6>;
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


}  // namespace hic::linalg
