"""The theta-star kind (the high-fidelity method of the authors' notebook).

theta*_i = (theta_ap,i + pi omega_i) mod pi, omega_{i+1} = omega_i + d_omega(omega_i, theta*_i),
theta_ap,i+1 = theta_ap,i + pi (omega_i + omega_{i+1}) + d_phi(omega_i, theta*_i), from a grid
store of d_omega and d_phi over (omega, theta*). `theta_star_update` is the one statement
of this step: the walk kernel, the vectorised `ThetaStarSurrogate.update` and the cost
measurement of `spinmodel.symplectic.accuracy_report` all run it.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..interp import padded_eval_pair
from ..walkkernel import LEFT_ABOVE, LEFT_BELOW, RUNNING, walk_loop, walk_loop_torque
from .interpolated import Surrogate

_INV_PI = 1.0 / math.pi
_INV_2PI = 0.5 / math.pi


@nb.njit(cache=True, inline="always")
def theta_star_update(P1, P2, n_w, n_p, w0, dw, method, theta, omega):
    """One orbit of the theta-star map: (theta' unwrapped, omega'); NaN outside the grid.

    ``theta`` is the aphelion angle (rad, any real value), ``omega`` the spin (n).
    """
    # multiplying by 1/pi instead of dividing changes floor() only within rounding of a
    # multiple of pi, and keeps the divider off the walk kernel's critical path
    ts = theta + math.pi * omega
    ts = ts - math.pi * math.floor(ts * _INV_PI)
    d, dphi = padded_eval_pair(P1, P2, n_w, n_p, w0, dw, method, omega, ts)
    new = omega + d
    return theta + math.pi * (omega + new) + dphi, new


@nb.njit(cache=True, inline="always")
def _walk_step(P1, P2, n_w, n_p, w0, dw, method, theta, omega, s):
    """The walk's step: one orbit, theta' reduced to [0, 2 pi)."""
    th1, w1 = theta_star_update(P1, P2, n_w, n_p, w0, dw, method, theta, omega)
    if w1 != w1:
        return theta, omega, LEFT_BELOW if omega < w0 else LEFT_ABOVE
    return th1 - 2 * math.pi * math.floor(th1 * _INV_2PI), w1, RUNNING


@nb.njit(cache=True)
def walk_kernel(
    P1, P2, n_w, n_p, w0, dw, method, chains, seed, n_orbits, start_lo, start_hi, given, pf,
    pi_, out_f, out_i, rec, hist,
):  # fmt: skip
    """Chains of the theta-star map (`spinmodel.walkkernel.walk_loop`)."""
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
def _update_many(P1, P2, n_w, n_p, w0, dw, method, theta, omega, t_out, w_out):
    for k in range(theta.size):
        t_out[k], w_out[k] = theta_star_update(P1, P2, n_w, n_p, w0, dw, method, theta[k], omega[k])


class ThetaStarSurrogate(Surrogate):
    """A theta-star store served as a deterministic map of (theta_ap, omega)."""

    kind = "theta-star"
    walk_kernel = staticmethod(walk_kernel)
    #: the walk kernel with the YORP torque's per-orbit increment (`spinmodel.walks.torque`)
    torque_kernel = staticmethod(torque_kernel)
    redraws_angle = False
    default_interpolation = "bicubic"

    def update(self, theta, omega, uniforms=None):
        """One orbit from (theta rad, omega n): (theta' unwrapped, omega'), NaN outside
        the grid (or raised / clamped, by the ``outside`` policy)."""
        omega = self._omega(omega)
        theta, omega = np.broadcast_arrays(np.asarray(theta, float), omega)
        t = self.kernel_tables()
        t1 = np.empty(omega.size)
        w1 = np.empty(omega.size)
        _update_many(
            *t,
            np.ascontiguousarray(theta.ravel()),
            np.ascontiguousarray(omega.ravel()),
            t1,
            w1,
        )
        return t1.reshape(omega.shape), w1.reshape(omega.shape)
