"""A theta-star surrogate whose map is area-preserving by construction.

The interpolated theta-star map (`spinmodel.surrogate`, `spinmodel.area.theta_star_step`)
is not area-preserving, and a small contraction near an elliptic point turns it into a
spurious attractor. Here the one-orbit map is written as drift, kick, drift in
``q = theta* = theta + pi omega``, and the kick comes from a generating function of the
second kind ``F2(q, P) = q P + V(q, P)`` (``P = omega'``)::

    omega  = omega' + V_q(q, omega')       (solved for omega' by Newton)
    Q      = q + V_P(q, omega')
    theta' = Q + pi omega'

which is exactly area-preserving (det J = 1) for any smooth V. Compared with a store,
``d_omega = omega' - omega = -V_q(theta*, omega')`` and ``d_phi = V_P(theta*, omega')``.

V is a tensor-product cubic B-spline (periodic in q with period pi, uniform knots in P on
the store's omega lattice), fitted by sparse linear least squares to both derivative
conditions at the scattered points (theta*_j, omega'_ij = omega_i + d_omega_ij) of the
store's nodes. The fit needs the twist condition d omega'/d omega > 0 at fixed theta*
(otherwise no type-2 generating function exists); for 2006 HY51 at sigma = 0.2 it fails
between ~0.2 n and ~190 n, and the default band starts above the highest failure.

Functions and classes
---------------------
`fit_generating_function` (store -> dataset of kind "symplectic"), `open_symplectic`,
`SymplecticSurrogate` (vectorised step, Jacobian, det J - 1, iteration), the numba kernels
`symplectic_step` / `symplectic_derivatives`, and `accuracy_report` (one-step errors
against the exact map and the plain bicubic theta-star surrogate, and cost per orbit).
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numba as nb
import numpy as np
import xarray as xr

from .errors import ParameterError, StoreError, check_count, check_real
from .grid import content_checksum, spec_from_attrs
from .interp import padded_eval_pair
from .provenance import provenance

KIND = "symplectic"
LAYOUT_VERSION = 1
#: Newton on omega': stop when the step is below NEWTON_RTOL max(1, |omega'|).
NEWTON_RTOL = 4.0 * np.finfo(float).eps
NEWTON_MAX_ITER = 30
#: Newton steps always taken before the convergence test.
NEWTON_MIN_ITER = 2
#: A Newton step below this (n) ends the solve after it: Newton converges quadratically, so
#: the error left is ~ |V_qPP / 2 g| 1e-16, at rounding (tests/test_symplectic.py measures
#: the result against iterating on to a step at rounding).
NEWTON_QUAD_STEP = 1e-8
#: Least acceptable d omega'/d omega at fixed theta* over a band's nodes (twist condition).
TWIST_MIN = 0.05
#: theta* knots of V at (l + KNOT_OFFSET) pi / n_p. Data on the knots would not see V's
#: alternating (Nyquist) pattern through V_q (the B-spline derivative vanishes on it there),
#: leaving near-null modes; half a spacing off, V_q sees it and the fit is well posed.
KNOT_OFFSET = 0.5
#: Ridges tried in turn on the normal equations' diagonal, relative to its mean (the
#: smallest that factorises is used; 1e-14 leaves the fit's residuals as an exact solve's).
RIDGES = (1e-14, 1e-12, 1e-10)
#: Twist the default band keeps above: for 2006 HY51 (sigma 0.2) the fitted map's one-orbit
#: error is <= 2e-2 n above it and reaches tens of n where the twist is 0.4-0.6 (265-350 n,
#: docs/validation.md section 6), although a generating function exists there.
DEFAULT_TWIST = 0.8
#: Margin (units of n) kept above the highest twist failure by the default band.
DEFAULT_MARGIN = 10.0


# ----------------------------------------------------------------------------- numba kernels
@nb.njit(cache=True, inline="always")
def _weights(t):
    s = 1.0 - t
    t2 = t * t
    t3 = t2 * t
    w = (s * s * s / 6, (3 * t3 - 6 * t2 + 4) / 6, (-3 * t3 + 3 * t2 + 3 * t + 1) / 6, t3 / 6)
    d = (-0.5 * s * s, 0.5 * (3 * t2 - 4 * t), 0.5 * (-3 * t2 + 2 * t + 1), 0.5 * t2)
    dd = (s, 3 * t - 2, 1 - 3 * t, t)
    return w, d, dd


@nb.njit(cache=True, inline="always")
def _locate(n_w, n_p, w0, dw, q, P):
    """Stencil of (q, P): omega' row i and offset, theta* column j and offset."""
    i, tu = _row_index(n_w, w0, 1.0 / dw, P)
    j, tv = _theta_column(n_p, q)
    return i, tu, j, tv


@nb.njit(cache=True)
def symplectic_derivatives(C, n_w, n_p, w0, dw, q, P):
    """(V, V_q, V_P, V_qq, V_qP, V_PP) of the generating function at (q, P).

    Parameters
    ----------
    C : ndarray, shape (n_p + 3, n_w + 3)
        Padded B-spline coefficients, theta*-major: C[column, row]
        (`SymplecticSurrogate.kernel_args`).
    q : float
        theta* in [0, pi), rad.
    P : float
        omega', units of n.
    """
    i, tu, j, tv = _locate(n_w, n_p, w0, dw, q, P)
    a, da, dda = _weights(tu)
    b, db, ddb = _weights(tv)
    out = np.zeros(6)
    for p in range(4):
        r0 = 0.0
        r1 = 0.0
        r2 = 0.0
        for k in range(4):
            c = C[j + k, i + p]
            r0 += b[k] * c
            r1 += db[k] * c
            r2 += ddb[k] * c
        out[0] += a[p] * r0
        out[1] += a[p] * r1
        out[2] += da[p] * r0
        out[3] += a[p] * r2
        out[4] += da[p] * r1
        out[5] += dda[p] * r0
    hq = math.pi / n_p
    out[1] /= hq
    out[2] /= dw
    out[3] /= hq * hq
    out[4] /= hq * dw
    out[5] /= dw * dw
    return out


@nb.njit(cache=True, inline="always")
def _theta_column(n_p, q):
    """First coefficient column j of the theta* stencil at q in [0, pi) and its offset."""
    # knots sit half a spacing off the store's theta* nodes (see KNOT_OFFSET)
    v = q * (n_p / math.pi) - KNOT_OFFSET
    if v < 0.0:
        v += n_p
    j = _clamp(int(v), n_p - 1)
    return j, v - j


@nb.njit(cache=True, inline="always")
def _clamp(k, top):
    """k limited to [0, top]."""
    return top if k > top else (0 if k < 0 else k)


