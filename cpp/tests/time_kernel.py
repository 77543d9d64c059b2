"""Time per call of the C++ kernel core against the numba kernel, interleaved, medians.

Usage (after building the harness, see CMakeLists.txt)::

    PYTHONPATH=. python cpp/tests/time_kernel.py BUILD_DIR [case ...]

For each case, the recorded closed loop is replayed up to its contact window
with both kernels in lockstep (tests/test_kernel_cpp.py's Lockstep); then
every tick of the window is timed on both, alternating which goes first,
with the Pinocchio terms computed beforehand. Printed: the median of each
over every timed call, and the C++ core alone (``time_step``: a loop in C++,
no Python call).
"""

from __future__ import annotations

import importlib.util
import statistics
import sys
import sysconfig
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests"))

import test_kernel_cpp as T

from hic import _kernel as K

ROUNDS = 20


def numba_loop():
    """The numba core alone: ``calls`` calls of ``_step_core`` in a compiled loop."""
    import numba

    @numba.njit(cache=False)
    def loop(calls, mem, q, v, f, pd, vd, ad, fd, rd, J6, drift6, Minv, nle, M, placement):
        for _ in range(calls):
            K._step_core(mem, q, v, f, pd, vd, ad, fd, rd, J6, drift6, Minv, nle, M, placement)

    def timed(mem, *args_and_calls):
        *args, calls = args_and_calls
        loop(1, mem, *args)  # compiled for these types
        start = time.perf_counter_ns()
        loop(calls, mem, *args)
        return (time.perf_counter_ns() - start) / calls

    return timed


def load(build: Path):
    """The built ``kernel_harness`` module in ``build``."""
    (library,) = build.glob("kernel_harness*" + sysconfig.get_config_var("EXT_SUFFIX"))
    spec = importlib.util.spec_from_file_location("kernel_harness", library)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def main() -> None:
    """Time the cases named on the command line (a planar and a Panda case by default)."""
    harness = load(Path(sys.argv[1]))
    names = sys.argv[2:] or ["ideal-model-based", "panda_tilted_plane/dob"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cases = T.build_cases(names)
    for case in cases:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            recorded = T.record_inputs(case, T.CALLS)
            lockstep = T.Lockstep(T._controller(case), harness)
        for tick in recorded.ticks[: recorded.window_start]:
            lockstep.step(tick.q, tick.v, tick.force, tick.reference)
        calls = []
        for tick in recorded.window:
            ref = tick.reference
            rotation = ref.rotation if lockstep.pose else None
            inputs = (
                tick.q,
                tick.v,
                tick.force,
                np.ascontiguousarray(ref.position, dtype=float),
                np.ascontiguousarray(ref.velocity, dtype=float),
                np.ascontiguousarray(ref.acceleration, dtype=float),
                float(ref.force_normal),
                np.eye(3) if rotation is None else np.ascontiguousarray(rotation, dtype=float),
            )
            calls.append(inputs + lockstep.terms(tick.q, tick.v))
        numba_mem, cpp_mem = lockstep.numba_mem, lockstep.cpp_mem
        numba_step, cpp_step = K.step, harness.step
        clock = time.perf_counter_ns
        numba_times, cpp_times = [], []
        for round_ in range(ROUNDS):
            for i, args in enumerate(calls):
                if (round_ + i) % 2:
                    t0 = clock()
                    numba_step(numba_mem, *args)
                    t1 = clock()
                    cpp_step(cpp_mem, *args)
                    t2 = clock()
                    numba_times.append(t1 - t0)
                    cpp_times.append(t2 - t1)
                else:
                    t0 = clock()
                    cpp_step(cpp_mem, *args)
                    t1 = clock()
                    numba_step(numba_mem, *args)
                    t2 = clock()
                    cpp_times.append(t1 - t0)
                    numba_times.append(t2 - t1)
        core = statistics.median(
            harness.time_step(cpp_mem.copy(), *args, 2000)
            for args in calls[:: max(1, len(calls) // 20)]
        )
        timed = numba_loop()
        numba_core = statistics.median(
            timed(numba_mem.copy(), *args, 2000) for args in calls[:: max(1, len(calls) // 20)]
        )
        p = numba_mem
        print(
            f"{case.name} (m={int(p[K.P_M])}, nv={int(p[K.P_NV])}, {len(calls)} ticks x {ROUNDS}):"
            f" numba K.step {statistics.median(numba_times) / 1e3:.2f} us,"
            f" C++ via nanobind {statistics.median(cpp_times) / 1e3:.2f} us,"
            f" core alone: numba {numba_core / 1e3:.2f} us, C++ {core / 1e3:.2f} us"
        )


if __name__ == "__main__":
    main()
