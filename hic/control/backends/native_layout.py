"""The compiled control step's buffer layout, shared with its C++ kernel.

The compiled step (``hic._core``, C++: ``cpp/module.cpp`` makes the
Pinocchio calls, ``cpp/kernel.cpp`` everything after them) is the fast twin
of :meth:`hic.control.controller.HybridImpedanceController._step_reference`, the
readable reference, which it is tested against tick by tick in
``tests/test_fast_step.py``. It runs the same arithmetic in the same order
on preallocated buffers: the task dynamics of Eq. (9), the constraint frame
of Eqs. (2)-(5) and its rate Ṙ, the contact detector (:mod:`hic.control.contact`),
the bracket of Eq. (12), the law (Eq. (14) or Eqs. (15)-(19)), the
null-space posture, priority saturation and the transactional commit of
the state.

Layouts: the kernel takes one float64 buffer ``mem`` (:func:`mem_layout`):
``params`` (constants, written once), ``state`` (the controller's memory),
``out`` (the results of one step, :func:`out_layout`) and scratch for every
intermediate, so that a step allocates nothing (but in the rare branch
that regularises W near a singularity with an eigendecomposition). The
offsets of ``params`` and ``state`` are the module constants below; the
C++ kernel's copies (``cpp/kernel.hpp``) are checked against them in
``tests/test_core_extension.py``.
"""

from __future__ import annotations

import importlib.util

import numpy as np

from hic._validation import _FORCE_SQUARED_FAST, ROTATION_ATOL

AVAILABLE = importlib.util.find_spec("hic._core") is not None
"""Whether the compiled extension was built into this install."""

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
LOG3_PRECISION = _EPS ** (1.0 / 3.0)  # Pinocchio's TaylorSeriesExpansion::precision<2>()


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


__all__ = ["AVAILABLE", "P_SIZE", "S_SIZE", "mem_layout", "out_layout", "work_size"]