@nb.njit(cache=True, inline="always")
def _row(C, i, j, w):
    """sum_k w[k] c(row i, column j + k) of the theta*-major coefficients C[column, row]."""
    return w[0] * C[j, i] + w[1] * C[j + 1, i] + w[2] * C[j + 2, i] + w[3] * C[j + 3, i]


@nb.njit(cache=True, inline="always")
def _row_index(n_w, w0, inv_dw, P):
    u = (P - w0) * inv_dw
    i = _clamp(int(math.floor(u)), n_w - 1)
    return i, u - i


@nb.njit(cache=True, inline="always")
def _solve_p(C, n_w, n_p, w0, dw, j, db, omega, P0):
    """Newton for omega' in omega = omega' + V_q(q, omega') from P0: (omega', converged).

    ``j, db``: the theta* column and derivative weights at q (fixed during the solve). On a
    knot interval of omega', V_q is a cubic in the local coordinate x; its coefficients are
    formed once per interval, so an iteration costs a Horner evaluation, not a stencil.
    Outside [w0, w_last] the end cubic continues. (Starting from a bilinear table of the
    map's own omega' saved about one iteration but no time: the cost is the serial latency
    of the iterations, not their count.)
    """
    inv_dw = 1.0 / dw
    kq = n_p / math.pi
    P = P0
    i_cur = -1
    c0 = c1 = c2 = c3 = 0.0
    for it in range(NEWTON_MAX_ITER):
        i, x = _row_index(n_w, w0, inv_dw, P)
        if i != i_cur:
            r0 = _row(C, i, j, db) * kq
            r1 = _row(C, i + 1, j, db) * kq
            r2 = _row(C, i + 2, j, db) * kq
            r3 = _row(C, i + 3, j, db) * kq
            # sum_p B_p(x) r_p of the uniform cubic B-spline, as a polynomial in x
            c0 = (r0 + 4.0 * r1 + r2) / 6.0
            c1 = 0.5 * (r2 - r0)
            c2 = 0.5 * (r0 - 2.0 * r1 + r2)
            c3 = (3.0 * (r1 - r2) + r3 - r0) / 6.0
            i_cur = i
        vq = c0 + x * (c1 + x * (c2 + x * c3))
        g = 1.0 + (c1 + x * (2.0 * c2 + 3.0 * x * c3)) * inv_dw
        if not g > 0.0:  # no twist: the generating function defines no map here
            return P, False
        step = (P + vq - omega) / g
        P -= step
        # converged when the step is at rounding, or when it is below NEWTON_QUAD_STEP, so
        # that the error it leaves, ~ |V_qPP / 2g| step^2, is at rounding; the first step
        # is never the last, and skipping its test saves a mispredicted branch
        if it + 1 >= NEWTON_MIN_ITER and (
            abs(step) <= NEWTON_QUAD_STEP or abs(step) <= NEWTON_RTOL * max(1.0, abs(P))
        ):
            return P, True
    return P, False


_INV_PI = 1.0 / math.pi


@nb.njit(cache=True, inline="always")
def _kick(C, n_w, n_p, w0, dw, theta, omega):
    """The implicit half of a step: (unreduced theta*, theta* in [0, pi), its stencil
    column j and weights b, omega', ok). ok is False when Newton fails, the twist fails or
    omega' leaves [w0, w0 + (n_w - 1) dw]."""
    qf = theta + math.pi * omega
    # multiplying by 1/pi changes floor() only within rounding of a multiple of pi and
    # keeps the divider off the critical path (as in the theta-star kernel)
    q = qf - math.pi * math.floor(qf * _INV_PI)
    if not (omega == omega) or not (q == q):
        return qf, q, 0, (0.0, 0.0, 0.0, 0.0), omega, False
    j, tv = _theta_column(n_p, q)
    b, db, _ = _weights(tv)
    P, conv = _solve_p(C, n_w, n_p, w0, dw, j, db, omega, omega)
    return qf, q, j, b, P, conv and w0 <= P <= w0 + (n_w - 1) * dw


@nb.njit(cache=True, inline="always")
def symplectic_step(C, n_w, n_p, w0, dw, theta, omega):
    """One orbit of the symplectic surrogate map.

    Parameters
    ----------
    C, n_w, n_p, w0, dw
        `SymplecticSurrogate.kernel_args` (padded coefficients, knots ``w0 + k dw``,
        k = 0..n_w-1, and n_p periodic knots over [0, pi)).
    theta : float
        Aphelion angle, rad (any real value).
    omega : float
        Aphelion spin, units of n.

    Returns
    -------
    theta_out : float
        theta' unwrapped (theta' ~ theta + 2 pi omega, as `spinmodel.fast.map_nodes`).
    omega_out : float
        omega', units of n.
    ok : bool
        False when Newton did not converge, the twist condition failed, or omega' is
        outside [w0, w0 + (n_w - 1) dw] (then theta_out, omega_out are NaN).
    """
    qf, q, j, b, P, ok = _kick(C, n_w, n_p, w0, dw, theta, omega)
    if not ok:
        return np.nan, np.nan, False
    i, x = _row_index(n_w, w0, 1.0 / dw, P)
    _, da, _ = _weights(x)
    vp = (
        da[0] * _row(C, i, j, b)
        + da[1] * _row(C, i + 1, j, b)
        + da[2] * _row(C, i + 2, j, b)
        + da[3] * _row(C, i + 3, j, b)
    ) / dw
    # unreduced q keeps theta' on the exact map's branch (theta' ~ theta + 2 pi omega)
    return qf + vp + math.pi * P, P, True


@nb.njit(cache=True)
def _step_many(C, n_w, n_p, w0, dw, theta, omega, t_out, w_out, ok):
    for k in range(theta.size):
        t_out[k], w_out[k], ok[k] = symplectic_step(C, n_w, n_p, w0, dw, theta[k], omega[k])


@nb.njit(cache=True)
def _jacobian_many(C, n_w, n_p, w0, dw, theta, omega, jac, dm1):
    """Jacobian of the map (rows theta', omega'; columns theta, omega) and det J - 1."""
    pi = math.pi
    for k in range(theta.size):
        _, q, _, _, P, ok = _kick(C, n_w, n_p, w0, dw, theta[k], omega[k])
        if not ok:
            jac[k, :, :] = np.nan
            dm1[k] = np.nan
            continue
        d = symplectic_derivatives(C, n_w, n_p, w0, dw, q, P)
        vqq, vqp, vpp = d[3], d[4], d[5]
        g = 1.0 + vqp
        # kick (q, omega) -> (Q, P) by implicit differentiation of omega = P + V_q(q, P)
        p_q = -vqq / g
        p_w = 1.0 / g
        q_q = g + vpp * p_q
        q_w = vpp * p_w
        # drifts: q = theta + pi omega;  theta' = Q + pi P
        dP_dth = p_q
        dP_dw = p_q * pi + p_w
        dQ_dth = q_q
        dQ_dw = q_q * pi + q_w
        jac[k, 0, 0] = dQ_dth + pi * dP_dth
        jac[k, 0, 1] = dQ_dw + pi * dP_dw
        jac[k, 1, 0] = dP_dth
        jac[k, 1, 1] = dP_dw
        # det of the kick, without forming the 2x2 product: q_q p_w - q_w p_q - 1
        # = (g + vpp p_q) / g - vpp p_q / g - 1, whose two vpp terms cancel exactly
        dm1[k] = (q_q * p_w - q_w * p_q) - 1.0


