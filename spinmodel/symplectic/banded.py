"""A block-banded Cholesky solver for symmetric positive definite normal equations.

The matrix is given by its upper blocks ``Nb[r, s] = N(r, r + s)`` (s = 0..3: block
half-bandwidth 3, as a cubic stencil couples 4 rows); factorisation and solves cost
O(rows x block^3) with no fill-in outside the band.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import cholesky, solve_triangular


def block_cholesky_factor(Nb):
    """In-place block Cholesky factorisation N = U^T U of a symmetric positive definite
    block-banded matrix (block half-bandwidth 3) given by its upper blocks
    Nb[r, s] = N(r, r + s): afterwards Nb[r, 0] holds the lower factor L_r of the diagonal
    block and Nb[r, s] = L_r^-1 N(r, r + s) the off-diagonal blocks of U."""
    n_rows, _, n_q, _ = Nb.shape
    for r in range(n_rows):
        L = cholesky(Nb[r, 0], lower=True, overwrite_a=True, check_finite=False)
        Nb[r, 0] = L
        k = min(3, n_rows - 1 - r)
        if k == 0:
            continue
        B = np.concatenate([Nb[r, s] for s in range(1, k + 1)], axis=1)
        M = solve_triangular(L, B, lower=True, check_finite=False, overwrite_b=True)
        G = M.T @ M
        for s in range(1, k + 1):
            Nb[r, s] = M[:, (s - 1) * n_q : s * n_q]
            for t in range(s, k + 1):
                Nb[r + s, t - s] -= G[(s - 1) * n_q : s * n_q, (t - 1) * n_q : t * n_q]


def block_cholesky_apply(U, rhs):
    """Solve N x = rhs with the factor from `block_cholesky_factor`."""
    n_rows = U.shape[0]
    z = rhs.copy()
    for r in range(n_rows):
        z[r] = solve_triangular(U[r, 0], z[r], lower=True, check_finite=False)
        for s in range(1, min(3, n_rows - 1 - r) + 1):
            z[r + s] -= U[r, s].T @ z[r]
    for r in range(n_rows - 1, -1, -1):
        acc = z[r].copy()
        for s in range(1, min(3, n_rows - 1 - r) + 1):
            acc -= U[r, s] @ z[r + s]
        z[r] = solve_triangular(U[r, 0], acc, lower=True, trans="T", check_finite=False)
    return z


def block_matvec(Nb, x):
    """N x for N given by its upper blocks (symmetric)."""
    n_rows = Nb.shape[0]
    y = np.einsum("rij,rj->ri", Nb[:, 0], x)
    for s in range(1, 4):
        if s < n_rows:
            y[:-s] += np.einsum("rij,rj->ri", Nb[:-s, s], x[s:])
            y[s:] += np.einsum("rji,rj->ri", Nb[:-s, s], x[:-s])
    return y
