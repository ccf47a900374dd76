"""The ρ-weighted P1 mass matrix solved by Jacobi-preconditioned conjugate gradients,
matrix-free (``solver.projection_weighting = "mass"``: its weights change every step).

The element matrix of ∫ w φ_i φ_j is w_e A_e (1 + δ_ij) / 12. Its diagonal D_e = w_e A_e / 6 · I
bounds it on both sides, ½ D_e ≤ M_e ≤ 2 D_e (the eigenvalues of D_e⁻¹ M_e are ½, ½ and 2);
summing over elements gives ½ D ≤ M ≤ 2 D for the assembled matrix, whatever the weights.
So D⁻¹M has a condition number of at most 4, and CG's error falls at least by
(√4 − 1)/(√4 + 1) = 1/3 per iteration: 1e-13 takes at most 28 iterations, on any mesh and at any
density ratio. Each iteration is one pass over the elements, so the solve costs less than a
banded factorisation that would have to be redone every step (Table 1: 0.3 against 1.6 ms).
"""
from __future__ import annotations

import numpy as np

from ..jit import inline, jit

# the bound above: 28 iterations reach 1e-13; more means the weights or areas are not positive
MAX_ITER = 60


@inline
def _apply(wa, tri, x, y):
    """y = M x for the (n, 2) field x, with wa = w_e A_e / 12."""
    y[:] = 0.0
    for e in range(tri.shape[0]):
        a, b, c = tri[e, 0], tri[e, 1], tri[e, 2]
        for k in range(2):
            s = x[a, k] + x[b, k] + x[c, k]
            y[a, k] += wa[e] * (x[a, k] + s)
            y[b, k] += wa[e] * (x[b, k] + s)
            y[c, k] += wa[e] * (x[c, k] + s)


@jit
def weighted_mass_solve(weight, areas, tri, b, rtol):
    """x with M x = b, M = ∫ w φ_i φ_j (w per cell) for both columns of ``b`` (n, 2); stops
    when ‖b − M x‖ ≤ rtol ‖b‖. Returns (x, iterations); iterations = −1 if it did not
    converge in ``MAX_ITER``."""
    n = b.shape[0]
    wa = weight * areas / 12.0
    diag = np.zeros(n)
    for e in range(tri.shape[0]):
        for i in range(3):
            diag[tri[e, i]] += 2.0 * wa[e]
    x = np.zeros((n, 2))
    for i in range(n):
        if not diag[i] > 0.0:
            return x, -1
    for i in range(n):
        x[i, 0] = b[i, 0] / diag[i]
        x[i, 1] = b[i, 1] / diag[i]
    r = np.empty((n, 2))
    q = np.empty((n, 2))
    _apply(wa, tri, x, q)
    bb = 0.0
    rz = 0.0
    z = np.empty((n, 2))
    for i in range(n):
        for k in range(2):
            r[i, k] = b[i, k] - q[i, k]
            z[i, k] = r[i, k] / diag[i]
            bb += b[i, k] * b[i, k]
            rz += r[i, k] * z[i, k]
    p = z.copy()
    stop = rtol * rtol * bb
    for it in range(MAX_ITER + 1):
        rr = 0.0
        for i in range(n):
            rr += r[i, 0] * r[i, 0] + r[i, 1] * r[i, 1]
        if rr <= stop:
            return x, it
        if it == MAX_ITER:
            break
        _apply(wa, tri, p, q)
        pq = 0.0
        for i in range(n):
            pq += p[i, 0] * q[i, 0] + p[i, 1] * q[i, 1]
        a = rz / pq
        rz_new = 0.0
        for i in range(n):
            for k in range(2):
                x[i, k] += a * p[i, k]
                r[i, k] -= a * q[i, k]
                z[i, k] = r[i, k] / diag[i]
                rz_new += r[i, k] * z[i, k]
        beta = rz_new / rz
        rz = rz_new
        for i in range(n):
            for k in range(2):
                p[i, k] = z[i, k] + beta * p[i, k]
    return x, -1