@nb.njit(cache=True)
def _iterate(C, n_w, n_p, w0, dw, theta, omega, n, th_out, w_out):
    th_out[0] = theta
    w_out[0] = omega
    for k in range(n):
        theta, omega, ok = symplectic_step(C, n_w, n_p, w0, dw, theta, omega)
        if not ok:
            return k
        theta = theta - 2 * math.pi * math.floor(theta / (2 * math.pi))
        th_out[k + 1] = theta
        w_out[k + 1] = omega
    return n


@nb.njit(cache=True)
def _time_symplectic(C, n_w, n_p, w0, dw, theta, omega, reps):
    acc = 0.0
    for _ in range(reps):
        for k in range(theta.size):
            t1, w1, ok = symplectic_step(C, n_w, n_p, w0, dw, theta[k], omega[k])
            acc += w1
    return acc


@nb.njit(cache=True)
def _time_theta_star(P1, P2, n_w, n_p, w0, dw, theta, omega, reps):
    acc = 0.0
    for _ in range(reps):
        for k in range(theta.size):
            ts = theta[k] + math.pi * omega[k]
            ts = ts - math.pi * math.floor(ts / math.pi)
            d, dphi = padded_eval_pair(P1, P2, n_w, n_p, w0, dw, 1, omega[k], ts)
            new = omega[k] + d
            t1 = theta[k] + math.pi * (omega[k] + new) + dphi
            acc += new + 1e-30 * t1
    return acc


# ----------------------------------------------------------------------------- B-spline basis
def _basis(t: np.ndarray, order: int) -> np.ndarray:
    """Cubic B-spline weights (order 0) or their first derivatives (order 1), shape (m, 4)."""
    s = 1.0 - t
    if order == 0:
        return np.stack(
            [
                s**3 / 6,
                (3 * t**3 - 6 * t**2 + 4) / 6,
                (-3 * t**3 + 3 * t**2 + 3 * t + 1) / 6,
                t**3 / 6,
            ],
            -1,
        )
    return np.stack(
        [-0.5 * s**2, 0.5 * (3 * t**2 - 4 * t), 0.5 * (-3 * t**2 + 2 * t + 1), 0.5 * t**2], -1
    )


def _locate_np(n_w, n_p, w0, dw, q, P):
    u = (P - w0) / dw
    i = np.clip(np.floor(u).astype(np.int64), 0, n_w - 1)
    v = q * (n_p / math.pi) - KNOT_OFFSET
    v = np.where(v < 0.0, v + n_p, v)
    j = np.clip(v.astype(np.int64), 0, n_p - 1)
    return i, u - i, j, v - j


def pad_coefficients(coef: np.ndarray) -> np.ndarray:
    """Coefficients (n_w + 3, n_p) padded to (n_w + 3, n_p + 3) by wrapping in theta*."""
    n_p = coef.shape[1]
    cols = np.arange(-1, n_p + 2) % n_p
    return np.ascontiguousarray(coef[:, cols], dtype=np.float64)


# ----------------------------------------------------------------------------- the fit
@dataclass(frozen=True)
class FitResult:
    """Residuals of the generating-function fit at the store's scattered points.

    d_omega in n, d_phi in rad; ``rms``/``max`` over every node used.
    """

    d_omega_rms: float
    d_omega_max: float
    d_phi_rms: float
    d_phi_max: float
    nodes: int
    unknowns: int
    seconds: float


def twist_minimum(store_ds: xr.Dataset) -> np.ndarray:
    """min over theta* of (omega'_{i+1} - omega'_i) / d omega between neighbouring rows.

    Returns shape (n_omega - 1,): the twist d omega'/d omega at fixed theta* (finite
    difference); a type-2 generating function exists only where it stays positive.
    """
    w = store_ds.omega.values
    P = w[:, None] + store_ds.d_omega.values
    return (np.diff(P, axis=0) / np.diff(w)[:, None]).min(axis=1)


def default_band(
    store_ds: xr.Dataset, twist_min: float = DEFAULT_TWIST, margin: float = DEFAULT_MARGIN
) -> tuple[float, float]:
    """The band above the store's highest omega where the twist falls below ``twist_min``
    (plus ``margin`` n), to its top. The default threshold DEFAULT_TWIST is stricter than
    the existence condition: the fit's one-orbit error grows as the twist drops."""
    w = store_ds.omega.values
    g = twist_minimum(store_ds)
    bad = np.nonzero(g < twist_min)[0]
    lo = float(w[0]) if bad.size == 0 else float(w[bad[-1] + 1]) + margin
    if lo >= float(w[-1]):
        raise ParameterError(
            "the store's map violates the twist condition up to its top "
            f"omega={w[-1]:g} n; accepted: a store with a band where "
            f"d omega'/d omega > {twist_min:g} at fixed theta*"
        )
    return lo, float(w[-1])


def trig_resample(values: np.ndarray, n_out: int) -> np.ndarray:
    """Periodic samples (..., n_in) over [0, pi) resampled to n_out points by trigonometric
    interpolation (the symmetric one: a Nyquist term, for even n_in, as a cosine)."""
    values = np.asarray(values, float)
    n_in = values.shape[-1]
    if n_out == n_in:
        return values.copy()
    c = np.fft.rfft(values, axis=-1) / n_in
    if n_in % 2 == 0:
        c[..., -1] *= 0.5  # split the Nyquist term between +-n_in/2
    k = np.arange(c.shape[-1])
    q = np.arange(n_out) * (2 * math.pi / n_out)
    basis = np.exp(1j * np.outer(k, q))
    weight = np.where(k == 0, 1.0, 2.0)
    return np.real((c * weight) @ basis)


