"""Taylor near field in SIMD lanes: several orbits advanced together, one step at a time.

The recurrences and the step-size rule are those of `spinmodel.engine.taylor.taylor_arc`
(see its module docstring); here every array carries a last axis of ``LANES`` independent
orbits, so that each multiply-add of the recurrences is one vector instruction over the
lanes (AVX2: four doubles).  Each lane has its own E, step size, end point and state; a
lane whose arc ends waits (its arithmetic continues on a copy of its last state, and is
discarded) until the caller gives it new work, so that lanes never exchange data and a
lane's result does not depend on what the other lanes hold.

The caller (spinmodel/engine/api.py, ``_run_lanes``) keeps every lane busy: whenever a
lane's arc ends it runs that lane's scalar far-field logic and gives the lane its next
arc, of the same orbit, of the chain's next orbit, or of the next node.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numba import types as nbt
from numba.core import config as nbconfig

from .dop853 import OMEGA_SCALE_CAP
from .farfield import OMEGA_FAR_MIN, _candidates, _choose, far_in, far_out
from .status import (
    STATUS_MAX_STEPS,
    STATUS_NONFINITE,
    STATUS_OK,
    STATUS_STEP_UNDERFLOW,
    STATUS_STOP_ABOVE,
    STATUS_STOP_BELOW,
)
from .taylor import order_for, shift, unshift

TWO_PI = 2.0 * math.pi

#: LLVM fast-math flags of the lane recurrences: contraction to FMA only.  Without
#: "reassoc" the loop vectoriser cannot turn each lane's convolution into a horizontal
#: reduction over the (short) series, so that the SLP vectoriser packs the four lanes'
#: accumulators into one register instead; each lane's sums keep their order.
_FML = {"contract", "afn"}

#: Orbits advanced together (four doubles fill one AVX2 register).
LANES = 4


@njit(cache=True)
def lanes_buffer(n):
    """Work space of `lanes_arcs` for series order n."""
    return np.empty((11, LANES * (n + 1)))


@njit(cache=True)
def inverse_factorials(m):
    """1/k! for k < m."""
    out = np.empty(m)
    f = 1.0
    for k in range(m):
        out[k] = f
        f /= k + 1
    return out


def _lanes_arcs(
    E, E1, th, w, ksh, wcap, active, status, steps, e, sig, sqe, tol, n, max_steps, ifac, buf
):
    """Step every active lane until at least one of them ends its arc (E reaches E1, or a
    failure); return the number of lanes that ended.

    Per lane (arrays of length LANES): E, th (reduced modulo pi; the removed multiples of
    pi are added to ksh), w and steps are updated in place; status is set and active
    cleared for the lanes that end.  wcap caps the omega error scale (as in taylor_arc).
    ifac: 1/k! for k <= n (`inverse_factorials`); buf: work space of shape
    (11, 4 (n + 1)) (`lanes_buffer`; n >= 5).  Series coefficient k of lane l sits at index
    4 k + l; the partners of each convolution are stored reversed (index 4 (n - k) + l),
    so that every convolution is a sum over increasing indices of four independent
    accumulators, which LLVM turns into vector instructions over the lanes.
    """
    L = LANES
    m = n + 1
    sr = buf[0]
    qr = buf[1]
    u = buf[2]
    lrr = buf[3]
    lir = buf[4]
    yr = buf[5]
    yi = buf[6]
    tt = buf[7]
    ww = buf[8]
    tmp = buf[9]
    inv_n = 1.0 / n
    inv_n1 = 1.0 / (n - 1)
    sc = buf[10]  # per-lane scratch (no allocation per call)
    cE = sc[0:L]
    sE = sc[L : 2 * L]
    cos2 = sc[2 * L : 3 * L]
    sin2 = sc[3 * L : 4 * L]
    h = sc[4 * L : 5 * L]
    hr = sc[5 * L : 6 * L]
    ended = 0
    while ended == 0:
        for lane in range(L):
            cE[lane] = math.cos(E[lane])
            sE[lane] = math.sin(E[lane])
            cos2[lane] = math.cos(2.0 * th[lane])
            sin2[lane] = math.sin(2.0 * th[lane])
        for k in range(m):
            r4 = k & 3
            fk = ifac[k]
            rk = 4 * (m - 1 - k)
            for lane in range(L):
                if r4 == 0:
                    ck = cE[lane]
                    sk = sE[lane]
                elif r4 == 1:
                    ck = -sE[lane]
                    sk = cE[lane]
                elif r4 == 2:
                    ck = -cE[lane]
                    sk = -sE[lane]
                else:
                    ck = sE[lane]
                    sk = -cE[lane]
                sr[rk + lane] = sk * fk
                qr[rk + lane] = -e * ck * fk
        r0 = 4 * (m - 1)
        for lane in range(L):
            q0 = 1.0 - e * cE[lane]
            qr[r0 + lane] = q0
            u[lane] = 1.0 / q0
        # u = 1/q (u_k = -u_0 sum_(i<k) u_i q_(k-i)) and s u, gather form over the lanes
        for lane in range(L):
            lrr[r0 + lane] = -2.0 * e * sr[r0 + lane] * u[lane]
        for k in range(1, m):
            o = 4 * (m - 1 - k)
            ua0 = 0.0
            ua1 = 0.0
            ua2 = 0.0
            ua3 = 0.0
            sa0 = 0.0
            sa1 = 0.0
            sa2 = 0.0
            sa3 = 0.0
            for j in range(0, k):
                b4 = 4 * j
                ua0 += u[b4 + 0] * qr[o + b4 + 0]
                sa0 += u[b4 + 0] * sr[o + b4 + 0]
                ua1 += u[b4 + 1] * qr[o + b4 + 1]
                sa1 += u[b4 + 1] * sr[o + b4 + 1]
                ua2 += u[b4 + 2] * qr[o + b4 + 2]
                sa2 += u[b4 + 2] * sr[o + b4 + 2]
                ua3 += u[b4 + 3] * qr[o + b4 + 3]
                sa3 += u[b4 + 3] * sr[o + b4 + 3]
            uk0 = -u[0] * ua0
            uk1 = -u[1] * ua1
            uk2 = -u[2] * ua2
            uk3 = -u[3] * ua3
            u[4 * k + 0] = uk0
            u[4 * k + 1] = uk1
            u[4 * k + 2] = uk2
            u[4 * k + 3] = uk3
            lrr[o + 0] = -2.0 * e * (sa0 + uk0 * sr[r0 + 0])
            lrr[o + 1] = -2.0 * e * (sa1 + uk1 * sr[r0 + 1])
            lrr[o + 2] = -2.0 * e * (sa2 + uk2 * sr[r0 + 2])
            lrr[o + 3] = -2.0 * e * (sa3 + uk3 * sr[r0 + 3])
        for lane in range(L):
            u0 = u[lane]
            cf = (cE[lane] - e) * u0
            sf = sqe * sE[lane] * u0
            u2 = u0 * u0
            gr = (cf * cf - sf * sf) * u2
            gi = -2.0 * sf * cf * u2
            yr[lane] = cos2[lane] * gr - sin2[lane] * gi
            yi[lane] = cos2[lane] * gi + sin2[lane] * gr
            tt[lane] = th[lane]
            ww[lane] = w[lane]
        for k in range(n):
            r = 1.0 / (k + 1)
            o = 4 * (m - 1 - k)
            k4 = 4 * k
            k5 = k4 + 4
            pa0 = 0.0
            pa1 = 0.0
            pa2 = 0.0
            pa3 = 0.0
            for j in range(0, k + 1):
                b4 = 4 * j
                pa0 += ww[b4 + 0] * qr[o + b4 + 0]
                pa1 += ww[b4 + 1] * qr[o + b4 + 1]
                pa2 += ww[b4 + 2] * qr[o + b4 + 2]
                pa3 += ww[b4 + 3] * qr[o + b4 + 3]
            tt[k5 + 0] = pa0 * r
            tt[k5 + 1] = pa1 * r
            tt[k5 + 2] = pa2 * r
            tt[k5 + 3] = pa3 * r
            ww[k5 + 0] = -1.5 * sig * yi[k4 + 0] * r
            ww[k5 + 1] = -1.5 * sig * yi[k4 + 1] * r
            ww[k5 + 2] = -1.5 * sig * yi[k4 + 2] * r
            ww[k5 + 3] = -1.5 * sig * yi[k4 + 3] * r
            lir[o + 0] = 2.0 * pa0 - 2.0 * sqe * u[k4 + 0]
            lir[o + 1] = 2.0 * pa1 - 2.0 * sqe * u[k4 + 1]
            lir[o + 2] = 2.0 * pa2 - 2.0 * sqe * u[k4 + 2]
            lir[o + 3] = 2.0 * pa3 - 2.0 * sqe * u[k4 + 3]
            ya0 = 0.0
            ya1 = 0.0
            ya2 = 0.0
            ya3 = 0.0
            yb0 = 0.0
            yb1 = 0.0
            yb2 = 0.0
            yb3 = 0.0
            yc0 = 0.0
            yc1 = 0.0
            yc2 = 0.0
            yc3 = 0.0
            yd0 = 0.0
            yd1 = 0.0
            yd2 = 0.0
            yd3 = 0.0
            for j in range(0, k + 1):
                b4 = 4 * j
                ya0 += yr[b4 + 0] * lrr[o + b4 + 0]
                yb0 += yi[b4 + 0] * lir[o + b4 + 0]
                yc0 += yr[b4 + 0] * lir[o + b4 + 0]
                yd0 += yi[b4 + 0] * lrr[o + b4 + 0]
                ya1 += yr[b4 + 1] * lrr[o + b4 + 1]
                yb1 += yi[b4 + 1] * lir[o + b4 + 1]
                yc1 += yr[b4 + 1] * lir[o + b4 + 1]
                yd1 += yi[b4 + 1] * lrr[o + b4 + 1]
                ya2 += yr[b4 + 2] * lrr[o + b4 + 2]
                yb2 += yi[b4 + 2] * lir[o + b4 + 2]
                yc2 += yr[b4 + 2] * lir[o + b4 + 2]
                yd2 += yi[b4 + 2] * lrr[o + b4 + 2]
                ya3 += yr[b4 + 3] * lrr[o + b4 + 3]
                yb3 += yi[b4 + 3] * lir[o + b4 + 3]
                yc3 += yr[b4 + 3] * lir[o + b4 + 3]
                yd3 += yi[b4 + 3] * lrr[o + b4 + 3]
            yr[k5 + 0] = (ya0 - yb0) * r
            yr[k5 + 1] = (ya1 - yb1) * r
            yr[k5 + 2] = (ya2 - yb2) * r
            yr[k5 + 3] = (ya3 - yb3) * r
            yi[k5 + 0] = (yc0 + yd0) * r
            yi[k5 + 1] = (yc1 + yd1) * r
            yi[k5 + 2] = (yc2 + yd2) * r
            yi[k5 + 3] = (yc3 + yd3) * r
        n4 = 4 * n
        for lane in range(L):
            tw = tol * min(wcap[lane], max(1.0, abs(w[lane])))
            g1 = max(abs(tt[n4 + lane]) / tol, abs(ww[n4 + lane]) / tw)
            g2 = max(abs(tt[n4 - 4 + lane]) / tol, abs(ww[n4 - 4 + lane]) / tw)
            hl = 1e300
            if g1 > 0.0:
                hl = g1 ** (-inv_n)
            if g2 > 0.0:
                hl = min(hl, g2 ** (-inv_n1))
            hr[lane] = hl
            h[lane] = min(hl, E1[lane] - E[lane])
        ha0 = tt[n4 + 0]
        ha1 = tt[n4 + 1]
        ha2 = tt[n4 + 2]
        ha3 = tt[n4 + 3]
        hb0 = ww[n4 + 0]
        hb1 = ww[n4 + 1]
        hb2 = ww[n4 + 2]
        hb3 = ww[n4 + 3]
        hh0 = h[0]
        hh1 = h[1]
        hh2 = h[2]
        hh3 = h[3]
        for k in range(n - 1, -1, -1):
            k4 = 4 * k
            ha0 = ha0 * hh0 + tt[k4 + 0]
            ha1 = ha1 * hh1 + tt[k4 + 1]
            ha2 = ha2 * hh2 + tt[k4 + 2]
            ha3 = ha3 * hh3 + tt[k4 + 3]
            hb0 = hb0 * hh0 + ww[k4 + 0]
            hb1 = hb1 * hh1 + ww[k4 + 1]
            hb2 = hb2 * hh2 + ww[k4 + 2]
            hb3 = hb3 * hh3 + ww[k4 + 3]
        tmp[0] = ha0
        tmp[1] = ha1
        tmp[2] = ha2
        tmp[3] = ha3
        tmp[4 + 0] = hb0
        tmp[4 + 1] = hb1
        tmp[4 + 2] = hb2
        tmp[4 + 3] = hb3
        for lane in range(L):
            if not active[lane]:
                continue
            a = tmp[lane]
            b = tmp[4 + lane]
            hl = hr[lane]
            st = STATUS_OK
            if not (hl == hl):
                st = STATUS_NONFINITE
            elif hl < 1e-14 * max(1.0, abs(E[lane])):
                st = STATUS_STEP_UNDERFLOW
            elif not (math.isfinite(a) and math.isfinite(b)):
                st = STATUS_NONFINITE
            if st != STATUS_OK:
                status[lane] = st
                active[lane] = False
                ended += 1
                continue
            steps[lane] += 1
            t_, kk = shift(a)
            th[lane] = t_
            ksh[lane] += kk
            w[lane] = b
            if E[lane] + hl >= E1[lane]:
                E[lane] = E1[lane]
                active[lane] = False
                ended += 1
            else:
                E[lane] = E[lane] + hl
                if steps[lane] >= max_steps:
                    status[lane] = STATUS_MAX_STEPS
                    active[lane] = False
                    ended += 1
    return ended


_A = nbt.float64[::1]
_SIG = nbt.int64(
    _A,
    _A,
    _A,
    _A,
    _A,
    _A,
    nbt.boolean[::1],
    nbt.int64[::1],
    nbt.int64[::1],
    nbt.float64,
    nbt.float64,
    nbt.float64,
    nbt.float64,
    nbt.int64,
    nbt.int64,
    _A,
    nbt.float64[:, ::1],
)


def _compile_slp(func, sig):
    """njit func for sig (compiled now, or loaded from the cache) with LLVM's SLP
    vectoriser on.  numba leaves it off by default (numba.core.config.SLP_VECTORIZE);
    it reads the setting when it builds the optimisation passes, so it is switched on
    only while this one function compiles.  The vectorised code stays vectorised when
    it is linked into its callers."""
    prev = nbconfig.SLP_VECTORIZE
    nbconfig.SLP_VECTORIZE = 1
    try:
        return njit(sig, cache=True, fastmath=_FML)(func)
    finally:
        nbconfig.SLP_VECTORIZE = prev


lanes_arcs = _compile_slp(_lanes_arcs, _SIG)


# ---------------------------------------------------------------- the lane scheduler
# stages of a lane's current arc (see _run_lanes)
_IDLE = 0  # no work
_IN = 1  # near field, -E_c1 -> 0
_OUT = 2  # near field, E_prev -> candidate E_c2
_TAIL = 3  # Taylor from E_prev to aphelion (far field refused on the way out)
_WHOLE = 4  # Taylor over the whole orbit


@njit(cache=True)
def _start_orbit(
    lane, th_in, w_in, far, e, sig, sqe, tol, cand, E, E1, th, w, ksh, wcap, stage, keep
):
    """Set lane up for one orbit from the aphelion state (th_in, w_in): the incoming far
    field (`far_in`, as in ``_map_one`` of spinmodel/engine/api.py) and the arc the near
    field then integrates.  keep[lane] holds (ewa, eta, e2a) for the way out."""
    pi = math.pi
    th0, k0 = shift(th_in)
    ksh[lane] = k0
    if far and abs(w_in) >= OMEGA_FAR_MIN:
        j1, th1, w1, ewa, eta, e2a = far_in(th0, w_in, e, sig, sqe, tol, cand)
        if j1 >= 0:
            th1, k1 = shift(th1)
            ksh[lane] += k1
            E[lane] = -cand[j1]
            E1[lane] = 0.0
            th[lane] = th1
            w[lane] = w1
            wcap[lane] = math.inf
            stage[lane] = _IN
            keep[lane, 0] = ewa
            keep[lane, 1] = eta
            keep[lane, 2] = e2a
            return
    E[lane] = -pi
    E1[lane] = pi
    th[lane] = th0
    w[lane] = w_in
    wcap[lane] = OMEGA_SCALE_CAP
    stage[lane] = _WHOLE


@njit(cache=True)
def _next_arc(lane, e, sig, sqe, tol, cand, E, E1, th, w, ksh, wcap, stage, jc, keep):
    """After lane's arc ended normally: set its next arc and return False, or finish the
    orbit (th[lane], w[lane] := the aphelion state, theta unwrapped) and return True.
    The same sequence of arcs as ``_map_one``."""
    pi = math.pi
    nc = cand.shape[0]
    s = stage[lane]
    if s == _IN or s == _OUT:
        if s == _IN:
            j2 = -1
            if abs(w[lane]) >= OMEGA_FAR_MIN:
                j2 = _choose(
                    cand,
                    w[lane],
                    e,
                    sig,
                    sqe,
                    tol,
                    keep[lane, 0],
                    keep[lane, 1],
                    keep[lane, 2],
                    0,
                    False,
                )
        else:
            ok, th2, w2 = far_out(E[lane], th[lane], w[lane], e, sig, sqe, tol)
            if ok:
                th[lane] = unshift(th2, ksh[lane])
                w[lane] = w2
                return True
            j2 = jc[lane] + 1
            if j2 >= nc:
                j2 = -1
        if j2 >= 0:
            jc[lane] = j2
            E1[lane] = cand[j2]
            stage[lane] = _OUT
        else:
            E1[lane] = pi
            wcap[lane] = OMEGA_SCALE_CAP
            stage[lane] = _TAIL
        return False
    th[lane] = unshift(th[lane], ksh[lane])
    return True


@njit(cache=True)
def run_lanes(
    th0,
    w0,
    e,
    sig,
    tol_t,
    tol,
    far,
    n_orbits,
    record_every,
    stop_above,
    stop_below,
    max_steps,
    wrap,
    th_h,
    w_h,
    turns_h,
    orb_h,
    nrec,
    status,
    done,
    steps_out,
):
    """Iterate the aphelion map along len(th0) independent chains of n_orbits orbits each,
    LANES chains at a time (a lane takes the next chain as soon as its chain ends).

    Each chain does exactly what ``_iterate_kernel`` does with ``_map_one`` (the same
    far field, near-field arcs, fall-backs, wrap, records and stop rules), only with the
    near-field steps taken in lanes.  Outputs (per chain c): records th_h[c, :nrec[c]],
    w_h, turns_h, orb_h; status[c]; orbits done[c]; Taylor steps of its last orbit in
    steps_out[c].  far: use the far field (method "auto"); else Taylor throughout.
    """
    L = LANES
    nch = th0.shape[0]
    sqe = math.sqrt(1.0 - e * e)
    n = order_for(tol_t)
    cand = _candidates(e)
    ifac = inverse_factorials(n + 1)
    buf = lanes_buffer(n)
    E = np.zeros(L)
    E1 = np.zeros(L)
    th = np.zeros(L)
    w = np.zeros(L)
    ksh = np.zeros(L)
    wcap = np.full(L, OMEGA_SCALE_CAP)
    active = np.zeros(L, dtype=np.bool_)
    lst = np.zeros(L, dtype=np.int64)
    lsteps = np.zeros(L, dtype=np.int64)
    stage = np.zeros(L, dtype=np.int64)
    jc = np.zeros(L, dtype=np.int64)
    keep = np.zeros((L, 3))
    chain = np.full(L, -1, dtype=np.int64)
    turns = np.zeros(L)
    nxt = 0
    for c in range(nch):
        th_h[c, 0] = th0[c]
        w_h[c, 0] = w0[c]
        turns_h[c, 0] = 0.0
        orb_h[c, 0] = 0
        nrec[c] = 1
        status[c] = STATUS_OK
        done[c] = 0
        steps_out[c] = 0
    while True:
        for lane in range(L):
            # give the lane work until it has an arc to integrate, or no chain is left
            while not active[lane]:
                c = chain[lane]
                if c < 0:
                    if nxt >= nch:
                        break
                    c = nxt
                    nxt += 1
                    chain[lane] = c
                    turns[lane] = 0.0
                    lsteps[lane] = 0
                    if not (math.isfinite(th0[c]) and math.isfinite(w0[c])):
                        lst[lane] = STATUS_NONFINITE
                        th[lane] = th0[c]
                        w[lane] = w0[c]
                        stage[lane] = _IDLE
                    else:
                        _start_orbit(
                            lane,
                            th0[c],
                            w0[c],
                            far,
                            e,
                            sig,
                            sqe,
                            tol,
                            cand,
                            E,
                            E1,
                            th,
                            w,
                            ksh,
                            wcap,
                            stage,
                            keep,
                        )
                        lst[lane] = STATUS_OK
                finished = False
                if lst[lane] != STATUS_OK:
                    th[lane] = unshift(th[lane], ksh[lane]) if stage[lane] != _IDLE else th[lane]
                    finished = True
                elif E[lane] >= E1[lane] and stage[lane] != _IDLE:
                    finished = _next_arc(
                        lane, e, sig, sqe, tol, cand, E, E1, th, w, ksh, wcap, stage, jc, keep
                    )
                if not finished:
                    if E[lane] < E1[lane]:
                        active[lane] = True
                    continue
                # the orbit of chain c ended: th[lane], w[lane] hold its aphelion state
                st = lst[lane]
                a = th[lane]
                b = w[lane]
                if st == STATUS_OK and not (math.isfinite(a) and math.isfinite(b)):
                    st = STATUS_NONFINITE
                if wrap and st == STATUS_OK:
                    tr = math.floor(a / TWO_PI)
                    a = a - TWO_PI * tr
                    turns[lane] += tr
                i = done[c] + 1
                done[c] = i
                steps_out[c] = lsteps[lane]
                if st == STATUS_OK:
                    if abs(b) >= stop_above:
                        st = STATUS_STOP_ABOVE
                    elif abs(b) <= stop_below:
                        st = STATUS_STOP_BELOW
                if st != STATUS_OK or i % record_every == 0:
                    k = nrec[c]
                    if k < th_h.shape[1]:
                        th_h[c, k] = a
                        w_h[c, k] = b
                        turns_h[c, k] = turns[lane]
                        orb_h[c, k] = i
                        nrec[c] = k + 1
                if st != STATUS_OK or i >= n_orbits:
                    status[c] = st
                    chain[lane] = -1
                    stage[lane] = _IDLE
                    continue
                lsteps[lane] = 0
                _start_orbit(
                    lane, a, b, far, e, sig, sqe, tol, cand, E, E1, th, w, ksh, wcap, stage, keep
                )
        if not active.any():
            break
        lanes_arcs(
            E,
            E1,
            th,
            w,
            ksh,
            wcap,
            active,
            lst,
            lsteps,
            e,
            sig,
            sqe,
            tol_t,
            n,
            max_steps,
            ifac,
            buf,
        )
