"""The YORP torque in the surrogate walks: the per-orbit increment split around pericentre.

A surrogate holds the zero-torque one-orbit map. With the rotation-averaged torque
d2 theta/dt2 += Y (a/r)^2 (`spinmodel.yorp`), an orbit from aphelion to aphelion is, to
first order in the torque, the zero-torque orbit between two increments:

    (theta, omega) -> (theta + pre_theta, omega + pre_omega) -> surrogate orbit
                   -> + (post_theta, post_omega),

with s the time from pericentre (1/n), J = int_0^pi (a/r)^2 ds = pi / sqrt(1 - e^2) and
I1 = int_0^pi s (a/r)^2 ds:

    pre  = (Y I1 - pi Y J, Y J),     post = (Y (pi J - I1), Y J).

The pre-increment, followed by the free rotation to pericentre, gives exactly the
pericentre state of the orbit with the torque (theta_peri = theta + pi omega + Y I1,
omega_peri = omega + Y J), which is what the gravity kick sees; the sum of both with the
free rotation is the whole orbit's torque share (pi v, v), v = 2 Y J per orbit. At sigma = 0
it is exact; the error is the torque acting during the kick (order sigma Y), measured
against the exact map with the torque by docs/studies/yorp_surrogate_check.py.

`orbit_increment` is the closed form (also `spinmodel.breakup.yorp_fission.split_increment`,
the split walks' increment), `kernel_increment` the four numbers a walk kernel adds
(`spinmodel.walkkernel.walk_loop_torque`), `one_orbit` one surrogate orbit with them.

Domain: the surrogate's spin range (a step whose pre-incremented spin leaves the store
ends the chain as leaving it). Below the pericentre rate f'_peri (`yorp.pericentre_rate`)
the rotation average does not hold (`yorp.check_averaging`); the walks apply the increment
there too, as the exact walks apply the torque at every spin, and their datasets say so
(``yorp_averaging``).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ParameterError, check_real


def orbit_increment(y: float, e: float) -> tuple[float, float, float, float]:
    """(pre_theta, pre_omega, post_theta, post_omega) of the torque Y (n^2) at eccentricity e.

    rad and n; zero torque gives four zeros.
    """
    from scipy.integrate import quad

    ecc = check_real("e", e, lo=0.0, hi=1.0)
    y = check_real("yorp", y)
    jj = math.pi / math.sqrt(1.0 - ecc * ecc)
    # I1 in the eccentric anomaly u: s = u - e sin u, (a/r)^2 ds = du / (1 - e cos u)
    i1 = quad(lambda u: (u - ecc * math.sin(u)) / (1.0 - ecc * math.cos(u)), 0.0, math.pi,
              epsabs=1e-13, epsrel=1e-13)[0]  # fmt: skip
    return y * i1 - math.pi * y * jj, y * jj, y * (math.pi * jj - i1), y * jj


def kernel_increment(y: float, e: float, redraws_angle: bool) -> tuple[float, float, float, float]:
    """The increments a walk kernel adds: `orbit_increment`, without the angle parts for a
    kind that redraws its angle every orbit (random-theta: a shift of a uniform angle is
    uniform, and the next angle is drawn afresh)."""
    pre_t, pre_w, post_t, post_w = orbit_increment(y, e)
    if redraws_angle:
        return 0.0, pre_w, 0.0, post_w
    return pre_t, pre_w, post_t, post_w


def torque_kernel(cls):
    """The compiled chains of kind class ``cls`` with the per-orbit increment, or None.

    The kind's ``torque_kernel`` attribute, else the ``torque_kernel`` of the module that
    defines its ``walk_kernel`` (the symplectic kind's kernels module); a kind without one
    (a plug-in written before the torque) has no walks with a torque.
    """
    import importlib

    k = getattr(cls, "torque_kernel", None)
    if k is not None:
        return k
    func = getattr(getattr(cls, "walk_kernel", None), "py_func", None)
    if func is None:
        return None
    return getattr(importlib.import_module(func.__module__), "torque_kernel", None)


def one_orbit(surrogate, y: float, theta, omega) -> tuple[np.ndarray, np.ndarray]:
    """One orbit of ``surrogate`` with the torque Y: pre-increment, the surrogate's orbit,
    post-increment. Returns (theta', omega'); NaN where the surrogate is left.

    For a kind that redraws its angle (random-theta) the orbit is evaluated at the given
    aphelion angle shifted by the pre-increment (its store's d_omega(theta_ap, omega)), and
    theta' is that angle plus the free rotation: a deterministic check of its table and
    increment.
    """
    pre_t, pre_w, post_t, post_w = orbit_increment(y, surrogate.e)
    th = np.asarray(theta, dtype=float) + pre_t
    om = np.asarray(omega, dtype=float) + pre_w
    if getattr(surrogate, "redraws_angle", False):
        if not hasattr(surrogate, "d_omega"):
            raise ParameterError(
                f"the {surrogate.kind!r} surrogate has no d_omega table; accepted: a grid kind"
            )
        d = surrogate.d_omega(np.mod(th, math.pi), om)
        w1 = om + d
        t1 = th + math.pi * (om + w1)
    else:
        t1, w1 = surrogate.update(th, om)
    return t1 + post_t, w1 + post_w


__all__ = ["kernel_increment", "one_orbit", "orbit_increment", "torque_kernel"]