@nb.njit(cache=True)
def _assemble_normal(i, tu, j, tv, D, F, r0, r1, n_q, dw, weight_omega, Nb, rhs):
    """Normal equations of the fit in block-banded form, from the data whose 4 x 4 stencil
    rows lie in [r0, r1).

    Unknowns (row r - r0, column l); Nb[r, s] is the n_q x n_q block coupling coefficient
    rows r and r + s (s = 0..3; a cubic stencil spans 4 rows, so the block half-bandwidth is
    3), rhs has shape (r1 - r0, n_q). Each datum gives the rows
    ``weight_omega V_q = -weight_omega d_omega`` and ``V_P = d_phi``.
    """
    hq = math.pi / n_q
    ri = np.empty(16, np.int64)
    ci = np.empty(16, np.int64)
    vq = np.empty(16)
    vp = np.empty(16)
    for m in range(i.size):
        if i[m] < r0 or i[m] + 3 >= r1:
            continue
        a, da, _ = _weights(tu[m])
        bq, dbq, _ = _weights(tv[m])
        n = 0
        for p in range(4):
            for k in range(4):
                ri[n] = i[m] + p - r0
                ci[n] = (j[m] + k - 1) % n_q
                vq[n] = weight_omega * a[p] * dbq[k] / hq
                vp[n] = da[p] * bq[k] / dw
                n += 1
        tq = -weight_omega * D[m]
        tp = F[m]
        for s in range(16):
            rhs[ri[s], ci[s]] += vq[s] * tq + vp[s] * tp
            for t in range(16):
                if ri[s] <= ri[t]:
                    Nb[ri[s], ri[t] - ri[s], ci[s], ci[t]] += vq[s] * vq[t] + vp[s] * vp[t]


@nb.njit(cache=True)
def _add_smoothing(Nb, lam):
    """lam x (periodic second differences of every coefficient row along theta*)^2: they
    see the alternating pattern the data miss and hardly touch the resolved harmonics."""
    n_rows, _, n_q, _ = Nb.shape
    c = (1.0, -2.0, 1.0)
    for r in range(n_rows):
        for col in range(n_q):
            cols = ((col - 1) % n_q, col, (col + 1) % n_q)
            for s in range(3):
                for t in range(3):
                    Nb[r, 0, cols[s], cols[t]] += lam * c[s] * c[t]


def _block_cholesky_factor(Nb):
    """In-place block Cholesky factorisation N = U^T U of a symmetric positive definite
    block-banded matrix (block half-bandwidth 3) given by its upper blocks
    Nb[r, s] = N(r, r + s): afterwards Nb[r, 0] holds the lower factor L_r of the diagonal
    block and Nb[r, s] = L_r^-1 N(r, r + s) the off-diagonal blocks of U."""
    from scipy.linalg import cholesky, solve_triangular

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


def _block_cholesky_apply(U, rhs):
    """Solve N x = rhs with the factor from `_block_cholesky_factor`."""
    from scipy.linalg import solve_triangular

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


def _block_matvec(Nb, x):
    """N x for N given by its upper blocks (symmetric)."""
    n_rows = Nb.shape[0]
    y = np.einsum("rij,rj->ri", Nb[:, 0], x)
    for s in range(1, 4):
        if s < n_rows:
            y[:-s] += np.einsum("rij,rj->ri", Nb[:-s, s], x[s:])
            y[s:] += np.einsum("rji,rj->ri", Nb[:-s, s], x[:-s])
    return y


def _solve_window(i, tu, j, tv, D, F, r0, r1, n_q, dw, weight_omega, smoothing):
    """Least-squares coefficients (r1 - r0, n_q) of rows [r0, r1), by a block-banded
    Cholesky factorisation of the normal equations (O(rows n_q^3), no fill-in)."""
    n_rows = r1 - r0
    Nb = np.zeros((n_rows, 4, n_q, n_q))
    rhs = np.zeros((n_rows, n_q))
    _assemble_normal(i, tu, j, tv, D, F, r0, r1, n_q, dw, weight_omega, Nb, rhs)
    scale = np.einsum("rii->", Nb[:, 0]) / (n_rows * n_q)
    _add_smoothing(Nb, smoothing * scale)
    Nb[0, 0, 0, 0] += scale  # pin V's additive constant (the data see only derivatives)
    # a ridge far below the data's weight keeps the rows that few data reach (the band's
    # edges) positive definite in floating point; raised only if the factorisation fails
    from scipy.linalg import LinAlgError

    for ridge in RIDGES:
        U = Nb.copy()
        U[:, 0] += ridge * scale * np.eye(n_q)
        try:
            _block_cholesky_factor(U)
        except LinAlgError:
            continue
        # one step of iterative refinement against the unridged equations
        x = _block_cholesky_apply(U, rhs)
        return x + _block_cholesky_apply(U, rhs - _block_matvec(Nb, x))
    raise ParameterError(
        "the generating-function fit is singular even with a ridge of "
        f"{RIDGES[-1]:g}; accepted: a band with data in every knot interval"
    )


def _solve_windows(i, tu, j, tv, D, F, n_rows, n_q, dw, weight_omega, smoothing, window_rows):
    """Coefficients from overlapping windows of coefficient rows, stitched.

    Each window solves for rows [r0, r1) from the data whose 4 x 4 stencil lies inside it;
    V is fixed by its derivatives only up to a constant, so a window's rows are shifted by
    the mean difference from the previous window over their overlap before its interior
    is kept (any coefficients give an area-preserving map; the splice only costs accuracy
    at the level of the fit's noise).
    """
    if n_rows <= window_rows:
        c = _solve_window(i, tu, j, tv, D, F, 0, n_rows, n_q, dw, weight_omega, smoothing)
        return c - c.mean()
    overlap = window_rows // 4
    coef = np.empty((n_rows, n_q))
    r0 = 0
    filled = 0  # rows [0, filled) hold values; the last `overlap` of them may be blended
    while filled < n_rows:
        r1 = min(n_rows, r0 + window_rows)
        c = _solve_window(i, tu, j, tv, D, F, r0, r1, n_q, dw, weight_omega, smoothing)
        if r0 > 0:
            # align V's constant, then blend linearly across the middle half of the overlap
            # (a window's edge rows are poorly determined and get no weight)
            ov = slice(r0, filled)
            c += np.mean(coef[ov] - c[: filled - r0])
            x = (np.arange(filled - r0) + 0.5) / (filled - r0)
            s = np.clip(2.0 * x - 0.5, 0.0, 1.0)[:, None]  # outer quarters: one window only
            coef[ov] = (1 - s) * coef[ov] + s * c[: filled - r0]
        coef[filled:r1] = c[filled - r0 :]
        filled = r1
        r0 = r1 - overlap
    return coef - coef.mean()


