// The pose task's rotations: Pinocchio's log3 (bit-equal to pin.log3,
// tests/test_kernel_log3.py) and the check of a reference rotation.
#pragma once

namespace hic::rotation {

// eps^(1/3) as Python's float power rounds it (pow(eps, 1/3), one ulp above
// cbrt(eps)): Pinocchio's TaylorSeriesExpansion::precision<2>() in log3.
inline constexpr double LOG3_PRECISION = 0x1.965fea53d6e41p-18;

// log3 of a 3x3 row-major rotation into `out` (3).
void log3(const double* rotation, double* out);

// Whether a 3x3 row-major matrix is a rotation within tolerance (R Rᵀ = I and
// row0 × row1 = row2 within hic::step::ROTATION_TOLERANCE, all finite; as
// hic._validation.check_rotation).
bool is_rotation(const double* rotation);

}  // namespace hic::rotation
