"""Compiled (numba) engine for the one-orbit aphelion map of the spin ODE.

Model (binding; identical to the CasADi reference model). Units: time in 1/n, spin omega
in units of n, angles in radians. State (theta, omega); independent variable the eccentric
anomaly E; one orbit runs from aphelion E = -pi to the next aphelion E = +pi::

    q = 1 - e cos E,   cos f = (cos E - e)/q,   sin f = sqrt(1 - e^2) sin E / q
    dtheta/dE = omega q
    domega/dE = -(3/2) sigma sin(2 (theta - f)) / q^2

The map returns theta' unwrapped (theta' ~ theta + 2 pi omega) and omega'.

Method
------
*Near field* (|E| < E_c, around pericentre): adaptive embedded Dormand-Prince 8(5,3)
(the DOP853 tableau of Hairer, Norsett & Wanner, with the Hairer error estimator and
step controller), error norm ``|err_theta| / tol_rk`` and
``|err_omega| / (tol_rk max(1, |omega|))`` with ``tol_rk = RK_TOL_FACTOR * tol`` (the
global one-orbit error is ~30 times the local one; the factor keeps the issue's accuracy
requirement at the default tol with a margin of >= 10).

*Far field* (E_c <= |E| <= pi, where the torque is weak and the spin phase
psi = 2 theta - 2 f turns quickly): a near-identity (averaging) transformation to mean
variables (theta_bar, omega_bar) in which the motion is uniform rotation plus a
second-order phase drift, omega_bar = const,
theta_bar(E) = theta_bar(E0) + omega_bar (t(E) - t(E0)) - int q a b dE, t = E - e sin E.
The transformation is the asymptotic (integration-by-parts) series of the first-order
perturbation in the torque plus the leading second-order term::

    omega = omega_bar + Im[C_omega(E, omega_bar) exp(i psi)] - (a b / 2) cos 2 psi
    theta = theta_bar + Im[C_theta(E, omega_bar) exp(i psi)]

with ``C_omega = (3/2) sigma i / psi' * sum_{k<=5} i^k u_k``, ``u_0 = q^-2``,
``u_{k+1} = d/dE (u_k / psi')``, ``psi' = 2 (omega_bar q - sqrt(1 - e^2) / q)``, the
analogous series (to k = 3) for theta, both evaluated exactly with truncated Taylor
arithmetic in E, and the signed second-order amplitudes ``a = 1.5 sigma q^-2 / psi'``,
``b = a q / psi'`` (derived from the frozen-coefficient energy integral).
Error estimate, per arc: (i) the first omitted term of both series at both ends,
(ii) ``4 |a b| r`` at both ends for what is neglected beyond second order, with ``r`` the
adiabatic ratio ``(6 e |sin E| + 1) / (q |psi'|) + 4 q |b|`` (the expansion is refused
where r > 0.2), and (iii) ``4 r |int q a b dE|`` for the drift.  Accepted when the omega
part is below ``tol max(1, |omega|)`` (on the incoming arc also ``tol / t(E_c)``, since an
omega error there becomes a theta error at pericentre that the passage amplifies) and the
theta part below ``tol`` on the incoming arc and ``0.1 tol max(1, |omega|)`` on the
outgoing one (whose theta error reaches theta' unamplified; relative to the ~2 pi |omega|
rad of phase of the orbit) (tol scaled by FAR_FRACTION).  E_c is the smallest accepted
candidate (binary search over ~48 candidates, geometric in q and uniform in E); the
estimate is re-checked with the actual state when the near-field integration reaches
E_c, and E_c moves outwards while it fails.  When no candidate passes
(|omega| < OMEGA_FAR_MIN, resonant spin near pericentre, tight tol) the orbit is
integrated with the Runge-Kutta method throughout.  ``method="rk"`` forces plain
Runge-Kutta.  Validation against scipy DOP853 (deviation variables, rtol = atol = 1e-13)
and against the plain RK is in tests/test_fast.py; measured errors at the default tol
are <= 4e-11 |omega| and <= 1e-7 rad (requirement 1e-9 |omega|, 1e-6 rad).

Status codes (per node / chain) are the ``STATUS_*`` constants below.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange
from scipy.integrate._ivp import dop853_coefficients as _dop

from .errors import IntegrationError, ParameterError, check_count, check_real

__all__ = [
    "STATUS_OK", "STATUS_MAX_STEPS", "STATUS_NONFINITE", "STATUS_STEP_UNDERFLOW",
    "STATUS_STOP_ABOVE", "STATUS_STOP_BELOW", "STATUS_MESSAGES",
    "map_nodes", "map_nodes_jacobian", "iterate", "warmup",
]

#: Node/chain integrated normally.
STATUS_OK = 0
#: More than ``max_steps`` Runge-Kutta steps in one orbit.
STATUS_MAX_STEPS = 1
#: A non-finite state (NaN/inf) appeared.
STATUS_NONFINITE = 2
#: The step size fell below 1e-14 |E| (tolerance unreachable).
STATUS_STEP_UNDERFLOW = 3
#: iterate(): the chain stopped because |omega| >= stop_above (not a failure).
STATUS_STOP_ABOVE = 4
#: iterate(): the chain stopped because |omega| <= stop_below (not a failure).
STATUS_STOP_BELOW = 5

STATUS_MESSAGES = {
    STATUS_OK: "ok",
    STATUS_MAX_STEPS: "too many Runge-Kutta steps in one orbit (max_steps)",
    STATUS_NONFINITE: "non-finite state",
    STATUS_STEP_UNDERFLOW: "step size underflow",
    STATUS_STOP_ABOVE: "stopped: |omega| reached stop_above",
    STATUS_STOP_BELOW: "stopped: |omega| reached stop_below",
}

#: Far field is tried only for |omega| >= this (units of n); below, plain RK is cheap.
OMEGA_FAR_MIN = 30.0
#: Far-field error estimates (per arc) are held to FAR_FRACTION * tol (theta) and
#: FAR_FRACTION * tol * max(1, |omega|) (omega); see the module docstring.
FAR_FRACTION = 1.0
#: Local Runge-Kutta error per step is held to RK_TOL_FACTOR * tol (global error of one
#: orbit grows over the steps; the omega error turns into theta error over the orbit).
RK_TOL_FACTOR = 0.03
#: Runge-Kutta runs over (most of) the whole orbit hold the omega error to
#: tol * min(max(1, |omega|), OMEGA_SCALE_CAP): an omega error made far from pericentre turns
#: into a theta error over the rest of the orbit and is amplified by the pericentre passage
#: (|J| up to 1e4 at e = 0.995), so a purely relative omega tolerance is not enough there.
#: The short near-field arcs of method="auto" use the plain max(1, |omega|) scale.
OMEGA_SCALE_CAP = 100.0
#: Default cap on Runge-Kutta steps per orbit.
DEFAULT_MAX_STEPS = 2_000_000

# ---------------------------------------------------------------- DOP853 tableau
_NS = 12
_A = np.ascontiguousarray(_dop.A[:_NS, :_NS], dtype=np.float64)
_B = np.ascontiguousarray(_dop.B, dtype=np.float64)
_C = np.ascontiguousarray(_dop.C[:_NS], dtype=np.float64)
_E3 = np.ascontiguousarray(_dop.E3, dtype=np.float64)
_E5 = np.ascontiguousarray(_dop.E5, dtype=np.float64)

# Series orders of the far-field transformation.
_KW = 5          # terms 0.._KW in the omega series
_KT = 3          # terms 0.._KT in the theta series
_ND = _KW + _KT + 3
_NCAND = 64      # candidate far-field boundaries (geometric in q)
_GLX, _GLW = np.polynomial.legendre.leggauss(8)
_GLX = np.ascontiguousarray(_GLX)
_GLW = np.ascontiguousarray(_GLW)

#: Share of tol granted to the theta error (and t(E_c) times the omega error) that the
#: incoming far-field arc hands to the pericentre passage.  0.1 was tried: 30 % more steps
#: and no gain at the worst-conditioned nodes (e = 0.995, |J| ~ 1e4), whose ~1e-7 rad error
#: is the double-precision floor of a ~10^4 rad spin phase amplified by |J|.
_INCOMING = 1.0
#: The outgoing arc's theta error reaches theta' unamplified: it is held to
#: _OUTGOING_THETA * tol * max(1, |omega|), i.e. relative to the ~2 pi |omega| rad of spin
#: phase of the orbit (the incoming arc and the Runge-Kutta keep theta to tol absolute).
_OUTGOING_THETA = 0.1
#: Largest relative size of the neglected terms at which the far-field expansion is used.
_R_MAX = 0.2

TWO_PI = 2.0 * math.pi
# pi split for exact shifts of theta by integer multiples of pi (Cody-Waite): k * _PI_HI is
# exact for |k| < 2^29, _PI_LO carries the rest of pi.
_PI_HI = float(np.float32(math.pi))
_PI_LO = math.pi - _PI_HI

_SAFETY = 0.9
_MIN_FACTOR = 0.2
_MAX_FACTOR = 10.0


# ---------------------------------------------------------------- right-hand side
# fastmath "afn" only lets LLVM fuse sin/cos of one argument into sincos (bit-identical
# results with glibc, checked; ~30 % cheaper right-hand side); no other fast-math flags.
_FM = {"afn"}


@njit(cache=True, inline="always", fastmath=_FM)
def _rhs(E, th, w, e, sig, sqe):
    cE = math.cos(E)
    sE = math.sin(E)
    q = 1.0 - e * cE
    iq = 1.0 / q
    cf = (cE - e) * iq
    sf = sqe * sE * iq
    c2f = cf * cf - sf * sf
    s2f = 2.0 * sf * cf
    s2t = math.sin(2.0 * th)
    c2t = math.cos(2.0 * th)
    s = s2t * c2f - c2t * s2f
    return w * q, -1.5 * sig * s * iq * iq


@njit(cache=True)
def _initial_step(E, w, e, sig):
    q = 1.0 - e * math.cos(E)
    rate = 2.0 * abs(w) * q + 1.5 * sig / (q * q) + 1.0 / q
    return 0.3 / rate


@njit(cache=True, fastmath=_FM)
def _rk(E0, E1, th, w, e, sig, sqe, tol, h, max_steps, steps, wcap):
    """DOP853 from E0 to E1 (> E0). Returns th, w, status, h_next, steps."""
    k_th = np.empty(_NS + 1)
    k_w = np.empty(_NS + 1)
    E = E0
    f_th, f_w = _rhs(E, th, w, e, sig, sqe)
    if h <= 0.0:
        h = _initial_step(E, w, e, sig)
    status = 0
    while E < E1:
        if steps >= max_steps:
            status = 1
            break
        hmin = 1e-14 * max(1.0, abs(E))
        if h < hmin:
            status = 3
            break
        last = False
        if E + h >= E1 - 1e-15 * max(1.0, abs(E1)):
            h = E1 - E
            last = True
        k_th[0] = f_th
        k_w[0] = f_w
        for s in range(1, _NS):
            dth = 0.0
            dw = 0.0
            for j in range(s):
                a = _A[s, j]
                dth += a * k_th[j]
                dw += a * k_w[j]
            k_th[s], k_w[s] = _rhs(E + _C[s] * h, th + h * dth, w + h * dw, e, sig, sqe)
        bth = 0.0
        bw = 0.0
        for j in range(_NS):
            bth += _B[j] * k_th[j]
            bw += _B[j] * k_w[j]
        th_new = th + h * bth
        w_new = w + h * bw
        E_new = E1 if last else E + h
        fn_th, fn_w = _rhs(E_new, th_new, w_new, e, sig, sqe)
        k_th[_NS] = fn_th
        k_w[_NS] = fn_w
        e5t = 0.0
        e5w = 0.0
        e3t = 0.0
        e3w = 0.0
        for j in range(_NS + 1):
            e5t += _E5[j] * k_th[j]
            e5w += _E5[j] * k_w[j]
            e3t += _E3[j] * k_th[j]
            e3w += _E3[j] * k_w[j]
        sc_t = tol
        sc_w = tol * min(wcap, max(1.0, max(abs(w), abs(w_new))))
        e5 = (e5t / sc_t) ** 2 + (e5w / sc_w) ** 2
        e3 = (e3t / sc_t) ** 2 + (e3w / sc_w) ** 2
        den = e5 + 0.01 * e3
        if den > 0.0:
            err = h * e5 / math.sqrt(den * 2.0)
        else:
            err = 0.0
        steps += 1
        if not (err == err) or not math.isfinite(th_new) or not math.isfinite(w_new):
            # non-finite: try a smaller step a few times
            h *= 0.25
            if not (math.isfinite(th) and math.isfinite(w)):
                status = 2
                break
            continue
        if err <= 1.0:
            if err == 0.0:
                fac = _MAX_FACTOR
            else:
                fac = min(_MAX_FACTOR, _SAFETY * err ** (-0.125))
            E = E_new
            th = th_new
            w = w_new
            f_th = fn_th
            f_w = fn_w
            if not last:
                h *= fac
        else:
            h *= max(_MIN_FACTOR, _SAFETY * err ** (-0.125))
    if status == 0 and not (math.isfinite(th) and math.isfinite(w)):
        status = 2
    return th, w, status, h, steps


# ---------------------------------------------------------------- Taylor jets
@njit(cache=True, inline="always")
def _mul(a, b, out, n):
    for k in range(n):
        s = 0.0 * a[0]
        for j in range(k + 1):
            s += a[j] * b[k - j]
        out[k] = s


@njit(cache=True)
def _recip(a, out, n):
    out[0] = 1.0 / a[0]
    for k in range(1, n):
        s = 0.0
        for j in range(1, k + 1):
            s += a[j] * out[k - j]
        out[k] = -s * out[0]


@njit(cache=True)
def _jet(E0, wbar, e, sig, sqe):
    """Far-field transformation coefficients at E0 for mean spin wbar.

    Returns (C_omega, C_theta, est_omega, est_theta, ab, r): complex amplitudes of the
    omega and theta corrections (multiply by exp(i psi), take Im), the first omitted
    series terms, the signed second-order amplitude ab (omega carries -ab/2 cos 2 psi,
    the mean phase drifts by -q ab per unit E) and the relative size r of what is
    neglected beyond second order.
    """
    n = _ND
    q = np.empty(n)
    c0 = math.cos(E0)
    s0 = math.sin(E0)
    fact = 1.0
    for k in range(n):
        if k > 0:
            fact *= k
        m = k % 4
        if m == 0:
            ck = c0
        elif m == 1:
            ck = -s0
        elif m == 2:
            ck = -c0
        else:
            ck = s0
        q[k] = -e * ck / fact
    q[0] += 1.0
    invq = np.empty(n)
    _recip(q, invq, n)
    g = np.empty(n)
    _mul(invq, invq, g, n)
    psip = np.empty(n)
    for k in range(n):
        psip[k] = 2.0 * wbar * q[k] - 2.0 * sqe * invq[k]
    ipp = np.empty(n)
    _recip(psip, ipp, n)
    # omega series
    u = g.copy()
    tmp = np.empty(n)
    Sw = np.zeros(n, dtype=np.complex128)
    ik = 1.0 + 0.0j
    for k in range(_KW + 1):
        for j in range(n):
            Sw[j] += ik * u[j]
        _mul(u, ipp, tmp, n)
        for j in range(n - 1):
            u[j] = (j + 1) * tmp[j + 1]
        u[n - 1] = 0.0
        ik *= 1.0j
    est_w = 1.5 * sig * abs(u[0] * ipp[0])
    # theta series: d(dtheta)/dE = q * domega  ->  H = -i q S_w / psi'
    qi = np.empty(n)
    _mul(q, ipp, qi, n)
    qic = np.empty(n, dtype=np.complex128)
    for j in range(n):
        qic[j] = qi[j]
    hj = np.empty(n, dtype=np.complex128)
    _mul(qic, Sw, hj, n)
    for j in range(n):
        hj[j] *= -1.0j
    ippc = np.empty(n, dtype=np.complex128)
    for j in range(n):
        ippc[j] = ipp[j]
    tmpc = np.empty(n, dtype=np.complex128)
    St = 0.0 + 0.0j
    ij = 1.0 + 0.0j
    for jj in range(_KT + 1):
        St += ij * hj[0]
        _mul(hj, ippc, tmpc, n)
        for j in range(n - 1):
            hj[j] = (j + 1) * tmpc[j + 1]
        hj[n - 1] = 0.0
        ij *= 1.0j
    est_t = 1.5 * sig * abs(hj[0] * ipp[0])
    pref = 1.5 * sig * 1.0j * ipp[0]
    Cw = pref * Sw[0]
    Ct = pref * St
    # second order: signed a b = (1.5 sigma q^-2)^2 q / psi'^3 and the relative size r of
    # the terms neglected beyond it (adiabatic ratio and the next order in the torque)
    a = 1.5 * sig * g[0] * ipp[0]
    b = a * q[0] * ipp[0]
    ab = a * b
    r = (6.0 * e * abs(math.sin(E0)) + 1.0) * abs(ipp[0]) / q[0] + 4.0 * q[0] * abs(b)
    return Cw, Ct, est_w, est_t, ab, r


@njit(cache=True, inline="always", fastmath=_FM)
def _expipsi(E, th, e, sqe):
    cE = math.cos(E)
    sE = math.sin(E)
    q = 1.0 - e * cE
    cf = (cE - e) / q
    sf = sqe * sE / q
    c2f = cf * cf - sf * sf
    s2f = 2.0 * sf * cf
    s2t = math.sin(2.0 * th)
    c2t = math.cos(2.0 * th)
    # exp(i(2 theta - 2 f)) = (c2t + i s2t)(c2f - i s2f)
    return complex(c2t * c2f + s2t * s2f, s2t * c2f - c2t * s2f)


@njit(cache=True)
def _secular(Ec, wbar, e, sig, sqe):
    """Second-order phase drift over the far-field arc [Ec, pi] (8-point Gauss).

    Averaging the exact equations over the fast phase gives, beyond uniform rotation,
    d(theta_bar)/dE = q (omega_bar - a b) with the signed leading amplitudes
    a = 1.5 sigma q^-2 / psi' and b = a q / psi'.  Returns int_{Ec}^{pi} q a b dE.
    """
    half = 0.5 * (math.pi - Ec)
    mid = 0.5 * (math.pi + Ec)
    s = 0.0
    for i in range(_GLX.shape[0]):
        E = mid + half * _GLX[i]
        q = 1.0 - e * math.cos(E)
        pp = 2.0 * (wbar * q - sqe / q)
        a = 1.5 * sig / (q * q * pp)
        s += _GLW[i] * q * a * a * q / pp
    return s * half


@njit(cache=True)
def _far_ok(Ec, wbar, e, sig, sqe, tol, est_ap_w, est_ap_t, e2_ap, incoming):
    """Is the far-field arc [Ec, pi] acceptable for spin wbar? Uses the jet at Ec."""
    qc = 1.0 - e * math.cos(Ec)
    if wbar > 0.0 and wbar * qc * qc < 4.0 * sqe:
        return False
    Cw, Ct, ew, et, ab, r = _jet(Ec, wbar, e, sig, sqe)
    return _est_ok(Ec, wbar, e, sig, sqe, tol, ew + est_ap_w, et + est_ap_t,
                   4.0 * abs(ab) * r + e2_ap, r, incoming)


@njit(cache=True)
def _est_ok(Ec, wbar, e, sig, sqe, tol, ibp_w, ibp_t, e2, r, incoming):
    """Far-field error estimate test: omega to tol max(1,|omega|); theta to tol on the
    incoming arc, to _OUTGOING_THETA tol max(1,|omega|) on the outgoing arc.

    ibp_w, ibp_t: first omitted series terms (both ends); e2: size of the neglected
    second-order omega terms (both ends); r: relative size of what is neglected beyond the
    second-order phase drift.  On the incoming arc an omega error d turns into a theta
    error d t(Ec) at pericentre, where the passage amplifies it (|J| up to 1e4 at
    e = 0.995): there theta, and omega times t(Ec), are held to _INCOMING * tol.
    """
    if r > _R_MAX:
        return False
    limw = tol * max(1.0, abs(wbar))
    limt = _OUTGOING_THETA * tol * max(1.0, abs(wbar))
    if incoming:
        tc = Ec - e * math.sin(Ec)
        limw = min(limw, _INCOMING * tol / max(tc, 1e-12))
        limt = _INCOMING * tol
    if ibp_w + e2 > limw:
        return False
    return ibp_t + 4.0 * r * abs(_secular(Ec, wbar, e, sig, sqe)) <= limt


@njit(cache=True)
def _choose(cand, wbar, e, sig, sqe, tol, est_ap_w, est_ap_t, e2_ap, lo, incoming):
    """Smallest candidate index >= lo that passes (binary search), or -1."""
    nc = cand.shape[0]
    if lo >= nc:
        return -1
    if not _far_ok(cand[nc - 1], wbar, e, sig, sqe, tol, est_ap_w, est_ap_t, e2_ap,
                   incoming):
        return -1
    left = lo
    right = nc - 1          # passes
    while left < right:
        mid = (left + right) // 2
        if _far_ok(cand[mid], wbar, e, sig, sqe, tol, est_ap_w, est_ap_t, e2_ap,
                   incoming):
            right = mid
        else:
            left = mid + 1
    return right


@njit(cache=True)
def _to_mean(E, th, w, e, sig, sqe, tol):
    """(theta, omega) at E -> (theta_bar, omega_bar, est_w, est_t, a, b)."""
    z = _expipsi(E, th, e, sqe)
    wb = w
    Cw = 0.0j
    Ct = 0.0j
    ew = 0.0
    et = 0.0
    a = 0.0
    b = 0.0
    for it in range(8):
        Cw, Ct, ew, et, a, b = _jet(E, wb, e, sig, sqe)
        wn = w - (Cw * z).imag + 0.5 * a * (z * z).real
        d = abs(wn - wb)
        wb = wn
        if d <= 1e-3 * tol * max(1.0, abs(w)):
            break
    Cw, Ct, ew, et, a, b = _jet(E, wb, e, sig, sqe)
    wb = w - (Cw * z).imag + 0.5 * a * (z * z).real
    tb = th - (Ct * z).imag
    return tb, wb, ew, et, a, b


@njit(cache=True)
def _from_mean(E, tb, wb, e, sig, sqe, tol):
    """(theta_bar, omega_bar) at E -> (theta, omega, est_w, est_t, a, b)."""
    Cw, Ct, ew, et, a, b = _jet(E, wb, e, sig, sqe)
    th = tb
    for it in range(20):
        z = _expipsi(E, th, e, sqe)
        tn = tb + (Ct * z).imag
        d = abs(tn - th)
        th = tn
        if d <= 1e-6 * tol:
            break
    z = _expipsi(E, th, e, sqe)
    w = wb + (Cw * z).imag - 0.5 * a * (z * z).real
    return th, w, ew, et, a, b


@njit(cache=True, inline="always")
def _shift(th):
    """theta - k pi (k = round(theta / pi)), nearly exact: the ODE is pi-periodic in theta,
    and integrating the small remainder keeps the rounding of theta's updates at the level
    of ulp(pi) instead of ulp(2 pi omega)."""
    k = math.floor(th / math.pi + 0.5)
    return (th - k * _PI_HI) - k * _PI_LO, k


@njit(cache=True, inline="always")
def _unshift(th, k):
    return (th + k * _PI_LO) + k * _PI_HI


@njit(cache=True)
def _candidates(e):
    """Candidate far-field boundaries E_c, increasing: geometric in q (resolves the
    pericentre region of very eccentric orbits) merged with a uniform grid in E."""
    qlo = 2.0 * (1.0 - e)
    qhi = 1.0 + 0.7 * e
    ng = _NCAND if qlo < qhi else 0
    nu = 16
    out = np.empty(ng + nu)
    for j in range(ng):
        qj = qlo * (qhi / qlo) ** (j / (_NCAND - 1.0))
        x = (1.0 - qj) / e
        x = min(1.0, max(-1.0, x))
        out[j] = math.acos(x)
    for j in range(nu):
        out[ng + j] = 0.15 + (2.6 - 0.15) * j / (nu - 1.0)
    return np.sort(out)


@njit(cache=True)
def _map_one(th, w, e, sig, tol_rk, tol, far, cand, max_steps):
    """One aphelion-to-aphelion orbit. Returns th, w, status, steps, far_used."""
    sqe = math.sqrt(1.0 - e * e)
    if not (math.isfinite(th) and math.isfinite(w)):
        return th, w, 2, 0, 0
    steps = 0
    pi = math.pi
    th, k0 = _shift(th)
    if far and abs(w) >= OMEGA_FAR_MIN:
        nc = cand.shape[0]
        # ---- incoming arc: aphelion -> -E_c
        tb, wb, ewa, eta, aba, ra = _to_mean(-pi, th, w, e, sig, sqe, tol)
        e2a = 4.0 * abs(aba) * ra
        j1 = _choose(cand, wb, e, sig, sqe, tol, ewa, eta, e2a, 0, True)
        if j1 >= 0:
            # propagate mean motion and transform back at -E_c (with checked estimate)
            th1 = th
            w1 = w
            ok = False
            while j1 < nc:
                Ec = cand[j1]
                tbc = (tb + wb * ((-Ec + e * math.sin(Ec)) + pi)
                       - _secular(Ec, wb, e, sig, sqe))
                th1, w1, ew, et, ab, r = _from_mean(-Ec, tbc, wb, e, sig, sqe, tol)
                if _est_ok(Ec, wb, e, sig, sqe, tol, ew + ewa, et + eta,
                           4.0 * abs(ab) * r + e2a, r, True):
                    ok = True
                    break
                j1 += 1
            if ok:
                Ec1 = cand[j1]
                th1, k1 = _shift(th1)
                k0 += k1
                th1, w1, st, h, steps = _rk(-Ec1, 0.0, th1, w1, e, sig, sqe, tol_rk, -1.0,
                                            max_steps, steps, math.inf)
                if st != 0:
                    return _unshift(th1, k0), w1, st, steps, 1
                # ---- outgoing arc: choose E_c2 with the pericentre spin
                j2 = -1
                if abs(w1) >= OMEGA_FAR_MIN:
                    j2 = _choose(cand, w1, e, sig, sqe, tol, ewa, eta, e2a, 0, False)
                Eprev = 0.0
                while j2 >= 0:
                    Ec2 = cand[j2]
                    th1, w1, st, h, steps = _rk(Eprev, Ec2, th1, w1, e, sig, sqe, tol_rk, h,
                                                max_steps, steps, math.inf)
                    if st != 0:
                        return _unshift(th1, k0), w1, st, steps, 1
                    Eprev = Ec2
                    qc = 1.0 - e * math.cos(Ec2)
                    if abs(w1) >= OMEGA_FAR_MIN and (w1 < 0.0 or w1 * qc * qc >= 4.0 * sqe):
                        tb2, wb2, ew, et, ab, r = _to_mean(Ec2, th1, w1, e, sig, sqe, tol)
                        # end-point (aphelion) terms for the outgoing spin
                        Cw, Ct, ew3, et3, ab3, r3 = _jet(pi, wb2, e, sig, sqe)
                        if _est_ok(Ec2, wb2, e, sig, sqe, tol, ew + ew3, et + et3,
                                   4.0 * (abs(ab) * r + abs(ab3) * r3), r, False):
                            tbp = (tb2 + wb2 * (pi - (Ec2 - e * math.sin(Ec2)))
                                   - _secular(Ec2, wb2, e, sig, sqe))
                            th2, w2, ew, et, ab, r = _from_mean(pi, tbp, wb2, e, sig, sqe,
                                                                tol)
                            th2 = _unshift(th2, k0)
                            if not (math.isfinite(th2) and math.isfinite(w2)):
                                return th2, w2, 2, steps, 1
                            return th2, w2, 0, steps, 1
                    j2 += 1
                    if j2 >= nc:
                        break
                th1, w1, st, h, steps = _rk(Eprev, pi, th1, w1, e, sig, sqe, tol_rk, h,
                                            max_steps, steps, OMEGA_SCALE_CAP)
                return _unshift(th1, k0), w1, st, steps, 1
    th1, w1, st, h, steps = _rk(-pi, pi, th, w, e, sig, sqe, tol_rk, -1.0, max_steps, steps,
                                OMEGA_SCALE_CAP)
    return _unshift(th1, k0), w1, st, steps, 0


# ---------------------------------------------------------------- batch kernels
@njit(cache=True)
def _map_nodes_kernel(theta, omega, e, sig, tol_rk, tol, far, max_steps):
    n = theta.shape[0]
    th_out = np.empty(n)
    w_out = np.empty(n)
    status = np.zeros(n, dtype=np.int64)
    steps = np.zeros(n, dtype=np.int64)
    cand = _candidates(e)
    for i in range(n):
        a, b, st, ns, fu = _map_one(theta[i], omega[i], e, sig, tol_rk, tol, far, cand, max_steps)
        th_out[i] = a
        w_out[i] = b
        status[i] = st
        steps[i] = ns
    return th_out, w_out, status, steps


@njit(cache=True, parallel=True)
def _map_nodes_kernel_par(theta, omega, e, sig, tol_rk, tol, far, max_steps):
    n = theta.shape[0]
    th_out = np.empty(n)
    w_out = np.empty(n)
    status = np.zeros(n, dtype=np.int64)
    steps = np.zeros(n, dtype=np.int64)
    cand = _candidates(e)
    for i in prange(n):
        a, b, st, ns, fu = _map_one(theta[i], omega[i], e, sig, tol_rk, tol, far, cand, max_steps)
        th_out[i] = a
        w_out[i] = b
        status[i] = st
        steps[i] = ns
    return th_out, w_out, status, steps


@njit(cache=True, inline="always")
def _wrap(th):
    """theta reduced to [0, 2 pi) and the number of whole turns removed."""
    turns = math.floor(th / TWO_PI)
    return th - TWO_PI * turns, turns


@njit(cache=True)
def _iterate_kernel(th, w, e, sig, tol_rk, tol, far, n_orbits, record_every, stop_above,
                    stop_below, max_steps, wrap):
    nrec = n_orbits // record_every + 2
    th_h = np.empty(nrec)
    w_h = np.empty(nrec)
    turns_h = np.zeros(nrec)
    orb = np.empty(nrec, dtype=np.int64)
    th_h[0] = th
    w_h[0] = w
    orb[0] = 0
    cand = _candidates(e)
    k = 1
    status = 0
    done = 0
    turns = 0.0
    for i in range(1, n_orbits + 1):
        th, w, st, ns, fu = _map_one(th, w, e, sig, tol_rk, tol, far, cand, max_steps)
        if wrap and st == 0:
            th, dk = _wrap(th)
            turns += dk
        done = i
        if st != 0:
            status = st
        elif abs(w) >= stop_above:
            status = 4
        elif abs(w) <= stop_below:
            status = 5
        if status != 0 or i % record_every == 0:
            th_h[k] = th
            w_h[k] = w
            turns_h[k] = turns
            orb[k] = i
            k += 1
        if status != 0:
            break
    return th_h[:k], w_h[:k], orb[:k], turns_h[:k], status, done


# ---------------------------------------------------------------- variational RK
@njit(cache=True, fastmath=_FM)
def _rhs_var(E, y, e, sig, sqe, out):
    cE = math.cos(E)
    sE = math.sin(E)
    q = 1.0 - e * cE
    cf = (cE - e) / q
    sf = sqe * sE / q
    c2f = cf * cf - sf * sf
    s2f = 2.0 * sf * cf
    s2t = math.sin(2.0 * y[0])
    c2t = math.cos(2.0 * y[0])
    s = s2t * c2f - c2t * s2f
    c = c2t * c2f + s2t * s2f
    k = -1.5 * sig / (q * q)
    out[0] = y[1] * q
    out[1] = k * s
    dk = 2.0 * k * c          # d(domega/dE)/dtheta
    # J = [[y2, y3], [y4, y5]];  J' = [[0, q], [dk, 0]] J
    out[2] = q * y[4]
    out[3] = q * y[5]
    out[4] = dk * y[2]
    out[5] = dk * y[3]


@njit(cache=True, fastmath=_FM)
def _rk_var(th, w, e, sig, tol, max_steps):
    sqe = math.sqrt(1.0 - e * e)
    E = -math.pi
    E1 = math.pi
    y = np.array([th, w, 1.0, 0.0, 0.0, 1.0])
    K = np.empty((_NS + 1, 6))
    yt = np.empty(6)
    yn = np.empty(6)
    f = np.empty(6)
    _rhs_var(E, y, e, sig, sqe, f)
    h = _initial_step(E, w, e, sig)
    steps = 0
    status = 0
    while E < E1:
        if steps >= max_steps:
            status = 1
            break
        if h < 1e-14 * max(1.0, abs(E)):
            status = 3
            break
        last = False
        if E + h >= E1 - 1e-15 * E1:
            h = E1 - E
            last = True
        for i in range(6):
            K[0, i] = f[i]
        for s in range(1, _NS):
            for i in range(6):
                acc = 0.0
                for j in range(s):
                    acc += _A[s, j] * K[j, i]
                yt[i] = y[i] + h * acc
            _rhs_var(E + _C[s] * h, yt, e, sig, sqe, K[s])
        for i in range(6):
            acc = 0.0
            for j in range(_NS):
                acc += _B[j] * K[j, i]
            yn[i] = y[i] + h * acc
        E_new = E1 if last else E + h
        _rhs_var(E_new, yn, e, sig, sqe, K[_NS])
        e5 = 0.0
        e3 = 0.0
        for i in range(6):
            a5 = 0.0
            a3 = 0.0
            for j in range(_NS + 1):
                a5 += _E5[j] * K[j, i]
                a3 += _E3[j] * K[j, i]
            if i == 1:
                sc = tol * min(OMEGA_SCALE_CAP, max(1.0, max(abs(y[1]), abs(yn[1]))))
            elif i == 0:
                sc = tol
            else:
                sc = tol * max(1.0, max(abs(y[i]), abs(yn[i])))
            e5 += (a5 / sc) ** 2
            e3 += (a3 / sc) ** 2
        den = e5 + 0.01 * e3
        err = h * e5 / math.sqrt(den * 6.0) if den > 0.0 else 0.0
        steps += 1
        if not (err == err):
            status = 2
            break
        if err <= 1.0:
            fac = _MAX_FACTOR if err == 0.0 else min(_MAX_FACTOR, _SAFETY * err ** (-0.125))
            E = E_new
            for i in range(6):
                y[i] = yn[i]
                f[i] = K[_NS, i]
            if not last:
                h *= fac
        else:
            h *= max(_MIN_FACTOR, _SAFETY * err ** (-0.125))
    return y, status


@njit(cache=True)
def _jac_kernel(theta, omega, e, sig, tol, max_steps):
    n = theta.shape[0]
    th_out = np.empty(n)
    w_out = np.empty(n)
    jac = np.empty((n, 2, 2))
    status = np.zeros(n, dtype=np.int64)
    for i in range(n):
        y, st = _rk_var(theta[i], omega[i], e, sig, tol, max_steps)
        th_out[i] = y[0]
        w_out[i] = y[1]
        jac[i, 0, 0] = y[2]
        jac[i, 0, 1] = y[3]
        jac[i, 1, 0] = y[4]
        jac[i, 1, 1] = y[5]
        status[i] = st
    return th_out, w_out, jac, status


# ---------------------------------------------------------------- Python wrappers
_METHODS = ("auto", "rk")


def _check_common(e, sigma, tol, method):
    e = check_real("e", e, lo=0.0, hi=1.0)
    sigma = check_real("sigma", sigma, lo=0.0, hi=1.0)
    tol = check_real("tol", tol, lo=0.0, hi=1e-3, hi_open=False)
    if method not in _METHODS:
        raise ParameterError(f"method={method!r} is not known; accepted: one of {_METHODS}")
    return e, sigma, tol, method == "auto"


def _as_nodes(theta, omega):
    th = np.atleast_1d(np.asarray(theta, dtype=np.float64))
    w = np.atleast_1d(np.asarray(omega, dtype=np.float64))
    if th.ndim != 1 or w.ndim != 1:
        raise ParameterError(f"theta/omega of shapes {th.shape}, {w.shape}; accepted: "
                             "scalars or 1-D arrays")
    if th.shape != w.shape:
        if th.size == 1:
            th = np.full(w.shape, th[0])
        elif w.size == 1:
            w = np.full(th.shape, w[0])
        else:
            raise ParameterError(f"theta has {th.size} nodes and omega {w.size}; accepted: "
                                 "equal lengths (or one of them a scalar)")
    for name, arr in (("theta", th), ("omega", w)):
        bad = ~np.isfinite(arr)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ParameterError(f"{name}[{i}]={float(arr[i])!r} is not finite; accepted: "
                                 "finite numbers")
    return np.ascontiguousarray(th), np.ascontiguousarray(w)


def _raise_failed(status, theta, omega, what="node"):
    bad = np.flatnonzero((status != STATUS_OK) & (status != STATUS_STOP_ABOVE)
                         & (status != STATUS_STOP_BELOW))
    if bad.size:
        i = int(bad[0])
        code = int(status[i])
        raise IntegrationError(
            f"{bad.size} {what}(s) failed; first: {what} {i} (theta={theta[i]!r}, "
            f"omega={omega[i]!r}): status {code} ({STATUS_MESSAGES.get(code, '?')})")


def map_nodes(theta, omega, e, sigma, tol=1e-10, *, method="auto", raise_on_fail=True,
              parallel=False, max_steps=DEFAULT_MAX_STEPS, return_steps=False):
    """One aphelion-to-aphelion orbit for many independent nodes.

    Parameters
    ----------
    theta, omega : float or 1-D array_like
        Aphelion states (theta in rad from the pericentre direction, omega in units of n).
    e, sigma : float
        Eccentricity in (0, 1) and triaxiality (B - A)/C in (0, 1).
    tol : float
        The one accuracy parameter, in (0, 1e-3]: Runge-Kutta local error per step below
        ``RK_TOL_FACTOR tol`` in theta and ``RK_TOL_FACTOR tol max(1, |omega|)`` in omega;
        far-field estimate below ``tol`` in omega / max(1, |omega|) per arc and in theta on
        the incoming arc (0.1 tol max(1, |omega|) on the outgoing arc).  At the default 1e-10 the measured one-orbit errors are <= 4e-11 |omega| and
        <= 1e-7 rad for e <= 0.995, |omega| <= 12000 n.
    method : {"auto", "rk"}
        "auto": near-field RK + far-field averaging transformation (fast);
        "rk": plain adaptive DOP853 over the whole orbit (omega error scale capped at
        OMEGA_SCALE_CAP; slower, and at e >= 0.99, |omega| > 1000 n less accurate than
        "auto" because its many steps accumulate error).
    raise_on_fail : bool
        If True (default) raise `IntegrationError` naming the first failed node;
        otherwise return the status array.
    parallel : bool
        Spread nodes over numba threads.
    max_steps : int
        Runge-Kutta steps allowed per orbit.

    Returns
    -------
    theta_out, omega_out : numpy.ndarray
        theta unwrapped (theta_out ~ theta + 2 pi omega) and omega after one orbit.
    status : numpy.ndarray of int
        ``STATUS_OK`` (0) or a failure code (see ``STATUS_MESSAGES``).
    steps : numpy.ndarray of int
        Only with ``return_steps=True``: Runge-Kutta steps per node.
    """
    e, sigma, tol, far = _check_common(e, sigma, tol, method)
    max_steps = check_count("max_steps", max_steps, minimum=1)
    th, w = _as_nodes(theta, omega)
    kern = _map_nodes_kernel_par if parallel else _map_nodes_kernel
    th1, w1, status, steps = kern(th, w, e, sigma, tol * RK_TOL_FACTOR, tol * FAR_FRACTION,
                                  far, max_steps)
    if raise_on_fail:
        _raise_failed(status, th, w)
    if return_steps:
        return th1, w1, status, steps
    return th1, w1, status


def map_nodes_jacobian(theta, omega, e, sigma, tol=1e-10, *, raise_on_fail=True,
                       max_steps=DEFAULT_MAX_STEPS):
    """One orbit plus its 2x2 Jacobian d(theta', omega')/d(theta, omega).

    Integrates the variational equations alongside the state with plain DOP853 over the
    whole orbit (variational components in the error norm, scaled by max(1, |J_ij|)).

    Returns
    -------
    theta_out, omega_out : numpy.ndarray, shape (n,)
    jac : numpy.ndarray, shape (n, 2, 2)
        ``jac[i] = [[dtheta'/dtheta, dtheta'/domega], [domega'/dtheta, domega'/domega]]``.
    status : numpy.ndarray of int
    """
    e, sigma, tol, _ = _check_common(e, sigma, tol, "rk")
    max_steps = check_count("max_steps", max_steps, minimum=1)
    th, w = _as_nodes(theta, omega)
    th1, w1, jac, status = _jac_kernel(th, w, e, sigma, tol * RK_TOL_FACTOR, max_steps)
    if raise_on_fail:
        _raise_failed(status, th, w)
    return th1, w1, jac, status


def iterate(theta0, omega0, e, sigma, n_orbits, tol=1e-10, record_every=1, *,
            stop_above=None, stop_below=None, wrap=True, method="auto", raise_on_fail=True,
            max_steps=DEFAULT_MAX_STEPS, full_output=False):
    """Iterate the aphelion map along one trajectory inside compiled code.

    Parameters
    ----------
    theta0, omega0 : float
        Start state at aphelion.
    n_orbits : int
        Number of orbits (>= 1).
    record_every : int
        Record every k-th aphelion state; record 0 is the start state.
    stop_above, stop_below : float, optional
        Stop the chain after the first orbit whose end state has ``|omega| >= stop_above``
        (e.g. fission) or ``|omega| <= stop_below``; that state is always recorded
        (as the last record) and status is ``STATUS_STOP_ABOVE`` / ``STATUS_STOP_BELOW``.
    wrap : bool
        If True (default) theta is reduced to [0, 2 pi) after every orbit, exactly as
        ``th - 2 pi floor(th / 2 pi)`` (the map is 2 pi-periodic in theta), so that long
        chains keep full precision in sin 2 theta; ``info["turns"]`` counts the removed
        turns (unwrapped angle = theta + 2 pi turns).  With False theta is left unwrapped
        (it grows by ~2 pi omega per orbit and loses precision over long chains).

    Returns
    -------
    theta_hist, omega_hist : numpy.ndarray
        Recorded states (theta in [0, 2 pi) with ``wrap=True``, else unwrapped).
    status : int
        ``STATUS_OK``, a stop code, or (with ``raise_on_fail=False``) a failure code.
    info : dict
        Only with ``full_output=True``: ``orbit`` (orbit number of each record),
        ``turns`` (whole turns removed by ``wrap`` up to each record), ``orbits_done`` and
        ``stopped`` (None, "above" or "below").
    """
    e, sigma, tol, far = _check_common(e, sigma, tol, method)
    th0 = check_real("theta0", theta0)
    w0 = check_real("omega0", omega0)
    n_orbits = check_count("n_orbits", n_orbits, minimum=1)
    record_every = check_count("record_every", record_every, minimum=1)
    max_steps = check_count("max_steps", max_steps, minimum=1)
    sa = math.inf if stop_above is None else check_real("stop_above", stop_above, lo=0.0)
    sb = -1.0 if stop_below is None else check_real("stop_below", stop_below, lo=0.0,
                                                     lo_open=False)
    if sb >= sa:
        raise ParameterError(f"stop_below={stop_below!r} is not below stop_above="
                             f"{stop_above!r}; accepted: stop_below < stop_above")
    th_h, w_h, orb, turns, status, done = _iterate_kernel(
        th0, w0, e, sigma, tol * RK_TOL_FACTOR, tol * FAR_FRACTION, far, n_orbits,
        record_every, sa, sb, max_steps, bool(wrap))
    status = int(status)
    if raise_on_fail and status not in (STATUS_OK, STATUS_STOP_ABOVE, STATUS_STOP_BELOW):
        raise IntegrationError(
            f"iterate failed at orbit {int(done)} (start of that orbit: the state recorded "
            f"last before it; theta0={th0!r}, omega0={w0!r}): status {status} "
            f"({STATUS_MESSAGES.get(status, '?')})")
    if full_output:
        stopped = {STATUS_STOP_ABOVE: "above", STATUS_STOP_BELOW: "below"}.get(status)
        return th_h, w_h, status, {"orbit": orb, "orbits_done": int(done), "stopped": stopped,
                                   "turns": turns}
    return th_h, w_h, status


def warmup():
    """Compile (or load from cache) the serial kernels."""
    map_nodes([0.1], [100.0], 0.9684, 0.2)
    iterate(0.1, 100.0, 0.9684, 0.2, 1)