def zero_flux(
    store_ds: xr.Dataset, omega_min: float | None = None, omega_max: float | None = None
) -> xr.Dataset:
    """The zero-flux check: the theta*-mean of d_omega at fixed omega' (and at fixed omega).

    An exact symplectic map of the cylinder carries no net flux, so for the kick
    (theta*, omega) -> (Q, omega') the mean over theta* of d_omega at fixed omega' vanishes
    (it is -mean V_q, and V is periodic). At fixed omega it need not (second order).

    Returns a dataset on omega_prime (the store's lattice inside the band's covered range):
    ``flux_fixed_omega_prime``, ``flux_fixed_omega`` (same lattice, read as omega) and
    ``amplitude`` = max |d_omega| over theta* there, all in n.
    """
    from scipy.interpolate import CubicSpline

    ds = _check_store(store_ds)
    if omega_min is None or omega_max is None:
        lo_d, hi_d = default_band(ds)
        omega_min = lo_d if omega_min is None else omega_min
        omega_max = hi_d if omega_max is None else omega_max
    w_all = ds.omega.values
    rows = (w_all >= omega_min - 1e-9) & (w_all <= omega_max + 1e-9)
    w = w_all[rows]
    D = ds.d_omega.values[rows][:, :-1]
    P = w[:, None] + D
    if (np.diff(P, axis=0) <= 0).any():
        raise ParameterError(
            f"band [{omega_min:g}, {omega_max:g}] n violates the twist "
            "condition (omega' not increasing with omega at fixed theta*); "
            "accepted: a band where it increases (see default_band)"
        )
    grid = w[(w >= P.min(axis=0).max()) & (w <= P.max(axis=0).min())]
    Dp = np.stack([CubicSpline(P[:, k], D[:, k])(grid) for k in range(D.shape[1])], -1)
    Dw = D[np.searchsorted(w, grid)] if grid.size else D[:0]
    attrs = {"units": "n"}
    return xr.Dataset(
        {
            "flux_fixed_omega_prime": (
                "omega_prime",
                Dp.mean(-1),
                {
                    **attrs,
                    "long_name": "theta*-mean of d_omega at fixed omega' (zero for an exact "
                    "symplectic map)",
                },
            ),
            "flux_fixed_omega": (
                "omega_prime",
                Dw.mean(-1),
                {**attrs, "long_name": "theta*-mean of d_omega at fixed omega (same lattice)"},
            ),
            "amplitude": (
                "omega_prime",
                np.abs(Dp).max(-1),
                {**attrs, "long_name": "max over theta* of |d_omega| at fixed omega'"},
            ),
        },
        coords={
            "omega_prime": ("omega_prime", grid, {"units": "n", "long_name": "new aphelion spin"})
        },
        attrs={"source_checksum": ds.attrs.get("checksum", "")},
    )


def _check_store(store_ds) -> xr.Dataset:
    if not isinstance(store_ds, xr.Dataset):
        raise ParameterError(
            f"store_ds={type(store_ds).__name__} is not a store; accepted: "
            "an xarray.Dataset of kind 'theta-star' (spinmodel.open_store)"
        )
    kind = store_ds.attrs.get("kind")
    if kind != "theta-star":
        raise ParameterError(
            f"store kind={kind!r} cannot be fitted; accepted: 'theta-star' "
            "(a deterministic map with d_omega and d_phi)"
        )
    return store_ds


