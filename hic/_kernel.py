"""The compiled control step: everything after the Pinocchio calls, in one numba kernel.

This is the fast twin of :meth:`hic.controller.HybridImpedanceController._step_reference`
(the readable reference, which it is tested against tick by tick in
``tests/test_fast_step.py``). It runs the same arithmetic in the same order
on preallocated buffers: the task dynamics of Eq. (9), the constraint
frame of Eqs. (2)-(5) and its rate Ṙ, the contact detector
(:mod:`hic.contact`), the bracket of Eq. (12), the law (Eq. (14) or
Eqs. (15)-(19)), the null-space posture, priority saturation and the
transactional commit of the state.

numba is optional (``pip install hic[fast]``): :data:`AVAILABLE` is False
without it and the controller runs the reference path. Kernels are compiled
with ``cache=True`` on first use, so only the first run on a machine pays
the compile (measured in ``benchmarks/kernel_choice/README.md``).

Layouts: the kernel takes one float64 buffer ``mem`` (:func:`mem_layout`):
``params`` (constants, written once), ``state`` (the controller's memory),
``out`` (the results of one step, :func:`out_layout`) and scratch for every
intermediate, so that a step allocates nothing (but in the rare branch
that regularises W near a singularity with an eigendecomposition). The
offsets of ``params`` and ``state`` are the module constants below.
"""

from __future__ import annotations

import math

import numpy as np

from hic._validation import _FORCE_SQUARED_FAST, ROTATION_ATOL

try:  # the optional compiled path
    import numba

    AVAILABLE = True
except ImportError:  # pragma: no cover - exercised in a core-only install
    numba = None  # type: ignore[assignment]
    AVAILABLE = False

NV_MAX = 32
"""Largest number of joint velocities the kernel's parameter layout holds."""

# ----------------------------------------------------------------- params layout
P_M, P_K, P_NV, P_NQ, P_NORMAL_ROW, P_POSE, P_ROTATING = 0, 1, 2, 3, 4, 5, 6
P_SURFACE, P_FLAT, P_LAW, P_POSTURE, P_MAX_INERTIA, P_ALPHA, P_MIN_SPEED = 7, 8, 9, 10, 11, 12, 13
P_ON, P_OFF, P_NOISE_FACTOR, P_NOISE_STD, P_HAS_NOISE_STD = 14, 15, 16, 17, 18
P_DWELL, P_SMOOTHING, P_GATE, P_HAS_GATE, P_AUTO_TARE, P_MAX_SAMPLES, P_FREE_FORCE = (
    19,
    20,
    21,
    22,
    23,
    24,
    25,
)
P_PERIOD, P_B0, P_B1, P_B2, P_A1, P_A2 = 26, 27, 28, 29, 30, 31
P_SURF = 32  # 12 surface numbers
P_DAMP0 = 44  # B_d diagonal out of contact, 6
P_DAMP1 = 50  # B_d diagonal in contact, 6
P_STIFF = 56  # K_d diagonal, 6
P_LIMIT = 62  # effort limit, NV_MAX
P_Q0 = P_LIMIT + NV_MAX  # posture q_0, NV_MAX
P_KQ = P_Q0 + NV_MAX
P_DQ = P_KQ + NV_MAX
P_NORMAL_ONLY = P_DQ + NV_MAX  # tangential_force_feedback == "normal_only"
P_TRUSTED = P_NORMAL_ONLY + 1  # 1: the shell validated force and rotation (skip their checks)
P_OUT, P_FLAGS, P_WORK = P_TRUSTED + 1, P_TRUSTED + 2, P_TRUSTED + 3  # offsets in ``mem``
P_SIZE = P_WORK + 1

SURFACE_PLANE, SURFACE_SPHERE, SURFACE_CYLINDER = 0.0, 1.0, 2.0
LAW_MODEL_BASED, LAW_DOB = 0.0, 1.0

# ------------------------------------------------------------------ state layout
S_TANGENT, S_HAS_TANGENT = 0, 3
S_IN_CONTACT, S_CANDIDATE, S_FILTERED, S_BIAS, S_VARIANCE, S_SAMPLES = 4, 5, 6, 7, 10, 11
S_FIXED_BIAS, S_HAS_FIXED_BIAS = 12, 15
S_PREV_VELOCITY, S_HAS_PREV, S_APPLIED, S_HAS_APPLIED = 16, 22, 23, 29
S_ESTIMATE, S_Z1, S_Z2 = 30, 36, 42
S_FORCE_LAST = 48  # the last force sample the step used (the controller's last valid one)
S_SIZE = 51

# -------------------------------------------------------------------- out layout
# Offsets depend on nv and m; see ``out_layout``.
STATUS_OK, STATUS_BAD_INPUT, STATUS_DEGENERATE, STATUS_SINGULAR = 0, 1, 2, 3
STATUS_BAD_DISTURBANCE, STATUS_BAD_TORQUE = 4, 5
STATUS_BAD_ROTATION, STATUS_BAD_FORCE = 6, 7  # the shell's own validation decides the error

FORCE_SQUARED_FAST = _FORCE_SQUARED_FAST
ROTATION_TOLERANCE = ROTATION_ATOL
_EPS = float(np.finfo(float).eps)
_LOG3_PRECISION = _EPS ** (1.0 / 3.0)  # Pinocchio's TaylorSeriesExpansion::precision<2>()


def out_layout(m: int, nv: int, nq: int) -> dict[str, tuple[int, int]]:
    """Offsets and sizes of each result in ``out``, by name."""
    sizes = (
        ("tau", nv),
        ("tau_unsaturated", nv),
        ("tau_null", nv),
        ("task_force_c", m),
        ("rotation", m * m),
        ("rotation_rate", m * m),
        ("error_world", m),
        ("velocity", m),
        ("inertia", m * m),
        ("bias_force", m),
        ("minv_jt", nv * m),
        ("jacobian", m * nv),
        ("mass_matrix", nv * nv),
        ("flags", 8),  # in_contact, saturated, task_scale, gated, first, force_normal, regularized
        # Copies of the step's inputs, so that one copy of ``out`` snapshots a step.
        ("q", nq),
        ("v", nv),
        ("position", 3),
        ("ee_rotation", 9),
        ("jacobian_dot_v", m),
        ("nonlinear_effects", nv),
        ("estimate", m),  # the DOB's Q f_dist after the step (zero for the model-based law)
    )
    layout, offset = {}, 0
    for name, size in sizes:
        layout[name] = (offset, size)
        offset += size
    layout["size"] = (offset, 0)
    return layout


