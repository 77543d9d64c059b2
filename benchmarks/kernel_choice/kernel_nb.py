"""Representative kernel (numba): W = (J M^-1 J^T)^-1 by Cholesky, eta, f, tau = J^T R^T f."""

import numpy as np
from numba import njit


@njit(cache=True, fastmath=False)
def step(J, Minv, nle, drift, R, a, out_tau, work):
    m, nv = J.shape
    X = work[: nv * m].reshape(nv, m)  # Minv J^T
    for i in range(nv):
        for j in range(m):
            s = 0.0
            for k in range(nv):
                s += Minv[i, k] * J[j, k]
            X[i, j] = s
    A = np.empty((m, m))
    for i in range(m):
        for j in range(m):
            s = 0.0
            for k in range(nv):
                s += J[i, k] * X[k, j]
            A[i, j] = s
    L = np.linalg.cholesky(A)
    W = np.linalg.inv(A)
    g = np.empty(m)
    for j in range(m):
        s = 0.0
        for k in range(nv):
            s += X[k, j] * nle[k]
        g[j] = s - drift[j]
    eta = W @ g
    f = R @ (W @ (R.T @ a)) + R @ eta
    fw = R.T @ f
    for i in range(nv):
        s = 0.0
        for j in range(m):
            s += J[j, i] * fw[j]
        out_tau[i] = s
    return L[0, 0]