def fit_generating_function(
    store_ds: xr.Dataset,
    omega_min: float | None = None,
    omega_max: float | None = None,
    theta_points: int | None = None,
    *,
    upsample: int = 4,
    omega_step: float | None = None,
    weight_omega: float = math.pi,
    smoothing: float = 1e-12,
    twist_min: float = TWIST_MIN,
    window_rows: int = 480,
) -> xr.Dataset:
    """Fit the generating function V(theta*, omega') of a theta-star store.

    Parameters
    ----------
    store_ds : xarray.Dataset
        A 'theta-star' store (`spinmodel.open_store`).
    omega_min, omega_max : float, optional
        Band of the store's omega nodes used, units of n. Default: from where the twist
        d omega'/d omega at fixed theta* stays above DEFAULT_TWIST (`default_band`) to the
        store's top. A band where it drops below ``twist_min`` is refused.
    theta_points : int, optional
        Periodic knots of V in theta* over [0, pi); default ``upsample`` times the store's
        (theta_points - 1).
    upsample : int
        Default knot refinement in theta*. The store's columns are resampled onto the knots
        by trigonometric interpolation (the updates are periodic and, where the store is
        usable at all, spectrally resolved in theta*), so V_q, a quadratic spline in
        theta*, is not limited by the store's angle spacing.
    omega_step : float, optional
        Knot spacing of V in omega', units of n; default the store's omega step. Knots lie
        on the store's omega lattice.
    weight_omega : float
        Weight of the d_omega conditions (n) relative to the d_phi ones (rad); the default
        pi converts an omega' error into the theta' error it causes at the next orbit.
    smoothing : float
        Weight (> 0), relative to the data's, of a periodic second-difference penalty on
        the coefficients along theta*. The data, all on theta* knots, do not see the
        alternating (Nyquist) coefficient pattern in theta*; the penalty sets it to zero
        and steadies the band's edges. V's additive constant is pinned separately.
    twist_min : float
        Least accepted d omega'/d omega at fixed theta* in the band.
    window_rows : int
        Coefficient rows (omega' knots) per least-squares window; windows overlap and are
        stitched (`_solve_windows`), so the cost grows linearly with the band.

    Returns
    -------
    xarray.Dataset
        kind "symplectic": ``V_coef`` on (omega_prime, theta_star), the padded-free
        B-spline coefficients; attrs carry the model, the source store's checksum, the
        knot grid, the valid omega' range and the fit residuals.

    Notes
    -----
    Unknowns c_kl: V(q, P) = sum_kl c_kl B((P - w0)/dw - k + 1) B(q/h - 1/2 - l + 1) with B the
    uniform cubic B-spline and l periodic mod n_p. Conditions at every store node
    (omega_i, theta*_j) with P = omega_i + d_omega_ij inside the knot range:
    ``weight_omega V_q(theta*_j, P) = -weight_omega d_omega_ij`` and
    ``V_P(theta*_j, P) = d_phi_ij``. The normal equations (banded, SPD with the penalty)
    are solved by a block-banded Cholesky factorisation.
    """

    t_start = time.perf_counter()
    ds = _check_store(store_ds)
    spec = spec_from_attrs(ds.attrs)
    w_all = ds.omega.values
    if omega_min is None or omega_max is None:
        lo_d, hi_d = default_band(ds)
        omega_min = lo_d if omega_min is None else omega_min
        omega_max = hi_d if omega_max is None else omega_max
    lo_s, hi_s = float(w_all[0]), float(w_all[-1])
    omega_min = check_real("omega_min", omega_min, lo=lo_s, hi=hi_s, lo_open=False, hi_open=False)
    omega_max = check_real("omega_max", omega_max, lo=lo_s, hi=hi_s, lo_open=False, hi_open=False)
    if omega_max <= omega_min:
        raise ParameterError(f"omega_max={omega_max!r} must exceed omega_min={omega_min!r}")
    n_store = spec.theta_points - 1
    upsample = check_count("upsample", upsample, minimum=1)
    n_q = (
        upsample * n_store
        if theta_points is None
        else check_count("theta_points", theta_points, minimum=4)
    )
    step = spec.omega_step if omega_step is None else check_real("omega_step", omega_step, lo=0.0)
    k_step = step / spec.omega_step
    if abs(k_step - round(k_step)) > 1e-9:
        raise ParameterError(
            f"omega_step={omega_step!r} is not a multiple of the store's step "
            f"{spec.omega_step!r}; accepted: a multiple of it"
        )
    weight_omega = check_real("weight_omega", weight_omega, lo=0.0)
    smoothing = check_real("smoothing", smoothing, lo=0.0)
    twist_min = check_real("twist_min", twist_min, lo=0.0)
    window_rows = check_count("window_rows", window_rows, minimum=48)

    rows = (w_all >= omega_min - 1e-9) & (w_all <= omega_max + 1e-9)
    if rows.sum() < 8:
        raise ParameterError(
            f"band [{omega_min:g}, {omega_max:g}] n holds {rows.sum()} store "
            "rows; accepted: at least 8"
        )
    w = w_all[rows]
    q_nodes = np.arange(n_q) * math.pi / n_q
    D = trig_resample(ds.d_omega.values[rows][:, :-1], n_q)
    F = trig_resample(ds.d_phi.values[rows][:, :-1], n_q)
    P = w[:, None] + D
    g = (np.diff(P, axis=0) / np.diff(w)[:, None]).min(axis=1)
    if g.min() < twist_min:
        badw = w[:-1][g < twist_min]
        raise ParameterError(
            f"band [{omega_min:g}, {omega_max:g}] n violates the twist condition: "
            f"d omega'/d omega at fixed theta* falls to {g.min():.3g} for omega in "
            f"[{badw.min():g}, {badw.max():g}] n, so no type-2 generating function exists "
            f"there; accepted: a band where it stays > {twist_min:g} (default band: "
            f"omega_min={default_band(ds)[0]:g})"
        )

    # knots on the store's lattice, inside the omega' range covered at every theta*
    P_lo = P.min(axis=0).max()
    P_hi = P.max(axis=0).min()
    w0 = lo_s + math.ceil((P_lo - lo_s) / step - 1e-9) * step
    n_w = int(math.floor((P_hi - w0) / step + 1e-9)) + 1
    if n_w < 4:
        raise ParameterError(
            f"band [{omega_min:g}, {omega_max:g}] n is too narrow for "
            "omega_step; accepted: a band of at least 4 knots of omega'"
        )
    w_last = w0 + (n_w - 1) * step
    use = (P >= w0) & (P <= w_last)
    Pu = P[use]
    qu = np.broadcast_to(q_nodes, P.shape)[use]
    Du = D[use]
    Fu = F[use]
    m = Pu.size

    n_rows = n_w + 3
    n_unk = n_rows * n_q
    i, tu, j, tv = _locate_np(n_w, n_q, w0, step, qu, Pu)
    hq = math.pi / n_q
    a, da = _basis(tu, 0), _basis(tu, 1) / step
    b, db = _basis(tv, 0), _basis(tv, 1) / hq
    ridx = (i[:, None] + np.arange(4))[:, :, None]
    coef = _solve_windows(
        i, tu, j, tv, Du, Fu, n_rows, n_q, step, weight_omega, smoothing, window_rows
    )

    # residuals at the data
    C = pad_coefficients(coef)
    Cg = C[ridx[:, :, 0][:, :, None], (j[:, None] + np.arange(4))[:, None, :]]
    vq = np.einsum("ma,mb,mab->m", a, db, Cg)
    vp = np.einsum("ma,mb,mab->m", da, b, Cg)
    r_w = -vq - Du
    r_p = vp - Fu
    fit = FitResult(
        float(np.sqrt(np.mean(r_w**2))),
        float(np.abs(r_w).max()),
        float(np.sqrt(np.mean(r_p**2))),
        float(np.abs(r_p).max()),
        int(m),
        int(n_unk),
        time.perf_counter() - t_start,
    )
    return make_symplectic_dataset(
        coef,
        w0=w0,
        dw=step,
        n_w=n_w,
        e=spec.e,
        sigma=spec.sigma,
        body=spec.body,
        source_checksum=ds.attrs.get("checksum", ""),
        source_spec=spec.to_json(),
        band=(float(w[0]), float(w[-1])),
        fit=fit,
        weight_omega=weight_omega,
        smoothing=smoothing,
    )


def make_symplectic_dataset(
    coef: np.ndarray,
    *,
    w0: float,
    dw: float,
    n_w: int,
    e: float,
    sigma: float,
    body: str = "",
    source_checksum: str = "",
    source_spec: str = "",
    band: tuple[float, float] | None = None,
    fit: FitResult | None = None,
    weight_omega: float = math.pi,
    smoothing: float = 0.0,
) -> xr.Dataset:
    """The self-describing dataset of a fitted generating function (kind "symplectic").

    Parameters
    ----------
    coef : ndarray, shape (n_w + 3, n_p)
        B-spline coefficients; row r is centred on knot omega' = w0 + (r - 1) dw, column l on
        theta* = (l + KNOT_OFFSET) pi / n_p.
    w0, dw, n_w : float, float, int
        The valid omega' range is [w0, w0 + (n_w - 1) dw], units of n.
    """
    coef = np.ascontiguousarray(coef, dtype=np.float64)
    n_p = coef.shape[1]
    if coef.shape[0] != n_w + 3:
        raise ParameterError(f"coef has {coef.shape[0]} rows; accepted: n_w + 3 = {n_w + 3}")
    ds = xr.Dataset(
        {
            "V_coef": (
                ("omega_prime", "theta_star"),
                coef,
                {
                    "units": "rad n",
                    "long_name": "cubic B-spline coefficients of the generating function V(theta*, "
                    "omega') (F2 = theta* omega' + V); d_omega = -dV/dtheta*, "
                    "d_phi = dV/domega'",
                },
            )
        },
        coords={
            "omega_prime": (
                "omega_prime",
                w0 + dw * (np.arange(n_w + 3) - 1.0),
                {"units": "n", "long_name": "B-spline knot in the new aphelion spin omega'"},
            ),
            "theta_star": (
                "theta_star",
                (np.arange(n_p) + KNOT_OFFSET) * math.pi / n_p,
                {
                    "units": "rad",
                    "long_name": "periodic B-spline knot in theta* = theta_ap + "
                    "pi omega (period pi)",
                },
            ),
        },
    )
    fit_attrs = {} if fit is None else {f"fit_{k}": v for k, v in asdict(fit).items()}
    attrs = provenance(
        kind=KIND,
        body=body or None,
        e=float(e),
        sigma=float(sigma),
        source_checksum=source_checksum or None,
        source_grid_spec=source_spec or None,
        omega_prime_min=float(w0),
        omega_prime_step=float(dw),
        omega_prime_points=int(n_w),
        omega_prime_max=float(w0 + (n_w - 1) * dw),
        theta_points=int(n_p),
        band_omega_min=None if band is None else band[0],
        band_omega_max=None if band is None else band[1],
        weight_omega=float(weight_omega),
        smoothing=float(smoothing),
        theta_knot_offset=KNOT_OFFSET,
        layout_version=LAYOUT_VERSION,
        **fit_attrs,
    )
    attrs["checksum"] = content_checksum(ds)
    ds.attrs = attrs
    return ds