def work_size(m: int, nv: int) -> int:
    """Floats of scratch the kernel takes from the end of ``mem``.

    An upper bound: above the sum of every scratch request of ``_step_core``
    on every branch (207 floats for m = nv = 2, 607 for m = 6, nv = 7, 1807
    for m = 6, nv = 32), which the kernel does not check.
    """
    return 2 * nv * nv + 12 * m * m + 16 * nv + 48 * m + 128


def mem_layout(m: int, nv: int, nq: int) -> tuple[int, int, int]:
    """(start of ``out``, start of the scratch, total size) of the kernel's ``mem`` buffer."""
    out = P_SIZE + S_SIZE
    work = out + out_layout(m, nv, nq)["size"][0]
    return out, work, work + work_size(m, nv)


def _kernel_source() -> None:  # pragma: no cover - documentation anchor only
    """The kernel is defined below only when numba is importable."""


if AVAILABLE:
    from numba.core import types as _types
    from numba.extending import intrinsic as _intrinsic

    _jit = numba.njit(cache=True, fastmath=False, nogil=True, error_model="numpy")

    @_intrinsic
    def _as_pointer(typingctx, address):  # type: ignore[no-untyped-def]
        """The float64 pointer at an integer address (a NumPy array's ``ctypes.data``)."""
        pointer = _types.CPointer(_types.float64)

        def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
            return builder.inttoptr(args[0], context.get_value_type(pointer))

        return pointer(_types.uintp), codegen

    @_jit
    def _cross(a, b, out):  # type: ignore[no-untyped-def]
        out[0] = a[1] * b[2] - a[2] * b[1]
        out[1] = a[2] * b[0] - a[0] * b[2]
        out[2] = a[0] * b[1] - a[1] * b[0]

    @_jit
    def _dot(a, b, n):  # type: ignore[no-untyped-def]
        s = 0.0
        for i in range(n):
            s += a[i] * b[i]
        return s

    @_jit
    def _matvec(A, x, y, rows, cols):  # type: ignore[no-untyped-def]
        for i in range(rows):
            s = 0.0
            for j in range(cols):
                s += A[i, j] * x[j]
            y[i] = s

    @_jit
    def _matmul(A, B, C, rows, inner, cols):  # type: ignore[no-untyped-def]
        """C = A B for A of shape (rows, inner), B of shape (inner, cols)."""
        for i in range(rows):
            for j in range(cols):
                s = 0.0
                for kk in range(inner):
                    s += A[i, kk] * B[kk, j]
                C[i, j] = s

    @_jit
    def _matmul_bt(A, B, C, rows, inner, cols):  # type: ignore[no-untyped-def]
        """C = A Bᵀ for A of shape (rows, inner), B of shape (cols, inner)."""
        for i in range(rows):
            for j in range(cols):
                s = 0.0
                for kk in range(inner):
                    s += A[i, kk] * B[j, kk]
                C[i, j] = s

    @_jit
    def _matvec_t(A, x, y, rows, cols):  # type: ignore[no-untyped-def]
        """Y = Aᵀ x for A of shape (rows, cols)."""
        for j in range(cols):
            s = 0.0
            for i in range(rows):
                s += A[i, j] * x[i]
            y[j] = s

    @_jit
    def _inverse_symmetric(A, out, m, w):  # type: ignore[no-untyped-def]
        """Mirror of hic._linalg.inverse_symmetric; False if it fails.

        ``w`` is scratch of at least 3 m² floats (used for m > 3).
        """
        if m == 2:
            a = A[0, 0]
            b = 0.5 * (A[0, 1] + A[1, 0])
            d = A[1, 1]
            if not a > 0.0:
                return False
            l21 = b / a
            d2 = d - l21 * b
            if not d2 > 0.0:
                return False
            out[0, 0] = 1.0 / a + l21 * l21 / d2
            out[0, 1] = -l21 / d2
            out[1, 0] = -l21 / d2
            out[1, 1] = 1.0 / d2
            return True
        if m == 3:
            a = A[0, 0]
            b = 0.5 * (A[0, 1] + A[1, 0])
            c = 0.5 * (A[0, 2] + A[2, 0])
            d = A[1, 1]
            e = 0.5 * (A[1, 2] + A[2, 1])
            f = A[2, 2]
            d1 = a
            if not d1 > 0.0:
                return False
            l21 = b / d1
            l31 = c / d1
            d2 = d - l21 * b
            if not d2 > 0.0:
                return False
            l32 = (e - l31 * b) / d2
            d3 = f - l31 * c - l32 * l32 * d2
            if not d3 > 0.0:
                return False
            m1 = -l21
            m2 = l21 * l32 - l31
            m3 = -l32
            i1 = 1.0 / d1
            i2 = 1.0 / d2
            i3 = 1.0 / d3
            x01 = m1 * i2 + m2 * m3 * i3
            x02 = m2 * i3
            x12 = m3 * i3
            out[0, 0] = i1 + m1 * m1 * i2 + m2 * m2 * i3
            out[0, 1] = x01
            out[0, 2] = x02
            out[1, 0] = x01
            out[1, 1] = i2 + m3 * m3 * i3
            out[1, 2] = x12
            out[2, 0] = x02
            out[2, 1] = x12
            out[2, 2] = i3
            return True
        sym = w[0 : m * m].reshape((m, m))
        for i in range(m):
            for j in range(m):
                sym[i, j] = 0.5 * (A[i, j] + A[j, i])
        # Cholesky A = L Lᵀ, then A⁻¹ = L⁻ᵀ L⁻¹ (the reference uses LAPACK;
        # the two agree to rounding).
        L = w[m * m : 2 * m * m].reshape((m, m))
        L[:, :] = 0.0
        for j in range(m):
            s = sym[j, j]
            for k in range(j):
                s -= L[j, k] * L[j, k]
            if not s > 0.0:
                return False
            L[j, j] = math.sqrt(s)
            for i in range(j + 1, m):
                s = sym[i, j]
                for k in range(j):
                    s -= L[i, k] * L[j, k]
                L[i, j] = s / L[j, j]
        Li = w[2 * m * m : 3 * m * m].reshape((m, m))
        Li[:, :] = 0.0
        for j in range(m):
            Li[j, j] = 1.0 / L[j, j]
            for i in range(j + 1, m):
                s = 0.0
                for k in range(j, i):
                    s -= L[i, k] * Li[k, j]
                Li[i, j] = s / L[i, i]
        for i in range(m):
            for j in range(m):
                s = 0.0
                for k in range(m):
                    s += Li[k, i] * Li[k, j]
                out[i, j] = s
        for i in range(m):
            for j in range(m):
                if not math.isfinite(out[i, j]):
                    return False
        for i in range(m):
            for j in range(i + 1, m):
                x = 0.5 * (out[i, j] + out[j, i])
                out[i, j] = x
                out[j, i] = x
        return True

    @_jit
    def _largest_scale(base, extra, limit, nv):  # type: ignore[no-untyped-def]
        upper = np.inf
        lower = np.inf
        for i in range(nv):
            if extra[i] > 0.0:
                upper = min(upper, (limit[i] - base[i]) / extra[i])
            elif extra[i] < 0.0:
                lower = min(lower, (-limit[i] - base[i]) / extra[i])
        return max(min(1.0, upper, lower), 0.0)

    @_jit
    def _held_tangent(normal, st, k, out):  # type: ignore[no-untyped-def]
        if st[S_HAS_TANGENT] > 0.0:
            prev = st[S_TANGENT : S_TANGENT + k]
            pn = _dot(prev, normal, k)
            norm = 0.0
            for i in range(k):
                out[i] = prev[i] - pn * normal[i]
                norm += out[i] * out[i]
            norm = math.sqrt(norm)
            if norm > 1e-6:
                for i in range(k):
                    out[i] = out[i] / norm
                return
        if k == 2:
            out[0] = normal[1]
            out[1] = -normal[0]
            return
        best = 0
        for i in range(1, 3):
            if abs(normal[i]) < abs(normal[best]):
                best = i
        # n̂ × e_best, as the cross product with the unit vector computes it
        a0 = 1.0 if best == 0 else 0.0
        a1 = 1.0 if best == 1 else 0.0
        a2 = 1.0 if best == 2 else 0.0
        out[0] = normal[1] * a2 - normal[2] * a1
        out[1] = normal[2] * a0 - normal[0] * a2
        out[2] = normal[0] * a1 - normal[1] * a0
        norm = math.sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2])
        for i in range(3):
            out[i] = out[i] / norm

    @_jit
    def _rotation_ok(r):  # type: ignore[no-untyped-def]
        """R Rᵀ = I and row0 × row1 = row2 within ROTATION_ATOL, all finite (as check_rotation)."""
        for i in range(3):
            for j in range(3):
                if not math.isfinite(r[i, j]):
                    return False
        worst = 0.0
        for i in range(3):
            for j in range(3):
                gram = r[i, 0] * r[j, 0] + r[i, 1] * r[j, 1] + r[i, 2] * r[j, 2]
                worst = max(worst, abs(gram - (1.0 if i == j else 0.0)))
        worst = max(worst, abs(r[0, 1] * r[1, 2] - r[0, 2] * r[1, 1] - r[2, 0]))
        worst = max(worst, abs(r[0, 2] * r[1, 0] - r[0, 0] * r[1, 2] - r[2, 1]))
        worst = max(worst, abs(r[0, 0] * r[1, 1] - r[0, 1] * r[1, 0] - r[2, 2]))
        return worst <= ROTATION_TOLERANCE

    @_jit
    def _theta_axis(i0, val, R, axis):  # type: ignore[no-untyped-def]
        """Pinocchio's internal::compute_theta_axis<i0>: the angle near π; axis into ``axis``."""
        i1 = (i0 + 1) % 3
        i2 = (i0 + 2) % 3
        sign = 1.0 if R[i2, i1] >= R[i1, i2] else -1.0
        s = math.sqrt(val + _EPS + _EPS * _EPS) * sign
        axis[i0] = s / 2.0
        axis[i1] = 1.0 / (2.0 * s) * (R[i1, i0] + R[i0, i1])
        axis[i2] = 1.0 / (2.0 * s) * (R[i2, i0] + R[i0, i2])
        w = 1.0 / (2.0 * s) * (R[i2, i1] - R[i1, i2])
        norm = math.sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2])
        angle = 2.0 * math.atan2(norm, w)
        for i in range(3):
            axis[i] = axis[i] / norm
        return angle

    @_jit
    def _log3(R, out, Rn):  # type: ignore[no-untyped-def]
        """pin.log3(R) into ``out``, operation for operation (Pinocchio's log3_impl).

        ``Rn`` is 3×3 scratch. Pinocchio renormalises R, then uses acos of
        (tr R − 1)/2 away from 0 and π, series near 0 and the axis from the
        largest diagonal entry near π.
        """
        for c in range(2):  # columns 0 and 1 normalised, then re-orthogonalised by crosses
            norm = math.sqrt(R[0, c] * R[0, c] + R[1, c] * R[1, c] + R[2, c] * R[2, c])
            for i in range(3):
                Rn[i, c] = R[i, c] / norm
        Rn[0, 2] = Rn[1, 0] * Rn[2, 1] - Rn[2, 0] * Rn[1, 1]
        Rn[1, 2] = Rn[2, 0] * Rn[0, 1] - Rn[0, 0] * Rn[2, 1]
        Rn[2, 2] = Rn[0, 0] * Rn[1, 1] - Rn[1, 0] * Rn[0, 1]
        Rn[0, 0] = Rn[1, 1] * Rn[2, 2] - Rn[2, 1] * Rn[1, 2]
        Rn[1, 0] = Rn[2, 1] * Rn[0, 2] - Rn[0, 1] * Rn[2, 2]
        Rn[2, 0] = Rn[0, 1] * Rn[1, 2] - Rn[1, 1] * Rn[0, 2]
        tr = Rn[0, 0] + (Rn[1, 1] + Rn[2, 2])  # Eigen's reduction tree for 3 terms
        cos_value = (tr - 1.0) / 2.0
        prec = _LOG3_PRECISION
        if cos_value >= -1.0 + prec:
            acos_expansion = math.sqrt(2.0 * (1.0 - cos_value) + _EPS * _EPS)
            if tr <= 3.0 - prec:
                theta = math.acos(cos_value) if tr >= -1.0 + prec else math.pi - acos_expansion
            else:
                theta = acos_expansion
            a0 = 0.5 * (Rn[2, 1] - Rn[1, 2])
            a1 = 0.5 * (Rn[0, 2] - Rn[2, 0])
            a2 = 0.5 * (Rn[1, 0] - Rn[0, 1])
            if theta >= prec:
                t = theta / math.sin(theta)
            else:
                squared = a0 * a0 + a1 * a1 + a2 * a2
                t = 1.0 + squared / 6.0 + squared * squared * 3.0 / 40.0
            out[0] = t * a0
            out[1] = t * a1
            out[2] = t * a2
            return
        v0 = 2.0 * Rn[0, 0] - tr + 1.0
        v1 = 2.0 * Rn[1, 1] - tr + 1.0
        v2 = 2.0 * Rn[2, 2] - tr + 1.0
        if v0 >= v1:
            i0 = 0 if v0 >= v2 else 2
        else:
            i0 = 1 if v1 >= v2 else 2
        val = v0 if i0 == 0 else (v1 if i0 == 1 else v2)
        theta = _theta_axis(i0, val, Rn, out)
        for i in range(3):
            out[i] = theta * out[i]

    @_jit
    def _step_core(  # type: ignore[no-untyped-def]
        mem_in,
        q,
        v,
        force,
        position_desired,
        velocity_desired,
        acceleration_desired,
        force_desired,
        rotation_desired,
        J6,
        drift6,
        Minv,
        nle,
        M,
        placement,
    ):
        """One control step after the Pinocchio calls; returns a STATUS_* code."""
        # ``mem`` without its reference count (the caller holds ``mem_in``
        # for the call): views of it then cost no atomic increments.
        mem = numba.carray(_as_pointer(mem_in.ctypes.data), mem_in.shape[0])
        p = mem[0:P_SIZE]
        st = mem[P_SIZE : P_SIZE + S_SIZE]
        out = mem[int(p[P_OUT]) : int(p[P_WORK])]
        w = mem[int(p[P_WORK]) :]
        wo = 0
        m = int(p[P_M])
        k = int(p[P_K])
        nv = int(p[P_NV])
        nq = int(p[P_NQ])
        nr = int(p[P_NORMAL_ROW])
        # --- the views of ``out``, in the order of ``out_layout``
        o = 0
        o_tau = out[o : o + nv]
        o += nv
        o_tau_unsat = out[o : o + nv]
        o += nv
        o_tau_null = out[o : o + nv]
        o += nv
        o_task_force_c = out[o : o + m]
        o += m
        o_rotation = out[o : o + m * m].reshape((m, m))
        o += m * m
        o_rotation_rate = out[o : o + m * m].reshape((m, m))
        o += m * m
        o_error = out[o : o + m]
        o += m
        o_velocity = out[o : o + m]
        o += m
        o_inertia = out[o : o + m * m].reshape((m, m))
        o += m * m
        o_bias = out[o : o + m]
        o += m
        o_minv_jt = out[o : o + nv * m].reshape((nv, m))
        o += nv * m
        o_jacobian = out[o : o + m * nv].reshape((m, nv))
        o += m * nv
        o_mass = out[o : o + nv * nv].reshape((nv, nv))
        o += nv * nv
        o_flags = out[o : o + 8]
        o += 8
        o_inputs = o  # q, v, position, ee_rotation, J̇q̇, h, Q f_dist: copied at the end
        # --- inputs finite (the shell checked types and shapes)
        for i in range(nq):
            if not math.isfinite(q[i]):
                return STATUS_BAD_INPUT
        for i in range(nv):
            if not math.isfinite(v[i]):
                return STATUS_BAD_INPUT
        trusted = p[P_TRUSTED] > 0.0  # the shell validated force and rotation itself
        if not trusted:  # finite and within MAX_FORCE, as hic._validation.as_force_vector
            squared = 0.0
            for i in range(k):
                squared += force[i] * force[i]
            if not squared <= FORCE_SQUARED_FAST:
                return STATUS_BAD_FORCE
        for i in range(k):
            if not math.isfinite(position_desired[i]):
                return STATUS_BAD_INPUT
        for i in range(m):
            if not (math.isfinite(velocity_desired[i]) and math.isfinite(acceleration_desired[i])):
                return STATUS_BAD_INPUT
        pose = p[P_POSE] > 0.0
        if pose and not trusted and not _rotation_ok(rotation_desired):
            return STATUS_BAD_ROTATION
        position = w[wo : wo + 3]
        wo += 3
        ee_rotation = w[wo : wo + 9].reshape((3, 3))
        wo += 9
        for i in range(3):
            position[i] = placement[i, 3]
            for j in range(3):
                ee_rotation[i, j] = placement[i, j]
        rotation_error = w[wo : wo + 3]
        wo += 3
        if pose:  # log3(R_d Rᵀ), as hic.impedance.compute_task_error
            relative = w[wo : wo + 9].reshape((3, 3))
            wo += 9
            _matmul_bt(rotation_desired, ee_rotation, relative, 3, 3, 3)
            _log3(relative, rotation_error, w[wo : wo + 9].reshape((3, 3)))
            wo += 9
        # --- task dynamics, Eq. (9)
        J = o_jacobian
        row0 = 0
        for i in range(m):
            for j in range(nv):
                J[i, j] = J6[row0 + i, j]
        drift = w[wo : wo + m]
        wo += m
        for i in range(m):
            drift[i] = drift6[i]
        # computeMinverse fills the upper triangle only.
        Mi = w[wo : wo + nv * nv].reshape((nv, nv))
        wo += nv * nv
        for i in range(nv):
            for j in range(nv):
                Mi[i, j] = Minv[i, j] if j >= i else Minv[j, i]
        minv_jt = o_minv_jt
        _matmul_bt(Mi, J, minv_jt, nv, nv, m)  # M⁻¹ Jᵀ
        A = w[wo : wo + m * m].reshape((m, m))
        wo += m * m
        _matmul(J, minv_jt, A, m, nv, m)  # J M⁻¹ Jᵀ
        W = o_inertia
        cap = p[P_MAX_INERTIA]
        ok = _inverse_symmetric(A, W, m, w[wo : wo + 3 * m * m])
        regularized = False
        if cap == np.inf:
            if not ok:
                return STATUS_SINGULAR
        else:
            trace = 0.0
            for i in range(m):
                trace += W[i, i]
            if not (ok and trace <= cap):
                sym = 0.5 * (A + A.T)
                values, vectors = np.linalg.eigh(sym)
                floor = 1.0 / cap
                for i in range(m):
                    if values[i] < floor:
                        regularized = True
                scaled = vectors / np.maximum(values, floor)
                inv = scaled @ vectors.T
                for i in range(m):
                    for j in range(m):
                        W[i, j] = 0.5 * (inv[i, j] + inv[j, i])
        g = w[wo : wo + m]
        wo += m
        _matvec_t(minv_jt, nle, g, nv, m)
        for i in range(m):
            g[i] = g[i] - drift[i]
        eta = o_bias
        _matvec(W, g, eta, m, m)
        vel = o_velocity
        _matvec(J, v, vel, m, nv)
        # --- surface normal (world) and signed distance
        surf = p[P_SURFACE]
        sp = p[P_SURF : P_SURF + 12]
        normal3 = w[wo : wo + 3]
        wo += 3
        if surf == SURFACE_PLANE:
            for i in range(3):
                normal3[i] = sp[6 + i]
            distance = (
                sp[0] * position[0] + sp[1] * position[1] + sp[2] * position[2] + sp[3]
            ) / sp[4]
        else:
            offset = w[wo : wo + 3]
            wo += 3
            if surf == SURFACE_SPHERE:
                for i in range(3):
                    offset[i] = position[i] - sp[i]
            else:
                tmp = w[wo : wo + 3]
                wo += 3
                for i in range(3):
                    tmp[i] = position[i] - sp[i]
                along = tmp[0] * sp[3] + tmp[1] * sp[4] + tmp[2] * sp[5]
                for i in range(3):
                    offset[i] = tmp[i] - along * sp[3 + i]
            norm = math.sqrt(_dot(offset, offset, 3))
            distance = sp[6] - norm
            if norm < 1e-12:
                return STATUS_DEGENERATE
            for i in range(3):
                normal3[i] = -offset[i] / norm
            norm2 = math.sqrt(_dot(normal3, normal3, 3))
            if not (math.isfinite(norm2) and norm2 >= 1e-12):
                return STATUS_DEGENERATE
            for i in range(3):
                normal3[i] = normal3[i] / norm2
        # --- constraint frame, Eqs. (2)-(5)
        normal = w[wo : wo + k]
        wo += k
        planar_norm = 1.0
        if k == 2:
            planar_norm = math.hypot(normal3[0], normal3[1])
            if planar_norm < 1e-9:
                return STATUS_DEGENERATE
            normal[0] = normal3[0] / planar_norm
            normal[1] = normal3[1] / planar_norm
        else:
            for i in range(3):
                normal[i] = normal3[i]
        min_speed = p[P_MIN_SPEED]
        tangent = w[wo : wo + k]
        wo += k
        Rk = w[wo : wo + k * k].reshape((k, k))
        wo += k * k
        if k == 2:
            vn = velocity_desired[0] * normal[0] + velocity_desired[1] * normal[1]
            t0 = velocity_desired[0] - vn * normal[0]
            t1 = velocity_desired[1] - vn * normal[1]
            speed = math.hypot(t0, t1)
            if speed > min_speed:
                tangent[0] = t0 / speed
                tangent[1] = t1 / speed
            else:
                _held_tangent(normal, st, 2, tangent)
            Rk[0, 0] = tangent[0]
            Rk[0, 1] = tangent[1]
            Rk[1, 0] = normal[0]
            Rk[1, 1] = normal[1]
        else:
            cross = w[wo : wo + 3]
            wo += 3
            _cross(normal, velocity_desired, cross)
            speed = math.sqrt(_dot(cross, cross, 3))
            if speed > min_speed:
                for i in range(3):
                    tangent[i] = cross[i] / speed
            else:
                _held_tangent(normal, st, 3, tangent)
            t1v = w[wo : wo + 3]
            wo += 3
            _cross(tangent, normal, t1v)
            for i in range(3):
                Rk[0, i] = t1v[i]
                Rk[1, i] = tangent[i]
                Rk[2, i] = normal[i]
        R = o_rotation
        R[:, :] = 0.0
        for i in range(k):
            for j in range(k):
                R[i, j] = Rk[i, j]
                if m == 6:
                    R[3 + i, 3 + j] = Rk[i, j]
        acc_c = w[wo : wo + m]
        wo += m
        _matvec(R, acceleration_desired, acc_c, m, m)
        Rdot = o_rotation_rate
        Rdot[:, :] = 0.0
        frv = w[wo : wo + m]
        wo += m
        frv[:] = 0.0
        skip = False
        if p[P_FLAT] > 0.0:
            skip = k == 2
            if not skip:
                skip = True
                for i in range(k):
                    if acceleration_desired[i] != 0.0:
                        skip = False
        if p[P_ROTATING] > 0.0 and not skip:
            vp = w[wo : wo + 3]
            wo += 3
            vp[:] = 0.0
            for i in range(k):
                vp[i] = vel[i]
            nrate3 = w[wo : wo + 3]
            wo += 3
            nrate3[:] = 0.0
            if surf != SURFACE_PLANE:
                # Sphere and cylinder: the closed form of Surface.normal_rate.
                offset = w[wo : wo + 3]
                wo += 3
                if surf == SURFACE_SPHERE:
                    for i in range(3):
                        offset[i] = position[i] - sp[i]
                    across = w[wo : wo + 3]
                    wo += 3
                    for i in range(3):
                        across[i] = vp[i]
                else:
                    tmp = w[wo : wo + 3]
                    wo += 3
                    for i in range(3):
                        tmp[i] = position[i] - sp[i]
                    along = tmp[0] * sp[3] + tmp[1] * sp[4] + tmp[2] * sp[5]
                    for i in range(3):
                        offset[i] = tmp[i] - along * sp[3 + i]
                    va = vp[0] * sp[3] + vp[1] * sp[4] + vp[2] * sp[5]
                    across = w[wo : wo + 3]
                    wo += 3
                    for i in range(3):
                        across[i] = vp[i] - va * sp[3 + i]
                dist = math.sqrt(_dot(offset, offset, 3))
                if dist < 1e-12:
                    return STATUS_DEGENERATE
                nn = w[wo : wo + 3]
                wo += 3
                for i in range(3):
                    nn[i] = -offset[i] / dist
                an = _dot(across, nn, 3)
                for i in range(3):
                    nrate3[i] = -(across[i] - an * nn[i]) / dist
            nrate = w[wo : wo + k]
            wo += k
            if k == 2:
                unit0 = normal3[0] / planar_norm
                unit1 = normal3[1] / planar_norm
                ur = unit0 * nrate3[0] + unit1 * nrate3[1]
                nrate[0] = (nrate3[0] - ur * unit0) / planar_norm
                nrate[1] = (nrate3[1] - ur * unit1) / planar_norm
                sign = 1.0 if Rk[0, 0] * Rk[1, 1] - Rk[0, 1] * Rk[1, 0] > 0.0 else -1.0
                rk0 = sign * nrate[1]
                rk1 = -sign * nrate[0]
                Rdot[0, 0] = rk0
                Rdot[0, 1] = rk1
                Rdot[1, 0] = nrate[0]
                Rdot[1, 1] = nrate[1]
            else:
                for i in range(3):
                    nrate[i] = nrate3[i]
                t2 = tangent
                cross = w[wo : wo + 3]
                wo += 3
                _cross(normal, velocity_desired, cross)
                speed = math.sqrt(_dot(cross, cross, 3))
                t2_rate = w[wo : wo + 3]
                wo += 3
                if speed > min_speed:
                    c1 = w[wo : wo + 3]
                    wo += 3
                    c2 = w[wo : wo + 3]
                    wo += 3
                    _cross(nrate, velocity_desired, c1)
                    _cross(normal, acceleration_desired, c2)
                    crate = w[wo : wo + 3]
                    wo += 3
                    for i in range(3):
                        crate[i] = c1[i] + c2[i]
                    tc = _dot(t2, crate, 3)
                    for i in range(3):
                        t2_rate[i] = (crate[i] - tc * t2[i]) / speed
                else:
                    tn = _dot(t2, nrate, 3)
                    for i in range(3):
                        t2_rate[i] = -tn * normal[i]
                c1 = w[wo : wo + 3]
                wo += 3
                c2 = w[wo : wo + 3]
                wo += 3
                _cross(t2_rate, normal, c1)
                _cross(t2, nrate, c2)
                for i in range(3):
                    Rdot[0, i] = c1[i] + c2[i]
                    Rdot[1, i] = t2_rate[i]
                    Rdot[2, i] = nrate[i]
            if m == 6:
                for i in range(3):
                    for j in range(3):
                        Rdot[3 + i, 3 + j] = Rdot[i, j]
            rv = w[wo : wo + m]
            wo += m
            _matvec(Rdot, velocity_desired, rv, m, m)
            for i in range(m):
                acc_c[i] = acc_c[i] + rv[i]
            _matvec(Rdot, vel, frv, m, m)
        # --- contact detector (hic.contact.ContactDetector.propose)
        gate = p[P_GATE]
        has_gate = p[P_HAS_GATE] > 0.0
        clear = has_gate and distance < -gate
        bias = w[wo : wo + 3]
        wo += 3
        for i in range(3):
            bias[i] = st[S_BIAS + i]
        variance = st[S_VARIANCE]
        samples = st[S_SAMPLES]
        has_fixed = st[S_HAS_FIXED_BIAS] > 0.0
        if p[P_AUTO_TARE] > 0.0 and clear and not has_fixed:
            samples = min(samples + 1.0, p[P_MAX_SAMPLES])
            weight = 1.0 / samples
            dev = w[wo : wo + k]
            wo += k
            sq = 0.0
            for i in range(k):
                dev[i] = force[i] - bias[i]
                sq += dev[i] ** 2
            for i in range(k):
                bias[i] = bias[i] + weight * dev[i]
            variance = (1.0 - weight) * (variance + weight * (sq / k))
        tared = w[wo : wo + k]
        wo += k
        for i in range(k):
            tared[i] = force[i] - (st[S_FIXED_BIAS + i] if has_fixed else bias[i])
        lam = 0.0
        for i in range(k):
            lam += tared[i] * R[nr, i]
        old_contact = st[S_IN_CONTACT] > 0.0
        filtered = st[S_FILTERED] + p[P_SMOOTHING] * (lam - st[S_FILTERED])
        if p[P_HAS_NOISE_STD] > 0.0:
            noise = p[P_NOISE_STD]
        else:
            noise = math.sqrt(max(variance, 0.0))
        scaled = p[P_NOISE_FACTOR] * noise
        on = scaled * 0.4 if distance >= 0.0 else scaled
        on = max(p[P_ON], on)
        off = max(p[P_OFF], 0.2 * scaled)
        wanted = filtered > (off if old_contact else on)
        gated = False
        if wanted and has_gate and distance < -gate:
            wanted = False
            gated = True
        in_contact = old_contact
        candidate = 0.0
        if wanted != old_contact:
            candidate = st[S_CANDIDATE] + 1.0
            if candidate > p[P_DWELL]:
                in_contact = wanted
                candidate = 0.0
        if not (in_contact or p[P_FREE_FORCE] > 0.0) or clear:
            for i in range(k):
                tared[i] = 0.0
        if p[P_NORMAL_ONLY] > 0.0:  # feed back λ n̂ only (tangential_force_feedback)
            along = 0.0
            for i in range(k):
                along += tared[i] * R[nr, i]
            for i in range(k):
                tared[i] = along * R[nr, i]
        force_world = w[wo : wo + m]
        wo += m
        force_world[:] = 0.0
        for i in range(k):
            force_world[i] = tared[i]
        force_c = w[wo : wo + m]
        wo += m
        _matvec(R, force_world, force_c, m, m)
        force_normal = force_c[nr]
        # --- selection, error, bracket of Eq. (12)
        s = w[wo : wo + m]
        wo += m
        s[:] = 1.0
        if in_contact:
            s[nr] = 0.0
        sf = w[wo : wo + m]
        wo += m
        for i in range(m):
            sf[i] = 1.0 - s[i]
        damp = p[P_DAMP1 : P_DAMP1 + m] if in_contact else p[P_DAMP0 : P_DAMP0 + m]
        err = o_error
        for i in range(k):
            err[i] = position_desired[i] - position[i]
        if m == 6:
            for i in range(3):
                err[3 + i] = rotation_error[i]
        vd_c = w[wo : wo + m]
        wo += m
        v_c = w[wo : wo + m]
        wo += m
        pe_c = w[wo : wo + m]
        wo += m
        _matvec(R, velocity_desired, vd_c, m, m)
        _matvec(R, vel, v_c, m, m)
        _matvec(R, err, pe_c, m, m)
        alpha = p[P_ALPHA]
        imp = w[wo : wo + m]
        wo += m
        for i in range(m):
            fd = force_desired * (1.0 if i == nr else 0.0)
            imp[i] = (
                damp[i] * (s[i] * vd_c[i] - v_c[i])
                + p[P_STIFF + i] * s[i] * pe_c[i]
                + alpha * (sf[i] * fd - force_c[i])
            )
        # --- the law
        RW = w[wo : wo + m * m].reshape((m, m))
        wo += m * m
        _matmul(R, W, RW, m, m, m)
        Wc = w[wo : wo + m * m].reshape((m, m))
        wo += m * m
        _matmul_bt(RW, R, Wc, m, m, m)  # W_c = R W Rᵀ
        sa = w[wo : wo + m]
        wo += m
        for i in range(m):
            sa[i] = s[i] * acc_c[i]
        wsa = w[wo : wo + m]
        wo += m
        _matvec(Wc, sa, wsa, m, m)
        wfr = w[wo : wo + m]
        wo += m
        _matvec(Wc, frv, wfr, m, m)
        f = o_task_force_c
        dob = p[P_LAW] == LAW_DOB
        disturbance = w[wo : wo + m]
        wo += m
        disturbance[:] = 0.0
        estimate = w[wo : wo + m]
        wo += m
        for i in range(m):
            estimate[i] = st[S_ESTIMATE + i]
        has_disturbance = False
        if not dob:
            reta = w[wo : wo + m]
            wo += m
            _matvec(R, eta, reta, m, m)
            for i in range(m):
                bias_c = reta[i] - wfr[i]
                f[i] = wsa[i] + imp[i] + bias_c + force_c[i]
        else:
            if st[S_HAS_PREV] > 0.0 and st[S_HAS_APPLIED] > 0.0:
                accel = w[wo : wo + m]
                wo += m
                for i in range(m):
                    accel[i] = (vel[i] - st[S_PREV_VELOCITY + i]) / p[P_PERIOD]
                wacc = w[wo : wo + m]
                wo += m
                _matvec(W, accel, wacc, m, m)
                for i in range(m):
                    disturbance[i] = st[S_APPLIED + i] - wacc[i] - force_world[i]
                    if not math.isfinite(disturbance[i]):
                        return STATUS_BAD_DISTURBANCE
                for i in range(m):
                    estimate[i] = p[P_B0] * disturbance[i] + st[S_Z1 + i]
                has_disturbance = True
            rest = w[wo : wo + m]
            wo += m
            _matvec(R, estimate, rest, m, m)
            for i in range(m):
                reference = wsa[i] + imp[i] + force_c[i]
                f[i] = reference - wfr[i] + rest[i]
        # --- torque τ = Jᵀ Rᵀ f (+ posture) and saturation
        tfw = w[wo : wo + m]
        wo += m
        _matvec_t(R, f, tfw, m, m)
        tau_task = w[wo : wo + nv]
        wo += nv
        _matvec_t(J, tfw, tau_task, m, nv)
        tau_null = o_tau_null
        if p[P_POSTURE] > 0.0:
            for i in range(nv):
                for j in range(nv):
                    o_mass[i, j] = M[i, j] if j >= i else M[j, i]
            a0 = w[wo : wo + nv]
            wo += nv
            for i in range(nv):
                a0[i] = p[P_KQ + i] * (p[P_Q0 + i] - q[i]) - p[P_DQ + i] * v[i]
            torque = w[wo : wo + nv]
            wo += nv
            _matvec(o_mass, a0, torque, nv, nv)
            for i in range(nv):
                torque[i] = torque[i] + nle[i]
            tmp = w[wo : wo + m]
            wo += m
            _matvec_t(minv_jt, torque, tmp, nv, m)
            tf = w[wo : wo + m]
            wo += m
            _matvec(W, tmp, tf, m, m)
            jt = w[wo : wo + nv]
            wo += nv
            _matvec_t(J, tf, jt, m, nv)
            for i in range(nv):
                tau_null[i] = torque[i] - jt[i]
        else:
            for i in range(nv):
                tau_null[i] = 0.0
        for i in range(nv):
            o_tau_unsat[i] = tau_task[i] + tau_null[i]
            if not math.isfinite(o_tau_unsat[i]):
                return STATUS_BAD_TORQUE
        limit = p[P_LIMIT : P_LIMIT + nv]
        nparts = 3 if in_contact else 2
        parts = w[wo : wo + nparts * nv].reshape((nparts, nv))
        wo += nparts * nv
        if in_contact:
            jn = w[wo : wo + nv]
            wo += nv
            _matvec_t(J, R[nr], jn, m, nv)
            for i in range(nv):
                tn = jn[i] * f[nr]
                parts[0, i] = tau_task[i] - tn
                parts[1, i] = tau_null[i]
                parts[2, i] = tn
        else:
            for i in range(nv):
                parts[0, i] = tau_task[i]
                parts[1, i] = tau_null[i]
        saturated = False
        for i in range(nv):
            total = parts[0, i]
            for r in range(1, nparts):
                total = total + parts[r, i]
            o_tau[i] = total
            if not abs(total) <= limit[i]:
                saturated = True
        task_scale = 1.0
        if saturated:
            applied = w[wo : wo + nv]
            wo += nv
            applied[:] = 0.0
            for r in range(nparts):
                scale = _largest_scale(applied, parts[r], limit, nv)
                for i in range(nv):
                    applied[i] = applied[i] + scale * parts[r, i]
                if (in_contact and r == 2) or (not in_contact and r == 0):
                    task_scale = scale
            for i in range(nv):
                o_tau[i] = min(max(applied[i], -limit[i]), limit[i])
        # --- commit (nothing above failed)
        for i in range(k):
            st[S_TANGENT + i] = tangent[i]
        st[S_HAS_TANGENT] = 1.0
        first_contact = in_contact and not old_contact
        st[S_IN_CONTACT] = 1.0 if in_contact else 0.0
        st[S_CANDIDATE] = candidate
        st[S_FILTERED] = filtered
        for i in range(3):
            st[S_BIAS + i] = bias[i]
        st[S_VARIANCE] = variance
        st[S_SAMPLES] = samples
        if dob:
            if has_disturbance:
                for i in range(m):
                    d = disturbance[i]
                    e = estimate[i]
                    st[S_Z1 + i] = p[P_B1] * d - p[P_A1] * e + st[S_Z2 + i]
                    st[S_Z2 + i] = p[P_B2] * d - p[P_A2] * e
                    st[S_ESTIMATE + i] = e
            for i in range(m):
                st[S_PREV_VELOCITY + i] = vel[i]
            st[S_HAS_PREV] = 1.0
            if saturated:
                tmp = w[wo : wo + m]
                wo += m
                _matvec_t(minv_jt, o_tau, tmp, nv, m)
                ap = w[wo : wo + m]
                wo += m
                _matvec(W, tmp, ap, m, m)
                for i in range(m):
                    st[S_APPLIED + i] = ap[i]
            else:
                for i in range(m):
                    st[S_APPLIED + i] = tfw[i]
            st[S_HAS_APPLIED] = 1.0
        o_flags[0] = 1.0 if in_contact else 0.0
        o_flags[1] = 1.0 if saturated else 0.0
        o_flags[2] = task_scale
        o_flags[3] = 1.0 if gated else 0.0
        o_flags[4] = 1.0 if first_contact else 0.0
        o_flags[5] = force_normal
        o_flags[6] = 1.0 if regularized else 0.0
        for i in range(k):
            st[S_FORCE_LAST + i] = force[i]
        o = o_inputs
        for i in range(nq):
            out[o + i] = q[i]
        o += nq
        for i in range(nv):
            out[o + i] = v[i]
        o += nv
        for i in range(3):
            out[o + i] = position[i]
            for j in range(3):
                out[o + 3 + 3 * i + j] = ee_rotation[i, j]
        o += 12
        for i in range(m):
            out[o + i] = drift6[i]
        o += m
        for i in range(nv):
            out[o + i] = nle[i]
        o += nv
        for i in range(m):
            out[o + i] = st[S_ESTIMATE + i] if dob else 0.0
        return STATUS_OK

    # The entry point keeps the GIL: releasing it costs more than the step
    # gains for a loop on one thread.
    @numba.njit(cache=True, fastmath=False, nogil=False, error_model="numpy")
    def step(  # type: ignore[no-untyped-def]
        mem,
        q,
        v,
        force,
        position_desired,
        velocity_desired,
        acceleration_desired,
        force_desired,
        rotation_desired,
        J6,
        drift6,
        Minv,
        nle,
        M,
        placement,
    ):
        """One control step after the Pinocchio calls (see the module docstring).

        Returns:
            (status, in_contact, saturated, task_scale, contact_gated,
            first_contact, force_normal, inertia_regularized): a STATUS_*
            code, then the step's flags (meaningful for STATUS_OK only).
        """
        status = _step_core(
            mem,
            q,
            v,
            force,
            position_desired,
            velocity_desired,
            acceleration_desired,
            force_desired,
            rotation_desired,
            J6,
            drift6,
            Minv,
            nle,
            M,
            placement,
        )
        f = int(mem[P_FLAGS])
        return (
            status,
            mem[f] > 0.0,
            mem[f + 1] > 0.0,
            mem[f + 2],
            mem[f + 3] > 0.0,
            mem[f + 4] > 0.0,
            mem[f + 5],
            mem[f + 6] > 0.0,
        )


__all__ = ["AVAILABLE", "P_SIZE", "S_SIZE", "mem_layout", "out_layout", "work_size"]
