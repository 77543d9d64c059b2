"""Time the representative kernel: NumPy, numba and C++/nanobind (call from Python, same inputs)."""

import sys
import time
import timeit

import numpy as np

sys.path.insert(0, "build")
t0 = time.perf_counter()
t_import = time.perf_counter() - t0
import kernel_cpp
from kernel_nb import step as nb_step

rng = np.random.default_rng(0)
for m, nv in ((2, 2), (6, 6), (3, 7)):
    J = rng.normal(size=(m, nv))
    Mh = rng.normal(size=(nv, nv))
    Minv = np.linalg.inv(Mh @ Mh.T + nv * np.eye(nv))
    nle = rng.normal(size=nv)
    drift = rng.normal(size=m)
    R = np.linalg.qr(rng.normal(size=(m, m)))[0]
    a = rng.normal(size=m)
    tau_nb = np.empty(nv)
    tau_cpp = np.empty(nv)
    work = np.empty(nv * m)
    t0 = time.perf_counter()
    nb_step(J, Minv, nle, drift, R, a, tau_nb, work)
    first = time.perf_counter() - t0
    kernel_cpp.step(J, Minv, nle, drift, R, a, tau_cpp)

    def py():
        X = Minv @ J.T
        W = np.linalg.inv(J @ X)
        eta = W @ (X.T @ nle - drift)
        f = R @ (W @ (R.T @ a)) + R @ eta
        return J.T @ (R.T @ f)

    assert np.allclose(py(), tau_nb) and np.allclose(py(), tau_cpp)
    res = {}
    for name, fn in (
        ("numpy", py),
        ("numba", lambda: nb_step(J, Minv, nle, drift, R, a, tau_nb, work)),
        ("cpp", lambda: kernel_cpp.step(J, Minv, nle, drift, R, a, tau_cpp)),
        ("noop", lambda: None),
    ):
        res[name] = 1e6 * min(timeit.repeat(fn, number=20000, repeat=7)) / 20000
    print(
        f"m={m} nv={nv}: "
        + "  ".join(f"{k} {v:.2f} us" for k, v in res.items())
        + f"  | numba first call {first * 1e3:.0f} ms"
    )
print(f"import numba: {t_import * 1e3:.0f} ms")
