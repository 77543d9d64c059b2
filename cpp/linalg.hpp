// Small dense algebra on row-major arrays, in the reference step's order of
// operations (no fused multiply-adds: compile with -ffp-contract=off).
//
// A of shape (rows, cols) is A(i, j) = A[i * cols + j].
#pragma once

#include <limits>

namespace hic::linalg {

inline constexpr double EPS = std::numeric_limits<double>::epsilon();
inline constexpr double INF = std::numeric_limits<double>::infinity();

// Python's min(a, b) and max(a, b): the first argument unless the second is
// strictly smaller (larger).
inline double py_min(double a, double b) { return b < a ? b : a; }
inline double py_max(double a, double b) { return b > a ? b : a; }

void cross(const double* a, const double* b, double* out);
double dot(const double* a, const double* b, int n);
// y = A x for A of shape (rows, cols).
void matvec(const double* A, const double* x, double* y, int rows, int cols);
// C = A B for A of shape (rows, inner), B of shape (inner, cols).
void matmul(const double* A, const double* B, double* C, int rows, int inner, int cols);
// C = A Bᵀ for A of shape (rows, inner), B of shape (cols, inner).
void matmul_bt(const double* A, const double* B, double* C, int rows, int inner, int cols);
// y = Aᵀ x for A of shape (rows, cols).
void matvec_t(const double* A, const double* x, double* y, int rows, int cols);
// The full symmetric n x n matrix (row-major) from the upper triangle (j >= i)
// of a column-major one, as Pinocchio's computeMinverse and crba fill it.
void symmetric_from_upper(const double* upper, int n, double* out);
// As hic.model._linalg.inverse_symmetric (m x m, row-major); false if it
// fails. Closed forms for m = 2 and 3 (which write `out` only on success),
// Cholesky above. `w` is scratch of at least 3 m² floats (used for m > 3).
bool inverse_symmetric(const double* A, double* out, int m, double* w);
// W = (sym(A) regularised)⁻¹: the eigenvalues of ½ (A + Aᵀ) below 1/cap
// raised to 1/cap. Returns whether an eigenvalue was raised. m <= 6.
bool regularized_inverse(const double* A, double cap, int m, double* W);

}  // namespace hic::linalg
