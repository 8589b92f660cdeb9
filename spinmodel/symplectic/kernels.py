"""Compiled kernels of the symplectic surrogate: the step, its Jacobian and V's derivatives.

The map is drift, kick, drift in ``q = theta* = theta + pi omega``; the kick solves
``omega = omega' + V_q(q, omega')`` for omega' by Newton (`_solve_p`) and moves the angle by
``V_P(q, omega')``. C holds V's padded cubic B-spline coefficients stored theta*-major,
shape (n_p + 3, n_w + 3) (`SymplecticSurrogate.kernel_args`).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..interp import bspline_derivatives, bspline_weights
from ..walkkernel import LEFT_ABOVE, LEFT_BELOW, RUNNING, walk_loop, walk_loop_torque

#: Newton on omega': stop when the step is below NEWTON_RTOL max(1, |omega'|).
NEWTON_RTOL = 4.0 * np.finfo(float).eps
NEWTON_MAX_ITER = 30
#: Newton steps always taken before the convergence test.
NEWTON_MIN_ITER = 2
#: A Newton step below this (n) ends the solve after it: Newton converges quadratically, so
#: the error left is ~ |V_qPP / 2 g| 1e-16, at rounding (tests/walks/test_symplectic.py measures
#: the result against iterating on to a step at rounding).
NEWTON_QUAD_STEP = 1e-8
#: theta* knots of V at (l + KNOT_OFFSET) pi / n_p. Data on the knots would not see V's
#: alternating (Nyquist) pattern through V_q (the B-spline derivative vanishes on it there),
#: leaving near-null modes; half a spacing off, V_q sees it and the fit is well posed.
KNOT_OFFSET = 0.5
_INV_PI = 1.0 / math.pi
_INV_2PI = 0.5 / math.pi


@nb.njit(cache=True, inline="always")
def _weights(t):
    """Cubic B-spline weights at t and their first and second derivatives."""
    d, dd = bspline_derivatives(t)
    return bspline_weights(t), d, dd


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
    Outside [w0, w_last] the end cubic continues.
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


@nb.njit(cache=True, inline="always")
def _walk_step(C, C2, n_w, n_p, w0, dw, method, theta, omega, s):
    """The walk's step: one orbit, theta' reduced to [0, 2 pi); leaving the band (or a
    failed solve) is below or above by the side of the band's middle omega is on."""
    th1, w1, ok = symplectic_step(C, n_w, n_p, w0, dw, theta, omega)
    if not ok:
        return theta, omega, LEFT_BELOW if omega < w0 + 0.5 * (n_w - 1) * dw else LEFT_ABOVE
    return th1 - 2 * math.pi * math.floor(th1 * _INV_2PI), w1, RUNNING


@nb.njit(cache=True)
def walk_kernel(
    P1, P2, n_w, n_p, w0, dw, method, chains, seed, n_orbits, start_lo, start_hi, given, pf,
    pi_, out_f, out_i, rec, hist,
):  # fmt: skip
    """Chains of the symplectic map (`spinmodel.walkkernel.walk_loop`)."""
    walk_loop(
        _walk_step, P1, P2, n_w, n_p, w0, dw, method, chains, seed, n_orbits, start_lo,
        start_hi, given, pf, pi_, out_f, out_i, rec, hist,
    )  # fmt: skip


@nb.njit(cache=True)
def torque_kernel(
    P1, P2, n_w, n_p, w0, dw, method, pre_theta, pre_omega, post_theta, post_omega, chains,
    seed, n_orbits, start_lo, start_hi, given, pf, pi_, out_f, out_i, rec, hist,
):  # fmt: skip
    """`walk_kernel` with the YORP torque's per-orbit increment
    (`spinmodel.walkkernel.walk_loop_torque`, `spinmodel.walks.torque`)."""
    walk_loop_torque(
        _walk_step, P1, P2, n_w, n_p, w0, dw, method, pre_theta, pre_omega, post_theta,
        post_omega, chains, seed, n_orbits, start_lo, start_hi, given, pf, pi_, out_f, out_i,
        rec, hist,
    )  # fmt: skip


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


def pad_coefficients(coef: np.ndarray) -> np.ndarray:
    """Coefficients (n_w + 3, n_p) padded to (n_w + 3, n_p + 3) by wrapping in theta*."""
    n_p = coef.shape[1]
    cols = np.arange(-1, n_p + 2) % n_p
    return np.ascontiguousarray(coef[:, cols], dtype=np.float64)