def write_symplectic(ds: xr.Dataset, path) -> Path:
    """Write a symplectic surrogate atomically (netCDF4)."""
    from .io import write_netcdf_atomic

    return write_netcdf_atomic(ds, path)


def open_symplectic(path, *, e: float | None = None, sigma: float | None = None) -> xr.Dataset:
    """Open and check a symplectic surrogate file (kind, variable, checksum, model)."""
    from .io import open_checked

    ds = open_checked(path, required=("V_coef",))
    where = repr(str(path))
    if ds.attrs.get("kind") != KIND:
        raise StoreError(
            f"{where} is a {ds.attrs.get('kind')!r} file; accepted: a "
            f"{KIND!r} surrogate (fit_generating_function)"
        )
    if ds.attrs.get("checksum") != content_checksum(ds):
        raise StoreError(f"{where}: content checksum does not match (file altered or corrupted)")
    for name, want in (("e", e), ("sigma", sigma)):
        if want is not None and not math.isclose(float(ds.attrs[name]), want, rel_tol=1e-12):
            raise StoreError(
                f"{where} was built for {name}={ds.attrs[name]!r}, not the "
                f"requested {name}={want!r}"
            )
    return ds


# ----------------------------------------------------------------------------- the surrogate
class SymplecticSurrogate:
    """The area-preserving surrogate map of a fitted generating function.

    Parameters
    ----------
    ds : xarray.Dataset or path
        Output of `fit_generating_function` (or a file written from it).
    """

    def __init__(self, ds) -> None:
        if not isinstance(ds, xr.Dataset):
            ds = open_symplectic(Path(ds))
        if ds.attrs.get("kind") != KIND or "V_coef" not in ds:
            raise ParameterError(
                f"dataset kind={ds.attrs.get('kind')!r} is not a symplectic "
                "surrogate; accepted: the output of fit_generating_function"
            )
        self.ds = ds
        a = ds.attrs
        self.n_w = int(a["omega_prime_points"])
        self.dw = float(a["omega_prime_step"])
        self.w0 = float(a["omega_prime_min"])
        coef = ds.V_coef.values
        self.n_p = coef.shape[1]
        # theta*-major: the omega' rows a Newton solve moves through at fixed theta* are
        # contiguous, so its later iterations mostly hit the cache lines of the first
        self.C = np.ascontiguousarray(pad_coefficients(coef).T)

    @property
    def e(self) -> float:
        return float(self.ds.attrs["e"])

    @property
    def sigma(self) -> float:
        return float(self.ds.attrs["sigma"])

    @property
    def omega_min(self) -> float:
        """Lowest valid omega' (and, in practice, omega), units of n."""
        return self.w0

    @property
    def omega_max(self) -> float:
        return self.w0 + (self.n_w - 1) * self.dw

    def kernel_args(self) -> tuple:
        """(C, n_w, n_p, w0, dw): the arguments `symplectic_step` takes before (theta, omega);
        C is the padded coefficient array stored theta*-major, shape (n_p + 3, n_w + 3)."""
        return self.C, self.n_w, self.n_p, self.w0, self.dw

    def _inputs(self, theta, omega):
        theta, omega = np.broadcast_arrays(np.asarray(theta, float), np.asarray(omega, float))
        if not (np.all(np.isfinite(theta)) and np.all(np.isfinite(omega))):
            raise ParameterError(
                "theta and omega must be finite; accepted: finite numbers (rad, units of n)"
            )
        return theta, omega

    def step(self, theta, omega, *, raise_outside: bool = True):
        """One orbit: (theta', omega', ok); theta' unwrapped (~ theta + 2 pi omega).

        Parameters
        ----------
        theta : array_like
            Aphelion angle, rad.
        omega : array_like
            Aphelion spin, units of n.
        raise_outside : bool
            Raise `ParameterError` when a step fails (omega' outside
            [omega_min, omega_max] or no convergence); otherwise return NaN with ok False.
        """
        theta, omega = self._inputs(theta, omega)
        shape = theta.shape
        th = np.ascontiguousarray(theta.ravel())
        w = np.ascontiguousarray(omega.ravel())
        t1, w1, ok = np.empty_like(th), np.empty_like(w), np.empty(th.size, np.bool_)
        _step_many(*self.kernel_args(), th, w, t1, w1, ok)
        if raise_outside and not ok.all():
            k = int(np.nonzero(~ok)[0][0])
            raise ParameterError(
                f"step from theta={float(th[k])!r}, omega={float(w[k])!r} "
                "leaves the symplectic surrogate; accepted: omega' in "
                f"[{self.omega_min:g}, {self.omega_max:g}] n"
            )
        return t1.reshape(shape), w1.reshape(shape), ok.reshape(shape)

    def jacobian(self, theta, omega):
        """Exact Jacobian of the map: (jac (..., 2, 2) rows (theta', omega'), det J - 1).

        Notes
        -----
        From omega = P + V_q(q, P): dP = (domega - V_qq dq) / (1 + V_qP); then
        dQ = (1 + V_qP) dq + V_PP dP, with q = theta + pi omega and theta' = Q + pi P.
        det J - 1 is that of the kick, evaluated from its entries (the drifts have det 1).
        """
        theta, omega = self._inputs(theta, omega)
        shape = theta.shape
        th = np.ascontiguousarray(theta.ravel())
        w = np.ascontiguousarray(omega.ravel())
        jac = np.empty((th.size, 2, 2))
        dm1 = np.empty(th.size)
        _jacobian_many(*self.kernel_args(), th, w, jac, dm1)
        return jac.reshape(shape + (2, 2)), dm1.reshape(shape)

    def det_minus_1(self, theta, omega):
        """det J - 1 of the map at (theta, omega) (rad, n); zero to rounding by construction."""
        return self.jacobian(theta, omega)[1]

    def derivatives(self, theta_star, omega_prime) -> np.ndarray:
        """(V, V_q, V_P, V_qq, V_qP, V_PP) at (theta*, omega'), shape (..., 6)."""
        q, P = np.broadcast_arrays(
            np.asarray(theta_star, float) % math.pi, np.asarray(omega_prime, float)
        )
        out = np.array(
            [
                symplectic_derivatives(*self.kernel_args(), float(a), float(b))
                for a, b in zip(q.ravel(), P.ravel(), strict=True)
            ]
        )
        return out.reshape(q.shape + (6,))

    def iterate(self, theta0: float, omega0: float, n_orbits: int):
        """n_orbits steps from (theta0, omega0): arrays theta (mod 2 pi), omega, stopping
        early (shorter arrays) when a step leaves the surrogate."""
        n = check_count("n_orbits", n_orbits, minimum=1)
        th = np.empty(n + 1)
        w = np.empty(n + 1)
        done = _iterate(
            *self.kernel_args(),
            check_real("theta0", theta0),
            check_real("omega0", omega0),
            n,
            th,
            w,
        )
        return th[: done + 1], w[: done + 1]


