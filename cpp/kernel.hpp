// The compiled control step after the Pinocchio calls: a C++17 translation
// of hic/_kernel.py's numba kernel (_step_core and its helpers).
//
// The kernel works on one float64 buffer `mem` laid out as hic.control.backends.native_layout lays
// it out: params (P_*), state (S_*), out (hic.control.backends.native_layout.out_layout, row-major
// matrices) and scratch. Everything but the scratch is bit-compatible with
// the numba kernel: same layout, same arithmetic in the same order. Compile
// without fast-math and with -ffp-contract=off.
//
// No Pinocchio and no Python here: the caller makes the Pinocchio calls and
// passes their results as raw pointers.
#pragma once

namespace hic::kernel {

// Largest number of joint velocities the parameter layout holds.
inline constexpr int NV_MAX = 32;

// ----------------------------------------------------------------- params layout
inline constexpr int P_M = 0;
inline constexpr int P_K = 1;
inline constexpr int P_NV = 2;
inline constexpr int P_NQ = 3;
inline constexpr int P_NORMAL_ROW = 4;
inline constexpr int P_POSE = 5;
inline constexpr int P_ROTATING = 6;
inline constexpr int P_SURFACE = 7;
inline constexpr int P_FLAT = 8;
inline constexpr int P_LAW = 9;
inline constexpr int P_POSTURE = 10;
inline constexpr int P_MAX_INERTIA = 11;
inline constexpr int P_ALPHA = 12;
inline constexpr int P_MIN_SPEED = 13;
inline constexpr int P_ON = 14;
inline constexpr int P_OFF = 15;
inline constexpr int P_NOISE_FACTOR = 16;
inline constexpr int P_NOISE_STD = 17;
inline constexpr int P_HAS_NOISE_STD = 18;
inline constexpr int P_DWELL = 19;
inline constexpr int P_SMOOTHING = 20;
inline constexpr int P_GATE = 21;
inline constexpr int P_HAS_GATE = 22;
inline constexpr int P_AUTO_TARE = 23;
inline constexpr int P_MAX_SAMPLES = 24;
inline constexpr int P_FREE_FORCE = 25;
inline constexpr int P_PERIOD = 26;
inline constexpr int P_B0 = 27;
inline constexpr int P_B1 = 28;
inline constexpr int P_B2 = 29;
inline constexpr int P_A1 = 30;
inline constexpr int P_A2 = 31;
inline constexpr int P_SURF = 32;                  // 12 surface numbers
inline constexpr int P_DAMP0 = 44;                 // B_d diagonal out of contact, 6
inline constexpr int P_DAMP1 = 50;                 // B_d diagonal in contact, 6
inline constexpr int P_STIFF = 56;                 // K_d diagonal, 6
inline constexpr int P_LIMIT = 62;                 // effort limit, NV_MAX
inline constexpr int P_Q0 = P_LIMIT + NV_MAX;      // posture q_0, NV_MAX
inline constexpr int P_KQ = P_Q0 + NV_MAX;         // posture stiffness, NV_MAX
inline constexpr int P_DQ = P_KQ + NV_MAX;         // posture damping, NV_MAX
inline constexpr int P_NORMAL_ONLY = P_DQ + NV_MAX;  // tangential_force_feedback == "normal_only"
inline constexpr int P_TRUSTED = P_NORMAL_ONLY + 1;  // 1: the shell validated force and rotation
inline constexpr int P_OUT = P_TRUSTED + 1;        // offset of `out` in mem
inline constexpr int P_FLAGS = P_TRUSTED + 2;      // offset of out's flags in mem
inline constexpr int P_WORK = P_TRUSTED + 3;       // offset of the scratch in mem
inline constexpr int P_SIZE = P_WORK + 1;

inline constexpr double SURFACE_PLANE = 0.0;
inline constexpr double SURFACE_SPHERE = 1.0;
inline constexpr double SURFACE_CYLINDER = 2.0;
inline constexpr double LAW_MODEL_BASED = 0.0;
inline constexpr double LAW_DOB = 1.0;

// ------------------------------------------------------------------ state layout
inline constexpr int S_TANGENT = 0;
inline constexpr int S_HAS_TANGENT = 3;
inline constexpr int S_IN_CONTACT = 4;
inline constexpr int S_CANDIDATE = 5;
inline constexpr int S_FILTERED = 6;
inline constexpr int S_BIAS = 7;
inline constexpr int S_VARIANCE = 10;
inline constexpr int S_SAMPLES = 11;
inline constexpr int S_FIXED_BIAS = 12;
inline constexpr int S_HAS_FIXED_BIAS = 15;
inline constexpr int S_PREV_VELOCITY = 16;
inline constexpr int S_HAS_PREV = 22;
inline constexpr int S_APPLIED = 23;
inline constexpr int S_HAS_APPLIED = 29;
inline constexpr int S_ESTIMATE = 30;
inline constexpr int S_Z1 = 36;
inline constexpr int S_Z2 = 42;
inline constexpr int S_FORCE_LAST = 48;  // the last force sample the step used
inline constexpr int S_SIZE = 51;

// ------------------------------------------------------------------ status codes
inline constexpr int STATUS_OK = 0;
inline constexpr int STATUS_BAD_INPUT = 1;
inline constexpr int STATUS_DEGENERATE = 2;
inline constexpr int STATUS_SINGULAR = 3;
inline constexpr int STATUS_BAD_DISTURBANCE = 4;
inline constexpr int STATUS_BAD_TORQUE = 5;
inline constexpr int STATUS_BAD_ROTATION = 6;  // the shell's own validation decides the error
inline constexpr int STATUS_BAD_FORCE = 7;

// (MAX_FORCE (1 - 1e-9))², MAX_FORCE = 1e6 N: the fast check of |force|² [N²].
inline constexpr double FORCE_SQUARED_FAST = (1e6 * (1.0 - 1e-9)) * (1e6 * (1.0 - 1e-9));
// |R Rᵀ - I| and the handedness error allowed for a reference rotation.
inline constexpr double ROTATION_TOLERANCE = 1e-6;
// eps^(1/3) as Python's float power rounds it (pow(eps, 1/3), one ulp above
// cbrt(eps)): Pinocchio's TaylorSeriesExpansion::precision<2>() in log3.
inline constexpr double LOG3_PRECISION = 0x1.965fea53d6e41p-18;

// One control step after the Pinocchio calls; returns a STATUS_* code.
//
// On STATUS_OK the results are in `out` (their offsets: hic.control.backends.native_layout.out_layout)
// and the state is committed; the flags are at mem[mem[P_FLAGS]]. On any
// other status the state is untouched (parts of `out` may have been written).
int step_core(double* mem,
              const double* q, const double* v, const double* force,
              const double* position_desired, const double* velocity_desired,
              const double* acceleration_desired, double force_desired,
              const double* rotation_desired,  // 3x3 row-major; ignored unless P_POSE
              const double* J6,                // 6 x nv column-major: J6[i + 6*j]
              const double* drift6,            // 6
              const double* Minv,              // nv x nv column-major, upper triangle (j >= i) valid
              const double* nle,               // nv
              const double* M,                 // nv x nv column-major (used only with a posture)
              const double* placement);        // 4x4 homogeneous column-major

// log3 of a 3x3 row-major rotation, as the pose task's error uses it
// (bit-equal to pin.log3, tests/test_kernel_log3.py): out is the 3-vector.
void rotation_log(const double* rotation, double* out);

// Whether a 3x3 row-major matrix is a rotation within ROTATION_TOLERANCE (the
// kernel's check of R_d, as hic._validation.check_rotation).
bool is_rotation(const double* rotation);

}  // namespace hic::kernel