# ----------------------------------------------------------------------------- accuracy
def _wrap_pi(x):
    """x reduced to [-pi/2, pi/2): angle errors modulo the body's half-turn symmetry."""
    return (x + math.pi / 2) % math.pi - math.pi / 2


def _stats(x) -> dict:
    x = np.abs(np.asarray(x, float))
    return {
        "max": float(x.max()),
        "p99": float(np.percentile(x, 99)),
        "median": float(np.median(x)),
    }


def accuracy_report(
    sym: SymplecticSurrogate,
    store_ds: xr.Dataset,
    *,
    omega_min=None,
    omega_max=None,
    points: int = 2000,
    seed: int = 0,
    tol: float = 1e-10,
    timing_points: int = 20000,
    timing_reps: int = 20,
) -> dict:
    """One-step errors against the exact map, beside the bicubic theta-star surrogate.

    Parameters
    ----------
    sym : SymplecticSurrogate
    store_ds : xarray.Dataset
        The theta-star store it was fitted to (the bicubic comparison).
    omega_min, omega_max : float, optional
        Band of random start spins, units of n; default the surrogate's valid range less
        2 n at each end.
    points : int
        Random off-node starts: theta_ap uniform in [0, 2 pi), omega uniform in the band.

    Returns
    -------
    dict
        ``symplectic`` and ``bicubic``: max/p99/median of |omega' error| (n) and of
        |theta' error| modulo pi (rad), plus |det J - 1|; ``cost``: seconds per orbit of
        each compiled step and their ratio; the band, points and seed.
    """
    from . import fast
    from .area import surrogate_det_minus_1, theta_star_step
    from .interp import pad_table
    from .surrogate import Surrogate

    points = check_count("points", points, minimum=10)
    lo = sym.omega_min + 2.0 if omega_min is None else check_real("omega_min", omega_min)
    hi = sym.omega_max - 2.0 if omega_max is None else check_real("omega_max", omega_max)
    if not sym.omega_min <= lo < hi <= sym.omega_max:
        raise ParameterError(
            f"band [{lo:g}, {hi:g}] n; accepted: within the surrogate's "
            f"[{sym.omega_min:g}, {sym.omega_max:g}] n"
        )
    rng = np.random.default_rng(seed)
    th = rng.uniform(0, 2 * math.pi, points)
    w = rng.uniform(lo, hi, points)
    t_ex, w_ex, _ = fast.map_nodes(th, w, sym.e, sym.sigma, tol=tol)
    t_s, w_s, ok = sym.step(th, w, raise_outside=False)
    sur = Surrogate(store_ds)
    t_b, w_b = theta_star_step(sur, th, w)
    dm1_s = sym.det_minus_1(th, w)
    dm1_b = surrogate_det_minus_1(sur, th, w)
    rep = {
        "band": (lo, hi),
        "points": points,
        "seed": seed,
        "failed_steps": int((~ok).sum()),
        "symplectic": {
            "omega": _stats((w_s - w_ex)[ok]),
            "theta_mod_pi": _stats(_wrap_pi(t_s - t_ex)[ok]),
            "det_minus_1": _stats(dm1_s[ok]),
        },
        "bicubic": {
            "omega": _stats(w_b - w_ex),
            "theta_mod_pi": _stats(_wrap_pi(t_b - t_ex)),
            "det_minus_1": _stats(dm1_b),
        },
    }
    # cost: the same random states, many passes, both compiled steps
    tp = rng.uniform(0, 2 * math.pi, timing_points)
    wp = rng.uniform(lo, hi, timing_points)
    P1 = pad_table(sur.tables["d_omega"])
    P2 = pad_table(sur.tables["d_phi"])
    nw, npp = sur.tables["d_omega"].shape
    args_b = (P1, P2, nw, npp, sur.omega0, sur.d_omega_step)
    _time_symplectic(*sym.kernel_args(), tp[:10], wp[:10], 1)
    _time_theta_star(*args_b, tp[:10], wp[:10], 1)
    t0 = time.perf_counter()
    _time_symplectic(*sym.kernel_args(), tp, wp, timing_reps)
    t_sym = (time.perf_counter() - t0) / (timing_points * timing_reps)
    t0 = time.perf_counter()
    _time_theta_star(*args_b, tp, wp, timing_reps)
    t_ts = (time.perf_counter() - t0) / (timing_points * timing_reps)
    rep["cost"] = {
        "symplectic_s_per_orbit": t_sym,
        "theta_star_s_per_orbit": t_ts,
        "ratio": t_sym / t_ts,
    }
    return rep


def format_report(rep: dict) -> str:
    """The accuracy report as a short plain-text table."""
    lines = [
        f"band {rep['band'][0]:g}..{rep['band'][1]:g} n, {rep['points']} random starts "
        f"(seed {rep['seed']}), failed symplectic steps: {rep['failed_steps']}",
        f"{'':12s}{'quantity':>16s}{'max':>11s}{'p99':>11s}{'median':>11s}",
    ]
    for name in ("symplectic", "bicubic"):
        for q, label in (
            ("omega", "|omega' err| n"),
            ("theta_mod_pi", "|theta' err| rad"),
            ("det_minus_1", "|det J - 1|"),
        ):
            s = rep[name][q]
            lines.append(
                f"{name:12s}{label:>16s}{s['max']:11.3e}{s['p99']:11.3e}{s['median']:11.3e}"
            )
    c = rep["cost"]
    lines.append(
        f"cost per orbit: symplectic {c['symplectic_s_per_orbit'] * 1e9:.1f} ns, "
        f"theta-star bicubic {c['theta_star_s_per_orbit'] * 1e9:.1f} ns "
        f"(ratio {c['ratio']:.2f})"
    )
    return "\n".join(lines)


def report_json(rep: dict) -> str:
    return json.dumps(rep, indent=1)
